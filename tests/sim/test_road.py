"""Roads from the network along the ego's route: frame, lanes, target side, lane ends."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from cosim_helpers import SCENARIOS, copy_scenario, edit_file

from planner.budget import Budget
from qlk_cosim.sim.episode import EpisodeConfig, run
from qlk_cosim.sim.geometry import grid_config_for
from qlk_cosim.sim.planners import Planner, make_planner
from qlk_cosim.sim.road import EGO, TARGET, RoadError, build_corridor
from qlk_cosim.sim.scenario import Scenario, ScenarioError, load_scenario

NEW_ROADS = ("three_lane_left", "three_lane_right", "lane_drop", "junction_route")


def _planner(name: str, sc: Scenario) -> Planner:
    """``name`` for the scenario's grid; ql-k at 8,600 rollouts per decision."""
    kw = {"budget": Budget(rollouts=8600)} if name == "qlk" else {}
    return make_planner(name, 0, grid=grid_config_for(sc), **kw)


def test_a_route_over_four_edges_has_one_frame_that_runs_on_through_the_junctions() -> None:
    road = load_scenario(SCENARIOS / "junction_route.sumocfg").road
    ego = road.chain(EGO)
    normal = [sp for sp in ego if not sp.internal]
    assert [sp.lane_id for sp in normal] == ["a_0", "b_0", "c_0", "d_0"]
    for a, b in zip(ego, ego[1:], strict=False):  # each lane starts where the one before ends
        assert b.start == pytest.approx(a.start + a.length * a.scale)
    assert road.length == pytest.approx(ego[-1].start + ego[-1].length * ego[-1].scale)
    assert road.lane_end is None
    assert [sp.lane_id for sp in road.chain(TARGET) if not sp.internal][:4] == [
        "a_1",
        "b_1",
        "c_1",
        "d_1",
    ]


def test_every_junction_lane_onto_the_route_is_in_the_corridor() -> None:
    # onramp_100: the highway's left lane acc_2 (beyond the target lane) crosses the
    # junction on :e_0_1; an ego that went on into it after merging was "off its route"
    road = load_scenario(SCENARIOS / "onramp_100.sumocfg").road
    far, left = road.span(":e_0_1"), road.span("acc_2")
    assert far is not None and left is not None and far.game_lane == left.game_lane == 2
    before = road.span("acc_1")
    assert before is not None and far.start == pytest.approx(before.start + before.length)


def test_a_lane_drop_ends_the_ego_lane_where_the_right_lane_stops() -> None:
    sc = load_scenario(SCENARIOS / "lane_drop.sumocfg")
    before = sc.road.span("before_0")
    assert before is not None and sc.road.lane_end == pytest.approx(before.length)
    after = sc.road.span("after_0")  # the one lane left continues the target lane
    assert after is not None and after.game_lane == TARGET
    assert sc.obstacles == ()  # the lane end is the only reason to merge


def test_lanes_that_flow_into_one_count_as_a_lane_drop(tmp_path) -> None:
    # netconvert's own connections: both lanes of "before" lead into after_0
    for f in ("lane_drop.nod.xml", "lane_drop.edg.xml"):
        shutil.copy(SCENARIOS / f, tmp_path / f)
    net = tmp_path / "zip.net.xml"
    _netconvert(tmp_path, "lane_drop", net)
    road = build_corridor(net, ("before", "after"), 0, None, "test")
    assert road.lane_end is not None and road.span("after_0").game_lane == TARGET  # type: ignore[union-attr]


def test_the_middle_lane_merges_left_unless_the_ego_names_the_right_lane() -> None:
    left = load_scenario(SCENARIOS / "three_lane_left.sumocfg")
    right = load_scenario(SCENARIOS / "three_lane_right.sumocfg")
    assert (left.ego_lane, left.target_lane, left.road.side) == (1, 2, 1)
    assert (right.ego_lane, right.target_lane, right.road.side) == (1, 0, -1)
    # the lane beyond the ego's far side is in the game as lane -1, not as a target
    assert right.road.span("road_2").game_lane == -1  # type: ignore[union-attr]
    assert right.road.lateral(1, 0.2) == pytest.approx(3.5 - 0.2)  # toward the right lane


def _netconvert(folder: Path, stem: str, out: Path) -> None:
    exe = Path(sys.executable).with_name("netconvert")
    subprocess.run(
        [
            str(exe),
            "--node-files",
            str(folder / f"{stem}.nod.xml"),
            "--edge-files",
            str(folder / f"{stem}.edg.xml"),
            "-o",
            str(out),
            "--no-turnarounds",
            "--no-warnings",
        ],
        check=True,
        capture_output=True,
    )


