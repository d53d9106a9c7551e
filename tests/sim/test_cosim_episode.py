"""Episodes on real libsumo with scripted planners: merge, collision, timeout, determinism."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest
from cosim_helpers import CONFIGS, SCENARIOS, Scripted, copy_scenario, edit_file

from planner.grid import EgoAction
from qlk_cosim.sim.episode import EpisodeConfig, run
from qlk_cosim.sim.metrics import MetricsConfig
from qlk_cosim.sim.planners import make_planner
from qlk_cosim.sim.scenario import load_scenario

pytestmark = pytest.mark.sumo

TIMING = ("wall_time", "sumo_time", "mean_planner_time", "backend")


def _stable(row: dict) -> dict:
    return {k: v for k, v in row.items() if k not in TIMING}


def test_gap_merging_script_cannot_merge_into_the_dense_stream_on_seed_0() -> None:
    # Gaps of 4-7 m never reach the script's 18 m window: it waits, safely, until timeout.
    path = SCENARIOS / "dense_stream.sumocfg"
    r = run(path, make_planner("scripted", 0), "scripted", 0).episode
    assert (r.outcome, r.collision, r.time_to_merge) == ("timeout", False, None)


@pytest.mark.parametrize("name", [c for c in CONFIGS if c != "dense_stream"])
def test_gap_merging_script_merges_in_each_scenario_on_seed_0(name: str) -> None:
    # Seed 0 draws aggressive humans; the script waits for a free gap and merges behind.
    path = SCENARIOS / f"{name}.sumocfg"
    r = run(path, make_planner("scripted", 0), "scripted", 0, EpisodeConfig(trace=True)).episode
    assert (r.outcome, r.collision, r.timeout) == ("merge", False, False)
    target = load_scenario(path).lane_width
    last = r.trace[-1]
    assert abs(last["ego_lat"] - target) <= MetricsConfig().merge_tol
    assert all(abs(row["ego_lat"] - target) > MetricsConfig().merge_tol for row in r.trace[:-1])
    assert r.time_to_merge == pytest.approx(r.sim_time)
    assert r.time_to_merge is not None
    assert abs(r.decisions - r.time_to_merge) <= 1.0
    assert r.min_gap > 2.0


def test_ego_merges_into_empty_target_lane_without_collision(tmp_path: Path) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle", drop="h0")
    r = run(cfg, Scripted(EgoAction.LANE_CHANGE), "lc", 0).episode
    assert r.outcome == "merge"
    assert not r.collision
    assert r.time_to_merge is not None and 1.0 < r.time_to_merge < 10.0


def test_ego_driven_into_stopped_vehicle_is_a_rear_end_collision(tmp_path: Path) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle", drop="h0")
    # The safety layer off (issue 9): it would brake for the stopped car.
    ecfg = EpisodeConfig(metrics=MetricsConfig(timeout_distance=-1.0), safety=None)
    r = run(cfg, Scripted(EgoAction.KEEP, cruise=8), "crash", 0, ecfg).episode
    assert r.outcome == "collision"
    assert r.collision_with == "stopped"
    assert r.collision_type == "rear-end"
    assert r.min_gap == 0.0


def test_cutting_in_beside_a_human_is_a_side_collision(tmp_path: Path) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle")
    rou = tmp_path / "one.rou.xml"
    # h0 is alongside when the ego reaches 3 m/s and turns in (aggressive: no yielding).
    edit_file(rou, 'departPos="92.00"', 'departPos="97.00"')
    ecfg = EpisodeConfig(yielding=False, safety=None)  # the safety layer would abort it
    r = run(cfg, Scripted(EgoAction.LANE_CHANGE, 3), "lc", 0, ecfg).episode
    assert r.outcome == "collision"
    assert (r.collision_type, r.collision_with) == ("side", "h0")


def test_ego_that_never_changes_lane_times_out() -> None:
    r = run(SCENARIOS / "two_vehicles.sumocfg", make_planner("keep-lane", 0), "keep", 0).episode
    assert r.outcome == "timeout"
    assert r.time_to_merge is None
    assert not r.collision


def test_standing_ego_times_out_after_15_s() -> None:
    r = run(SCENARIOS / "one_vehicle.sumocfg", Scripted(EgoAction.KEEP, cruise=0), "stand", 0)
    assert r.episode.outcome == "timeout"
    assert r.episode.sim_time == pytest.approx(15.1, abs=0.11)


def test_same_seed_gives_identical_row_and_trace() -> None:
    cfg = EpisodeConfig(trace=True, max_time=12.0)
    a = run(SCENARIOS / "six_vehicles.sumocfg", make_planner("scripted", 4), "s", 4, cfg)
    b = run(SCENARIOS / "six_vehicles.sumocfg", make_planner("scripted", 4), "s", 4, cfg)
    assert _stable(a.row()) == _stable(b.row())
    strip = [{k: v for k, v in r.items() if k != "planner_time"} for r in a.episode.trace]
    assert strip == [{k: v for k, v in r.items() if k != "planner_time"} for r in b.episode.trace]


def test_libsumo_and_traci_agree_on_one_episode() -> None:
    cfg = EpisodeConfig(trace=True, max_time=8.0, yielding=True)
    a = run(SCENARIOS / "two_vehicles.sumocfg", make_planner("scripted", 2), "s", 2, cfg)
    b = run(SCENARIOS / "two_vehicles.sumocfg", make_planner("scripted", 2), "s", 2, cfg, "traci")
    assert b.backend == "traci"
    assert _stable(a.row()) == _stable(b.row())
    keys = ("time", "ego_x", "ego_speed", "ego_lat", "h0_x", "h1_x")
    assert [[r.get(k) for k in keys] for r in a.episode.trace] == [
        [r.get(k) for k in keys] for r in b.episode.trace
    ]


def test_trace_carries_actions_rollouts_and_beliefs() -> None:
    cfg = replace(EpisodeConfig(), trace=True, max_time=5.0)
    r = run(SCENARIOS / "one_vehicle.sumocfg", Scripted(EgoAction.KEEP, cruise=2), "k", 0, cfg)
    rows = r.episode.trace
    assert rows[0]["action"] == "ACCEL" and rows[0]["rollouts"] == 1
    assert any("belief_h0_k1" in row for row in rows)
    assert r.episode.mean_rollouts == 1.0


def test_a_planners_rss_human_brake_is_the_safety_layer_of_its_episode() -> None:
    # Counting on a human behind to brake at only 0.5 m/s^2 makes the layer's gaps long:
    # the same script, seed and humans are held back where the default layer lets it go.
    path = SCENARIOS / "two_vehicles.sumocfg"
    base = run(path, make_planner("scripted", 0), "scripted", 0).episode
    soft = run(path, make_planner("scripted", 0, rss_human_brake=0.5), "scripted", 0).episode
    assert (base.outcome, soft.outcome) == ("merge", "merge")
    assert soft.interventions > base.interventions
    assert soft.time_to_merge is not None and base.time_to_merge is not None
    assert soft.time_to_merge > base.time_to_merge


def test_a_planners_controller_kp_is_the_speed_controller_of_its_episode() -> None:
    # From rest the first ACCEL asks for 3 m/s within the 1 s period: the default gain
    # (2 per s) eases off short of it, a gain of 10 holds the vType's 3 m/s^2 to the end.
    path = SCENARIOS / "one_vehicle.sumocfg"
    cfg = EpisodeConfig(trace=True, max_time=3.0)

    def speed_after_one_period(**kw: float) -> float:
        r = run(path, make_planner("keep-lane", 0, None, **kw), "keep-lane", 0, cfg).episode
        t0 = r.trace[0]["time"]
        return max(row["ego_speed"] for row in r.trace if row["time"] <= t0 + 0.95)

    slow, fast = speed_after_one_period(), speed_after_one_period(controller_kp=10.0)
    assert slow < 2.8 < fast <= 3.0 + 1e-6


def test_an_ego_that_reaches_its_routes_end_in_the_run_on_ends_the_episode_a_merge() -> None:
    # sumo-lc's ego drives on at the road's speed after its merge and leaves the 422 m road
    sc = load_scenario(SCENARIOS / "one_vehicle.sumocfg")
    cfg = EpisodeConfig(run_on=50.0, max_time=100.0, trace=True)
    r = run(sc, make_planner("sumo-lc", 0), "sumo-lc", 0, cfg).episode
    assert (r.outcome, r.collision) == ("merge", False)
    assert r.trace[-1]["ego_x"] > sc.road.length - 20.0  # it ran on to the end, not 50 s
    assert r.trace[-1]["time"] < 50.0
