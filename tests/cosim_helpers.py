"""Shared helpers for the co-simulation tests (scenario copies, scripted planners)."""

from __future__ import annotations

import re
import shutil
from dataclasses import dataclass
from pathlib import Path

from planner.decision import Decision, DecisionInfo
from planner.grid import EgoAction, GridState

SCENARIOS = Path(__file__).resolve().parent.parent / "sumo_scenarios"
PAPER_CONFIGS = ("one_vehicle", "two_vehicles", "six_vehicles")
CONFIGS = (*PAPER_CONFIGS, "narrow_bend", "platoon_beside", "dense_stream")

#: vTypes of the three roles for route files the tests write: an ego that accelerates 3
#: and brakes 5 m/s^2, IDM humans that keep their lane, a parked obstacle.
ROLE_VTYPES = """
    <vType id="ego_t" vClass="passenger" accel="3.0" decel="5.0" sigma="0" maxSpeedLat="2.5"
           latAlignment="center"><param key="qlk.role" value="ego"/></vType>
    <vType id="car" vClass="passenger" carFollowModel="IDM" lcStrategic="-1" lcSpeedGain="0"
           lcKeepRight="0"><param key="qlk.role" value="human"/></vType>
    <vType id="parked" vClass="passenger"><param key="qlk.role" value="obstacle"/></vType>
"""


def copy_scenario(tmp: Path, name: str = "one_vehicle", drop: str = "") -> Path:
    """Copy a scenario (its .sumocfg, net and route file) into ``tmp``; ``drop`` is a
    regex of vehicle ids to remove."""
    cfg = SCENARIOS / f"{name}.sumocfg"
    rou_m = re.search(r'route-files value="([^"]+)"', cfg.read_text())
    net_m = re.search(r'net-file value="([^"]+)"', cfg.read_text())
    assert rou_m is not None and net_m is not None
    rou, net = rou_m.group(1), net_m.group(1)
    shutil.copy(SCENARIOS / net, tmp / net)
    shutil.copy(cfg, tmp / cfg.name)
    text = (SCENARIOS / rou).read_text()
    if drop:
        text = re.sub(
            rf'\s*<vehicle id="(?:{drop})"[^>]*?(/>|>.*?</vehicle>)', "", text, flags=re.S
        )
    (tmp / rou).write_text(text)
    return tmp / cfg.name


def edit_file(path: Path, old: str, new: str, count: int = -1) -> None:
    """Replace ``old`` by ``new`` in the text file at ``path`` (``count`` times, -1 all);
    AssertionError if ``old`` is not there (so a test cannot silently edit nothing)."""
    text = path.read_text()
    assert old in text, f"{path.name}: {old!r} not found"
    path.write_text(text.replace(old, new, count))


@dataclass
class Scripted:
    """A planner that plays a fixed action until the ego speed reaches ``cruise``."""

    action: EgoAction = EgoAction.KEEP
    cruise: int = 5

    def reset(self) -> None:
        pass

    def act(self, state: GridState) -> Decision:
        if state.ego_v < self.cruise:
            return Decision(EgoAction.ACCEL, DecisionInfo(rollouts=1))
        return Decision(self.action, DecisionInfo(rollouts=1, beliefs={"h0": {1: 0.5, 2: 0.5}}))
