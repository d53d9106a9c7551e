"""Geometry from the scenario's files: the grid config, unsupported networks, metrics."""

from __future__ import annotations

import re

import pytest
from cosim_helpers import SCENARIOS, copy_scenario, edit_file

from planner.grid import GridConfig
from planner.levelk import cache_key
from qlk_cosim.sim.geometry import grid_config_for
from qlk_cosim.sim.mapping import Observation, VehicleObs
from qlk_cosim.sim.metrics import MetricsConfig, in_ego_lane, merged, min_gap
from qlk_cosim.sim.scenario import ScenarioError, load_scenario


@pytest.mark.parametrize("name", ["one_vehicle", "two_vehicles", "six_vehicles"])
def test_paper_road_gives_the_default_grid_config_and_its_cached_tables(name: str) -> None:
    grid = grid_config_for(load_scenario(SCENARIOS / f"{name}.sumocfg"))
    assert grid == GridConfig()
    assert cache_key(grid, 2) == cache_key(GridConfig(), 2)


def test_narrow_road_gives_its_own_grid_with_the_body_entering_at_0_7_m() -> None:
    sc = load_scenario(SCENARIOS / "narrow_bend.sumocfg")
    assert (sc.lane_width, sc.ego_width, sc.ego_length) == (3.2, 1.8, 5.0)
    assert len(sc.humans) == 4 and sc.humans[0].depart_pos == 100.0
    grid = grid_config_for(sc)
    assert grid.lane_width == 3.2
    assert grid.y_enter_target == pytest.approx(0.7)
    assert grid.y_leave_ego == pytest.approx(2.5)
    assert (grid.cell, grid.half_window, grid.v_max, grid.dt) == (1.0, 20.0, 8, 1.0)
    assert cache_key(grid, 2) != cache_key(GridConfig(), 2)


def test_vehicle_sizes_and_speed_cap_come_from_the_route_and_net_files(tmp_path) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle")
    rou = tmp_path / "one.rou.xml"
    text = rou.read_text().replace(
        'length="5.00" width="1.80" minGap="0.50" accel="3.0"',
        'length="4.20" width="1.60" minGap="0.50" accel="3.0"',
        1,
    )
    rou.write_text(
        text.replace(
            'maxSpeed="13.89" speedDev="0" sigma="0"', 'maxSpeed="6.5" speedDev="0" sigma="0"', 1
        )
    )
    sc = load_scenario(cfg)
    assert (sc.ego_length, sc.ego_width, sc.ego_max_speed) == (4.2, 1.6, 6.5)
    assert sc.sizes["bicycle"] == (1.6, 0.65)
    grid = grid_config_for(sc)
    # one car length for the grid: the longest (the 5 m human); v_max rounded down to 6
    assert (grid.car_length, grid.car_width, grid.v_max, grid.v_des) == (5.0, 1.6, 6, 5)


def _edit_net(tmp_path, pattern: str, repl: str, count: int = 1) -> None:
    net = tmp_path / "road.net.xml"
    text, n = re.subn(pattern, repl, net.read_text(), count=count)
    assert n == count
    net.write_text(text)


def test_three_lane_network_is_rejected_naming_the_net_file(tmp_path) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle")
    net = tmp_path / "road.net.xml"
    text = net.read_text()
    lane1 = re.search(r'<lane id="road_1" index="1"[^>]*/>', text).group(0)
    lane2 = lane1.replace("road_1", "road_2").replace('index="1"', 'index="2"')
    net.write_text(text.replace(lane1, lane1 + lane2))
    with pytest.raises(ScenarioError, match=r"road\.net\.xml: edge road: numLanes: need exactly 2"):
        load_scenario(cfg)


def test_lanes_of_different_widths_are_rejected(tmp_path) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle")
    _edit_net(
        tmp_path,
        r'(<lane id="road_1" index="1" speed="13.89" length="420.00") width="3.50"',
        r'\1 width="3.20"',
    )
    with pytest.raises(
        ScenarioError, match=r"road\.net\.xml: edge road: lane width: .*3\.5 m, 3\.2 m"
    ):
        load_scenario(cfg)


def test_an_ego_whose_target_lane_is_to_its_right_is_rejected(tmp_path) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle")
    rou = tmp_path / "one.rou.xml"
    edit_file(
        rou,
        'id="ego" type="ego_type" route="r" depart="0" departLane="0"',
        'id="ego" type="ego_type" route="r" depart="0" departLane="1"',
    )
    with pytest.raises(
        ScenarioError, match=r"one\.rou\.xml: vehicle ego: departLane: .*to the right"
    ):
        load_scenario(cfg)


def _veh(vid: str, s: float, lat: float, lane: int = 1, width: float = 1.8) -> VehicleObs:
    return VehicleObs(vid=vid, s=s, speed=3.0, lane=lane, lat=lat, length=5.0, width=width)


def _obs(ego_lat: float, others: tuple[VehicleObs, ...] = ()) -> Observation:
    return Observation(time=0.0, ego=_veh("ego", 100.0, ego_lat), humans=others, obstacles=())


@pytest.mark.parametrize(
    ("lat", "is_merged"), [(2.69, False), (2.71, True), (3.2, True), (3.69, True), (3.71, False)]
)
def test_merge_window_is_half_a_metre_around_the_centre_of_a_3_2_m_lane(
    lat: float, is_merged: bool
) -> None:
    assert merged(_obs(lat), 3.2, MetricsConfig()) is is_merged


def test_ego_lane_ends_at_half_the_lane_width() -> None:
    assert in_ego_lane(_obs(1.59), 3.2) and not in_ego_lane(_obs(1.61), 3.2)


def test_min_gap_counts_vehicles_whose_bodies_overlap_laterally() -> None:
    # a bicycle 0.65 m wide beside a 1.8 m ego: bodies overlap below 1.225 m of offset
    beside = _veh("bike", 110.0, lat=1.3, lane=0, width=0.65)
    assert min_gap(_obs(0.0, (beside,))) == float("inf")
    closer = _veh("bike", 110.0, lat=1.2, lane=0, width=0.65)
    assert min_gap(_obs(0.0, (closer,))) == pytest.approx(5.0)
