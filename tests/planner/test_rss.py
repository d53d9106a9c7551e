"""The grid's prediction of the safety layer's lane-change abort (grid.crossing_conflict)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from planner.grid import (
    EgoAction,
    GridConfig,
    GridState,
    Human,
    crossing_conflict,
    forecast_leaf,
    gap_wait,
    layer_rounded,
    sensed_tails,
    step_raw,
    stream_speed,
    stream_tails,
)
from planner.mcts import MctsConfig
from planner.rss import SafetyConfig, rear_need
from qlk_cosim.sim.mapping import Observation, VehicleObs
from qlk_cosim.sim.safety import lane_change_conflict

#: The onramp_100 grid: 3 m cells, 3 m/s speed steps, up to 27 m/s.
FAST = GridConfig(
    half_window=66.0,
    cell=3.0,
    speed_unit=3.0,
    v_max=9,
    d_max=40,
    v_des=8,
    ego_accel_step=1,
    ego_brake_step=1,
)
RSS = SafetyConfig()
#: A follower that keeps its vType's minGap (2.5 m) plus 0.5 s of headway behind the ego.
FOLLOW = SafetyConfig(follower_gap=2.5, follower_headway=0.5)


def _lane_change(cfg: GridConfig, ego_v: int, human_x: int, human_v: int, rss, resume=None) -> int:
    out = step_raw(
        cfg,
        0,
        ego_v,
        cfg.nudge_units,
        40,
        (human_x,),
        (human_v,),
        (1,),
        EgoAction.LANE_CHANGE,
        (2,),
        rss,
        rss_resume=resume,
    )
    return out[2]


def test_lane_change_ahead_of_a_much_faster_human_is_aborted_to_the_nudge() -> None:
    # The ego at 9 m/s, a human at 21 m/s 30 m behind: the RSS gap it needs is ~55 m.
    assert _lane_change(FAST, 3, -10, 7, None) >= FAST.merge_units  # the contact test alone
    assert _lane_change(FAST, 3, -10, 7, RSS) == FAST.nudge_units


def test_the_same_lane_change_goes_once_the_ego_nearly_matches_the_stream() -> None:
    # At 18 m/s the human 36 m behind needs ~29 m: the crossing goes on.
    assert _lane_change(FAST, 6, -12, 7, RSS) >= FAST.merge_units


def test_rear_need_is_at_least_the_gap_a_follower_keeps_itself() -> None:
    # A human at 4 m/s behind an ego at 8 m/s: RSS needs no gap, the follower 2.5 + 2 m.
    assert rear_need(RSS, 4.0, 8.0) == 0.0
    assert rear_need(FOLLOW, 4.0, 8.0) == pytest.approx(4.5)
    # A human closing in fast: its RSS gap is the larger.
    assert rear_need(FOLLOW, 20.0, 8.0) == rear_need(RSS, 20.0, 8.0) > 4.5 + 10.0


def test_cut_in_just_ahead_of_a_slower_human_waits_for_the_gap_it_keeps() -> None:
    # The lane drop's cut-in (issue 33): the ego at 8 m/s, a human at 4 m/s whose front
    # is 7 m behind the ego's (2 m of bumper gap). RSS lets it go; the follower's own gap
    # (4.5 m) does not, until the ego is 10 m ahead.
    cfg = GridConfig()
    assert _lane_change(cfg, 8, -7, 4, RSS) >= cfg.merge_units
    assert _lane_change(cfg, 8, -7, 4, FOLLOW) == cfg.nudge_units
    assert _lane_change(cfg, 8, -10, 4, FOLLOW) >= cfg.merge_units


def test_a_held_lane_change_starts_within_the_step_once_its_gap_opens_with_rss_resume() -> None:
    # The cut-in above: held at the step's start; at its end the ego is 8 m on, the human 4
    # (11 m front to front, 6 m of bumper gap >= 4.5 + 0.3 margin + 0.5 hysteresis).
    cfg = GridConfig()
    resume = replace(FOLLOW, margin=FOLLOW.margin + FOLLOW.hysteresis)
    full = _lane_change(cfg, 8, -10, 4, FOLLOW)  # an open gap: the whole step's move
    assert _lane_change(cfg, 8, -7, 4, FOLLOW) == cfg.nudge_units
    held = _lane_change(cfg, 8, -7, 4, FOLLOW, resume)
    assert held == cfg.nudge_units + (full - cfg.nudge_units) // 2 > cfg.nudge_units
    # 1 m closer the gap is still short at the step's end: held for the whole step
    assert _lane_change(cfg, 8, -6, 4, FOLLOW, resume) == cfg.nudge_units


def test_rounding_allowance_refuses_a_gap_safe_only_on_the_rounded_state() -> None:
    # Ego and human both at 7 steps (21 m/s), the human 8 cells behind: 18 m bumper to
    # bumper against an RSS gap of 17.6 m on the rounded state. Half a cell less gap and
    # half a step more closing speed (what rounding can hide) make it unsafe.
    assert not crossing_conflict(FAST, RSS, 0, 7, (-8,), (7,), (1,))
    assert crossing_conflict(FAST, SafetyConfig(rounding=1.0), 0, 7, (-8,), (7,), (1,))
    # well clear of the rounding the allowance changes nothing
    assert not crossing_conflict(FAST, SafetyConfig(rounding=1.0), 0, 7, (-14,), (7,), (1,))


def test_layer_rounding_moves_a_human_the_layer_refuses_until_the_grid_refuses_it_too() -> None:
    # The gap above: safe on the rounded state, unsafe to the layer (state.unsafe).
    state = GridState(7, FAST.nudge_units, 30, (Human("r", -8, 7), Human("f", 12, 7)))
    assert layer_rounded(FAST, RSS, state) == state  # the layer found nothing
    flagged = replace(state, unsafe=("r",))
    moved = layer_rounded(FAST, RSS, flagged)
    assert [h.x for h in moved.humans] == [-7, 12]
    assert crossing_conflict(FAST, RSS, 0, 7, (-7, 12), (7, 7), (1, 1))
    # a human the grid already refuses stays where it was mapped
    near = replace(flagged, humans=(Human("r", -5, 7),))
    assert layer_rounded(FAST, RSS, near) == near


def test_layer_rounding_moves_a_human_no_further_than_its_cells() -> None:
    far = GridState(7, FAST.nudge_units, 30, (Human("r", -10, 7),), unsafe=("r",))
    assert [h.x for h in layer_rounded(FAST, RSS, far).humans] == [-8]  # 2 cells
    assert [h.x for h in layer_rounded(FAST, RSS, far, cells=4).humans] == [-7]


def test_a_slowly_closing_human_is_left_to_the_contact_test_under_a_closing_threshold() -> None:
    # The ego at 9 m/s, a human at 12 m/s 13 m behind: inside its RSS gap (13.8 m),
    # closing in at 3 m/s. With a 6 m/s threshold it does not abort.
    assert _lane_change(FAST, 3, -6, 4, RSS) == FAST.nudge_units
    out = step_raw(
        FAST, 0, 3, FAST.nudge_units, 40, (-6,), (4,), (1,), EgoAction.LANE_CHANGE, (2,), RSS, 6.0
    )
    assert out[2] >= FAST.merge_units
    # The much faster human of the first test still aborts it.
    out = step_raw(
        FAST, 0, 3, FAST.nudge_units, 40, (-10,), (7,), (1,), EgoAction.LANE_CHANGE, (2,), RSS, 6.0
    )
    assert out[2] == FAST.nudge_units


def test_a_crossing_under_way_turns_back_toward_the_nudge_when_the_gap_closes() -> None:
    cfg = GridConfig()
    lat = 3  # 1.5 m: past the nudge, the body still in its own lane
    free = step_raw(cfg, 0, 3, lat, 30, (-9,), (3,), (1,), EgoAction.KEEP, (2,), RSS)
    closing = step_raw(cfg, 0, 3, lat, 30, (-9,), (9,), (1,), EgoAction.KEEP, (2,), RSS)
    assert free[2] > lat
    assert cfg.nudge_units <= closing[2] < lat


def test_grid_conflict_agrees_with_the_safety_layer_on_the_same_positions() -> None:
    # The grid's check is the layer's, read in cells and speed steps: on random states
    # both name a conflict exactly when the other does.
    rng = np.random.default_rng(5)
    agree = conflicts = 0
    for cfg, rss in ((GridConfig(), RSS), (FAST, RSS), (GridConfig(), FOLLOW), (FAST, FOLLOW)):
        for _ in range(400):
            ev = int(rng.integers(0, cfg.v_max + 1))
            n = int(rng.integers(1, 4))
            hx = tuple(int(x) for x in rng.integers(-cfg.window_cells, cfg.window_cells, n))
            hv = tuple(int(v) for v in rng.integers(0, cfg.v_max + 1, n))
            lanes = tuple(int(x) for x in rng.integers(0, 2, n))
            grid = crossing_conflict(cfg, rss, 0, ev, hx, hv, lanes)
            ego = VehicleObs("ego", 0.0, ev * cfg.speed_unit, 0, cfg.nudge, 5.0, 1.8)
            humans = tuple(
                VehicleObs(f"h{i}", x * cfg.cell, v * cfg.speed_unit, lane, 3.5 * lane, 5.0, 1.8)
                for i, (x, v, lane) in enumerate(zip(hx, hv, lanes, strict=True))
            )
            layer = lane_change_conflict(Observation(0.0, ego, humans, ()), 3.5, rss)
            agree += grid == (layer is not None)
            conflicts += grid
    assert agree == 1600
    assert 200 < conflicts < 1400


def _forecast(cfg: GridConfig, ego_v: int, obstacle_d: int, hx, hv, bound: float = -2.0) -> float:
    lanes = (1,) * len(hx)
    return forecast_leaf(
        cfg, RSS, 0, ego_v, cfg.nudge_units, obstacle_d, hx, hv, lanes, -np.inf, 20, bound, 0.9
    )


def test_forecast_leaf_is_the_bound_where_no_target_lane_human_is_in_the_way() -> None:
    cfg = GridConfig()
    assert _forecast(cfg, 3, 30, (), ()) == -2.0
    assert _forecast(cfg, 3, 30, (-30,), (3,)) == -2.0  # far behind at the ego's speed


def test_forecast_leaf_waits_for_the_passing_human_then_takes_the_bound() -> None:
    # A standing ego beside a human 2 m behind at 4 m/s: the leaf is the periods until
    # the human has passed far enough, then the bound, discounted.
    cfg = GridConfig()
    t = next(
        s for s in range(20) if not crossing_conflict(cfg, RSS, 0, 0, (-2 + 4 * s,), (4,), (1,))
    )
    assert t >= 2
    expect = sum(0.9**s * cfg.ego_step_reward for s in range(t)) + 0.9**t * -2.0
    assert _forecast(cfg, 0, 60, (-2,), (4,)) == pytest.approx(expect)


def test_forecast_leaf_values_driving_beside_a_blocking_stream_to_the_lane_end_as_failure() -> None:
    # Alongside a stream at its own speed nothing changes until the lane ends: the leaf
    # fails; standing back while the stream passes does not.
    cfg = GridConfig()
    stream = (-9, -2, 5, 12)
    beside = _forecast(cfg, 4, 30, stream, (4,) * 4)
    waiting = _forecast(cfg, 0, 30, stream, (4,) * 4)
    assert beside < cfg.ego_fail_reward * 0.9**8 + 1e-9
    assert waiting > beside


def _first_gap(cfg: GridConfig, xs, vs, hx, hv) -> int:
    """The first period whose crossing no target-lane human blocks, the ego at ``xs[s]``,
    ``vs[s]`` and the humans at their constant speeds."""
    lanes = (1,) * len(hx)
    return next(
        s
        for s in range(len(xs))
        if not crossing_conflict(
            cfg, RSS, xs[s], vs[s], tuple(x + v * s for x, v in zip(hx, hv, strict=True)), hv, lanes
        )
    )


def test_forecast_leaf_with_match_v_speeds_the_ego_up_to_the_stream() -> None:
    # A slow ego with two faster humans behind it: the constant-speed forecast waits until
    # both have raced past; the matching one, at their speed, takes the gap ahead of them.
    cfg = GridConfig()
    hx, hv = (-20, -10), (6, 6)
    keep = _first_gap(cfg, [s for s in range(20)], [1] * 20, hx, hv)
    speeds = [min(1 + s * cfg.ego_accel_step, 6) for s in range(20)]
    xs = [sum(speeds[1 : s + 1]) for s in range(20)]
    match = _first_gap(cfg, xs, speeds, hx, hv)
    assert (keep, match) == (6, 2)

    def expect(t: int) -> float:
        return sum(0.9**s * cfg.ego_step_reward for s in range(t)) + 0.9**t * -2.0

    lanes = (1, 1)
    args = (cfg, RSS, 0, 1, cfg.nudge_units, 200, hx, hv, lanes, -np.inf, 20, -2.0, 0.9)
    assert forecast_leaf(*args) == pytest.approx(expect(keep))
    assert forecast_leaf(*args, match_v=6) == pytest.approx(expect(match))
    # never slowing: an ego faster than the stream keeps its speed
    fast = (cfg, RSS, 0, 7, cfg.nudge_units, 200, hx, hv, lanes, -np.inf, 20, -2.0, 0.9)
    assert forecast_leaf(*fast, match_v=6) == forecast_leaf(*fast)
    # with match_slow it slows toward the stream by its DECEL step a period: an ego at
    # 10 m/s behind a 6 m/s human waits to overtake it at constant speed, and falls in
    # behind it sooner slowing down
    ahead = (-20, 10)
    speeds = [max(10 - s * cfg.ego_brake_step, 6) for s in range(20)]
    xs = [sum(speeds[1 : s + 1]) for s in range(20)]
    slowing = _first_gap(cfg, xs, speeds, ahead, hv)
    assert (_first_gap(cfg, [10 * s for s in range(20)], [10] * 20, ahead, hv), slowing) == (4, 2)
    faster = (cfg, RSS, 0, 10, cfg.nudge_units, 200, ahead, hv, lanes, -np.inf, 20, -2.0, 0.9)
    assert forecast_leaf(*faster, match_v=6, match_slow=True) == pytest.approx(expect(slowing))
    assert forecast_leaf(*faster, match_v=6) == pytest.approx(expect(4))


def test_stream_speed_is_the_rounded_mean_of_the_target_lane_and_the_sensed() -> None:
    humans = (Human("a", -5, 4), Human("b", 6, 5), Human("l", 10, 1, lane=0))
    assert stream_speed(GridState(0, 0, 60, humans)) == 5  # 4.5 rounds up
    assert stream_speed(GridState(0, 0, 60, humans, sensed=((30, 3),), sensed_range=20)) == 4
    assert stream_speed(GridState(0, 0, 60, humans[2:])) == -1


def test_a_stream_that_fills_the_window_goes_on_past_its_edges() -> None:
    cfg = GridConfig()  # a window of 20 cells each way
    stream = (-17, -8, 2, 11, 19)
    assert stream_tails(cfg, stream, (1,) * 5) == (0, 4, 9)
    assert stream_tails(cfg, (-5, 4), (1, 1)) == (-1, -1, 9)  # both ends well inside
    assert stream_tails(cfg, (-17,), (1,)) == (-1, -1, 0)  # one human: no spacing


def test_forecast_leaf_with_the_stream_going_on_behind_never_finds_a_gap() -> None:
    # A standing ego beside the window's humans: without the continuation the last of
    # them passes and the gap comes; with it the stream keeps coming.
    cfg = GridConfig()
    stream = (-17, -8, 2, 11, 19)
    lanes = (1,) * 5
    speeds = (4,) * 5
    tails = stream_tails(cfg, stream, lanes)
    args = (cfg, RSS, 0, 0, cfg.nudge_units, 60, stream, speeds, lanes, -np.inf, 12, -2.0, 0.9)
    seen = forecast_leaf(*args)
    going_on = forecast_leaf(*args, tails)
    assert seen > sum(0.9**s * cfg.ego_step_reward for s in range(12))
    assert going_on == pytest.approx(
        sum(0.9**s * cfg.ego_step_reward for s in range(12)) - 2.0 * 0.9**12
    )


def test_forecast_leaf_waits_for_a_sensed_tail_so_standing_back_beats_driving_on() -> None:
    # A gapless stream beside the ego whose last car is 40 m back (sensed, beyond the
    # window): a standing ego merges once it has passed; one driving on at 6 m/s reaches
    # the lane end first and fails.
    cfg = GridConfig()
    stream = (-18, -11, -4, 3, 10, 17)
    lanes = (1,) * 6
    speeds = (4,) * 6
    far = ((-25, 4), (-32, 4), (-40, 4))
    args = (cfg, RSS, 0, 0, cfg.nudge_units, 60, stream, speeds, lanes, -np.inf, 20, -2.0, 0.9)
    standing = forecast_leaf(*args, (-1, -1, 0), far, 0)
    no_gap = sum(0.9**s * cfg.ego_step_reward for s in range(20)) - 2.0 * 0.9**20
    assert standing > no_gap + 0.5  # the gap behind the last sensed car comes in time
    longer = far + tuple((-47 - 7 * j, 4) for j in range(6))
    assert forecast_leaf(*args, (-1, -1, 0), longer, 0) < standing
    moving = (cfg, RSS, 0, 6, cfg.nudge_units, 60, stream, (6,) * 6, lanes, -np.inf, 20, -2.0, 0.9)
    assert forecast_leaf(*moving, (-1, -1, 0), ((-25, 6), (-32, 6), (-40, 6)), 0) < standing
    # far_shift: the same cars, sensed 3 periods before the leaf, are 12 cells on
    shifted = forecast_leaf(*args, (-1, -1, 0), tuple((x - 12, v) for x, v in far), 3)
    assert shifted == pytest.approx(standing)


def test_a_sensed_stream_goes_on_past_the_range_only_where_it_reaches_its_edge() -> None:
    cfg = GridConfig()
    humans = tuple(Human(f"h{i}", x, 4) for i, x in enumerate((-14, -4, 6, 16)))
    dense = tuple((x, 4) for x in range(-94, -23, 10))  # -94, -84, ..., -24
    reaching = GridState(0, 0, 60, humans, sensed=dense, sensed_range=100)
    assert sensed_tails(cfg, reaching) == (0, -1, 10)  # the rearmost sensed: 94 + 10 > 100
    ending = GridState(0, 0, 60, humans, sensed=((-34, 4), (-24, 4)), sensed_range=100)
    assert sensed_tails(cfg, ending) == (-1, -1, 10)  # the tail at 34 m: the lane empty behind
    assert sensed_tails(cfg, GridState(0, 0, 60, humans)) == (-1, -1, 0)  # not sensed
    # A forecast from the stream that goes on never sees its tail pass; the one that ends does.
    stream = tuple(h.x for h in humans)
    args = (cfg, RSS, 0, 0, cfg.nudge_units, 60, stream, (4,) * 4, (1,) * 4, -np.inf, 20, -2.0, 0.9)
    far = reaching.sensed or ()
    going_on = forecast_leaf(*args, (-1, -1, 0), far, 0, sensed_tails(cfg, reaching))
    assert going_on == pytest.approx(sum(0.9**s * -1.0 for s in range(20)) - 2.0 * 0.9**20)
    assert forecast_leaf(*args, (-1, -1, 0), ending.sensed or (), 0, (-1, -1, 10)) > going_on + 0.5


def test_cells_to_merge_is_the_road_a_standing_ego_needs_and_zero_once_merged() -> None:
    cfg = GridConfig()
    room = cfg.cells_to_merge
    # from rest at the nudge: speed up (3 cells), steer at 3 m/s (3), merge speeding up
    assert room[cfg.nudge_units][0] == 6
    assert room[cfg.merge_units] == (0,) * (cfg.v_max + 1)
    assert all(r > 0 for r in room[0])  # from the lane's centre a step never merges


def test_forecast_leaf_fails_a_standing_ego_with_too_little_road_left_to_merge() -> None:
    # The stream has passed (an empty lane): 16 m before the obstacle the ego still
    # merges (6 cells past the 10 m line); 14 m before it, it never can.
    cfg = GridConfig()
    assert _forecast(cfg, 0, 16, (), ()) == -2.0
    assert _forecast(cfg, 0, 14, (), ()) == cfg.ego_fail_reward
    # waiting for a passing human with the road running out: fails when the room does
    assert _forecast(cfg, 2, 30, (-2,), (4,)) < _forecast(cfg, 0, 30, (-2,), (4,))


def test_a_gap_forecast_without_the_rss_abort_is_refused_naming_both() -> None:
    with pytest.raises(ValueError, match="gap_forecast needs rss_abort"):
        MctsConfig(gap_forecast=5, rss_abort=False)
    assert MctsConfig(gap_forecast=5, rss_abort=True).gap_forecast == 5


def test_gap_wait_counts_the_periods_until_the_passing_human_leaves_a_gap() -> None:
    # The root-level form of the forecast leaf's wait: a standing ego, a human 2 m
    # behind at 4 m/s; the same first period as the crossing check finds.
    cfg = GridConfig()
    t = next(
        s for s in range(20) if not crossing_conflict(cfg, RSS, 0, 0, (-2 + 4 * s,), (4,), (1,))
    )
    state = GridState(0, 0, 60, (Human("a", -2, 4),))
    assert gap_wait(cfg, RSS, state, -np.inf, 20) == t
    assert gap_wait(cfg, RSS, state, -np.inf, t - 1) is None
    assert gap_wait(cfg, RSS, GridState(0, 0, 60), -np.inf, 0) == 0  # an empty lane


def test_gap_wait_finds_no_gap_in_a_stream_that_goes_on_past_the_window() -> None:
    cfg = GridConfig()
    humans = tuple(Human(str(i), x, 4) for i, x in enumerate((-17, -8, 2, 11, 19)))
    assert gap_wait(cfg, RSS, GridState(0, 0, 60, humans), -np.inf, 30) is None
    # the same humans with the lane seen empty beyond the window: the last one passes
    seen = GridState(0, 0, 60, humans, sensed=(), sensed_range=60)
    assert gap_wait(cfg, RSS, seen, -np.inf, 30) is not None
