"""Quantal level-k policies: pi(a|s) proportional to exp(lambda * Q_k(s, a))."""

from __future__ import annotations

import math

import numpy as np

from planner.grid import GridState
from planner.levelk import QTables


def quantal(q: np.ndarray, lam: float) -> np.ndarray:
    """Softmax of ``lam * q`` along the last axis; stable for any lam > 0 and any q."""
    if not lam > 0:
        raise ValueError(f"rationality lambda must be > 0, got {lam}")
    z = lam * (np.asarray(q, dtype=np.float64) - np.max(q, axis=-1, keepdims=True))
    e = np.exp(z)
    return e / e.sum(axis=-1, keepdims=True)


def quantal_row(q: tuple[float, ...] | list[float], lam: float) -> tuple[float, ...]:
    """Pure-Python softmax for a handful of actions (the MCTS hot path)."""
    m = max(q)
    e = [math.exp(lam * (x - m)) for x in q]
    s = sum(e)
    return tuple(x / s for x in e)


class PolicyTable:
    """Quantal policies of a human for every hypothesis theta = (k, lambda).

    Rows are memoised per pair-state index, so repeated look-ups in the search are cheap.
    ``thetas`` lists (k, lambda) in belief order.
    """

    def __init__(self, tables: QTables, lambdas: tuple[float, ...]):
        if not lambdas or any(not lam > 0 for lam in lambdas):
            raise ValueError(f"lambdas must be a non-empty tuple of values > 0, got {lambdas}")
        self.tables = tables
        self.lambdas = tuple(float(x) for x in lambdas)
        self.thetas: tuple[tuple[int, float], ...] = tuple(
            (k, lam) for k in range(1, tables.k_max + 1) for lam in self.lambdas
        )
        self._q = [tables.human[k] for k in range(1, tables.k_max + 1)]
        self._memo: dict[int, tuple[tuple[float, ...], ...]] = {}

    def rows(self, index: int) -> tuple[tuple[float, ...], ...]:
        """pi_theta(. | s) for each theta at pair-state ``index``: n_theta tuples of 3."""
        got = self._memo.get(index)
        if got is None:
            out: list[tuple[float, ...]] = []
            for q in self._q:
                qs = q[index].tolist()
                out.extend(quantal_row(qs, lam) for lam in self.lambdas)
            got = tuple(out)
            self._memo[index] = got
        return got

    def k_of(self, theta: int) -> int:
        return self.thetas[theta][0]


def pair_policy(
    tables: QTables, k: int, lam: float, ego_lat: int, ego_v: int, rel: int | None, hv: int, d: int
) -> np.ndarray:
    """pi(ACCEL, DECEL, KEEP) of a level-k human at relative position ``rel`` (m; None or
    outside the window = absent, its free-driving policy) and speed ``hv`` (m/s)."""
    if not 1 <= k <= tables.k_max:
        raise ValueError(f"level k must be in 1..{tables.k_max}, got {k}")
    return quantal(tables.human[k][tables.space.index(ego_lat, ego_v, rel, hv, d)], lam)


def human_policy(tables: QTables, state: GridState, vid: str, k: int, lam: float) -> np.ndarray:
    """pi(ACCEL, DECEL, KEEP) of the ql-k human ``vid`` of ``state`` (target lane)."""
    h = state.human(vid)
    if h is None:
        raise KeyError(f"human {vid!r} is not in the state")
    return pair_policy(tables, k, lam, state.ego_lat, state.ego_v, h.x, h.v, state.obstacle_d)
