"""Giving way at a junction without a light: the ego's route crosses a priority road on a
minor link (netconvert's priority junction), and the safety layer stops it for a car
with the right of way as SUMO's own drivers stop (``safety.yield_line``)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from cosim_helpers import ROLE_VTYPES

from qlk_cosim.sim.episode import EpisodeConfig, run
from qlk_cosim.sim.mapping import JunctionFoe, Observation, VehicleObs
from qlk_cosim.sim.planners import make_planner
from qlk_cosim.sim.safety import SafetyConfig, following_accel, yield_line
from qlk_cosim.sim.scenario import load_scenario

NODES = """<nodes>
    <node id="w" x="-300" y="0"/><node id="j" x="0" y="0" type="priority"/>
    <node id="e" x="300" y="0"/><node id="s" x="0" y="-200"/><node id="n" x="0" y="200"/>
</nodes>"""
#: The ego's road (A, B: two lanes, priority 1) crosses X -> Y (one lane, priority 5).
EDGES = """<edges>
    <edge id="A" from="w" to="j" numLanes="2" speed="13.89" priority="1"/>
    <edge id="B" from="j" to="e" numLanes="2" speed="13.89" priority="1"/>
    <edge id="X" from="s" to="j" numLanes="1" speed="13.89" priority="5"/>
    <edge id="Y" from="j" to="n" numLanes="1" speed="13.89" priority="5"/>
</edges>"""
ROUTES = (
    "<routes>"
    + ROLE_VTYPES
    + """
    <vType id="cross" vClass="passenger" sigma="0" speedDev="0"/>
    <route id="r" edges="A B"/><route id="rb" edges="B"/><route id="x" edges="X Y"/>
    <vehicle id="stop" type="parked" route="rb" depart="0" departLane="0" departPos="250">
        <stop lane="B_0" endPos="250" duration="100000" parking="false"/>
    </vehicle>
    <vehicle id="ego" type="ego_t" route="r" depart="0" departLane="0" departPos="200"
             departSpeed="10"/>
    <vehicle id="h0" type="car" route="r" depart="0" departLane="1" departPos="20"
             departSpeed="3"/>
    FOE
</routes>"""
)
#: A car with the right of way that reaches the junction about when the ego does (keep-lane
#: cruises at 6 m/s and is at the line at about 15.5 s).
FOE = '<vehicle id="c0" type="cross" route="x" depart="8" departPos="95" departSpeed="13"/>'


def _crossing(folder: Path, foe: bool) -> Path:
    (folder / "x.nod.xml").write_text(NODES)
    (folder / "x.edg.xml").write_text(EDGES)
    exe = Path(sys.executable).with_name("netconvert")
    cmd = [str(exe), "-n", str(folder / "x.nod.xml"), "-e", str(folder / "x.edg.xml")]
    cmd += ["-o", str(folder / "x.net.xml"), "--no-turnarounds", "--no-warnings"]
    subprocess.run(cmd, check=True, capture_output=True)
    (folder / "x.rou.xml").write_text(ROUTES.replace("FOE", FOE if foe else ""))
    cfg = folder / "x.sumocfg"
    cfg.write_text(
        '<configuration><input><net-file value="x.net.xml"/><route-files value="x.rou.xml"/>'
        '</input><time><begin value="0"/><step-length value="0.1"/></time>'
        '<processing><lateral-resolution value="0.25"/>'
        '<collision.check-junctions value="true"/></processing></configuration>'
    )
    return cfg


def test_a_minor_link_on_the_route_lists_the_lanes_with_the_right_of_way(tmp_path) -> None:
    road = load_scenario(_crossing(tmp_path, foe=True)).road
    (link,) = road.yields
    assert "X_0" in dict(link.foe_lanes) and link.line == pytest.approx(road.span("A_0").length)  # type: ignore[union-attr]


def _obs(ego_s: float, speed: float, foe_dist: float, foe_speed: float) -> Observation:
    ego = VehicleObs("ego", ego_s, speed, 0, 0.0, 5.0, 1.8)
    foe = JunctionFoe("c0", 100.0, 10.0, foe_dist, foe_speed)
    return Observation(0.0, ego, (), (), junction_foes=(foe,))


def test_the_layer_gives_way_unless_the_foe_is_far_or_the_ego_cannot_stop() -> None:
    cfg = SafetyConfig()
    assert yield_line(_obs(70.0, 10.0, 40.0, 13.0), cfg) == 100.0  # the foe first: wait
    assert yield_line(_obs(70.0, 10.0, 150.0, 13.0), cfg) is None  # 11 s away: go
    assert yield_line(_obs(95.0, 10.0, 40.0, 13.0), cfg) is None  # 5 m left at 10 m/s: go on
    assert yield_line(_obs(70.0, 10.0, 40.0, 0.0), cfg) is None  # a foe standing still
    assert following_accel(_obs(89.0, 10.0, 30.0, 13.0), 1.0, 0.1, 3.5, cfg) == -5.0


@pytest.mark.sumo
def test_the_ego_gives_way_to_a_car_with_the_right_of_way(tmp_path) -> None:
    def slowest_before_the_junction(foe: bool, safety: bool = True) -> float:
        folder = tmp_path / f"{foe}{safety}"
        folder.mkdir()
        cfg = _crossing(folder, foe)
        line = load_scenario(cfg).road.yields[0].line
        planner = make_planner("keep-lane", 0, safety=safety)
        ep = run(cfg, planner, "keep-lane", 0, EpisodeConfig(trace=True, max_time=20.0)).episode
        assert ep.collision is False
        return min(r["ego_speed"] for r in ep.trace if line - 30.0 < r["ego_x"] < line)

    alone = slowest_before_the_junction(foe=False)
    assert slowest_before_the_junction(foe=True) < alone - 3.0  # it slowed for the car
    assert slowest_before_the_junction(foe=True, safety=False) > alone - 1.0  # the layer did