@pytest.mark.parametrize(
    ("route", "lane", "target", "message"),
    [
        (("a", "x"), 0, None, "route: edge 'x' is not in junction_route.net.xml"),
        (("a", "c"), 0, None, "no connection from edge a to c: the ego cannot follow"),
        (("a",), 2, None, "departLane: 2 is not a lane of edge a (2 lanes"),
        (("a",), 1, "left", "qlk.targetLane: no lane to the left of lane 1 on edge a"),
        (("a",), 0, "up", "qlk.targetLane: 'up' not in ('left', 'right')"),
        (("side",), 0, None, "edge side of junction_route.net.xml has no lane beside"),
    ],
)
def test_a_route_the_ego_cannot_merge_on_is_an_error_naming_the_field(
    route: tuple[str, ...], lane: int, target: str | None, message: str
) -> None:
    with pytest.raises(RoadError, match=re.escape(message)):
        build_corridor(SCENARIOS / "junction_route.net.xml", route, lane, target, "r.rou.xml")


def test_the_corridor_ends_where_its_target_lane_ends() -> None:
    # the ego on the lane drop's left lane, told to merge right into the lane that ends
    road = build_corridor(SCENARIOS / "lane_drop.net.xml", ("before", "after"), 1, "right", "r")
    end = road.target_end
    assert end is not None and (end.lane_id, end.next_edge) == ("before_0", "after")
    assert road.route == ("before",) and road.length == pytest.approx(end.s)
    assert road.span("after_0") is None and road.lane_end is None
    # a neighbour that runs to the route's end wins the default choice
    assert (
        build_corridor(
            SCENARIOS / "lane_drop.net.xml", ("before", "after"), 0, None, "r"
        ).target_end
        is None
    )


def _left_lane_ego(tmp_path: Path, obstacle_lane: str, obstacle_pos: float) -> Path:
    """The lane drop with the ego on the lane that goes on, told to merge right into the
    one that ends (the humans on it), and a stopped car at ``obstacle_pos`` m of
    ``obstacle_lane``."""
    tmp_path.mkdir()
    cfg = copy_scenario(tmp_path, "lane_drop")
    rou = tmp_path / "lane_drop.rou.xml"
    edit_file(rou, 'departLane="0" departPos="150.00"', "EGO_LANE")
    edit_file(rou, 'departLane="1"', 'departLane="0"')
    edit_file(rou, "EGO_LANE", 'departLane="1" departPos="150.00"')
    ego_role = '<param key="qlk.role" value="ego"/>'
    edit_file(rou, ego_role, ego_role + '<param key="qlk.targetLane" value="right"/>', 1)
    edge, _, index = obstacle_lane.rpartition("_")
    edit_file(
        rou,
        '<route id="r" edges="before after"/>',
        f'<route id="r" edges="before after"/><route id="o" edges="{edge}"/>'
        f'<vehicle id="stopped" type="stopped_car_type" route="o" depart="0" '
        f'departLane="{index}" departPos="{obstacle_pos}">'
        f'<stop lane="{obstacle_lane}" endPos="{obstacle_pos}" duration="100000" '
        f'parking="false"/></vehicle>',
    )
    return cfg


def test_a_merge_into_a_lane_that_ends_later_is_refused_only_past_its_end(tmp_path) -> None:
    ok = load_scenario(_left_lane_ego(tmp_path / "a", "before_1", 220.0))
    assert ok.road.target_end is not None and ok.road.route == ("before",)
    with pytest.raises(
        ScenarioError,
        match=r"target lane before_0 .* ends at 246 m .*"
        r"before the ego's reason to merge \(beyond it, on edge after",
    ):
        load_scenario(_left_lane_ego(tmp_path / "b", "after_0", 50.0))


def test_a_scenario_without_an_obstacle_on_a_lane_that_runs_on_is_refused(tmp_path) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle", drop="stopped|bicycle")
    with pytest.raises(ScenarioError, match=r"one\.rou\.xml: no reason to merge"):
        load_scenario(cfg)


def test_an_obstacle_outside_the_ego_lane_is_refused(tmp_path) -> None:
    cfg = copy_scenario(tmp_path, "one_vehicle")
    rou = tmp_path / "one.rou.xml"
    text = re.sub(
        r'(<vehicle id="stopped"[^>]*?)departLane="0"', r'\1departLane="1"', rou.read_text()
    )
    rou.write_text(
        text.replace('<stop lane="road_0" endPos="205.00"', '<stop lane="road_1" endPos="205.00"')
    )
    with pytest.raises(ScenarioError, match=r"vehicle stopped departLane: an obstacle must stand"):
        load_scenario(cfg)


