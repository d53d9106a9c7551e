"""Geometry from the scenario's files: the grid config, unsupported networks, metrics."""

from __future__ import annotations

import re

import pytest
from cosim_helpers import SCENARIOS, copy_scenario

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
    # the ego vType's accel 3.0 and decel 5.0 m/s^2 over the 1 s period: 3 up, 2 down
    assert grid.ego_dv == (3, -2, 0, 0, 0)


@pytest.mark.parametrize(
    ("accel", "decel", "steps"),
    [("3.0", "5.0", (3, 2)), ("2.6", "1.5", (2, 1)), ("0.8", "0.2", (1, 1)), (None, None, (2, 2))],
)
def test_ego_speed_steps_are_the_grids_lowered_to_what_its_vtype_reaches_in_a_decision(
    tmp_path, accel: str | None, decel: str | None, steps: tuple[int, int]
) -> None:
    """At least 1 m/s; no accel / decel: SUMO's passenger 2.6 / 4.5 m/s^2."""
    cfg = copy_scenario(tmp_path, "one_vehicle")
    rou = tmp_path / "one.rou.xml"
    new = ("" if accel is None else f'accel="{accel}"') + (
        "" if decel is None else f' decel="{decel}"'
    )
    rou.write_text(rou.read_text().replace('accel="3.0" decel="5.0"', new, 1))
    sc = load_scenario(cfg)
    assert sc.ego_accel == (2.6 if accel is None else float(accel))
    assert sc.ego_decel == (4.5 if decel is None else float(decel))
    grid = grid_config_for(sc)
    assert (grid.ego_accel_step, grid.ego_brake_step) == steps


def test_non_positive_ego_accel_names_the_file_and_field(tmp_path) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle")
    rou = tmp_path / "one.rou.xml"
    rou.write_text(rou.read_text().replace('accel="3.0"', 'accel="0"', 1))
    with pytest.raises(ScenarioError, match=r"one.rou.xml: vType ego_type: accel: must be > 0"):
        load_scenario(cfg)


def _edit_net(tmp_path, pattern: str, repl: str, count: int = 1) -> None:
    net = tmp_path / "road.net.xml"
    text, n = re.subn(pattern, repl, net.read_text(), count=count)
    assert n == count
    net.write_text(text)


def test_a_third_lane_beside_the_ego_lane_is_a_lane_of_the_game_on_its_far_side(tmp_path) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle")
    _edit_net(
        tmp_path,
        r'(<lane id="road_1" index="1"[^>]*/>)',
        r'\1<lane id="road_2" index="2" speed="13.89" length="420.00" width="3.50" '
        r'shape="0,10 420,10"/>',
    )
    sc = load_scenario(cfg)
    # the ego on lane 0 merges left into lane 1; lane 2 is one lane beyond the target
    span = sc.road.span("road_2")
    assert (sc.road.side, sc.target_lane, span and span.game_lane) == (1, 1, 2)


def test_lanes_of_different_widths_make_the_game_lane_their_centre_distance(tmp_path) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle")
    _edit_net(
        tmp_path,
        r'(<lane id="road_1" index="1" speed="13.89" length="420.00") width="3.50"',
        r'\1 width="3.20"',
    )
    sc = load_scenario(cfg)
    assert sc.lane_width == pytest.approx((3.5 + 3.2) / 2)
    assert grid_config_for(sc).lane_width == pytest.approx(3.35)


def test_an_ego_on_the_left_lane_merges_right(tmp_path) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle")
    rou = tmp_path / "one.rou.xml"
    text = rou.read_text()
    # swap the lanes: the ego and the stopped car on lane 1, the human on lane 0
    text = (
        text.replace('departLane="1"', 'departLane="X"')
        .replace('departLane="0"', 'departLane="1"')
        .replace('departLane="X"', 'departLane="0"')
    )
    rou.write_text(text.replace('lane="road_0"', 'lane="road_1"'))
    sc = load_scenario(cfg)
    assert (sc.ego_lane, sc.target_lane, sc.road.side) == (1, 0, -1)
    span = sc.road.span("road_0")
    assert span is not None and span.game_lane == 1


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


def test_a_motorway_on_ramp_gets_a_coarser_grid_that_reaches_its_speeds() -> None:
    from planner.pairspace import PairSpace
    from qlk_cosim.sim.geometry import MAX_PAIR_STATES, WINDOW_HEADWAY

    sc = load_scenario(SCENARIOS / "onramp_100.sumocfg")  # 100 km/h, humans 22-26 m/s
    grid = grid_config_for(sc)
    assert (grid.speed_unit, grid.cell) == (3.0, 3.0)
    assert grid.mps(grid.v_max) == 27.0  # the limit 27.78 m/s in whole 3 m/s steps
    assert grid.mps(grid.v_des) == 24.0  # the humans' 22-26 m/s
    assert grid.half_window >= WINDOW_HEADWAY * 26.0
    assert PairSpace.build(grid).size <= MAX_PAIR_STATES
    assert grid.ego_dv[:2] == (1, -1)  # 3 m/s per 1 s: what 3 m/s^2 reaches
    assert grid_config_for(sc, grid) == grid  # a scenario's grid is its own fixed point


def test_level_k_humans_desire_their_target_speeds() -> None:
    sc = load_scenario(SCENARIOS / "dense_stream.sumocfg")  # targetSpeed 5-8 m/s
    assert grid_config_for(sc).v_des == 7  # 6.5 m/s, rounded half up


def test_a_grid_beyond_its_memory_bound_names_the_route_file() -> None:
    from dataclasses import replace

    sc = load_scenario(SCENARIOS / "one_vehicle.sumocfg")
    with pytest.raises(ScenarioError, match=r"^one\.rou\.xml: grid: no speed unit keeps"):
        grid_config_for(sc, replace(GridConfig(), half_window=2000.0))
