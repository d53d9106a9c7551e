"""The scenario's geometry drives the episode: lane centre, planner grid, outcomes."""

from __future__ import annotations

import pytest
from cosim_helpers import SCENARIOS, copy_scenario

from planner.grid import EgoAction
from qlk_cosim.sim import control
from qlk_cosim.sim.control import next_targets
from qlk_cosim.sim.episode import insert_all, run, step_outcome
from qlk_cosim.sim.geometry import grid_config_for
from qlk_cosim.sim.planners import make_planner
from qlk_cosim.sim.scenario import load_scenario
from qlk_cosim.sim.session import STEP_LENGTH, open_session


def test_a_collision_in_the_step_of_the_merge_is_a_collision() -> None:
    assert step_outcome(contact=True, is_merged=True, timed_out=False) == "collision"
    assert step_outcome(contact=False, is_merged=True, timed_out=True) == "merge"
    assert step_outcome(contact=False, is_merged=False, timed_out=True) == "timeout"
    assert step_outcome(contact=False, is_merged=False, timed_out=False) is None


def test_speed_targets_move_by_the_grids_speed_steps_within_0_and_v_max() -> None:
    grid = grid_config_for(load_scenario(SCENARIOS / "one_vehicle.sumocfg"))  # +3 / -2
    t = control.Targets(speed=2.0)
    assert next_targets(t, EgoAction.ACCEL, 0, grid).speed == 5.0
    assert next_targets(t, EgoAction.DECEL, 0, grid).speed == 0.0
    assert next_targets(control.Targets(speed=7.0), EgoAction.ACCEL, 0, grid).speed == 10.0
    # the grid's top speed on the paper road: 11 m/s
    assert next_targets(control.Targets(speed=10.0), EgoAction.ACCEL, 0, grid).speed == 11.0
    assert next_targets(t, EgoAction.INDICATE, 0, grid).speed == 2.0


def test_indicate_past_the_nudge_aborts_the_lane_change_and_other_actions_go_on() -> None:
    grid = grid_config_for(load_scenario(SCENARIOS / "one_vehicle.sumocfg"))
    t = control.Targets(speed=3.0)
    crossing = grid.nudge_units + 2
    assert next_targets(t, EgoAction.INDICATE, crossing, grid).lateral == grid.nudge
    for action in (EgoAction.ACCEL, EgoAction.KEEP, EgoAction.LANE_CHANGE):
        assert next_targets(t, action, crossing, grid).lateral == grid.lane_width


@pytest.mark.sumo
def test_after_a_lane_change_on_3_2_m_lanes_the_ego_settles_on_the_target_lane_centre(
    tmp_path,
) -> None:
    sc = load_scenario(copy_scenario(tmp_path, "narrow_bend", drop="h[0-9]"))
    grid = grid_config_for(sc)
    targets = next_targets(control.Targets(speed=4.0), EgoAction.LANE_CHANGE, 0, grid)
    assert targets.lateral == pytest.approx(3.2)
    offsets, lane_pos_lat = [], []
    with open_session(sc.sumocfg, 0) as s:
        conn = s.conn
        insert_all(conn, sc)
        control.take_over(conn, "ego")
        limits = control.read_limits(conn, "ego", grid.heading_max)
        pid = control.PidState()
        for _ in range(150):  # 15 s at up to 4 m/s: from 100 m through the bend
            pid = control.apply(
                conn, "ego", targets, pid, control.PidGains(), limits, sc.road, STEP_LENGTH
            )
            conn.simulationStep()
            offsets.append(control.lateral_offset(conn, "ego", sc.road))
            lane_pos_lat.append(
                (conn.vehicle.getLaneIndex("ego"), conn.vehicle.getLateralLanePosition("ego"))
            )
    assert all(abs(y - 3.2) <= 0.05 for y in offsets[-10:]), offsets[-10:]
    assert all(lane == 1 and abs(p) <= 0.05 for lane, p in lane_pos_lat[-10:])


@pytest.mark.sumo
def test_a_planner_built_for_another_road_is_refused() -> None:
    with pytest.raises(ValueError, match="narrow_bend.sumocfg: the planner's grid config differs"):
        run(SCENARIOS / "narrow_bend.sumocfg", make_planner("cv-mpc", 0), "cv-mpc", 0)


@pytest.mark.sumo
def test_cv_mpc_built_for_the_narrow_bend_drives_it_without_collision() -> None:
    sc = load_scenario(SCENARIOS / "narrow_bend.sumocfg")
    planner = make_planner("cv-mpc", 0, grid=grid_config_for(sc))
    r = run(sc, planner, "cv-mpc", 0).episode
    assert not r.collision and r.outcome in ("merge", "timeout")
    assert r.merged_at == r.time_to_merge
