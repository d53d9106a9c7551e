"""The controller's safety layer as pure functions (RSS gaps, following, lane-change abort)."""

from __future__ import annotations

from dataclasses import replace

import pytest
from cosim_helpers import SCENARIOS

from planner.agent import QlkPlanner
from planner.baselines import ConservativeMpcPlanner
from planner.budget import Budget
from planner.grid import GridConfig, GridState, Human
from planner.mcts import MctsConfig
from qlk_cosim.sim.mapping import Observation, VehicleObs
from qlk_cosim.sim.planners import (
    PlannerOptionError,
    check_planner_kwargs,
    make_planner,
    planner_options,
    safety_config_of,
    safety_on,
)
from qlk_cosim.sim.qlk_humans import BeliefRecorder
from qlk_cosim.sim.safety import (
    SafetyConfig,
    clamp_state,
    filter_step,
    following_accel,
    gap_unsafe,
    lane_change_conflict,
    rss_gap,
    unsafe_vehicles,
)

GRID = GridConfig()
CFG = SafetyConfig()


def _veh(vid: str, s: float, speed: float, lane: int, lat: float | None = None) -> VehicleObs:
    return VehicleObs(vid, s, speed, lane, lane * 3.5 if lat is None else lat, 5.0, 1.8)


def _obs(ego_s: float, ego_v: float, ego_lat: float, *humans: VehicleObs) -> Observation:
    return Observation(0.0, _veh("ego", ego_s, ego_v, 0, ego_lat), tuple(humans), ())


def test_rss_gap_is_the_hand_computed_stopping_distance_difference() -> None:
    # Rear at 5 m/s, reacts in 0.5 s without accelerating, brakes at 4; front at 3 m/s
    # brakes at 5: 2.5 + 25/8 - 9/10 = 4.725 m.
    assert rss_gap(5.0, 3.0, 0.5, 0.0, 4.0, 5.0) == pytest.approx(4.725)
    # With 2 m/s^2 during the reaction: 2.5 + 0.25 + 36/8 - 0.9.
    assert rss_gap(5.0, 3.0, 0.5, 2.0, 4.0, 5.0) == pytest.approx(6.35)
    assert rss_gap(0.0, 8.0, 0.5, 0.0, 4.0, 5.0) == 0.0  # never negative


def test_following_keeps_the_pid_acceleration_with_room_and_brakes_without() -> None:
    far = _obs(100.0, 4.0, 3.5, _veh("h", 130.0, 4.0, 1))
    assert following_accel(far, 1.5, 0.1, 3.5, CFG) == 1.5
    # 0.5 m behind a car at the same speed in its lane (RSS: 0.4 + 1.6 - 1.33 + 0.3 m):
    # brake at the ego's decel.
    near = _obs(100.0, 4.0, 3.5, _veh("h", 105.5, 4.0, 1))
    assert following_accel(near, 1.5, 0.1, 3.5, CFG) == -CFG.ego_brake


def test_a_car_in_the_other_lane_is_followed_only_once_the_body_overlaps_its_lane() -> None:
    h = _veh("h", 105.5, 4.0, 1)
    assert following_accel(_obs(100.0, 4.0, 0.0, h), 1.0, 0.1, 3.5, CFG) == 1.0
    assert following_accel(_obs(100.0, 4.0, 1.0, h), 1.0, 0.1, 3.5, CFG) < 0  # 1.9 m > 1.75
    # A lane change asked for counts the target-lane car ahead already.
    assert following_accel(_obs(100.0, 4.0, 0.0, h), 1.0, 0.1, 3.5, CFG, changing=True) < 0


def test_a_lane_change_conflicts_with_a_close_follower_and_with_a_car_alongside() -> None:
    # The human's front 3 m behind the ego's rear at 5 m/s, ego at 3 m/s: RSS needs
    # 5 * 0.3 + 25/8 - 9/10 + 0.3 = 4.025 m.
    close = _obs(100.0, 3.0, 0.5, _veh("h", 92.0, 5.0, 1))
    conflict = lane_change_conflict(close, 3.5, CFG)
    assert conflict is not None and conflict.vid == "h"
    roomy = _obs(100.0, 3.0, 0.5, _veh("h", 90.5, 5.0, 1))  # 4.5 m
    assert lane_change_conflict(roomy, 3.5, CFG) is None
    alongside = _obs(100.0, 3.0, 0.5, _veh("h", 101.0, 3.0, 1))
    conflict = lane_change_conflict(alongside, 3.5, CFG)
    assert conflict is not None and conflict.vid == "h"