def test_a_run_on_a_route_the_ego_cannot_follow_exits_2_naming_the_file(tmp_path, capsys) -> None:
    from qlk_cosim.cli import main

    for f in ("junction_route.sumocfg", "junction_route.rou.xml", "junction_route.net.xml"):
        shutil.copy(SCENARIOS / f, tmp_path / f)
    edit_file(tmp_path / "junction_route.rou.xml", 'edges="a b c d"', 'edges="a c d"')
    code = main(
        ["run", "--scenario", str(tmp_path / "junction_route.sumocfg"), "--planner", "sumo-lc"]
    )
    assert code == 2
    err = capsys.readouterr().err
    assert "junction_route.rou.xml: vehicle ego route" in err and "from edge a to c" in err


#: SUMO's SL2015, directed right with changeLane from the middle of three lanes, sways
#: between 0.9 and 2.7 m toward the right lane at 11 m/s (and at the vType's 13.89) and
#: never completes the change before the timeout line; capped at 8 m/s (the old grid's top
#: speed) it merges in 11.4 s. SUMO's behaviour at the road's speed, kept as it is.
_SUMO_LC_SWAYS = pytest.mark.xfail(
    strict=True, reason="SL2015 sways without completing a right change at 11 m/s"
)


@pytest.mark.sumo
@pytest.mark.parametrize("name", NEW_ROADS)
@pytest.mark.parametrize(
    "planner",
    ["qlk", "sumo-lc"],
)
def test_the_ego_merges_on_each_new_road(
    name: str, planner: str, request: pytest.FixtureRequest
) -> None:
    if (planner, name) == ("sumo-lc", "three_lane_right"):
        request.applymarker(_SUMO_LC_SWAYS)
    sc = load_scenario(SCENARIOS / f"{name}.sumocfg")
    r = run(sc, _planner(planner, sc), planner, 0, EpisodeConfig(trace=True)).episode
    assert (r.outcome, r.collision) == ("merge", False), name
    assert abs(r.trace[-1]["ego_lat"] - sc.lane_width) <= 0.5


@pytest.mark.sumo
def test_a_right_merge_ends_on_the_lane_to_the_right_in_sumo() -> None:
    from qlk_cosim.sim.session import open_session

    sc = load_scenario(SCENARIOS / "three_lane_right.sumocfg")
    with open_session(sc.sumocfg, 0) as s:
        from qlk_cosim.sim.episode import Episode

        ep = Episode(s.conn, sc, _planner("qlk", sc), 0)
        ep.run()
        assert s.conn.vehicle.getLaneID(sc.ego_id) == "road_0"


@pytest.mark.sumo
def test_a_car_that_keeps_its_lane_times_out_ten_metres_before_the_lane_end() -> None:
    sc = load_scenario(SCENARIOS / "lane_drop.sumocfg")
    r = run(sc, _planner("keep-lane", sc), "keep-lane", 0, EpisodeConfig(trace=True)).episode
    assert r.outcome == "timeout"
    last = r.trace[-1]
    assert sc.road.lane_end is not None
    assert sc.road.lane_end - last["ego_x"] == pytest.approx(10.0, abs=1.0)
    assert last["obstacle_rear_x"] == pytest.approx(sc.road.lane_end)  # the trace's obstacle


@pytest.mark.sumo
def test_the_ego_moves_smoothly_through_the_junctions_of_its_route() -> None:
    sc = load_scenario(SCENARIOS / "junction_route.sumocfg")
    planner = _planner("qlk", sc)
    r = run(sc, planner, "qlk", 0, EpisodeConfig(trace=True, run_on=30.0)).episode
    assert r.outcome == "merge"
    xs = [row["ego_x"] for row in r.trace]
    speeds = [row["ego_speed"] for row in r.trace]
    assert max(xs) > 349.3  # through the bend (b), junction n2, c and junction j into d
    for i in range(len(xs) - 1):
        assert xs[i + 1] - xs[i] == pytest.approx(0.05 * (speeds[i] + speeds[i + 1]), abs=0.05)


@pytest.mark.sumo
def test_the_ego_merges_into_a_lane_that_ends_after_its_reason_to_merge(tmp_path) -> None:
    cfg = _left_lane_ego(tmp_path / "s", "before_1", 220.0)
    r = run(cfg, make_planner("scripted", 0), "scripted", 0, EpisodeConfig(run_on=5.0)).episode
    assert (r.outcome, r.collision) == ("merge", False)


