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


def _mw_obs(ego_lat: float, ego_speed: float, humans: tuple[tuple[str, float, float], ...]):
    from qlk_cosim.sim.mapping import Observation, VehicleObs

    def veh(vid: str, s: float, v: float, lane: int, lat: float) -> VehicleObs:
        return VehicleObs(vid=vid, s=s, speed=v, lane=lane, lat=lat, length=5.0, width=1.8)

    return Observation(
        time=0.0,
        ego=veh("ego", 100.0, ego_speed, 0, ego_lat),
        humans=tuple(veh(v, s, sp, 1, 3.5) for v, s, sp in humans),
        obstacles=(),
    )


def test_merge_watch_takes_the_speed_at_the_first_crossing_and_the_followers_braking() -> None:
    from qlk_cosim.sim.metrics import MergeWatch

    w = MergeWatch()
    # not signalling yet: the follower's braking does not count
    w.update(_mw_obs(0.0, 4.0, (("h1", 90.0, 6.0), ("h2", 70.0, 6.0))), 3.5, 0.1)
    w.update(_mw_obs(0.0, 4.0, (("h1", 90.0, 5.5), ("h2", 70.0, 6.0))), 3.5, 0.1)
    assert w.human_brake == 0.0
    # signalling: h1 (the ego's follower) brakes 0.3 m/s in 0.1 s; h2 behind it harder
    w.update(_mw_obs(0.5, 4.0, (("h1", 90.0, 5.2), ("h2", 70.0, 4.0))), 3.5, 0.1)
    assert w.human_brake == pytest.approx(3.0) and w.merge_speed is None
    w.update(_mw_obs(1.8, 4.5, (("h1", 90.0, 5.2), ("h2", 70.0, 4.0))), 3.5, 0.1)
    w.update(_mw_obs(2.5, 5.0, (("h1", 90.0, 5.2), ("h2", 70.0, 4.0))), 3.5, 0.1)
    assert w.merge_speed == 4.5  # the step its centre passed half the lane width


def test_merge_watch_splits_the_followers_braking_by_where_the_egos_body_is() -> None:
    from qlk_cosim.sim.metrics import MergeWatch

    w = MergeWatch()
    w.update(_mw_obs(0.5, 4.0, (("h1", 90.0, 6.0),)), 3.5, 0.1)
    # signalling, the body (1.8 m wide) wholly in its lane up to 0.85 m: 2 m/s^2
    w.update(_mw_obs(0.85, 4.0, (("h1", 90.0, 5.8),)), 3.5, 0.1)
    assert (w.brake_signal, w.brake_cross) == (pytest.approx(2.0), 0.0)
    # the body over the lane line: 4 m/s^2 counts as crossing
    w.update(_mw_obs(0.9, 4.0, (("h1", 90.0, 5.4),)), 3.5, 0.1)
    w.update(_mw_obs(2.0, 4.0, (("h1", 90.0, 5.3),)), 3.5, 0.1)
    assert (w.brake_signal, w.brake_cross) == (pytest.approx(2.0), pytest.approx(4.0))
    assert w.human_brake == pytest.approx(4.0)


def test_stream_speed_is_the_target_lanes_mean_speed_near_the_ego_as_it_crosses() -> None:
    from qlk_cosim.sim.metrics import STREAM_REACH, MergeWatch

    w = MergeWatch()
    far = 100.0 + STREAM_REACH + 1.0
    lane1 = (("h1", 120.0, 10.0), ("h2", 80.0, 14.0), ("h3", far, 30.0))
    w.update(_mw_obs(0.5, 8.0, lane1), 3.5, 0.1)
    assert w.stream_speed is None  # not crossed yet
    w.update(_mw_obs(2.5, 9.0, lane1), 3.5, 0.1)
    assert (w.merge_speed, w.stream_speed) == (9.0, pytest.approx(12.0))  # h3 is too far
    w.update(_mw_obs(3.5, 11.0, (("h1", 120.0, 20.0),)), 3.5, 0.1)
    assert w.stream_speed == pytest.approx(12.0)  # kept from the crossing step
