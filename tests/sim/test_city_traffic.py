"""A merge inside city traffic as SUMO's own tools make it: a netgenerate grid and
randomTrips.py's vehicles (SUMO's undeclared default type, no roles) around the scenario's
ego, humans and stopped car."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from cosim_helpers import SCENARIOS

from planner.budget import Budget
from qlk_cosim.sim.episode import EpisodeConfig, run
from qlk_cosim.sim.geometry import grid_config_for
from qlk_cosim.sim.planners import make_planner
from qlk_cosim.sim.scenario import load_scenario

pytestmark = pytest.mark.sumo

ROLES = """<routes>{vtypes}
<route id="r" edges="B2C2 C2D2 D2E2"/><route id="o" edges="C2D2"/>
<vehicle id="stopped" type="stopped_car_type" route="o" depart="0" departLane="0"
    departPos="100.00" departSpeed="0"><stop lane="C2D2_0" endPos="100.00"
    duration="100000" parking="false"/></vehicle>
<vehicle id="ego" type="ego_type" route="r" depart="0" departLane="0" departPos="60.00"
    departSpeed="0"/>
<vehicle id="h0" type="human_type" route="r" depart="0" departLane="1" departPos="52.00"
    departSpeed="3.00"/>
<vehicle id="h1" type="human_type" route="r" depart="0" departLane="1" departPos="39.50"
    departSpeed="3.00"/>
</routes>"""


def _city(tmp: Path) -> Path:
    """A 5 x 5 grid of two-lane 200 m streets, 100 s of random trips, and the roles."""
    import sumo

    bin_dir = Path(sys.executable).parent
    net = tmp / "city.net.xml"
    subprocess.run(
        [str(bin_dir / "netgenerate"), "--grid", "--grid.number", "5", "--grid.length", "200"]
        + ["--default.lanenumber", "2", "--no-turnarounds", "-o", str(net)],
        check=True,
        capture_output=True,
    )
    trips = Path(sumo.SUMO_HOME) / "tools" / "randomTrips.py"
    subprocess.run(
        [sys.executable, str(trips), "-n", str(net), "-e", "100", "-p", "0.4", "--seed", "1"]
        + ["--validate", "-o", str(tmp / "trips.xml"), "-r", str(tmp / "bg.rou.xml")],
        check=True,
        capture_output=True,
        env={"PATH": f"{bin_dir}:/usr/bin:/bin", "SUMO_HOME": sumo.SUMO_HOME},
    )
    one = (SCENARIOS / "one.rou.xml").read_text()
    vtypes = "".join(re.findall(r"<vType .*?</vType>", one, flags=re.S))
    (tmp / "roles.rou.xml").write_text(ROLES.format(vtypes=vtypes))
    cfg = tmp / "city.sumocfg"
    text = (SCENARIOS / "one_vehicle.sumocfg").read_text()
    cfg.write_text(
        text.replace("road.net.xml", net.name).replace("one.rou.xml", "roles.rou.xml,bg.rou.xml")
    )
    return cfg


@pytest.mark.parametrize("name", ["qlk", "cv-mpc"])
def test_the_ego_merges_through_random_city_traffic(tmp_path, name) -> None:
    sc = load_scenario(_city(tmp_path))
    assert set(sc.sizes) == {"ego", "h0", "h1", "stopped"}  # the trips have no role
    kw = {"budget": Budget(rollouts=8600)} if name == "qlk" else {}
    planner = make_planner(name, 0, grid=grid_config_for(sc), **kw)
    r = run(sc, planner, name, 0, EpisodeConfig(trace=True)).episode
    assert (r.outcome, r.collision) == ("merge", False)
    seen = {k for row in r.trace for k in row if re.fullmatch(r"\d+_x", k)}
    assert seen  # random-trip cars on the corridor were observed