def test_an_ego_on_the_ramp_leads_in_to_the_corridor_where_its_lane_gets_a_neighbour() -> None:
    net = SCENARIOS / "onramp_50.net.xml"
    road = build_corridor(net, ("ramp", "acc", "hw_out"), 0, None, "r")
    assert road.lead_in == 0.0 and road.route == ("acc", "hw_out")
    assert road.ego_start_lane == "acc_0" and road.target_start_lane == "acc_1"
    ramp = road.span("ramp_0")
    assert ramp is not None and ramp.game_lane == 0 and ramp.start + ramp.length < 0.0
    assert build_corridor(net, ("acc", "hw_out"), 0, None, "r").lead_in is None
    # a one-lane side road into a two-lane one leads in too
    side = build_corridor(SCENARIOS / "junction_route.net.xml", ("side", "d"), 0, None, "r")
    assert side.lead_in == 0.0 and side.route == ("d",)
    with pytest.raises(RoadError, match="no lane to merge into"):
        build_corridor(net, ("ramp",), 0, None, "r")


@pytest.mark.sumo
def test_sumo_drives_the_lead_in_and_the_planner_takes_over_on_the_acceleration_lane(
    tmp_path,
) -> None:
    cfg = copy_scenario(tmp_path, "onramp_50")
    rou = tmp_path / "onramp_50.rou.xml"
    edit_file(
        rou, '<route id="merge" edges="acc hw_out"/>', '<route id="merge" edges="ramp acc hw_out"/>'
    )
    edit_file(
        rou,
        'route="merge" depart="0" departLane="0" departPos="20.00"',
        'route="merge" depart="0" departLane="0" departPos="100.00"',
    )
    sc = load_scenario(cfg)
    ramp = sc.road.span("ramp_0")
    assert ramp is not None
    r = run(cfg, _planner("scripted", sc), "scripted", 0, EpisodeConfig(trace=True)).episode
    assert r.collision is False
    lead = [row for row in r.trace if row["ego_x"] < 0.0]
    assert lead and all(row["ego_lat"] == 0.0 and row["action"] == "" for row in lead)
    on_ramp = [row["ego_speed"] for row in lead if row["ego_x"] < ramp.s(ramp.length)]
    assert max(on_ramp) <= ramp.speed + 1e-6  # SUMO's own speed model, the ramp's limit
    assert any(row["action"] for row in r.trace if row["ego_x"] >= 0.0)


def _with_sidewalks(net: Path) -> None:
    """Re-make the network file ``net`` with netconvert's guessed sidewalks, as an OSM
    import gives them: every road gets a pedestrian lane 0, its car lanes move up one."""
    exe = Path(sys.executable).with_name("netconvert")
    out = net.with_suffix(".sidewalks.xml")
    subprocess.run(
        [str(exe), "--sumo-net-file", str(net), "--sidewalks.guess", "true", "-o", str(out)]
        + ["--no-warnings"],
        check=True,
        capture_output=True,
    )
    out.replace(net)


def test_a_sidewalk_beside_the_ego_is_no_lane_to_merge_into(tmp_path) -> None:
    net = tmp_path / "junction_route.net.xml"
    shutil.copy(SCENARIOS / net.name, net)
    _with_sidewalks(net)
    # the one-lane side road has only a sidewalk beside it: a lead-in, not a merge onto it
    side = build_corridor(net, ("side", "d"), 1, None, "r")
    assert (side.lead_in, side.route, side.target_start_lane) == (0.0, ("d",), "d_2")
    # on the two-lane road the car lane to the left, not the sidewalk to the right
    road = build_corridor(net, ("a", "b", "c", "d"), 1, None, "r")
    assert (road.ego_start_lane, road.target_start_lane, road.side) == ("a_1", "a_2", 1)
    with pytest.raises(RoadError, match=r"lane a_0: it allows pedestrian, not the ego's vClass"):
        build_corridor(net, ("a",), 1, "right", "r.rou.xml: vehicle ego")
    with pytest.raises(RoadError, match=r"departLane: lane a_0 .* does not allow the ego's vClass"):
        build_corridor(net, ("a",), 0, None, "r.rou.xml: vehicle ego")


