"""A network as an OSM import gives it (sidewalks, a side street, a bend, traffic without a
role), built here with netconvert from a small OSM file, with SUMO driving every planner."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from cosim_helpers import SCENARIOS, edit_file

from planner.budget import Budget
from qlk_cosim.sim.episode import EpisodeConfig, run
from qlk_cosim.sim.geometry import grid_config_for
from qlk_cosim.sim.planners import make_planner
from qlk_cosim.sim.scenario import load_scenario

OSM = Path(__file__).resolve().parent / "osm"
#: The web wizard's import options (``osmWebWizard.py``), sidewalks and bike access on.
WIZARD = [
    "--geometry.remove",
    "--ramps.guess",
    "--junctions.join",
    "--tls.guess-signals",
    "--tls.discard-simple",
    "--tls.join",
    "--osm.sidewalks",
    "--osm.bike-access",
    "--no-warnings",
]


def _import(tmp: Path, side_street: bool = False) -> Path:
    """main_street.osm through netconvert, its route file and a .sumocfg in ``tmp``; with
    ``side_street`` the ego departs on the side street (a lead-in) instead."""
    exe = Path(sys.executable).with_name("netconvert")
    net = tmp / "main_street.net.xml"
    subprocess.run(
        [str(exe), "--osm-files", str(OSM / "main_street.osm"), "-o", str(net), *WIZARD],
        check=True,
        capture_output=True,
    )
    rou = tmp / "main_street.rou.xml"
    shutil.copy(OSM / rou.name, rou)
    if side_street:
        edit_file(
            rou,
            'route="r" depart="0" departLane="1" departPos="200.00"',
            'route="s" depart="0" departLane="1" departPos="60.00"',
        )
        for a, b in (
            ("192.00", "260.00"),
            ("179.50", "247.50"),
            ("167.00", "235.00"),
            ('"60.00"', '"90.00"'),
        ):
            edit_file(rou, a, b)
    cfg = tmp / "main_street.sumocfg"
    text = (SCENARIOS / "one_vehicle.sumocfg").read_text()
    cfg.write_text(text.replace("road.net.xml", net.name).replace("one.rou.xml", rou.name))
    return cfg


def test_the_corridor_of_an_osm_import_skips_its_sidewalks(tmp_path) -> None:
    road = load_scenario(_import(tmp_path)).road
    assert (road.ego_start_lane, road.target_start_lane, road.route) == (
        "100_1",
        "100_2",
        ("100", "102"),
    )
    (tmp_path / "s").mkdir()
    side = load_scenario(_import(tmp_path / "s", side_street=True)).road
    assert side.lead_in == 0.0 and side.target_start_lane == "102_2"


@pytest.mark.sumo
@pytest.mark.parametrize("side_street", [False, True])
@pytest.mark.parametrize("name", ["qlk", "cv-mpc", "sumo-lc"])
def test_every_planner_merges_on_an_osm_import(tmp_path, name, side_street) -> None:
    sc = load_scenario(_import(tmp_path, side_street))
    kw = {"budget": Budget(rollouts=8600)} if name == "qlk" else {}
    planner = make_planner(name, 0, grid=grid_config_for(sc), **kw)
    r = run(sc, planner, name, 0, EpisodeConfig()).episode
    assert (r.outcome, r.collision) == ("merge", False)
