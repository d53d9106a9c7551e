"""Where levels 1 and 2 disagree: total variation between their quantal policies per state.

TV(s) = 1/2 sum_a |pi_1(a|s) - pi_2(a|s)| with pi_k = softmax(lambda Q_k(s, .)), in [0, 1].
The *merge band* is where a merge is decided and beliefs must move: the human 3..20 m
behind the ego (front bumpers, ``rel`` in [-20, -3]) while the ego signals or crosses
(offset from the nudge up to, not including, merged), at typical speeds (ego 1..4 m/s,
human 2..6 m/s) with the obstacle still ahead (distance > the timeout distance).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.levelk import QTables
from planner.policy import quantal

#: Relative positions (m, human front minus ego front) of the merge band.
BAND_REL = (-20, -3)
#: Ego and human speeds (m/s) of the merge band.
BAND_EGO_V = (1, 4)
BAND_HUMAN_V = (2, 6)


@dataclass(frozen=True)
class BandSummary:
    """TV over the merge band: mean, median, share above 0.2, states counted, and the
    mean over its signalling states alone (ego at the nudge offset: while it crosses,
    the lane change can still be aborted, but the level-0 and level-1 egos the two
    levels answer both go on with it in most states, so the levels mostly agree there)."""

    mean_tv: float
    median_tv: float
    frac_above_0_2: float
    states: int
    signal_mean_tv: float

    def line(self) -> str:
        return (
            f"merge band ({self.states} states): mean TV {self.mean_tv:.3f}, median "
            f"{self.median_tv:.3f}, share > 0.2 {self.frac_above_0_2:.2f}; "
            f"signalling states only: mean TV {self.signal_mean_tv:.3f}"
        )


def tv_all(tables: QTables, lam: float = 3.0, k_a: int = 1, k_b: int = 2) -> np.ndarray:
    """TV between the level-``k_a`` and level-``k_b`` quantal policies, one per pair state."""
    pa = quantal(tables.human[k_a], lam)
    pb = quantal(tables.human[k_b], lam)
    return 0.5 * np.abs(pa - pb).sum(axis=1)


def merge_band_mask(tables: QTables) -> np.ndarray:
    """Boolean per pair state: in the merge band (see the module docstring)."""
    cfg = tables.cfg
    c = tables.space.components()
    return (
        ~c["absent"]
        & (c["rel"] >= BAND_REL[0])
        & (c["rel"] <= BAND_REL[1])
        & (c["lat"] >= cfg.nudge_units)
        & (c["lat"] < cfg.merge_units)
        & (c["ve"] >= BAND_EGO_V[0])
        & (c["ve"] <= BAND_EGO_V[1])
        & (c["hv"] >= BAND_HUMAN_V[0])
        & (c["hv"] <= BAND_HUMAN_V[1])
        & (c["d"] > cfg.d_fail_cells)
    )


def merge_band_summary(tables: QTables, lam: float = 3.0) -> BandSummary:
    """TV statistics over the merge band."""
    band = merge_band_mask(tables)
    tv_s = tv_all(tables, lam)
    tv = tv_s[band]
    signal = band & (tables.space.components()["lat"] == tables.cfg.nudge_units)
    return BandSummary(
        float(tv.mean()),
        float(np.median(tv)),
        float((tv > 0.2).mean()),
        int(tv.size),
        float(tv_s[signal].mean()),
    )


def tv_map(tables: QTables, ego_v: int, human_v: int, d: int, lam: float = 3.0) -> np.ndarray:
    """TV over (ego offset index, relative position): shape (n_lat, 2W+1) at the given
    ego speed, human speed (m/s) and obstacle distance (m)."""
    sp = tables.space
    tv = tv_all(tables, lam)
    out = np.empty((sp.n_lat, 2 * sp.window + 1))
    for li, lat in enumerate(sp.lats):
        for j, rel in enumerate(range(-sp.window, sp.window + 1)):
            out[li, j] = tv[sp.index(lat, ego_v, rel, human_v, d)]
    return out
