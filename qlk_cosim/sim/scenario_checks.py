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
from collections.abc import Callable, Sequence
from dataclasses import dataclass

#: The vType (or vehicle) param of a human's highest target speed (m/s).
TARGET_SPEED_MAX_KEY = "qlk.targetSpeedMax"
#: SUMO departSpeed keywords (not numbers) that are fine for any vehicle.
DEPART_SPEED_WORDS = ("random", "max", "desired", "speedLimit", "last", "avg")


class PositionError(ValueError):
    """A vehicle's departPos or departSpeed is unusable; the message names file and field."""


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


@dataclass(frozen=True)
class Placed:
    """A role vehicle of a route file and where it departs: its lane's length (m) and the
    corridor's frame position (m) of its departPos, None off the corridor or not a number;
    ``game_lane`` its lane in the game (None off the corridor); ``lane_speed`` the lane's
    speed limit (m/s)."""

    fname: str
    veh: ET.Element
    lane_id: str
    lane_length: float
    s_of: Callable[[float], float | None]
    game_lane: int | None
    lane_speed: float


def check_positions(vehicles: Sequence[Placed], ego: str, obstacles: Sequence[str]) -> None:
    """Raise PositionError unless every role vehicle fits the road.

    departPos must be a number in [0, its depart lane's length] (m); departSpeed, if a
    number, finite and >= 0 (m/s); every obstacle in the ego's lane and ahead of the ego.
    """
    pos: dict[str, float | None] = {}
    lanes: dict[str, int | None] = {}
    for pv in vehicles:
        fname, veh = pv.fname, pv.veh
        vid = veh.get("id", "")
        p = _number(fname, vid, "departPos", veh.get("departPos"))
        if not 0 <= p <= pv.lane_length:
            raise PositionError(
                f"{fname}: vehicle {vid} departPos: {p:g} m is outside its lane {pv.lane_id} "
                f"(0..{pv.lane_length:g} m)"
            )
        pos[vid] = pv.s_of(p)
        lanes[vid] = pv.game_lane
        speed = veh.get("departSpeed")
        if speed is not None and speed not in DEPART_SPEED_WORDS:
            s = _number(fname, vid, "departSpeed", speed, "m/s")
            if s < 0:
                raise PositionError(f"{fname}: vehicle {vid} departSpeed: {s:g} m/s is negative")
    ego_s = pos.get(ego)
    for vid in obstacles:
        fname = next((pv.fname for pv in vehicles if pv.veh.get("id") == vid), "")
        at = pos.get(vid)
        if lanes.get(vid) != 0 or at is None:
            raise PositionError(
                f"{fname}: vehicle {vid} departLane: an obstacle must stand in the ego's lane "
                f"(or a lane it continues into along its route)"
            )
        if ego_s is not None and at <= ego_s:  # the ego departs on the corridor
            raise PositionError(
                f"{fname}: vehicle {vid} departPos: {at:g} m is not "
                f"ahead of the ego ({ego} at {ego_s:g} m along its route); obstacles must be ahead"
            )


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
