"""Human drivers on real libsumo: ql-k policy plug-in, yielding vs aggressive, lane intrusion."""

from __future__ import annotations

import numpy as np
import pytest
from cosim_helpers import SCENARIOS, Scripted, copy_scenario, edit_file

from planner.grid import EgoAction, GridState, HumanAction
from qlk_cosim.sim import control
from qlk_cosim.sim.drivers import (
    HumanParams,
    IdmDriver,
    QlkDriver,
    lane_intrusion_gap,
    sample_action,
)
from qlk_cosim.sim.episode import EpisodeConfig, insert_all, run
from qlk_cosim.sim.mapping import Observation, VehicleObs, observe
from qlk_cosim.sim.scenario import load_scenario
from qlk_cosim.sim.session import open_session


def test_sample_action_follows_a_deterministic_policy_and_rejects_bad_ones() -> None:
    rng = np.random.default_rng(0)
    assert sample_action([0.0, 1.0, 0.0], rng) == HumanAction.DECEL
    with pytest.raises(ValueError, match="3 non-negative probabilities"):
        sample_action([0.5, 0.5], rng)


@pytest.mark.sumo
@pytest.mark.parametrize(
    ("policy", "decisions", "dv"),
    [([1.0, 0.0, 0.0], 4, 1.0), ([0.0, 1.0, 0.0], 2, -1.0)],
    ids=["accel", "decel"],
)
def test_qlk_driver_changes_speed_by_one_m_s_per_decision(policy, decisions, dv) -> None:
    seen: list[GridState] = []

    def fixed(state: GridState) -> list[float]:
        seen.append(state)
        return policy

    def drivers(scenario, d):
        return [QlkDriver("h0", fixed, v_max=8.0)]

    cfg = EpisodeConfig(trace=True, max_time=float(decisions))
    r = run(
        SCENARIOS / "one_vehicle.sumocfg",
        Scripted(EgoAction.KEEP, 0),
        "k",
        0,
        cfg,
        "libsumo",
        make_drivers=drivers,
    )
    assert len(seen) == decisions and seen[0].human("h0") is not None
    # 3 m/s at the start, ±1 m/s per decision; IDM (2 / 3 m/s^2) tracks each within 0.5 s
    assert r.episode.trace[-1]["h0_speed"] == pytest.approx(3.0 + dv * decisions, abs=0.1)


@pytest.mark.sumo
@pytest.mark.parametrize(("yielding", "passes"), [(True, False), (False, True)])
def test_follower_yields_to_a_nudging_ego_only_when_yielding(yielding: bool, passes: bool) -> None:
    # the ego creeps at 1 m/s and nudges (a standing car cannot); h1 comes from behind
    cfg = EpisodeConfig(trace=True, max_time=12.0, yielding=yielding)
    r = run(SCENARIOS / "two_vehicles.sumocfg", Scripted(EgoAction.INDICATE, 1), "n", 1, cfg)
    last = r.episode.trace[-1]
    assert (last["h1_x"] > last["ego_x"]) is passes
    assert not r.episode.collision


@pytest.mark.sumo
def test_standing_ego_cannot_nudge_so_a_yielding_human_alongside_drives_on(tmp_path) -> None:
    # A standing car cannot move sideways: INDICATE at 0 m/s leaves it in its lane, and a
    # yielding human beside it does not stop (stopping there would block both).
    cfg_path = copy_scenario(tmp_path, "one_vehicle")
    rou = tmp_path / "one.rou.xml"
    edit_file(rou, 'departPos="92.00"', 'departPos="99.00"')
    cfg = EpisodeConfig(trace=True, max_time=8.0, yielding=True)
    r = run(cfg_path, Scripted(EgoAction.INDICATE, 0), "n", 0, cfg)
    assert max(abs(row["ego_lat"]) for row in r.episode.trace) < 0.05
    last = r.episode.trace[-1]
    assert last["h0_x"] > last["ego_x"] + 5.0
    assert not r.episode.collision


@pytest.mark.sumo
@pytest.mark.parametrize("yielding", [True, False])
def test_yielding_human_drops_back_alongside_a_moving_nudging_ego(tmp_path, yielding) -> None:
    # h0 starts level with the ego; the ego reaches 3 m/s, then nudges while h0 is alongside
    # (its front bumper 0-3 m behind the ego's): the yielder drops back, the aggressive passes.
    cfg_path = copy_scenario(tmp_path, "one_vehicle")
    rou = tmp_path / "one.rou.xml"
    edit_file(rou, 'departPos="92.00"', 'departPos="97.00"')
    cfg = EpisodeConfig(trace=True, max_time=8.0, yielding=yielding)
    r = run(cfg_path, Scripted(EgoAction.INDICATE, 3), "n", 0, cfg)
    nudging = [row for row in r.episode.trace if row["ego_lat"] >= 0.4]
    assert nudging and -2.0 <= nudging[0]["ego_x"] - nudging[0]["h0_x"] < 5.0  # alongside
    last = r.episode.trace[-1]
    if yielding:
        assert min(row["h0_speed"] for row in nudging) < last["ego_speed"] - 1.0
        assert last["ego_x"] - last["h0_x"] > 4.0
    else:
        assert min(row["h0_speed"] for row in nudging) > 3.5
        assert last["h0_x"] > last["ego_x"]
    assert not r.episode.collision


