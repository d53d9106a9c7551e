"""Episode metrics as pure functions of observations (no SUMO)."""

from __future__ import annotations

import math

import pytest

from qlk_cosim.sim.mapping import Observation, VehicleObs
from qlk_cosim.sim.metrics import (
    MetricsConfig,
    Phase,
    merged,
    min_gap,
    phase,
    stopped_time,
    timed_out_near_obstacle,
)

CFG = MetricsConfig()
W = 3.5  # lane width (m): the target-lane centre is W from the ego-lane centre


def _v(vid: str, s: float, lat: float = 0.0, speed: float = 3.0, length: float = 5.0):
    lane = 1 if lat > W / 2 else 0
    return VehicleObs(vid=vid, s=s, speed=speed, lane=lane, lat=lat, length=length, width=1.8)


def _obs(ego: VehicleObs, humans=(), obstacles=()) -> Observation:
    return Observation(time=1.0, ego=ego, humans=tuple(humans), obstacles=tuple(obstacles))


def test_min_gap_is_the_bumper_gap_to_the_nearest_vehicle_in_the_egos_lane() -> None:
    ego = _v("ego", 100.0)
    ahead = _v("a", 112.0)  # rear bumper at 107: 7 m ahead of the ego's front
    behind = _v("b", 91.0)  # front bumper 4 m behind the ego's rear (95)
    assert min_gap(_obs(ego, [ahead])) == pytest.approx(7.0)
    assert min_gap(_obs(ego, [behind])) == pytest.approx(4.0)
    assert min_gap(_obs(ego, [ahead, behind])) == pytest.approx(4.0)


def test_min_gap_ignores_vehicles_in_the_other_lane_until_the_ego_overlaps_it() -> None:
    beside = _v("h", 101.0, lat=W)
    assert min_gap(_obs(_v("ego", 100.0), [beside])) == math.inf
    crossing = _v("ego", 100.0, lat=2.0)  # 1.5 m from the human's centre line
    assert min_gap(_obs(crossing, [beside])) == 0.0


def test_min_gap_counts_obstacles_and_clips_overlap_at_zero() -> None:
    ego = _v("ego", 100.0)
    assert min_gap(_obs(ego, obstacles=[_v("stopped", 130.0, speed=0.0)])) == pytest.approx(25.0)
    assert min_gap(_obs(ego, obstacles=[_v("stopped", 102.0, speed=0.0)])) == 0.0


def test_merged_means_within_the_tolerance_of_the_target_lane_centre() -> None:
    t, tol = W, CFG.merge_tol
    assert merged(_obs(_v("ego", 0.0, lat=t)), W, CFG)
    assert merged(_obs(_v("ego", 0.0, lat=t - tol + 0.01)), W, CFG)
    assert merged(_obs(_v("ego", 0.0, lat=t + tol - 0.01)), W, CFG)
    assert not merged(_obs(_v("ego", 0.0, lat=t - tol - 0.01)), W, CFG)
    assert not merged(_obs(_v("ego", 0.0, lat=0.5)), W, CFG)


def test_timeout_near_the_obstacle_only_when_close_and_not_merged() -> None:
    ego = _obs(_v("ego", 0.0, lat=0.5))
    assert timed_out_near_obstacle(ego, CFG.timeout_distance, W, CFG)
    assert timed_out_near_obstacle(ego, 3.0, W, CFG)
    assert not timed_out_near_obstacle(ego, CFG.timeout_distance + 0.1, W, CFG)
    assert not timed_out_near_obstacle(ego, None, W, CFG)
    assert not timed_out_near_obstacle(_obs(_v("ego", 0.0, lat=W)), 3.0, W, CFG)


def test_stopped_time_accumulates_only_while_standing_in_the_ego_lane() -> None:
    standing = _obs(_v("ego", 0.0, speed=0.0))
    moving = _obs(_v("ego", 0.0, speed=0.5))
    over = _obs(_v("ego", 0.0, lat=W, speed=0.0))
    t = 0.0
    for _ in range(3):
        t = stopped_time(t, standing, 0.1, W, CFG)
    assert t == pytest.approx(0.3)
    assert stopped_time(t, moving, 0.1, W, CFG) == 0.0
    assert stopped_time(t, over, 0.1, W, CFG) == 0.0


@pytest.mark.parametrize(
    ("lat", "speed", "retreating", "want"),
    [
        (0.0, 0.0, False, Phase.STANDING),
        (0.0, 3.0, False, Phase.IN_LANE),
        (0.5, 0.0, False, Phase.STANDING),  # standing at the nudge still counts as standing
        (0.5, 2.0, False, Phase.AT_NUDGE),
        (0.3, 2.0, False, Phase.AT_NUDGE),
        (0.7, 2.0, False, Phase.AT_NUDGE),  # just past the nudge, within its 0.25 m band
        (0.7, 0.0, False, Phase.STANDING),  # standing there: not crossing
        (0.8, 2.0, False, Phase.CROSSING),  # past the band
        (0.2, 2.0, False, Phase.IN_LANE),  # short of the band
        (1.2, 0.0, False, Phase.CROSSING),  # part-way over, whatever its speed
        (2.5, 3.0, False, Phase.CROSSING),
        (1.2, 3.0, True, Phase.AFTER_ABORT),  # an aborted lane change, not yet back
        (0.0, 0.0, True, Phase.AFTER_ABORT),
    ],
)
def test_phase_splits_the_egos_time_by_what_it_is_doing(lat, speed, retreating, want) -> None:
    assert phase(_obs(_v("ego", 100.0, lat=lat, speed=speed)), 0.5, retreating, CFG) is want
