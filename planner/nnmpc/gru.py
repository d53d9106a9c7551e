"""The NNMPC predictor's forward pass in numpy (no torch needed to plan).

A one-layer GRU (PyTorch's equations and gate order r, z, n) over the encoded sequence
(:func:`planner.nnmpc.features.encode`), then a linear head on the hidden state of each
plan step: the residual (m) over the constant-velocity displacement.
"""

from __future__ import annotations

import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planner.grid import GridConfig
from planner.nnmpc.features import HISTORY, HORIZON, N_FEATURES, constant_velocity, encode

#: The committed weights (how they were made: results/nnmpc/README.md).
DEFAULT_WEIGHTS = Path(__file__).resolve().parent.parent / "nnmpc_weights.npz"
_KEYS = ("w_ih", "w_hh", "b_ih", "b_hh", "w_out", "b_out")


@dataclass(frozen=True, eq=False)
class GruWeights:
    """GRU weights: w_ih (3H, N_FEATURES), w_hh (3H, H), b_ih and b_hh (3H,), head
    w_out (H,), b_out (scalar array)."""

    w_ih: np.ndarray
    w_hh: np.ndarray
    b_ih: np.ndarray
    b_hh: np.ndarray
    w_out: np.ndarray
    b_out: np.ndarray

    def __post_init__(self) -> None:
        h = self.w_hh.shape[1] if self.w_hh.ndim == 2 else -1
        shapes = {
            "w_ih": (3 * h, N_FEATURES),
            "w_hh": (3 * h, h),
            "b_ih": (3 * h,),
            "b_hh": (3 * h,),
            "w_out": (h,),
            "b_out": (),
        }
        bad = [k for k, shape in shapes.items() if getattr(self, k).shape != shape]
        if h < 1 or bad:
            raise ValueError(f"GruWeights: bad shape of {', '.join(bad) or 'w_hh'}")

    @property
    def hidden(self) -> int:
        return self.w_hh.shape[1]

    def save(self, path: str | Path, **meta: str) -> None:
        """Write an .npz with the arrays and string metadata (``meta_<key>``)."""
        arrays = {k: getattr(self, k) for k in _KEYS}
        arrays.update({f"meta_{k}": np.array(v) for k, v in meta.items()})
        np.savez(path, **arrays)


def load_weights(path: str | Path = DEFAULT_WEIGHTS) -> GruWeights:
    """Weights from an .npz written by :meth:`GruWeights.save`; ValueError naming the
    file and the missing or malformed array."""
    path = Path(path)
    try:
        with np.load(path) as z:
            missing = [k for k in _KEYS if k not in z.files]
            if missing:
                raise ValueError(f"{path}: missing array(s) {', '.join(missing)}")
            arrays = {k: np.asarray(z[k], dtype=float) for k in _KEYS}
    except FileNotFoundError:
        raise ValueError(f"{path}: weights file not found") from None
    except (OSError, EOFError, zipfile.BadZipFile, TypeError) as exc:
        raise ValueError(f"{path}: cannot read weights, not a complete .npz ({exc})") from None
    except ValueError as exc:
        if str(exc).startswith(f"{path}:"):
            raise
        raise ValueError(f"{path}: cannot read weights ({exc})") from None
    bad = [k for k in _KEYS if not np.all(np.isfinite(arrays[k]))]
    if bad:
        raise ValueError(f"{path}: array(s) {', '.join(bad)} hold nan or inf values")
    try:
        return GruWeights(**arrays)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from exc


def weights_meta(path: str | Path = DEFAULT_WEIGHTS) -> dict[str, str]:
    """The string metadata stored with the weights (command, data, commit...)."""
    with np.load(path) as z:
        return {k[5:]: str(z[k]) for k in z.files if k.startswith("meta_")}


def _sigmoid(x: np.ndarray) -> np.ndarray:
    return 0.5 * (1.0 + np.tanh(0.5 * x))


def _gru_steps(w: GruWeights, x: np.ndarray, h: np.ndarray, head: bool) -> np.ndarray:
    """Run the GRU over x (N, T, N_FEATURES) from hidden states h (N, H); returns the
    head's output per step (N, T) if ``head``, else the last hidden state (N, H)."""
    hid = w.hidden
    gi_all = x @ w.w_ih.T + w.b_ih  # (N, T, 3H)
    out = np.empty(x.shape[:2])
    for t in range(x.shape[1]):
        gi = gi_all[:, t]
        gh = h @ w.w_hh.T + w.b_hh
        r = _sigmoid(gi[:, :hid] + gh[:, :hid])
        z = _sigmoid(gi[:, hid : 2 * hid] + gh[:, hid : 2 * hid])
        c = np.tanh(gi[:, 2 * hid :] + r * gh[:, 2 * hid :])
        h = (1.0 - z) * c + z * h
        if head:
            out[:, t] = h @ w.w_out + w.b_out
    return out if head else h


def gru_residuals(w: GruWeights, x: np.ndarray) -> np.ndarray:
    """(N, HORIZON) residuals (m) for inputs x (N, HISTORY + HORIZON, N_FEATURES)."""
    h = _gru_steps(w, x[:, :HISTORY], np.zeros((len(x), w.hidden)), head=False)
    return _gru_steps(w, x[:, HISTORY:], h, head=True)


@dataclass(frozen=True, eq=False)
class GruPredictor:
    """Predicts target-lane humans' displacements (m) over HORIZON steps from their
    histories and candidate ego plans (see :mod:`planner.nnmpc.features`)."""

    weights: GruWeights
    grid: GridConfig

    def displacements(self, history: np.ndarray, plan: np.ndarray) -> np.ndarray:
        """(N, HORIZON) displacements from t0 (m) for histories (N, HISTORY, 4) and
        plans (N, HORIZON, 3)."""
        x = encode(history, plan, self.grid)
        return constant_velocity(history, self.grid) + gru_residuals(self.weights, x)

    def displacements_for_plans(self, history: np.ndarray, plans: np.ndarray) -> np.ndarray:
        """(M, n, HORIZON) displacements (m) of n humans (histories (n, HISTORY,
        N_HISTORY)) under each of M plans (M, HORIZON, 3); the same as
        :meth:`displacements` on every pair, with each history run once and each
        distinct plan once."""
        n, m = len(history), len(plans)
        uniq, inverse = np.unique(plans.reshape(m, -1), axis=0, return_inverse=True)
        u = len(uniq)
        x = encode(
            np.tile(history, (u, 1, 1)),
            np.repeat(uniq.reshape(u, *plans.shape[1:]), n, 0),
            self.grid,
        )  # row j * n + i: plan j, human i
        h = _gru_steps(self.weights, x[:n, :HISTORY], np.zeros((n, self.weights.hidden)), False)
        res = _gru_steps(self.weights, x[:, HISTORY:], np.tile(h, (u, 1)), head=True)
        disp = constant_velocity(history, self.grid)[None] + res.reshape(u, n, -1)
        return disp[inverse.reshape(-1)]


__all__ = ["DEFAULT_WEIGHTS", "GruPredictor", "GruWeights", "HORIZON", "load_weights"]