def _ego_held_beside_lane_while_h0_approaches(
    tmp_path, lat: float, driver_cls=IdmDriver, steps: int = 160
) -> list[tuple[float, float, float, float]]:
    """Ego at 4 m/s held at lateral offset ``lat`` (m) on lane 0; h0 (IDM, target 8 m/s)
    comes from 30 m behind on lane 1. Per step: (ego front, ego lat, h0 front, h0 speed)."""
    cfg_path = copy_scenario(tmp_path, "one_vehicle")
    rou = tmp_path / "one.rou.xml"
    edit_file(rou, 'departPos="92.00"', 'departPos="70.00"')
    sc = load_scenario(cfg_path)
    rows = []
    with open_session(sc.sumocfg, 0) as session:
        conn = session.conn
        insert_all(conn, sc)
        control.take_over(conn, "ego")
        conn.vehicle.setPreviousSpeed("ego", 4.0)
        driver = driver_cls("h0", HumanParams(target_speed=8.0, gap=7.5))
        driver.setup(conn)
        for _ in range(steps):
            obs = observe(conn, sc)
            conn.vehicle.setAcceleration("ego", 2.0 * (4.0 - obs.ego.speed), 0.1)
            if abs(lat - obs.ego.lat) > 0.01:
                conn.vehicle.changeSublane("ego", lat - obs.ego.lat)
            driver.on_step(conn, obs)
            conn.simulationStep()
            assert not conn.simulation.getCollisions()
            h0 = observe(conn, sc)
            rows.append((h0.ego.s, h0.ego.lat, h0.humans[0].s, h0.humans[0].speed))
    return rows


@pytest.mark.sumo
@pytest.mark.parametrize("lat", [0.5, 0.8])  # the nudge; the deepest offset inside lane 0
def test_aggressive_human_does_not_slow_for_a_nudging_ego_outside_its_lane(tmp_path, lat) -> None:
    # ego body edge at lat + 0.9 m < 1.75 m (the lane boundary): h0 keeps closing and passes
    rows = _ego_held_beside_lane_while_h0_approaches(tmp_path, lat)
    speeds = [r[3] for r in rows]
    assert all(b >= a - 1e-9 for a, b in zip(speeds, speeds[1:], strict=False))
    ego_s, ego_lat, h_s, h_v = rows[-1]
    assert ego_lat == pytest.approx(lat, abs=0.05)
    assert h_s > ego_s + 5.0 and h_v == pytest.approx(8.0, abs=0.05)


@pytest.mark.sumo
def test_aggressive_human_brakes_for_an_ego_whose_body_is_in_its_lane_ahead(tmp_path) -> None:
    # offset 1.2 m: the ego's body is 0.35 m into lane 1 but beside h0's body, which plain
    # SUMO ignores (h0 would pass at 8 m/s); the driver follows the ego instead
    rows = _ego_held_beside_lane_while_h0_approaches(tmp_path, 1.2)
    assert all(h_s < ego_s - 5.0 for ego_s, _, h_s, _ in rows)
    ego_s, ego_lat, h_s, h_v = rows[-1]
    assert ego_lat == pytest.approx(1.2, abs=0.05)
    assert h_v == pytest.approx(4.0, abs=0.3)
    assert ego_s - 5.0 - h_s < 12.0  # it closed up to a following distance


def _obs(ego_lat: float, ego_s: float, h_lat: float = 3.5, h_s: float = 90.0) -> Observation:
    ego = VehicleObs("ego", ego_s, 4.0, 0, ego_lat, 5.0, 1.8)
    return Observation(0.0, ego, (VehicleObs("h0", h_s, 6.0, 1, h_lat, 5.0, 1.8),), ())


@pytest.mark.parametrize(
    ("ego_lat", "ego_s", "gap"),
    [
        (0.5, 100.0, None),  # nudging: body edge at 1.4 m, inside lane 0
        (0.84, 100.0, None),  # body edge 1.74 m: still inside
        (1.2, 100.0, 5.0),  # body 0.35 m into lane 1, beside h0's body
        (1.2, 93.0, 0.0),  # its rear already beside h0's front: gap 0
        (1.2, 89.0, None),  # behind h0
        (1.8, 100.0, None),  # bodies overlap laterally: SUMO's own car following
    ],
)
def test_lane_intrusion_gap_counts_only_an_ego_body_in_the_lane_ahead(ego_lat, ego_s, gap) -> None:
    assert lane_intrusion_gap(_obs(ego_lat, ego_s), "h0", 3.5, 1.8, 1.8) == gap


@pytest.mark.sumo
def test_qlk_driver_of_a_human_that_left_the_road_sends_no_command(tmp_path) -> None:
    # h0 starts 10 m before the road's end and leaves it after a few seconds while the
    # ego stands; the episode goes on (a belief run of Table I failed here with "Vehicle
    # 'h0' is not known").
    cfg_path = copy_scenario(tmp_path, "one_vehicle")
    edit_file(tmp_path / "one.rou.xml", 'departPos="92.00"', 'departPos="410.00"')

    def drivers(scenario, d):
        return [QlkDriver("h0", lambda state: [1.0, 0.0, 0.0], v_max=8.0)]

    cfg = EpisodeConfig(trace=True, max_time=8.0)
    r = run(cfg_path, Scripted(EgoAction.KEEP, 0), "k", 0, cfg, make_drivers=drivers)
    assert r.episode.outcome == "timeout" and r.episode.sim_time >= 7.9
    assert "h0_x" in r.episode.trace[0] and r.episode.trace[-1].get("h0_x") in (None, "")