def test_a_target_lane_that_becomes_a_bus_lane_ends_the_corridor_there(tmp_path) -> None:
    (tmp_path / "bus.nod.xml").write_text(
        '<nodes><node id="n0" x="0" y="0"/><node id="n1" x="200" y="0"/>'
        '<node id="n2" x="400" y="0"/></nodes>'
    )
    (tmp_path / "bus.edg.xml").write_text(
        '<edges><edge id="a" from="n0" to="n1" numLanes="2" speed="13.89"/>'
        '<edge id="b" from="n1" to="n2" numLanes="2" speed="13.89">'
        '<lane index="1" allow="bus"/></edge></edges>'
    )
    net = tmp_path / "bus.net.xml"
    _netconvert(tmp_path, "bus", net)
    road = build_corridor(net, ("a", "b"), 0, None, "r")
    assert road.target_end is not None and road.target_end.lane_id == "a_1"
    assert road.route == ("a",) and road.span("b_1") is None
    # a bus may go on into it
    assert build_corridor(net, ("a", "b"), 0, None, "r", vclass="bus").target_end is None


@pytest.mark.sumo
def test_an_ego_on_a_ramp_with_a_sidewalk_leads_in_and_merges_into_the_car_lane(
    tmp_path,
) -> None:
    cfg = copy_scenario(tmp_path, "onramp_50")
    _with_sidewalks(tmp_path / "onramp_50.net.xml")
    rou = tmp_path / "onramp_50.rou.xml"
    edit_file(rou, 'departLane="0"', 'departLane="1"')  # every vehicle on the car lane
    edit_file(
        rou, '<route id="merge" edges="acc hw_out"/>', '<route id="merge" edges="ramp acc hw_out"/>'
    )
    edit_file(
        rou,
        'route="merge" depart="0" departLane="1" departPos="20.00"',
        'route="merge" depart="0" departLane="1" departPos="100.00"',
    )
    sc = load_scenario(cfg)
    assert sc.road.lead_in == 0.0
    assert (sc.road.ego_start_lane, sc.road.target_start_lane) == ("acc_1", "acc_2")
    r = run(cfg, _planner("qlk", sc), "qlk", 0, EpisodeConfig(trace=True)).episode
    assert (r.outcome, r.collision) == ("merge", False)
    assert r.trace[0]["ego_x"] < 0.0  # it departed on the ramp, before the corridor


def test_an_unset_departlane_is_the_first_lane_the_vehicle_may_drive(tmp_path) -> None:
    # SUMO's default departLane, "first": on a road with a sidewalk the car lane 1
    cfg = copy_scenario(tmp_path, "one_vehicle")
    _with_sidewalks(tmp_path / "road.net.xml")
    rou = tmp_path / "one.rou.xml"
    edit_file(rou, 'departLane="1"', 'departLane="2"')
    edit_file(rou, ' departLane="0"', "")
    edit_file(rou, 'lane="road_0"', 'lane="road_1"')
    sc = load_scenario(cfg)
    assert (sc.road.ego_start_lane, sc.road.target_start_lane) == ("road_1", "road_2")
    assert {o.vid for o in sc.obstacles} == {"stopped", "bicycle"}  # in the ego's lane


def _restricted_road(tmp_path: Path, lanes: int, rule: str) -> Path:
    """A straight 300 m road of ``lanes`` lanes whose lane 1 (or 0 if alone) carries the
    lane-change restriction ``rule`` (e.g. changeLeft="emergency": a solid line)."""
    (tmp_path / "r.nod.xml").write_text(
        '<nodes><node id="a" x="0" y="0"/><node id="b" x="300" y="0"/></nodes>'
    )
    (tmp_path / "r.edg.xml").write_text(
        f'<edges><edge id="road" from="a" to="b" numLanes="{lanes}" speed="13.89">'
        f'<lane index="{min(1, lanes - 2)}" {rule}/></edge></edges>'
    )
    net = tmp_path / "r.net.xml"
    _netconvert(tmp_path, "r", net)
    return net


def test_a_solid_line_beside_the_ego_is_no_lane_to_merge_into(tmp_path) -> None:
    net = _restricted_road(tmp_path, 2, 'changeLeft="emergency"')
    with pytest.raises(
        RoadError, match=r"lets a passenger change to the left \(changeLeft of road_0"
    ):
        build_corridor(net, ("road",), 0, None, "r")
    # the emergency vehicles the line lets through may merge
    assert build_corridor(net, ("road",), 0, None, "r", vclass="emergency").side == 1
    (tmp_path / "3").mkdir()
    three = _restricted_road(tmp_path / "3", 3, 'changeLeft="emergency"')
    assert build_corridor(three, ("road",), 1, None, "r").side == -1  # the open side
