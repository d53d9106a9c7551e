"""The README's metric definitions checked against SUMO's own output (fcd, collisions).

Merge time: from the ego's first fcd record to its first record whose centre is within
0.5 m of the target-lane centre (offset = posLat + lane index x lane width). Collision
time: from the ego's first fcd record to SUMO's first collision involving the ego.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from cosim_helpers import SCENARIOS, Scripted, copy_scenario

from planner.grid import EgoAction
from qlk_cosim.sim.episode import EpisodeConfig, EpisodeResult, run_episode
from qlk_cosim.sim.geometry import grid_config_for
from qlk_cosim.sim.metrics import MetricsConfig
from qlk_cosim.sim.planners import Planner, make_planner
from qlk_cosim.sim.scenario import Scenario, load_scenario
from qlk_cosim.sim.session import open_session

pytestmark = pytest.mark.sumo

#: s; the issue asks for 0.15 s, the episode's clock matches SUMO's to the step (0.1 s),
#: so a clock started one step late (as it was, after placing the humans) fails.
TOL = 0.05


def _episode_with_sumo_output(
    sc: Scenario, planner: Planner, seed: int, tmp: Path, cfg: EpisodeConfig | None = None
) -> tuple[EpisodeResult, Path, Path]:
    fcd, coll = tmp / "fcd.xml", tmp / "collisions.xml"
    extra = ["--fcd-output", str(fcd), "--fcd-output.attributes", "lane,pos,posLat,speed"]
    extra += ["--collision-output", str(coll)]
    with open_session(sc.sumocfg, seed, extra_args=extra) as s:
        result = run_episode(s.conn, sc, planner, seed, cfg)
    return result, fcd, coll


def _ego_records(fcd: Path, ego: str, lane_width: float) -> list[tuple[float, float]]:
    """(time s, offset from the ego-lane centre m) of every fcd record of the ego."""
    out = []
    for step in ET.parse(fcd).getroot().iter("timestep"):
        for v in step.iter("vehicle"):
            if v.get("id") == ego:
                lane = int(v.get("lane", "").rsplit("_", 1)[1])
                out.append(
                    (float(step.attrib["time"]), float(v.attrib["posLat"]) + lane * lane_width)
                )
    return out


def _check_against_sumo(sc: Scenario, r: EpisodeResult, fcd: Path, coll: Path) -> None:
    records = _ego_records(fcd, sc.ego_id, sc.lane_width)
    t_first = records[0][0]
    merged = [t - t_first for t, y in records if abs(y - sc.lane_width) <= 0.5]
    if r.merged_at is None:
        assert not merged
    else:
        assert merged and abs(merged[0] - r.merged_at) <= TOL, (merged[:1], r.merged_at)
    hits = [
        float(c.attrib["time"]) - t_first
        for c in ET.parse(coll).getroot().iter("collision")
        if sc.ego_id in (c.get("collider"), c.get("victim"))
    ]
    if r.collision:
        assert r.collision_at is not None
        assert hits and abs(hits[0] - r.collision_at) <= TOL, (hits[:1], r.collision_at)
    else:
        assert not hits


@pytest.mark.parametrize(
    ("name", "planner", "seed", "safety"),
    [
        ("narrow_bend", "scripted", 0, True),
        ("narrow_bend", "scripted", 2, True),
        # a side collision with the lead beside (the safety layer off: it would abort)
        ("narrow_bend", "always-merge", 1, False),
        ("two_vehicles", "scripted", 0, True),
    ],
)
def test_merge_and_collision_times_agree_with_sumos_fcd_and_collision_output(
    name: str, planner: str, seed: int, safety: bool, tmp_path
) -> None:
    sc = load_scenario(SCENARIOS / f"{name}.sumocfg")
    p = make_planner(planner, seed, grid=grid_config_for(sc), safety=safety)
    r, fcd, coll = _episode_with_sumo_output(sc, p, seed, tmp_path)
    assert r.outcome in ("merge", "collision")
    _check_against_sumo(sc, r, fcd, coll)


def test_a_rear_end_crash_in_the_bend_is_timed_as_sumo_records_it(tmp_path: Path) -> None:
    sc = load_scenario(copy_scenario(tmp_path, "narrow_bend", drop="h[0-9]"))
    # The safety layer off (issue 9): it would brake for the stopped car.
    cfg = EpisodeConfig(metrics=MetricsConfig(timeout_distance=-1.0), safety=None)
    r, fcd, coll = _episode_with_sumo_output(sc, Scripted(EgoAction.KEEP, 8), 0, tmp_path, cfg)
    assert (r.outcome, r.collision_with, r.merged_at) == ("collision", "stopped", None)
    _check_against_sumo(sc, r, fcd, coll)
