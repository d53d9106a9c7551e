"""Mapping SUMO lane coordinates to the planner's grid state."""

from __future__ import annotations

import pytest
from cosim_helpers import SCENARIOS, copy_scenario

from planner.grid import GridConfig, GridState, Human
from qlk_cosim.sim import control
from qlk_cosim.sim.episode import insert_all
from qlk_cosim.sim.geometry import grid_config_for
from qlk_cosim.sim.mapping import Observation, VehicleObs, observe, to_grid
from qlk_cosim.sim.road import LaneSpan
from qlk_cosim.sim.scenario import load_scenario
from qlk_cosim.sim.session import open_session

CFG = GridConfig()


def _veh(vid: str, s: float, v: float = 3.0, lane: int = 1, lat: float = 3.5) -> VehicleObs:
    return VehicleObs(vid=vid, s=s, speed=v, lane=lane, lat=lat, length=5.0, width=1.8)


def _obs(ego: VehicleObs, humans: tuple[VehicleObs, ...]) -> Observation:
    stopped = _veh("stopped", 185.0, 0.0, lane=0, lat=0.0)
    return Observation(time=1.0, ego=ego, humans=humans, obstacles=(stopped,))


def test_a_lane_of_another_length_is_scaled_to_the_ego_lanes_frame() -> None:
    target = LaneSpan(
        "e_1", "e", 1, 1, start=50.0, scale=400.0 / 380.0, length=380.0, width=3.5, speed=13.89
    )
    assert target.s(95.0) == pytest.approx(150.0)


def test_grid_state_rounds_clips_and_windows() -> None:
    ego = _veh("ego", 100.0, v=4.6, lane=0, lat=0.55)
    humans = (
        _veh("h0", 110.4, v=12.7),  # x=10, v clipped to v_max (11)
        _veh("h1", 79.6, v=-0.2),  # x=-20 is inside the window (|x| <= 20)
        _veh("h2", 78.0),  # x=-22 outside
        _veh("h3", 130.0),  # x=30 outside
    )
    state = to_grid(_obs(ego, humans), CFG)
    assert state == GridState(
        ego_v=5,
        ego_lat=1,
        obstacle_d=80,
        humans=(Human("h0", 10, 11, 1, speed=12.7), Human("h1", -20, 0, 1, speed=-0.2)),
        sensed=((-22, 3), (30, 3)),
        sensed_range=100,
    )


def test_target_lane_vehicles_beyond_the_window_are_sensed_within_the_range_only() -> None:
    ego = _veh("ego", 100.0, v=4.6, lane=0)
    humans = (
        _veh("far", 10.0, v=4.0),  # 90 m behind: sensed
        _veh("past", -5.0, v=4.0),  # 105 m behind: out of range
        _veh("own", 50.0, v=4.0, lane=0),  # the ego's lane beyond the window: not sensed
    )
    state = to_grid(_obs(ego, humans), CFG)
    assert state.humans == ()
    assert state.sensed == ((-90, 4),)
    assert to_grid(_obs(ego, humans), CFG, sensor_range=120.0).sensed == ((-105, 4), (-90, 4))


def test_ego_mid_lane_change_maps_its_offset_from_the_ego_lane() -> None:
    # front bumper already on lane 1: SUMO's offset formula gives 2.4 m -> 5 units
    ego = _veh("ego", 100.0, v=5.0, lane=1, lat=2.4)
    assert to_grid(_obs(ego, ()), CFG).ego_lat == 5
    merged = _veh("ego", 100.0, v=5.0, lane=1, lat=3.9)
    assert to_grid(_obs(merged, ()), CFG).ego_lat == CFG.lat_target_units


def test_passed_obstacles_leave_obstacle_distance_at_d_max() -> None:
    ego = _veh("ego", 200.0, v=5.0, lane=1, lat=3.5)
    assert to_grid(_obs(ego, ()), CFG).obstacle_d == CFG.d_max


@pytest.mark.sumo
def test_known_sumo_positions_map_to_the_expected_grid_state() -> None:
    sc = load_scenario(SCENARIOS / "one_vehicle.sumocfg")
    with open_session(sc.sumocfg, 0) as s:
        conn = s.conn
        insert_all(conn, sc)
        control.take_over(conn, "ego")
        conn.vehicle.moveTo("ego", "road_0", 100.0)
        conn.vehicle.moveTo("h0", "road_1", 110.0)
        conn.vehicle.setAcceleration("ego", 0.0, 0.1)
        conn.simulationStep()  # moveTo takes effect in the next step; h0 moves ~0.3 m
        obs = observe(conn, sc)
        state = to_grid(obs, CFG)
    assert obs.ego.s == pytest.approx(100.0, abs=0.05)
    assert state.ego_v == 0 and state.ego_lat == 0
    assert state.obstacle_d == 100  # stopped car rear bumper at 200 m
    (h0,) = state.humans
    assert (h0.vid, h0.x, h0.v, h0.lane) == ("h0", 10, 3, 1)
    assert h0.speed == obs.humans[0].speed  # the measured speed rides along