def test_an_aborted_lane_change_goes_to_the_nudge_from_either_side() -> None:
    h = _veh("h", 92.0, 5.0, 1)
    out = filter_step(_obs(100.0, 3.0, 1.5, h), 0.5, 3.5, 0.1, GRID, CFG, aborted=False)
    assert out.lateral == GRID.nudge and "abort" in out.events
    # not yet at the nudge: it goes on to it (and signals there), it does not hold
    out = filter_step(_obs(100.0, 3.0, 0.2, h), 0.5, 3.5, 0.1, GRID, CFG, aborted=False)
    assert out.lateral == GRID.nudge and "abort" in out.events
    # Past the ego lane (body fully in the target lane): finished, not aborted.
    out = filter_step(_obs(100.0, 3.0, 2.7, h), 0.5, 3.5, 0.1, GRID, CFG, aborted=False)
    assert out.lateral == 3.5 and "abort" not in out.events
    # A nudge is never aborted.
    out = filter_step(_obs(100.0, 3.0, 0.0, h), 0.5, GRID.nudge, 0.1, GRID, CFG, aborted=False)
    assert out.events == ()


def test_an_aborted_lane_change_resumes_only_with_the_hysteresis() -> None:
    # 4.2 m behind: clear of the 4.025 m RSS gap, not of 4.025 + 0.5 once aborted.
    h = _veh("h", 90.8, 5.0, 1)
    assert not filter_step(_obs(100.0, 3.0, 0.5, h), 0, 3.5, 0.1, GRID, CFG, False).events
    assert "abort" in filter_step(_obs(100.0, 3.0, 0.5, h), 0, 3.5, 0.1, GRID, CFG, True).events


def test_the_unsafe_gap_flag_uses_the_plain_margin_not_the_hysteresis() -> None:
    # At a decision the layer starts a new period: a lane change asked for now is aborted
    # only within the plain RSS gap (4.025 m behind), so 4.2 m is not flagged, though an
    # abort earlier in a period would need 4.525 m to resume.
    clear = _obs(100.0, 3.0, 0.5, _veh("h", 90.8, 5.0, 1))
    assert not gap_unsafe(clear, 3.5, CFG)
    assert not filter_step(clear, 0, 3.5, 0.1, GRID, CFG, False).events  # not aborted
    close = _obs(100.0, 3.0, 0.5, _veh("h", 92.0, 5.0, 1))  # 3 m behind
    assert gap_unsafe(close, 3.5, CFG)
    assert "abort" in filter_step(close, 0, 3.5, 0.1, GRID, CFG, False).events


def test_unsafe_vehicles_names_every_target_lane_vehicle_inside_its_gap() -> None:
    obs = _obs(
        100.0, 3.0, 0.5, _veh("far", 80.0, 5.0, 1), _veh("b", 92.0, 5.0, 1), _veh("e", 92.0, 5.0, 0)
    )
    assert unsafe_vehicles(obs, CFG) == ("b",)
    first = lane_change_conflict(obs, 3.5, CFG)
    assert first is not None and first.vid == "b"


def test_the_planner_sees_an_aborted_lane_change_at_the_nudge() -> None:
    s = GridState(3, 4, 50, (Human("h", -8, 5),))
    assert clamp_state(s, GRID).ego_lat == GRID.nudge_units
    assert clamp_state(GridState(3, 1, 50), GRID).ego_lat == 1


