"""Kinematics on real SUMO: a car moves sideways only while it moves forward.

Judged from SUMO's own fcd output (speed, lane, posLat), not from our observation code.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from cosim_helpers import SCENARIOS, Scripted

from planner.budget import Budget
from planner.grid import EgoAction, GridConfig
from qlk_cosim.sim.episode import EpisodeConfig, run_episode
from qlk_cosim.sim.planners import Planner, make_planner
from qlk_cosim.sim.scenario import load_scenario
from qlk_cosim.sim.session import open_session

pytestmark = pytest.mark.sumo


def ego_track(fcd: Path, lane_width: float, ego: str = "ego") -> list[tuple[float, float, float]]:
    """(time s, speed m/s, offset from the ego-lane centre m) of the ego, from SUMO's fcd."""
    out = []
    for step in ET.parse(fcd).getroot().iter("timestep"):
        for v in step.iter("vehicle"):
            if v.get("id") == ego:
                lane = int(v.get("lane", "_0").rsplit("_", 1)[1])
                lat = float(v.get("posLat", "0")) + lane * lane_width
                out.append((float(step.attrib["time"]), float(v.attrib["speed"]), lat))
    return out


def run_with_fcd(tmp: Path, name: str, planner: Planner, seed: int, yielding: bool | None):
    sc = load_scenario(SCENARIOS / f"{name}.sumocfg")
    fcd = tmp / f"fcd_{name}_{seed}.xml"
    extra = ["--fcd-output", str(fcd), "--fcd-output.attributes", "speed,posLat,lane"]
    extra += ["--precision", "4"]
    cfg = EpisodeConfig(max_time=30.0, yielding=yielding)
    with open_session(sc.sumocfg, seed, extra_args=extra) as session:
        result = run_episode(session.conn, sc, planner, seed, cfg)
    return result, ego_track(fcd, sc.lane_width)


def slides(track: list[tuple[float, float, float]], slow: float = 0.3) -> list[tuple]:
    """Steps in which the ego, below ``slow`` m/s, moved sideways by more than 0.05 m."""
    bad = []
    for (t0, v0, y0), (_t1, v1, y1) in zip(track, track[1:], strict=False):
        if min(v0, v1) < slow and abs(y1 - y0) > 0.05:
            bad.append((t0, v0, v1, round(y1 - y0, 3)))
    return bad


PLANNERS = {
    "scripted": lambda: make_planner("scripted", 0),
    "always-merge": lambda: make_planner("always-merge", 0),
    "cv-mpc": lambda: make_planner("cv-mpc", 0),
    "nnmpc": lambda: make_planner("nnmpc", 0),
    "sumo-lc": lambda: make_planner("sumo-lc", 0),
    "qlk": lambda: make_planner("qlk", 0, budget=Budget(rollouts=300)),
    "indicate-at-rest": lambda: Scripted(EgoAction.INDICATE, 0),
    "change-at-rest": lambda: Scripted(EgoAction.LANE_CHANGE, 0),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(PLANNERS))
def test_no_planner_moves_the_ego_sideways_while_it_stands(tmp_path: Path, name) -> None:
    for seed, yielding in ((0, True), (1, False)):
        result, track = run_with_fcd(tmp_path, "two_vehicles", PLANNERS[name](), seed, yielding)
        assert len(track) >= 10
        assert slides(track) == [], (name, seed, result.outcome)


def test_standing_ego_told_to_change_lanes_stays_in_its_lane(tmp_path: Path) -> None:
    result, track = run_with_fcd(
        tmp_path, "one_vehicle", Scripted(EgoAction.LANE_CHANGE, 0), 0, False
    )
    assert result.outcome == "timeout" and result.time_to_merge is None
    assert max(abs(y) for _, _, y in track) < 0.01


def too_fast_sideways(track: list[tuple[float, float, float]], tan: float) -> list[tuple]:
    """Steps in which the ego moved sideways faster than its forward speed times ``tan``."""
    bad = []
    for (t0, v0, y0), (t1, v1, y1) in zip(track, track[1:], strict=False):
        if abs(y1 - y0) > max(v0, v1) * tan * (t1 - t0) + 2e-3:
            bad.append((t0, v0, v1, round(y1 - y0, 3)))
    return bad


# sumo-lc: SUMO's SL2015 drives the ego; on the 50 m bend (seed 0) it moved sideways at
# 0.84 of its forward speed until the planner bounded its maxSpeedLat every step.
@pytest.mark.parametrize(
    ("name", "scenario", "seed"),
    [("always-merge", "one_vehicle", 1), ("sumo-lc", "narrow_bend", 0)],
)
def test_lateral_speed_in_sumo_never_exceeds_the_heading_limit(
    tmp_path: Path, name, scenario, seed
) -> None:
    tan = math.tan(GridConfig().heading_max)
    result, track = run_with_fcd(tmp_path, scenario, PLANNERS[name](), seed, None)
    assert result.outcome == "merge"
    assert too_fast_sideways(track, tan) == []
    moved = sum(abs(b[2] - a[2]) for a, b in zip(track, track[1:], strict=False))
    assert moved > 2.5  # it did cross (merged: within 0.5 m of the target-lane centre)
