"""Grid dynamics: collisions over the whole step, the crossing phase, the obstacle."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner.grid import (
    EgoAction,
    GridConfig,
    HumanAction,
    abortable,
    lane_intervals,
    lateral_rate,
    speed_action,
    step_named,
)
from planner.pairspace import PairSpace, pair_step

CFG = GridConfig()
A, D, K = HumanAction.ACCEL, HumanAction.DECEL, HumanAction.KEEP


def _step(ego_v, ego_lat, d, humans, ego_action, human_actions):
    hx = tuple(h[0] for h in humans)
    hv = tuple(h[1] for h in humans)
    lanes = tuple(h[2] for h in humans)
    return step_named(CFG, 0, ego_v, ego_lat, d, hx, hv, lanes, ego_action, human_actions)


def test_fast_car_cannot_pass_through_slow_car_between_grid_instants() -> None:
    # Ego lane: the ego stands; a fast car starts 6 m behind (bodies clear) and would end
    # 7 m ahead (bodies clear): it passed through the ego, which is a collision.
    cfg = GridConfig(v_max=13)
    out = step_named(cfg, 0, 0, 0, 100, (-6,), (12,), (0,), EgoAction.KEEP, (A,))
    assert out.hx[0] - out.ego_x >= cfg.car_length
    assert out.collision
    # The same car 11 m behind ends 2 m behind the ego's front: overlapping, a collision;
    # From 21 m behind it ends 3 m short of the ego's rear bumper: no collision.
    assert step_named(cfg, 0, 0, 0, 100, (-11,), (12,), (0,), EgoAction.KEEP, (A,)).collision
    assert not step_named(cfg, 0, 0, 0, 100, (-21,), (12,), (0,), EgoAction.KEEP, (A,)).collision


def test_tunnelling_is_detected_even_when_both_instants_are_clear() -> None:
    # Ego merged at 0 m/s; human starts 6 m behind (clear) and ends 7 m ahead (clear).
    cfg = GridConfig(v_max=13)
    out = step_named(cfg, 0, 0, 7, 100, (-6,), (12,), (1,), EgoAction.KEEP, (A,))
    start_gap, end_gap = -6 - 0, out.hx[0] - out.ego_x
    assert start_gap <= -cfg.car_length and end_gap >= cfg.car_length
    assert out.collision


def test_crossing_phase_collides_with_target_lane_car_beside_the_ego() -> None:
    out = _step(3, 0, 100, [(-1, 3, 1)], EgoAction.LANE_CHANGE, (K,))
    assert out.collision
    assert out.ego_lat == CFG.lat_steps[3]  # mid-crossing (1 m at 3 m/s): in both lanes
    assert not out.merged


def test_nudge_does_not_touch_the_target_lane() -> None:
    out = _step(3, 0, 100, [(-1, 3, 1)], EgoAction.INDICATE, (K,))
    assert not out.collision
    assert out.ego_lat == CFG.nudge_units


def test_lane_change_at_full_lateral_speed_takes_two_steps_and_one_from_the_nudge() -> None:
    # At 7 m/s the heading limit allows 2.55 m/s sideways: the 2.5 m/s cap binds.
    assert CFG.lat_steps[7] == CFG.lat_step_units == 5
    s1 = _step(7, 0, 100, [], EgoAction.LANE_CHANGE, ())
    assert not s1[8]
    s2 = _step(s1[1], s1[2], s1[3], [], EgoAction.KEEP, ())
    assert s2[8] and s2[6] == 0.0
    nudged = _step(7, CFG.nudge_units, 100, [], EgoAction.LANE_CHANGE, ())
    assert nudged[8]


def test_standing_ego_told_to_change_lanes_stays_in_its_lane() -> None:
    for action in (EgoAction.LANE_CHANGE, EgoAction.INDICATE):
        out = _step(0, 0, 100, [], action, ())
        assert (out.ego_v, out.ego_lat, out.merged) == (0, 0, False)
    # Crossing (past the nudge) but braking to a stop: it stays where it is, straddling.
    out = _step(1, 3, 100, [], EgoAction.DECEL, ())
    assert (out.ego_v, out.ego_lat) == (0, 3)


def test_indicate_past_the_nudge_aborts_the_lane_change_back_toward_the_nudge() -> None:
    # At 3 m/s the ego moves 1 m (2 units) sideways per step: from 1.5 m back to the
    # nudge; from 2.5 m (body not yet out of its lane, 2.65 m) at 1 m/s half a unit back.
    assert _step(3, 3, 100, [], EgoAction.INDICATE, ()).ego_lat == CFG.nudge_units
    assert _step(2, 5, 100, [], EgoAction.INDICATE, ()).ego_lat == 4
    # Every other action goes on with the lane change.
    for action in (EgoAction.ACCEL, EgoAction.DECEL, EgoAction.KEEP, EgoAction.LANE_CHANGE):
        assert _step(3, 3, 100, [], action, ()).ego_lat > 3


def test_a_lane_change_is_committed_once_the_body_has_left_its_lane() -> None:
    # Quarter-metre units: 2.75 m is past the ego lane's edge plus half a body (2.65 m)
    # and not yet merged (3.0 m), so INDICATE goes on toward the target lane.
    cfg = GridConfig(lat_unit=0.25)
    assert abortable(cfg, 10) and not abortable(cfg, 11)
    assert not abortable(cfg, cfg.nudge_units)
    out = step_named(cfg, 0, 3, 11, 100, (), (), (), EgoAction.INDICATE, ())
    assert out.ego_lat > 11
    assert step_named(cfg, 0, 3, 10, 100, (), (), (), EgoAction.INDICATE, ()).ego_lat < 10


def test_an_aborting_ego_that_starts_in_the_target_lane_collides_with_a_car_beside_it() -> None:
    # From 1.5 m (in both lanes) back to the nudge: it counts in the target lane for the
    # whole step, so a car alongside collides; a car 20 m behind does not.
    assert _step(3, 3, 100, [(-2, 3, 1)], EgoAction.INDICATE, (K,)).collision
    assert not _step(3, 3, 100, [(-20, 3, 1)], EgoAction.INDICATE, (K,)).collision
    # From 0.5 m (the nudge) it never touches the target lane.
    assert not _step(3, 1, 100, [(-2, 3, 1)], EgoAction.INDICATE, (K,)).collision


def test_lateral_speed_is_bounded_by_the_heading_limit() -> None:
    for v in range(CFG.v_max + 1):
        assert CFG.lat_reach[v] <= v * math.tan(CFG.heading_max) * CFG.dt + 1e-12
        assert CFG.lat_reach[v] <= CFG.lat_speed * CFG.dt
    assert CFG.lat_steps[:4] == (0, 1, 1, 2)  # 0, 0.37, 0.73, 1.10 m rounded to 0.5 m


def test_lane_change_from_a_crawl_takes_longer() -> None:
    def steps_to_merge(v: int) -> int:
        lat, n = 0, 0
        while lat < CFG.merge_units:
            lat = _step(v, lat, 100, [], EgoAction.LANE_CHANGE, ())[2]
            n += 1
        return n

    assert [steps_to_merge(v) for v in (1, 3, 5, 7)] == [6, 3, 2, 2]


def test_crossing_time_sets_when_a_slow_ego_enters_the_target_lane() -> None:
    # From the nudge (0.5 m) at 3 m/s the body enters the target lane (0.85 m) after
    # 0.35 m at 1.10 m/s: 0.32 of the step (at full lateral speed it would be 0.14).
    tau_in, tau_out = lane_intervals(CFG, 1, 3, lateral_rate(CFG, 1, 3, 3))
    assert tau_in == pytest.approx(0.35 / CFG.lat_reach[3]) and tau_out == 2.0


def test_stopped_vehicle_is_an_obstacle_in_the_ego_lane() -> None:
    out = _step(5, 0, 3, [], EgoAction.KEEP, ())
    assert out.collision and out.ego_reward == CFG.ego_collision_reward


def test_merged_ego_passes_the_obstacle() -> None:
    out = _step(5, 7, 3, [], EgoAction.KEEP, ())
    assert not out.collision


def test_unmerged_ego_within_fail_distance_fails() -> None:
    out = _step(2, 0, CFG.d_fail + 1, [], EgoAction.KEEP, ())
    assert out.failed and out.ego_reward == CFG.ego_fail_reward


def test_vectorised_pair_dynamics_match_the_scalar_step() -> None:
    space = PairSpace.build(CFG)
    rng = np.random.default_rng(3)
    n = 400
    comp = {
        "lat": rng.choice(space.lats, n),
        "ve": rng.integers(0, CFG.v_max + 1, n),
        "rel": rng.integers(-space.window, space.window + 1, n),
        "hv": rng.integers(0, CFG.v_max + 1, n),
        "d": rng.integers(0, CFG.d_max + 1, n),
        "absent": np.zeros(n, dtype=bool),
    }
    for a_e in EgoAction:
        for a_h in HumanAction:
            o = pair_step(space, comp, a_e, a_h)
            for i in range(n):
                ref = step_named(
                    CFG,
                    0,
                    int(comp["ve"][i]),
                    int(comp["lat"][i]),
                    int(comp["d"][i]),
                    (int(comp["rel"][i]),),
                    (int(comp["hv"][i]),),
                    (1,),
                    a_e,
                    (a_h,),
                )
                assert (o["ve1"][i], o["lat1"][i], o["d1"][i]) == (
                    ref.ego_v,
                    ref.ego_lat,
                    ref.obstacle_d,
                )
                assert o["rel1"][i] == ref.hx[0] - ref.ego_x
                assert bool(o["collision"][i]) == ref.collision
                assert bool(o["merged1"][i]) == ref.merged
                assert o["ego_r"][i] == pytest.approx(ref.ego_reward)


def test_invalid_grid_config_names_the_field() -> None:
    with pytest.raises(ValueError, match="gamma"):
        GridConfig(gamma=1.5)


KEEP = EgoAction.KEEP


@pytest.mark.parametrize("rel", [5, 6])
def test_bumper_gap_inside_the_collision_margin_is_a_collision(rel) -> None:
    # A standing car ahead in the ego's lane, its front ``rel`` m ahead of the ego's front:
    # a bumper gap of rel - 5 m (0 or 1 m). With a 1.5 m margin both are collisions;
    # without a margin neither is (the bodies do not overlap). Nobody moves.
    humans, act = (rel,), (K,)
    with_margin = step_named(
        GridConfig(collision_margin=1.5), 0, 0, 0, 100, humans, (0,), (0,), 0, act
    )
    without = step_named(
        GridConfig(collision_margin=0.0), 0, 0, 0, 100, humans, (0,), (0,), KEEP, act
    )
    assert with_margin.collision and with_margin.ego_reward == CFG.ego_collision_reward
    assert not without.collision


def test_bumper_gap_beyond_the_collision_margin_is_no_collision() -> None:
    out = step_named(GridConfig(collision_margin=1.5), 0, 0, 0, 100, (7,), (0,), (0,), KEEP, (K,))
    assert not out.collision  # 2 m bumper gap > 1.5 m


@pytest.mark.parametrize(
    ("v", "target", "dv", "want"),
    [
        (0, 5, (1, -1, 0, 0, 0), EgoAction.ACCEL),
        (6, 5, (1, -1, 0, 0, 0), EgoAction.DECEL),
        (5, 5, (1, -1, 0, 0, 0), EgoAction.KEEP),
        (0, 5, (3, -2, 0, 0, 0), EgoAction.ACCEL),  # 3 is nearer 5 than 0
        (3, 5, (3, -2, 0, 0, 0), EgoAction.ACCEL),  # 6 (off by 1) beats 3 (off by 2)
        (6, 5, (3, -2, 0, 0, 0), EgoAction.KEEP),  # 4 and 6 are both 1 off: a tie keeps
        (4, 5, (3, -2, 0, 0, 0), EgoAction.KEEP),  # 7 is farther than 4
    ],
)
def test_speed_action_takes_the_speed_nearest_the_target_and_keeps_on_a_tie(
    v: int, target: int, dv: tuple[int, ...], want: EgoAction
) -> None:
    assert speed_action(v, target, dv) == want


def test_the_egos_speed_steps_are_its_accel_and_brake_steps() -> None:
    cfg = GridConfig(ego_accel_step=3, ego_brake_step=2)
    assert cfg.ego_dv == (3, -2, 0, 0, 0)
    out = step_named(cfg, 0, 4, 0, 60, (), (), (), EgoAction.ACCEL, ())
    assert out.ego_v == 7 and out.ego_x == 7
    out = step_named(cfg, 0, 4, 0, 60, (), (), (), EgoAction.DECEL, ())
    assert out.ego_v == 2
    top = cfg.v_max - 1
    assert step_named(cfg, 0, top, 0, 60, (), (), (), EgoAction.ACCEL, ()).ego_v == cfg.v_max
    with pytest.raises(ValueError, match="ego_brake_step"):
        GridConfig(ego_brake_step=0)


def test_a_coarse_grid_moves_a_cell_per_speed_step_and_measures_contact_in_metres() -> None:
    from dataclasses import replace

    cfg = replace(GridConfig(), speed_unit=3.0, cell=3.0, v_max=9, v_des=4)
    assert (cfg.contact_cells, cfg.d_fail_cells) == (2.0, pytest.approx(10.0 / 3.0))
    assert cfg.lat_reach[1] == pytest.approx(cfg.lat_rate(3.0))  # one step is 3 m/s
    out = step_named(cfg, 0, 4, 0, 30, (), (), (), EgoAction.KEEP, ())
    assert (out.ego_x, out.ego_v) == (4, 4)  # 12 m/s for 1 s: 4 cells of 3 m
    merged = cfg.lat_target_units
    # a merged ego and a human 1 cell (3 m) ahead at its speed: closer than 5 + 1 m
    hit = step_named(cfg, 0, 4, merged, 30, (1,), (4,), (1,), EgoAction.KEEP, (2,))
    assert hit.collision
    # 2 cells (6 m, exactly the contact length) ahead: no contact
    clear = step_named(cfg, 0, 4, merged, 30, (2,), (4,), (1,), EgoAction.KEEP, (2,))
    assert not clear.collision


def test_a_cell_that_is_not_a_speed_step_per_period_is_refused() -> None:
    with pytest.raises(ValueError, match="cell"):
        GridConfig(speed_unit=2.0, cell=1.0)