def test_safety_false_is_an_option_of_the_planners_the_episode_drives() -> None:
    for name in ("qlk", "qlk-noig", "cv-mpc", "nnmpc", "scripted"):
        assert planner_options(name)["safety"] is bool
        check_planner_kwargs(name, {"safety": False})
    assert "safety" not in planner_options("sumo-lc")
    p = make_planner("qlk", 0, safety=False, budget=Budget(rollouts=10))
    assert isinstance(p, QlkPlanner)
    assert safety_on(p) is False and BeliefRecorder(p).safety is False  # Table I's wrapper too
    assert p.config.mcts.delta is None and p.config.grid.collision_margin == 0.0
    assert not p.config.mcts.rss_abort and p.config.mcts.gap_forecast == 0  # no layer to predict
    q = make_planner("cv-mpc", 0, safety=False)
    assert isinstance(q, ConservativeMpcPlanner)
    assert safety_on(q) is False and q.config.grid.collision_margin == 0.0
    with pytest.raises(ValueError, match="safety"):
        make_planner("sumo-lc", 0, safety=False)


def test_collision_margin_alone_changes_the_grid_margin_and_nothing_else_of_safety() -> None:
    p = make_planner("qlk", 0, collision_margin=0.0, budget=Budget(rollouts=10))
    assert isinstance(p, QlkPlanner)
    assert p.config.grid.collision_margin == 0.0 and p.config.mcts.delta == MctsConfig().delta
    assert getattr(p, "safety", True) is True  # the controller layer stays on
    q = make_planner("cv-mpc", 0, collision_margin=0.5)
    assert isinstance(q, ConservativeMpcPlanner)
    assert q.config.grid.collision_margin == 0.5
    check_planner_kwargs("qlk", {"collision_margin": 0.5})
    for bad, field_ in (
        ({"collision_margin": -1.0}, "collision_margin"),
        ({"collision_margin": 0.5, "safety": False}, "collision_margin"),
    ):
        with pytest.raises(PlannerOptionError, match=field_):
            check_planner_kwargs("qlk", bad)
    with pytest.raises(ValueError, match="collision_margin"):
        make_planner("sumo-lc", 0, collision_margin=0.5)


def test_rss_human_brake_sets_the_layer_and_the_grids_prediction_of_it() -> None:
    p = make_planner("qlk", 0, rss_human_brake=5.0, rss_abort=True, budget=Budget(rollouts=10))
    assert isinstance(p, QlkPlanner)
    assert p.config.mcts.rss == SafetyConfig(human_brake=5.0)
    assert safety_config_of(p) == SafetyConfig(human_brake=5.0)
    assert BeliefRecorder(p).safety_config == SafetyConfig(human_brake=5.0)
    plain = make_planner("qlk", 0, budget=Budget(rollouts=10))
    assert isinstance(plain, QlkPlanner) and plain.config.mcts.rss == SafetyConfig()
    assert safety_config_of(plain) is None
    q = make_planner("cv-mpc", 0, rss_human_brake=3.0)
    assert safety_config_of(q) == SafetyConfig(human_brake=3.0)
    check_planner_kwargs("qlk", {"rss_human_brake": 5.0})
    for bad in ({"rss_human_brake": 0.0}, {"rss_human_brake": 5.0, "safety": False}):
        with pytest.raises(PlannerOptionError, match="rss_human_brake"):
            check_planner_kwargs("qlk", bad)
    with pytest.raises(ValueError, match="rss_human_brake"):
        make_planner("sumo-lc", 0, rss_human_brake=5.0)


def test_follower_gap_options_set_the_layer_and_the_grids_prediction_of_it() -> None:
    kw: dict[str, object] = {"rss_follower_gap": 2.5, "rss_follower_headway": 0.5}
    want = SafetyConfig(follower_gap=2.5, follower_headway=0.5)
    p = make_planner("qlk", 0, None, budget=Budget(rollouts=10), **kw)
    assert isinstance(p, QlkPlanner)
    assert p.config.mcts.rss == want and safety_config_of(p) == want
    q = make_planner("cv-mpc", 0, rss_follower_gap=3.0)
    assert safety_config_of(q) == SafetyConfig(follower_gap=3.0)
    check_planner_kwargs("qlk-noig", kw)
    for bad, key in (
        ({"rss_follower_gap": -1.0}, "rss_follower_gap"),
        ({"rss_follower_headway": 9.0}, "rss_follower_headway"),
        ({"rss_follower_headway": 0.5, "safety": False}, "rss_follower_headway"),
    ):
        with pytest.raises(PlannerOptionError, match=key):
            check_planner_kwargs("qlk", bad)
    with pytest.raises(ValueError, match="rss_follower_gap"):
        make_planner("sumo-lc", 0, rss_follower_gap=2.5)


