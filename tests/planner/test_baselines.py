"""The conservative constant-velocity MPC baseline (cv-mpc) on the grid model alone."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from planner.baselines import ConservativeMpcPlanner, MpcConfig
from planner.grid import EgoAction, GridConfig, GridState, Human, step_named
from qlk_cosim.sim.planners import controls_ego, make_planner

CFG = GridConfig()


@dataclass(frozen=True)
class Run:
    """A closed-loop run: actions taken, outcome flags, humans' final x relative to the ego."""

    actions: tuple[EgoAction, ...]
    merged: bool
    collision: bool
    speeds: tuple[int, ...]
    obstacle_d: tuple[int, ...]
    rel_x: tuple[int, ...]


def run_loop(planner, ego_v: int, obstacle_d: int, humans: list[tuple[int, int]], steps: int):
    """Grid closed loop: target-lane humans (x m, v m/s) at constant velocity, world frame."""
    ex, ev, lat, d = 0, ego_v, 0, obstacle_d
    hx = tuple(x for x, _ in humans)
    hv = tuple(v for _, v in humans)
    lanes = (1,) * len(humans)
    actions, speeds, ds = [], [], []
    merged = collision = False
    for _ in range(steps):
        visible = tuple(
            Human(f"h{i}", x - ex, v)
            for i, (x, v) in enumerate(zip(hx, hv, strict=True))
            if abs(x - ex) <= CFG.window_cells
        )
        a = planner.act(GridState(ev, lat, d, visible)).action
        actions.append(a)
        out = step_named(CFG, ex, ev, lat, d, hx, hv, lanes, int(a), (2,) * len(hx))
        ex, ev, lat, d, hx, hv = out.ego_x, out.ego_v, out.ego_lat, out.obstacle_d, out.hx, out.hv
        collision, merged = out.collision, out.merged
        speeds.append(ev)
        ds.append(d)
        if collision or merged:
            break
    rel = tuple(x - ex for x in hx)
    return Run(tuple(actions), merged, collision, tuple(speeds), tuple(ds), rel)


def test_changes_lane_at_once_when_the_target_lane_is_empty() -> None:
    d = ConservativeMpcPlanner().act(GridState(ego_v=5, ego_lat=0, obstacle_d=60))
    assert d.action == EgoAction.LANE_CHANGE
    # Plans enumerated (deterministic): v_max + 1 target speeds x lane-change steps x
    # crossing speeds.
    assert d.info.rollouts == (CFG.v_max + 1) * 16
    again = ConservativeMpcPlanner().act(GridState(ego_v=5, ego_lat=0, obstacle_d=60))
    assert (again.action, again.info.cost) == (d.action, d.info.cost)


def test_merges_promptly_from_standstill_with_an_empty_target_lane() -> None:
    # A standing car cannot move sideways (heading limit): the fastest merge from rest
    # speeds up first; 5 steps is the grid's minimum (e.g. ACCEL x2, LANE_CHANGE, ACCEL x2).
    r = run_loop(ConservativeMpcPlanner(), ego_v=0, obstacle_d=100, humans=[], steps=10)
    assert r.merged and not r.collision
    assert len(r.actions) <= 6
    assert r.actions[0] == EgoAction.ACCEL


@pytest.mark.parametrize("v", [2, 4, 6])
def test_never_changes_lane_into_a_gap_below_the_safe_gap(v: int) -> None:
    cfg = MpcConfig()
    p = ConservativeMpcPlanner(cfg)
    changed = []
    for behind in range(-20, 0):
        for ahead in range(1, 21):
            s = GridState(v, 0, 60, (Human("a", ahead, v), Human("b", behind, v)))
            if p.act(s).action != EgoAction.LANE_CHANGE:
                continue
            changed.append((ahead, behind))
            front_gap = ahead - CFG.car_length
            rear_gap = -behind - CFG.car_length
            assert front_gap >= cfg.time_gap * v + cfg.standstill_gap
            assert rear_gap >= cfg.time_gap * v + cfg.standstill_gap
    # Wide gaps are taken; at 2 m/s the crossing (0.73 m/s sideways) is too long for the
    # same-speed platoon's gaps, and accelerating first is cheaper.
    assert changed or v < 3


def test_does_not_cut_in_beside_a_faster_car_and_merges_clear_of_it() -> None:
    # With the paper road's top speed (11 m/s) it may pull ahead of the car (up to 8 m/s
    # it had to wait and merge behind it); either way not at once and at a safe distance.
    r = run_loop(ConservativeMpcPlanner(), ego_v=3, obstacle_d=80, humans=[(-2, 5)], steps=30)
    assert r.actions[0] != EgoAction.LANE_CHANGE
    assert r.merged and not r.collision
    assert abs(r.rel_x[0]) - CFG.car_length >= 3.0


def test_stops_before_the_obstacle_when_the_target_lane_is_jammed() -> None:
    jam = [(x, 0) for x in range(-20, 140, 6)]  # standing cars 1 m apart
    r = run_loop(ConservativeMpcPlanner(), ego_v=5, obstacle_d=60, humans=jam, steps=40)
    assert not r.collision and not r.merged
    assert EgoAction.LANE_CHANGE not in r.actions
    assert r.speeds[-1] == 0
    assert min(r.obstacle_d) >= CFG.d_fail


def test_is_deterministic_and_registered() -> None:
    s = GridState(4, 0, 40, (Human("a", -6, 5), Human("b", 9, 3)))
    a = make_planner("cv-mpc", 0).act(s)
    b = make_planner("cv-mpc", 7).act(s)
    assert a.action == b.action and a.info.cost == b.info.cost
    assert controls_ego(make_planner("cv-mpc", 0))
    assert not controls_ego(make_planner("sumo-lc", 0))


def test_rejects_a_horizon_too_short_for_a_lane_change() -> None:
    with pytest.raises(ValueError, match="horizon"):
        MpcConfig(horizon=2)