def _sumo_gap(conn, ego: str, other: str) -> float:
    """SUMO's bumper gap (m) between ``ego`` and a vehicle on its left lane: getLeftLeaders
    and getLeftFollowers report it minus the follower's minGap."""
    for vid, dist in conn.vehicle.getLeftLeaders(ego, False):
        if vid == other:
            return dist + conn.vehicle.getMinGap(ego)
    for vid, dist in conn.vehicle.getLeftFollowers(ego, False):
        if vid == other:
            return dist + conn.vehicle.getMinGap(other)
    raise AssertionError(f"{other} is no left neighbour of {ego}")


@pytest.mark.sumo
@pytest.mark.parametrize("offset", [9.0, -9.0])
def test_cross_lane_gaps_on_a_50_m_bend_agree_with_sumos_neighbour_gaps(offset: float) -> None:
    # narrow_bend: the bend (radius 50 m, 3.2 m lanes) runs from 120 m to 207 m
    sc = load_scenario(SCENARIOS / "narrow_bend.sumocfg")
    errors = []
    with open_session(sc.sumocfg, 0) as s:
        conn = s.conn
        insert_all(conn, sc)
        control.take_over(conn, "ego")
        for others, far in zip(("h1", "h2", "h3"), (20.0, 30.0, 40.0), strict=True):
            conn.vehicle.moveTo(others, "road_1", far)
        for ego_pos in (110.0, 130.0, 145.0, 160.0, 175.0, 190.0, 200.0):
            conn.vehicle.moveTo("ego", "road_0", ego_pos)
            conn.vehicle.moveTo("h0", "road_1", ego_pos + offset)
            for vid in ("ego", "h0"):
                conn.vehicle.setSpeed(vid, 0.0)
            conn.simulationStep()
            obs = observe(conn, sc)
            ego, h0 = obs.ego, next(h for h in obs.humans if h.vid == "h0")
            gap = h0.s - h0.length - ego.s if offset > 0 else ego.s - ego.length - h0.s
            errors.append(gap - _sumo_gap(conn, "ego", "h0"))
    assert max(abs(e) for e in errors) <= 0.1, errors


@pytest.mark.sumo
def test_the_ego_position_does_not_jump_when_it_changes_lane_in_the_bend(tmp_path) -> None:
    sc = load_scenario(copy_scenario(tmp_path, "narrow_bend", drop="h[0-9]"))
    targets = control.Targets(speed=5.0, lateral=sc.lane_width)
    with open_session(sc.sumocfg, 0) as s:
        conn = s.conn
        insert_all(conn, sc)
        control.take_over(conn, "ego")
        conn.vehicle.moveTo("ego", "road_0", 130.0)  # in the bend
        conn.simulationStep()
        limits = control.read_limits(conn, "ego", grid_config_for(sc).heading_max)
        pid = control.PidState()
        seen = [observe(conn, sc).ego]
        for _ in range(100):  # 10 s: from 130 m to at most 180 m, still in the bend
            pid = control.apply(conn, "ego", targets, pid, control.PidGains(), limits, sc.road, 0.1)
            conn.simulationStep()
            seen.append(observe(conn, sc).ego)
    assert {o.lane for o in seen} == {0, 1}
    for a, b in zip(seen, seen[1:], strict=False):
        assert b.s - a.s == pytest.approx(0.05 * (a.speed + b.speed), abs=0.03)


@pytest.mark.sumo
@pytest.mark.parametrize("hold", [0, 5])
def test_a_lane_change_crosses_at_the_heading_limited_lateral_speed(tmp_path, hold: int) -> None:
    """At 6 m/s the heading limit allows 6 tan(0.35) = 2.19 m/s sideways: from the nudge
    (0.5 m) the ego reaches the target-lane centre (3.5 m) in under 1.6 s, also when the
    lane change was held at the nudge first (``hold`` steps, as after a safety abort).
    Asked for one step's reach at a time SUMO's sublane model settled at 0.17 m/s."""
    sc = load_scenario(copy_scenario(tmp_path, "one_vehicle", drop="h[0-9]"))
    with open_session(sc.sumocfg, 0) as s:
        conn = s.conn
        insert_all(conn, sc)
        control.take_over(conn, "ego")
        limits = control.read_limits(conn, "ego", grid_config_for(sc).heading_max)
        gains, pid = control.PidGains(), control.PidState()
        conn.vehicle.setSpeed("ego", 6.0)
        for _ in range(30):
            conn.simulationStep()
        conn.vehicle.setSpeed("ego", -1)
        plan = [0.5] * 15 + [sc.lane_width] * 3 + [0.5] * hold + [sc.lane_width] * 16
        lat = []
        for lateral in plan:
            targets = control.Targets(speed=6.0, lateral=lateral)
            pid = control.apply(conn, "ego", targets, pid, gains, limits, sc.road, 0.1)
            conn.simulationStep()
            lat.append(control.lateral_offset(conn, "ego", sc.road))
    assert lat[-1] > sc.lane_width - 0.1, lat
