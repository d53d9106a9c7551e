"""Inputs of the NNMPC predictor, built from what the planner sees (grid states).

One sample = one target-lane human at a decision instant t0: its last ``HISTORY``
grid observations (gap to the ego in m, its speed, the gap to and speed of its leader
in the target lane), the ego's (speed m/s, lateral offset m) at the same instants,
and a candidate ego plan over ``HORIZON`` decision periods (the ego's displacement
from its position at t0 in m, speed, offset). The
network sees one sequence of ``HISTORY + HORIZON`` steps of ``N_FEATURES`` values and
predicts, for each future step k, the residual of the human's displacement over the
constant-velocity one: Δx_k = v0·k·dt + r_k.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from planner.grid import GridConfig, GridState

HISTORY = 6  # decision instants of history (s at dt = 1 s), t0 included
HORIZON = 8  # decision periods predicted
N_FEATURES = 7
LEAD_GAP_MAX = 30.0  # m: a leader farther (or none) counts as this far
N_HISTORY = 6  # columns of human_history
GAP_SCALE = 10.0  # m
SPEED_SCALE = 8.0  # m/s


def _leader(s: GridState, vid: str, x: int, v: int, cfg: GridConfig) -> list[float]:
    """[gap (m, front to front, <= LEAD_GAP_MAX), speed] of the nearest target-lane
    human ahead of the one at x; none within the window: LEAD_GAP_MAX at its own speed."""
    ahead = [h for h in s.humans if h.lane == 1 and h.vid != vid and h.x > x]
    if not ahead:
        return [LEAD_GAP_MAX, float(cfg.mps(v))]
    lead = min(ahead, key=lambda h: h.x)
    return [min((lead.x - x) * cfg.cell, LEAD_GAP_MAX), float(cfg.mps(lead.v))]


def human_history(states: Sequence[GridState], vid: str, cfg: GridConfig) -> np.ndarray:
    """(HISTORY, N_HISTORY) array [gap to the ego (m, human front − ego front), human
    speed, ego speed (m/s), ego offset (m), leader gap (m), leader speed] over the last
    HISTORY states (oldest first).

    Fewer states, or instants at which the human was outside the window, are padded
    with the nearest later instant at which it was seen; the last state must hold it.
    """
    states = list(states)[-HISTORY:]
    rows: list[list[float] | None] = []
    for s in states:
        h = s.human(vid)
        ego = [float(cfg.mps(s.ego_v)), s.ego_lat * cfg.lat_unit]
        rows.append(
            None
            if h is None
            else [h.x * cfg.cell, float(cfg.mps(h.v)), *ego, *_leader(s, vid, h.x, h.v, cfg)]
        )
    if rows[-1] is None:
        raise ValueError(f"human_history: {vid!r} is not in the last state")
    for i in range(len(rows) - 2, -1, -1):
        if rows[i] is None:
            rows[i] = rows[i + 1]
    out = np.array(rows, dtype=float)
    if len(out) < HISTORY:
        out = np.vstack([np.repeat(out[:1], HISTORY - len(out), axis=0), out])
    return out


def encode(history: np.ndarray, plan: np.ndarray, cfg: GridConfig) -> np.ndarray:
    """Network input (N, HISTORY + HORIZON, N_FEATURES) from histories (N, HISTORY,
    N_HISTORY) (:func:`human_history`) and ego plans (N, HORIZON, 3): [displacement
    from t0 (m), speed (m/s), offset (m)].

    History steps: [gap, v_h, v_e, offset/lane width, leader gap, leader speed, 0]. Plan
    steps, with the human and its leader extrapolated at constant velocity: [gap the
    human would have (x_h0 + v_h0·k·dt − ego displacement), v_h0, v_e, offset/lane
    width, leader gap (clipped to 0..LEAD_GAP_MAX), leader speed, 1]; gaps over
    GAP_SCALE, speeds over SPEED_SCALE.
    """
    n = history.shape[0]
    hist = np.empty((n, HISTORY, N_FEATURES))
    hist[..., 0] = history[..., 0] / GAP_SCALE
    hist[..., 1] = history[..., 1] / SPEED_SCALE
    hist[..., 2] = history[..., 2] / SPEED_SCALE
    hist[..., 3] = history[..., 3] / cfg.lane_width
    hist[..., 4] = history[..., 4] / GAP_SCALE
    hist[..., 5] = history[..., 5] / SPEED_SCALE
    hist[..., 6] = 0.0
    gap0 = history[:, -1, 0:1]
    v0 = history[:, -1, 1:2]
    lgap0 = history[:, -1, 4:5]
    lv0 = history[:, -1, 5:6]
    k = np.arange(1, HORIZON + 1)[None, :] * cfg.dt
    fut = np.empty((n, HORIZON, N_FEATURES))
    fut[..., 0] = (gap0 + v0 * k - plan[..., 0]) / GAP_SCALE
    fut[..., 1] = v0 / SPEED_SCALE
    fut[..., 2] = plan[..., 1] / SPEED_SCALE
    fut[..., 3] = plan[..., 2] / cfg.lane_width
    fut[..., 4] = np.clip(lgap0 + (lv0 - v0) * k, 0.0, LEAD_GAP_MAX) / GAP_SCALE
    fut[..., 5] = lv0 / SPEED_SCALE
    fut[..., 6] = 1.0
    return np.concatenate([hist, fut], axis=1)


def constant_velocity(history: np.ndarray, cfg: GridConfig) -> np.ndarray:
    """(N, HORIZON) displacements (m) of each human at its last observed speed."""
    k = np.arange(1, HORIZON + 1)[None, :] * cfg.dt
    return history[:, -1, 1:2] * k
