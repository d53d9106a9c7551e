"""Mapping SUMO lane coordinates to the planner's grid state."""

from __future__ import annotations

import math

import numpy as np
import pytest
from cosim_helpers import SCENARIOS

from planner.grid import GridConfig, GridState, Human
from qlk_cosim import control
from qlk_cosim.episode import insert_all
from qlk_cosim.mapping import Frame, Observation, VehicleObs, observe, to_grid
from qlk_cosim.scenario import load_scenario
from qlk_cosim.session import open_session

CFG = GridConfig()


def _veh(vid: str, s: float, v: float = 3.0, lane: int = 1, lat: float = 3.5) -> VehicleObs:
    return VehicleObs(vid=vid, s=s, speed=v, lane=lane, lat=lat, length=5.0)


def _obs(ego: VehicleObs, humans: tuple[VehicleObs, ...]) -> Observation:
    stopped = _veh("stopped", 185.0, 0.0, lane=0, lat=0.0)
    return Observation(time=1.0, ego=ego, humans=humans, obstacles=(stopped,))


def test_frame_projects_points_on_an_arc_to_arc_length() -> None:
    r = 100.0
    th = np.linspace(0.0, 1.0, 201)
    shape = [(r * math.sin(t), r * (1 - math.cos(t))) for t in th]
    frame = Frame.from_shape(shape, lane_length=100.0)
    # a point 3.5 m inside the arc at angle 0.5 rad projects to arc length 50 m
    x, y = (r - 3.5) * math.sin(0.5), r - (r - 3.5) * math.cos(0.5)
    assert frame.project(x, y) == pytest.approx(50.0, abs=0.01)


def test_grid_state_rounds_clips_and_windows() -> None:
    ego = _veh("ego", 100.0, v=4.6, lane=0, lat=0.55)
    humans = (
        _veh("h0", 110.4, v=9.7),  # x=10, v clipped to v_max
        _veh("h1", 79.6, v=-0.2),  # x=-20 is inside the window (|x| <= 20)
        _veh("h2", 78.0),  # x=-22 outside
        _veh("h3", 130.0),  # x=30 outside
    )
    state = to_grid(_obs(ego, humans), CFG)
    assert state == GridState(
        ego_v=5,
        ego_lat=1,
        obstacle_d=80,
        humans=(Human("h0", 10, 8, 1), Human("h1", -20, 0, 1)),
    )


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
        frame = Frame.from_conn(conn, "road_0")
        obs = observe(conn, sc, frame)
        state = to_grid(obs, CFG)
    assert obs.ego.s == pytest.approx(100.0, abs=0.05)
    assert state.ego_v == 0 and state.ego_lat == 0
    assert state.obstacle_d == 100  # stopped car rear bumper at 200 m
    assert state.humans == (Human("h0", 10, 3, 1),)
