"""The baselines on real libsumo: cv-mpc and nnmpc through our controller, sumo-lc left
to SUMO."""

from __future__ import annotations

from pathlib import Path

import pytest
from cosim_helpers import SCENARIOS, copy_scenario, edit_file

from qlk_cosim.sim.episode import EpisodeConfig, run
from qlk_cosim.sim.planners import make_planner

pytestmark = pytest.mark.sumo


@pytest.mark.parametrize("name", ["cv-mpc", "nnmpc", "sumo-lc"])
def test_baseline_merges_safely_past_one_human(name: str) -> None:
    r = run(SCENARIOS / "one_vehicle.sumocfg", make_planner(name, 0), name, 0).episode
    assert (r.outcome, r.collision) == ("merge", False)
    assert r.time_to_merge is not None and abs(r.decisions - r.time_to_merge) <= 1.0
    assert r.min_gap > 3.0  # both keep wide margins (the gap rule / SUMO's safety checks)


@pytest.mark.parametrize("name", ["cv-mpc", "nnmpc", "sumo-lc"])
def test_baseline_merges_into_an_empty_target_lane_without_collision(
    name: str, tmp_path: Path
) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle", drop="h0")
    r = run(cfg, make_planner(name, 0), name, 0).episode
    assert r.outcome == "merge"
    assert not r.collision
    assert r.time_to_merge is not None and r.time_to_merge < 15.0


def test_sumo_lc_ego_is_driven_by_sumo_not_by_our_controller(tmp_path: Path) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle", drop="h0")
    ecfg = EpisodeConfig(trace=True)
    r = run(cfg, make_planner("sumo-lc", 0), "sumo-lc", 0, ecfg).episode
    assert {row["action"] for row in r.trace} == {""}  # no action was sent
    assert max(row["ego_speed"] for row in r.trace) > 1.0  # SUMO drove it anyway
    assert r.mean_rollouts == 0.0


def test_sumo_lc_does_not_collide_with_a_human_starting_alongside(tmp_path: Path) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle")
    rou = tmp_path / "one.rou.xml"
    edit_file(rou, 'departPos="92.00"', 'departPos="100.00"')
    r = run(cfg, make_planner("sumo-lc", 0), "sumo-lc", 0, EpisodeConfig(yielding=False))
    assert r.episode.outcome != "collision"