def test_layer_aborts_a_cut_in_inside_the_gap_a_slower_follower_keeps() -> None:
    # The ego at 8 m/s, its rear bumper 2 m ahead of a 4 m/s human's front: RSS is met,
    # the follower's own 2.5 m + 0.5 s x 4 m/s is not.
    ego = _veh("ego", 100.0, 8.0, 0, GRID.nudge)
    h = _veh("h", 93.0, 4.0, 1)
    obs = Observation(0.0, ego, (h,), ())
    assert lane_change_conflict(obs, 3.5, CFG) is None
    follow = SafetyConfig(follower_gap=2.5, follower_headway=0.5)
    assert lane_change_conflict(obs, 3.5, follow) is h
    far = Observation(0.0, ego, (_veh("h", 90.0, 4.0, 1),), ())
    assert lane_change_conflict(far, 3.5, follow) is None


def test_bad_safety_config_names_the_field() -> None:
    with pytest.raises(ValueError, match="human_brake"):
        SafetyConfig(human_brake=0.0)


def test_ego_margin_weight_is_a_qlk_option_of_the_humans_model_the_episode_accepts() -> None:
    from types import SimpleNamespace

    from qlk_cosim.sim.episode import _check_planner_grid
    from qlk_cosim.sim.planners import _model_grid
    from qlk_cosim.sim.scenario import load_scenario

    grid = GridConfig()
    assert _model_grid("qlk", grid, 40) == replace(grid, ego_margin_weight=40.0)
    assert _model_grid("qlk", grid, None) is grid
    with pytest.raises(ValueError, match="ego_margin_weight is not available"):
        _model_grid("cv-mpc", grid, 40)
    check_planner_kwargs("qlk-noig", {"ego_margin_weight": 40})
    for planner, bad in (
        ("qlk", {"ego_margin_weight": 2000.0}),
        ("cv-mpc", {"ego_margin_weight": 1.0}),
    ):
        with pytest.raises(PlannerOptionError, match="ego_margin_weight"):
            check_planner_kwargs(planner, bad)
    # the planner's model of the humans is its own; any other grid difference is refused
    scenario = load_scenario(SCENARIOS / "one_vehicle.sumocfg")
    own = SimpleNamespace(grid=replace(grid, ego_margin_weight=40.0))
    _check_planner_grid(own, grid, scenario)
    with pytest.raises(ValueError, match="grid config differs"):
        _check_planner_grid(
            SimpleNamespace(grid=replace(grid, v_max=grid.v_max - 1)), grid, scenario
        )


def test_controller_kp_is_an_option_of_every_planner_the_episode_drives() -> None:
    from qlk_cosim.sim.control import PidGains
    from qlk_cosim.sim.planners import pid_gains_of

    p = make_planner("qlk", 0, controller_kp=10.0, budget=Budget(rollouts=10))
    assert isinstance(p, QlkPlanner) and pid_gains_of(p) == PidGains(kp=10.0)
    assert BeliefRecorder(p).pid_gains == PidGains(kp=10.0)
    assert pid_gains_of(make_planner("cv-mpc", 0)) is None
    check_planner_kwargs("nnmpc", {"controller_kp": 5.0})
    for bad in ({"controller_kp": 0.0}, {"controller_kp": 1000.0}):
        with pytest.raises(PlannerOptionError, match="controller_kp"):
            check_planner_kwargs("qlk", bad)
    with pytest.raises(ValueError, match="controller_kp"):
        make_planner("sumo-lc", 0, controller_kp=10.0)
    with pytest.raises(ValueError, match="kp"):
        PidGains(kp=0.0)
