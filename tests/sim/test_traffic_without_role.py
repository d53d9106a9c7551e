"""Vehicles without a role (a flow, SUMO-driven traffic of a user's route file) are seen:
the game, the safety layer and the metrics count them as humans on the corridor."""

from __future__ import annotations

import re

import pytest
from cosim_helpers import copy_scenario, edit_file

from planner.budget import Budget
from qlk_cosim.sim.episode import EpisodeConfig, run
from qlk_cosim.sim.geometry import grid_config_for
from qlk_cosim.sim.planners import make_planner
from qlk_cosim.sim.scenario import load_scenario

pytestmark = pytest.mark.sumo

#: A stream without a role in the target lane beside the ego: a car every 1.5 s at 5 m/s.
FLOW = (
    '<vType id="traffic" vClass="passenger" length="4.50" width="1.80" minGap="2.50" '
    'accel="2.0" decel="3.0" maxSpeed="13.89" speedDev="0" carFollowModel="IDM" tau="1.0" '
    'laneChangeModel="SL2015" lcStrategic="-1" lcCooperative="0" lcSpeedGain="0" '
    'lcKeepRight="0"/>'
    '<flow id="traffic" type="traffic" route="r" begin="0" end="40" period="1.5" '
    'departLane="1" departPos="98" departSpeed="5"/></routes>'
)


def _stream_only(tmp_path):
    """one_vehicle with its humans replaced by the stream without a role."""
    cfg = copy_scenario(tmp_path, "one_vehicle", drop=r"h\d+")
    edit_file(tmp_path / "one.rou.xml", "</routes>", FLOW)
    return cfg


@pytest.mark.parametrize("name", ["qlk", "cv-mpc"])
def test_a_stream_without_a_role_is_seen_and_not_cut_into(tmp_path, name) -> None:
    sc = load_scenario(_stream_only(tmp_path))
    assert sc.humans == ()  # no role human: before, nothing in the target lane was seen
    kw = {"budget": Budget(rollouts=8600)} if name == "qlk" else {}
    planner = make_planner(name, 0, grid=grid_config_for(sc), **kw)
    cfg = EpisodeConfig(trace=True, max_time=15.0)
    r = run(sc, planner, name, 0, cfg).episode
    assert r.collision is False  # both drove into the stream when it was not observed
    if r.outcome == "merge":  # the gap it took is measured to the stream's cars
        assert r.min_gap < 20.0
    seen = {k for row in r.trace for k in row if re.fullmatch(r"traffic\.\d+_x", k)}
    assert len(seen) >= 3  # the trace follows them as it follows the humans
