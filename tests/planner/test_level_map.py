"""Where levels 1 and 2 disagree: the merge band, and the ``levels`` command."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from planner.grid import HumanAction
from planner.level_map import merge_band_mask, merge_band_summary, tv_all
from planner.levelk import QTables
from planner.policy import quantal


def _pi(tables: QTables, k, lat, ve, rel, hv, d=30, lam=3.0):
    return quantal(tables.human[k][tables.space.index(lat, ve, rel, hv, d)], lam)


def test_levels_disagree_in_the_merge_band(tables: QTables) -> None:
    # Measured: mean TV 0.110 over the band, 0.292 over its signalling states (MODEL_VERSION
    # 7: issue 8's levels with issue 9's 1 m collision margin; the levels alone 0.124 /
    # 0.330; MODEL_VERSION 5, 2 s headway and a strong pull toward 5 m/s: 0.146 / 0.379;
    # before issue 8: 0.054 and 0.168).
    # The paper road's grid at its 11 m/s top speed (issue 33): a band of 45000 states,
    # mean TV 0.119, signalling states 0.285.
    s = merge_band_summary(tables)
    assert s.states == 45000
    assert s.mean_tv > 0.10
    assert s.signal_mean_tv > 0.27


def test_level1_makes_room_and_level2_drives_on_behind_a_signalling_ego(tables: QTables) -> None:
    # The ego nudges at 2 m/s; the human 10 m behind at 4 m/s (outside the old 1 s headway).
    # Level 2 drives on: it keeps its speed or speeds up, it does not brake.
    nudge = tables.cfg.nudge_units
    p1 = _pi(tables, 1, nudge, 2, -10, 4)
    p2 = _pi(tables, 2, nudge, 2, -10, 4)
    assert p1[HumanAction.DECEL] > 0.7
    assert p2[HumanAction.DECEL] < 0.1


def test_total_variation_is_near_zero_far_ahead_and_bounded_everywhere(tables: QTables) -> None:
    tv = tv_all(tables)
    assert tv.min() >= 0.0 and tv.max() <= 1.0 + 1e-9
    c = tables.space.components()
    # A human 15-20 m ahead of an ego in its own lane that is not closing on it: the
    # levels agree (an ego that speeds up 3 m/s in a step can close on it in a few states).
    ahead = ~c["absent"] & (c["rel"] >= 15) & (c["lat"] == 0) & (c["ve"] <= c["hv"])
    # (0.993 of them below 0.05 on the 11 m/s grid, 0.995+ on the old 8 m/s one)
    assert np.mean(tv[ahead] < 0.05) > 0.99 and tv[ahead].mean() < 0.005
    assert not np.any(merge_band_mask(tables) & ahead)


def test_levels_command_prints_the_summary_and_writes_the_map(
    qtable_cache: Path, tables: QTables, tmp_path: Path, capsys
) -> None:
    from qlk_cosim.cli import main

    out = tmp_path / "levels.png"
    assert main(["levels", "--out", str(out), "--cache-dir", str(qtable_cache)]) == 0
    text = capsys.readouterr().out
    # 0.146 (v5), 0.133 (v5 + 1 m collision margin), 0.124 (issue 8 levels, no margin), 0.110
    # (both), 0.108 (issue 25: the ego speeds up 3 m/s and brakes 2 m/s per step), 0.115
    # (issue 34: a crossing can be aborted while the body is in its own lane), 0.119 (issue
    # 33: the paper road's grid to 11 m/s, its band of 45000 states)
    assert "merge band (45000 states): mean TV 0.119" in text
    assert out.stat().st_size > 10_000
    assert main(["levels", "--out", str(tmp_path / "x.png"), "--lam", "0"]) == 2
    assert "--lam must be > 0" in capsys.readouterr().err
