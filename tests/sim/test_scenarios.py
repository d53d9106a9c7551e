"""Scenario files: loading, role identification, validation errors, plain `sumo -c`."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
from cosim_helpers import CONFIGS, SCENARIOS, copy_scenario, edit_file

from qlk_cosim.sim.episode import insert_all, place_humans
from qlk_cosim.sim.randomize import depart_speeds, draw, platoon_positions
from qlk_cosim.sim.scenario import ScenarioError, load_scenario
from qlk_cosim.sim.session import open_session, sumo_binary


@pytest.mark.parametrize(
    ("name", "n"), [("one_vehicle", 1), ("two_vehicles", 2), ("six_vehicles", 6)]
)
def test_scenario_identifies_ego_humans_and_obstacles(name: str, n: int) -> None:
    sc = load_scenario(SCENARIOS / f"{name}.sumocfg")
    assert sc.ego_id == "ego"
    assert len(sc.humans) == n
    assert set(sc.obstacle_ids) == {"stopped", "bicycle"}
    assert sc.lane_width == pytest.approx(3.5)
    assert (sc.ego_lane, sc.target_lane) == (0, 1)
    assert all(h.target_speed_min == 3.0 and h.target_speed_max == 6.0 for h in sc.humans)
    assert [h.depart_pos for h in sc.humans] == sorted(
        (h.depart_pos for h in sc.humans), reverse=True
    )


def test_scenario_without_ego_names_file_and_field(tmp_path: Path) -> None:
    cfg = copy_scenario(tmp_path, "six_vehicles", drop="ego")
    with pytest.raises(
        ScenarioError, match=r"six\.rou\.xml: no vehicle with vType param qlk\.role=ego"
    ):
        load_scenario(cfg)


def test_scenario_without_obstacle_is_rejected(tmp_path: Path) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle", drop="stopped|bicycle")
    with pytest.raises(ScenarioError, match=r"one\.rou\.xml: .*qlk\.role=obstacle"):
        load_scenario(cfg)


def test_missing_and_unparsable_files_are_named(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="nothere.sumocfg: file not found"):
        load_scenario(tmp_path / "nothere.sumocfg")
    cfg = copy_scenario(tmp_path, "two_vehicles")
    (tmp_path / "two.rou.xml").write_text("<routes><vehicle")
    with pytest.raises(ScenarioError, match=r"two\.rou\.xml: cannot parse XML"):
        load_scenario(cfg)


def test_bad_human_param_is_named(tmp_path: Path) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle")
    rou = tmp_path / "one.rou.xml"
    edit_file(rou, 'key="qlk.gapMax" value="10.0"', 'key="qlk.gapMax" value="x"')
    with pytest.raises(ScenarioError, match=r"one\.rou\.xml: h0 qlk\.gapMax: not a number"):
        load_scenario(cfg)


def test_draw_is_reproducible_and_within_ranges() -> None:
    sc = load_scenario(SCENARIOS / "six_vehicles.sumocfg")
    a, b = draw(sc, 7), draw(sc, 7)
    assert a == b
    assert draw(sc, 8) != a
    assert all(3.0 <= v <= 6.0 for v in a.target_speeds.values())
    assert all(5.0 <= g <= 10.0 for vid, g in a.gaps.items() if vid != "h0")
    assert draw(sc, 7, yielding=True).yielding is True
    pos = platoon_positions(sc, a)
    assert abs(pos["h0"] - 92.0) <= 4.0
    assert pos["h0"] - 5.0 - pos["h1"] == pytest.approx(a.gaps["h1"])


@pytest.mark.sumo
@pytest.mark.parametrize("name", CONFIGS)
def test_plain_sumo_runs_each_config(name: str) -> None:
    res = subprocess.run(
        [sumo_binary(), "-c", str(SCENARIOS / f"{name}.sumocfg"), "--end", "5"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode == 0, res.stderr


# The draws of the paper scenarios as the code before the interaction scenarios made them
# (commit 2f4b975): (yielding, lead_shift, target speeds, gaps) in platoon order.
PAPER_DRAWS = {
    ("one_vehicle", 0): (False, -3.8677789157717672, [3.809360141291611], [0.0]),
    ("one_vehicle", 3): (True, 0.6572962885149423, [3.7104315197882993], [0.0]),
    ("two_vehicles", 0): (
        False,
        3.3020446182217738,
        [3.809360141291611, 3.049582906585587],
        [0.0, 9.066351196001362],
    ),
    ("two_vehicles", 17): (
        False,
        -0.9134076992864122,
        [3.4829192735073207, 4.104239824992813],
        [0.0, 6.074709817808842],
    ),
    ("six_vehicles", 3): (
        True,
        0.6943885715051259,
        [3.7104315197882993, 4.746486108193103, 4.2993808207094215]
        + [3.479216743911236, 3.3410160597642102, 4.550220547864091],
        [0.0, 5.470643211201996, 7.3952564907041705]
        + [8.672885757046073, 6.95614095247831, 7.153140102070889],
    ),
}


@pytest.mark.parametrize(("name", "seed"), list(PAPER_DRAWS))
def test_paper_scenarios_draw_exactly_what_they_drew_before(name: str, seed: int) -> None:
    sc = load_scenario(SCENARIOS / f"{name}.sumocfg")
    d = draw(sc, seed)
    yielding, shift, speeds, gaps = PAPER_DRAWS[name, seed]
    assert d.yielding is yielding
    assert d.lead_shift == pytest.approx(shift, rel=1e-12)
    assert list(d.target_speeds.values()) == pytest.approx(speeds, rel=1e-12)
    assert list(d.gaps.values()) == pytest.approx(gaps, rel=1e-12)
    assert not any(h.depart_at_target for h in sc.humans)  # they start at 3 m/s


def test_platoon_beside_has_the_lead_level_with_or_ahead_of_the_ego_every_seed() -> None:
    sc = load_scenario(SCENARIOS / "platoon_beside.sumocfg")
    assert len(sc.humans) == 4 and all(h.depart_at_target for h in sc.humans)
    for seed in range(50):
        d = draw(sc, seed)
        pos = list(platoon_positions(sc, d).values())
        assert 100.0 <= pos[0] <= 106.0  # ego front bumper at 100 m
        assert pos[-1] < 100.0 - 5.0  # the rest of the platoon is beside and behind
        assert all(4.0 <= v <= 7.0 for v in d.target_speeds.values())


def test_dense_stream_spans_60_m_behind_to_60_m_ahead_of_the_ego_every_seed() -> None:
    sc = load_scenario(SCENARIOS / "dense_stream.sumocfg")
    assert len(sc.humans) >= 12 and all(h.depart_at_target for h in sc.humans)
    for seed in range(50):
        d = draw(sc, seed)
        pos = list(platoon_positions(sc, d).values())
        assert pos[0] >= 100.0 + 58.0 and pos[-1] <= 100.0 - 60.0
        assert pos[-1] - 5.0 >= 0.0  # on the road
        assert all(5.0 <= v <= 8.0 for v in d.target_speeds.values())


def test_platoon_that_may_not_fit_on_the_lane_names_file_and_vehicle(tmp_path: Path) -> None:
    cfg = copy_scenario(tmp_path, "dense_stream")
    rou = tmp_path / "dense.rou.xml"
    edit_file(rou, 'key="qlk.gapMax" value="7.0"', 'key="qlk.gapMax" value="9.0"')
    with pytest.raises(ScenarioError, match=r"dense\.rou\.xml: h1\d: the platoon does not fit"):
        draw(load_scenario(cfg), 0)


def test_bad_depart_speed_param_is_named(tmp_path: Path) -> None:
    cfg = copy_scenario(tmp_path, "platoon_beside")
    rou = tmp_path / "platoon.rou.xml"
    edit_file(rou, 'value="target"', 'value="fast"')
    with pytest.raises(ScenarioError, match=r"platoon\.rou\.xml: h0 qlk\.departSpeed: 'fast'"):
        load_scenario(cfg)


@pytest.mark.sumo
@pytest.mark.parametrize("name", ["platoon_beside", "dense_stream"])
def test_humans_start_at_their_drawn_positions_and_speeds(name: str) -> None:
    sc = load_scenario(SCENARIOS / f"{name}.sumocfg")
    d = draw(sc, 5)
    pos = platoon_positions(sc, d)
    starts = depart_speeds(sc, d)
    leader_start = [min(list(d.target_speeds.values())[: i + 1]) for i in range(len(pos))]
    assert list(starts.values()) == pytest.approx(leader_start)  # drawn, capped by leaders
    assert len(set(starts.values())) > 1
    with open_session(sc.sumocfg, 5) as session:
        conn = session.conn
        insert_all(conn, sc)
        place_humans(conn, sc, d)
        for vid in sc.human_ids:
            # one 0.1 s step of IDM after placement (the route says 3 m/s); accel <= 2 m/s^2
            v = starts[vid]
            assert conn.vehicle.getSpeed(vid) == pytest.approx(v, abs=0.2)
            assert conn.vehicle.getLanePosition(vid) == pytest.approx(pos[vid] + 0.1 * v, abs=0.03)


def test_two_opponents_puts_one_human_ahead_of_the_ego_and_one_behind_it_in_the_window() -> None:
    sc = load_scenario(SCENARIOS / "two_opponents.sumocfg")
    ego_front, half_window = 100.0, 20.0  # the ego's departPos; the planner's 40 m window
    h0, h1 = sc.humans
    for seed in (*range(100), *range(1000, 1100)):
        pos = platoon_positions(sc, draw(sc, seed))
        assert ego_front < pos["h0"] < ego_front + half_window, seed
        assert ego_front - half_window < pos["h1"] < ego_front, seed
        assert 8.0 <= pos["h0"] - h0.length - pos["h1"] <= 14.0, seed  # room for the 5 m ego


EGO = '<vehicle id="ego" type="ego_type" route="r" depart="0"'


def test_a_role_vehicle_out_of_departure_order_is_refused_naming_it(tmp_path: Path) -> None:
    # SUMO ignores a vehicle that departs earlier than one before it in the file
    cfg = copy_scenario(tmp_path)
    edit_file(tmp_path / "one.rou.xml", EGO, EGO.replace('depart="0"', 'depart="2"'))
    with pytest.raises(ScenarioError, match=r"vehicle h0 departs at 0 s, after vehicle ego"):
        load_scenario(cfg)


def test_departs_count_from_the_configurations_begin(tmp_path: Path) -> None:
    cfg = copy_scenario(tmp_path)
    edit_file(cfg, '<begin value="0"/>', '<begin value="10"/>')
    with pytest.raises(
        ScenarioError, match=r"depart: '0': need .* in 10\.\.15 .*one_vehicle\.sumocfg begins"
    ):
        load_scenario(cfg)
    edit_file(tmp_path / "one.rou.xml", 'depart="0"', 'depart="10"')
    assert load_scenario(cfg).ego_id == "ego"


def test_an_ego_written_as_a_trip_is_named(tmp_path: Path) -> None:
    cfg = copy_scenario(tmp_path)
    edit_file(
        tmp_path / "one.rou.xml",
        EGO,
        '<trip id="ego" type="ego_type" from="road" to="road" depart="0"',
    )
    with pytest.raises(ScenarioError, match=r"trip ego has it, but the ego must be a <vehicle>"):
        load_scenario(cfg)


def test_vehicles_of_sumos_undeclared_default_type_load(tmp_path: Path) -> None:
    # randomTrips.py writes vehicles without a type: SUMO's DEFAULT_VEHTYPE, undeclared
    cfg = copy_scenario(tmp_path)
    edit_file(
        tmp_path / "one.rou.xml",
        "</routes>",
        '<vehicle id="bg" route="r" depart="0" departLane="1" departPos="20"/>'
        '<vehicle id="h9" route="r" depart="0" departLane="1" departPos="10">'
        '<param key="qlk.role" value="human"/></vehicle></routes>',
    )
    sc = load_scenario(cfg)
    assert "bg" not in sc.sizes  # traffic without a role
    assert sc.sizes["h9"][:2] == (5.0, 1.8)  # a human of SUMO's default passenger car
