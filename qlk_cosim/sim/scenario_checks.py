"""Position and speed checks of a scenario's route files against its road.

Called by ``load_scenario`` once roles are known. SUMO would accept much of what is
rejected here (a negative departPos counts from the lane end, ``random`` draws one),
but the episode needs the ego and the obstacles at fixed places on the road, the
obstacles ahead of the ego, and every vehicle inside the road. A human's target speeds
must stay within its vType's maxSpeed (:func:`target_speed_error`).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

#: The vType (or vehicle) param of a human's highest target speed (m/s).
TARGET_SPEED_MAX_KEY = "qlk.targetSpeedMax"
#: SUMO departSpeed keywords (not numbers) that are fine for any vehicle.
DEPART_SPEED_WORDS = ("random", "max", "desired", "speedLimit", "last", "avg")


class PositionError(ValueError):
    """A vehicle's departPos or departSpeed is unusable; the message names file and field."""


def road_length(net: Path, root: ET.Element) -> float:
    """Length (m) of the first lane of the network's first normal edge."""
    for edge in root.iter("edge"):
        if edge.get("function") == "internal":
            continue
        lane = edge.find("lane")
        text = None if lane is None else lane.get("length")
        try:
            length = float(text) if text is not None else math.nan
        except ValueError:
            length = math.nan
        if not (math.isfinite(length) and length > 0):
            raise PositionError(f"{net.name}: edge {edge.get('id')}: lane length {text!r}")
        return length
    raise PositionError(f"{net.name}: no edge")


def _number(fname: str, vid: str, field: str, text: str | None, unit: str = "m") -> float:
    try:
        v = float(text) if text is not None else 0.0
    except ValueError:
        v = math.nan
    if not math.isfinite(v):
        raise PositionError(
            f"{fname}: vehicle {vid} {field}: {text!r} is not a finite number ({unit})"
        )
    return v


def check_positions(
    net: Path,
    net_root: ET.Element,
    vehicles: Sequence[tuple[str, ET.Element]],
    ego: str,
    obstacles: Sequence[str],
) -> None:
    """Raise PositionError unless every ``(file name, <vehicle>)`` with a role fits the road.

    departPos must be a number in [0, road length] (m); departSpeed, if a number, finite
    and >= 0 (m/s); every obstacle ahead of the ego.
    """
    length = road_length(net, net_root)
    pos: dict[str, float] = {}
    for fname, veh in vehicles:
        vid = veh.get("id", "")
        p = _number(fname, vid, "departPos", veh.get("departPos"))
        if not 0 <= p <= length:
            raise PositionError(
                f"{fname}: vehicle {vid} departPos: {p:g} m is outside the road (0..{length:g} m)"
            )
        pos[vid] = p
        speed = veh.get("departSpeed")
        if speed is not None and speed not in DEPART_SPEED_WORDS:
            s = _number(fname, vid, "departSpeed", speed, "m/s")
            if s < 0:
                raise PositionError(f"{fname}: vehicle {vid} departSpeed: {s:g} m/s is negative")
    for vid in obstacles:
        if pos[vid] <= pos[ego]:
            raise PositionError(
                f"{fname_of(vehicles, vid)}: vehicle {vid} departPos: {pos[vid]:g} m is not "
                f"ahead of the ego ({ego} at {pos[ego]:g} m); obstacles must be ahead"
            )


def fname_of(vehicles: Sequence[tuple[str, ET.Element]], vid: str) -> str:
    return next((f for f, v in vehicles if v.get("id") == vid), "")


def target_speed_error(where: str, target_max: float, tid: str, max_speed: float) -> str:
    """Why a human's ``qlk.targetSpeedMax`` of ``target_max`` m/s, set at ``where`` (file
    and vType or vehicle), is unusable ("" when it is at most ``max_speed``, vType
    ``tid``'s maxSpeed): its driver sets the vehicle's maxSpeed to the drawn target
    speed, so a higher one would lift the cap of its vType (SUMO takes it silently)."""
    if target_max <= max_speed + 1e-9:
        return ""
    return (
        f"{where} param {TARGET_SPEED_MAX_KEY}: {target_max:g} m/s is above vType {tid}'s "
        f"maxSpeed {max_speed:g} m/s; lower it (or raise maxSpeed)"
    )
