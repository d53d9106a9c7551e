"""Traffic lights on the ego's route: the safety layer stops the ego at a red one."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import sumolib
from cosim_helpers import ROLE_VTYPES

from qlk_cosim.sim.episode import EpisodeConfig, run
from qlk_cosim.sim.mapping import Observation, VehicleObs
from qlk_cosim.sim.planners import make_planner
from qlk_cosim.sim.safety import SafetyConfig, following_accel, stop_line
from qlk_cosim.sim.scenario import load_scenario

NODES = """<nodes>
    <node id="a" x="0" y="0" type="dead_end"/>
    <node id="j" x="300" y="0" type="traffic_light"/>
    <node id="b" x="600" y="0" type="dead_end"/>
</nodes>"""
EDGES = """<edges>
    <edge id="e1" from="a" to="j" numLanes="2" speed="13.89" width="3.5"/>
    <edge id="e2" from="j" to="b" numLanes="2" speed="13.89" width="3.5"/>
</edges>"""
ROUTES = (
    "<routes>"
    + ROLE_VTYPES
    + """
    <route id="r" edges="e1 e2"/>
    <route id="rs" edges="e2"/>
    <vehicle id="ego" type="ego_t" route="r" depart="0" departLane="0" departPos="230"
             departSpeed="5"/>
    <vehicle id="h0" type="car" route="r" depart="0" departLane="1" departPos="20"
             departSpeed="3"/>
    <vehicle id="stop" type="parked" route="rs" depart="0" departLane="0" departPos="100">
        <stop lane="e2_0" endPos="100" duration="100000" parking="false"/>
    </vehicle>
</routes>"""
)


def _signal_road(folder: Path) -> tuple[Path, float]:
    """A two-lane road whose light at 300 m shows red throughout; the .sumocfg and the
    stop line's position along the ego's route (m)."""
    (folder / "s.nod.xml").write_text(NODES)
    (folder / "s.edg.xml").write_text(EDGES)
    net = folder / "s.net.xml"
    exe = Path(sys.executable).with_name("netconvert")
    cmd = [str(exe), "-n", str(folder / "s.nod.xml"), "-e", str(folder / "s.edg.xml")]
    cmd += ["-o", str(net), "--no-turnarounds", "--no-warnings"]
    subprocess.run(cmd, check=True, capture_output=True)
    links = sum(
        len(lane.getOutgoing()) for lane in sumolib.net.readNet(str(net)).getEdge("e1").getLanes()
    )
    red = "r" * links
    (folder / "red.add.xml").write_text(
        f'<additional><tlLogic id="j" type="static" programID="red" offset="0">'
        f'<phase duration="1000" state="{red}"/></tlLogic></additional>'
    )
    (folder / "s.rou.xml").write_text(ROUTES)
    cfg = folder / "s.sumocfg"
    cfg.write_text(
        '<configuration><input><net-file value="s.net.xml"/><route-files value="s.rou.xml"/>'
        '<additional-files value="red.add.xml"/></input>'
        '<time><begin value="0"/><step-length value="0.1"/></time>'
        '<processing><lateral-resolution value="0.25"/></processing></configuration>'
    )
    line = sumolib.net.readNet(str(net)).getLane("e1_0").getLength()
    return cfg, line


def _obs(ego_s: float, speed: float, signal: tuple[float, str] | None) -> Observation:
    ego = VehicleObs("ego", ego_s, speed, 0, 0.0, 5.0, 1.8)
    return Observation(0.0, ego, (), (), None, signal)


def test_the_layer_stops_for_red_and_for_a_yellow_it_can_still_stop_at() -> None:
    cfg = SafetyConfig()
    assert stop_line(_obs(100.0, 10.0, (130.0, "r")), cfg) == 130.0
    assert stop_line(_obs(100.0, 10.0, (130.0, "G")), cfg) is None
    assert stop_line(_obs(100.0, 10.0, (130.0, "y")), cfg) == 130.0  # 10 m of braking
    assert stop_line(_obs(100.0, 10.0, (105.0, "y")), cfg) is None  # too late: go on
    # 6 m before a red line at 10 m/s the layer brakes; before a green one it does not.
    assert following_accel(_obs(100.0, 10.0, (106.0, "r")), 1.0, 0.1, 3.5, cfg) == -5.0
    assert following_accel(_obs(100.0, 10.0, (106.0, "G")), 1.0, 0.1, 3.5, cfg) == 1.0


@pytest.mark.sumo
def test_the_ego_stops_at_a_red_light_on_its_route_unless_the_layer_is_off(tmp_path) -> None:
    cfg, line = _signal_road(tmp_path)
    assert load_scenario(cfg).road.signals
    episode = EpisodeConfig(trace=True, max_time=25.0)
    held = run(cfg, make_planner("keep-lane", 0), "keep-lane", 0, episode).episode
    assert max(row["ego_x"] for row in held.trace) < line  # its front bumper never passes
    assert held.collision is False
    free = run(cfg, make_planner("keep-lane", 0, safety=False), "keep-lane", 0, episode).episode
    assert max(row["ego_x"] for row in free.trace) > line


def test_a_route_without_signals_reads_none() -> None:
    from cosim_helpers import SCENARIOS

    assert not load_scenario(SCENARIOS / "junction_route.sumocfg").road.signals
