"""Observe SUMO vehicles in the corridor's frame and map them onto the planner's grid.

Frame: the corridor of the ego's route (``qlk_cosim.sim.road``): a front-bumper position
``s`` (m) that continues across edges and junctions, measured along the ego's lane
chain (on a bend, a target-lane position is scaled by the ratio of the two lanes'
lengths, so gaps across lanes are SUMO's own, ``getLeftLeaders`` / ``getLeftFollowers``
plus minGap; projecting x/y onto the ego lane's polyline instead was off by up to ~1 m on
a 50 m-radius bend), a game lane (0 the ego's lane, 1 the target lane, -1 the lane on
the ego's far side, ...) and a lateral offset toward the target lane (m). Four getters per
vehicle per step (lane id, lane position, lateral position, speed); sizes come from the
scenario. A vehicle on a lane outside the corridor is not observed.

Vehicles without a role (a ``<flow>``, trips, SUMO-driven traffic a user's route file
brings) are observed as humans where they are on the corridor: the game, the safety layer
and the metrics see them as they see the role humans (SUMO drives them; they have no
driver of ours). Their sizes are SUMO's (``getLength`` / ``getWidth``), and a vehicle
without a role costs one getter per step (its lane) while it is off the corridor.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from planner.grid import GridConfig, GridState, Human
from qlk_cosim.sim.road import Corridor
from qlk_cosim.sim.scenario import Scenario


@dataclass(frozen=True)
class VehicleObs:
    """One vehicle at one instant: front-bumper position s (m, corridor frame), speed (m/s),
    game lane (0 ego lane, 1 target lane, module doc), lateral offset from the ego-lane
    centre toward the target lane (m), length and width (m)."""

    vid: str
    s: float
    speed: float
    lane: int
    lat: float
    length: float
    width: float


@dataclass(frozen=True)
class JunctionFoe:
    """A vehicle with the right of way at a junction ahead where the ego's link is minor
    (``Corridor.yields``): the ego's stop line there and the junction's length (m, frame;
    m), the foe's distance to the junction (m, 0 inside it) and its speed (m/s)."""

    vid: str
    line: float
    length: float
    foe_dist: float
    foe_speed: float


#: How far ahead (m) of the ego a junction where it yields is watched.
YIELD_RANGE = 100.0


@dataclass(frozen=True)
class Observation:
    """All vehicles on the corridor at one instant (time s): the ego, the humans (the role
    humans in scenario order, then every vehicle without a role by id) and the obstacles;
    ``lane_end``: where the ego's lane ends (m, frame), None if it runs on to the route's
    end; ``signal``: the next traffic light on the ego's route as (its stop line's frame
    position m, the state of the ego's link: SUMO's character, "r" red, "y" yellow, "G"
    green, ...), None where the route has none ahead (read only on routes with signals,
    ``Corridor.signals``); ``junction_foes``: the vehicles with the right of way at the
    junctions ahead where the ego's link is minor (:func:`junction_foes`)."""

    time: float
    ego: VehicleObs
    humans: tuple[VehicleObs, ...]
    obstacles: tuple[VehicleObs, ...]
    lane_end: float | None = None
    signal: tuple[float, str] | None = None
    junction_foes: tuple[JunctionFoe, ...] = ()


class OffRoadError(RuntimeError):
    """The ego is on a lane outside its corridor (it left its route)."""


def observe_vehicle(
    conn: Any, road: Corridor, vid: str, size: tuple[float, float]
) -> VehicleObs | None:
    """Observe ``vid`` of the given (length, width); None when it is off the corridor."""
    v = conn.vehicle
    span = road.span(v.getLaneID(vid))
    if span is None:
        return None
    return VehicleObs(
        vid=vid,
        s=span.s(v.getLanePosition(vid)),
        speed=v.getSpeed(vid),
        lane=span.game_lane,
        lat=road.lateral(span.game_lane, v.getLateralLanePosition(vid)),
        length=size[0],
        width=size[1],
    )


def observe(conn: Any, scenario: Scenario) -> Observation:
    """Observe the ego, the humans still on the corridor and the obstacles."""
    present = set(conn.vehicle.getIDList())
    road = scenario.road
    sizes = scenario.sizes

    def obs(ids: tuple[str, ...]) -> tuple[VehicleObs, ...]:
        seen = (observe_vehicle(conn, road, v, sizes[v]) for v in ids if v in present)
        return tuple(o for o in seen if o is not None)

    others = []  # vehicles without a role on the corridor (module doc)
    for vid in sorted(present.difference(sizes)):
        if road.span(conn.vehicle.getLaneID(vid)) is not None:
            size = (conn.vehicle.getLength(vid), conn.vehicle.getWidth(vid))
            seen = observe_vehicle(conn, road, vid, size)
            if seen is not None:
                others.append(seen)
    eid = scenario.ego_id
    ego = observe_vehicle(conn, road, eid, sizes[eid])
    if ego is None:
        raise OffRoadError(
            f"{scenario.sumocfg.name}: the ego {eid} is on lane {conn.vehicle.getLaneID(eid)}, "
            f"off its route's lanes ({' '.join(road.route)})"
        )
    signal = None
    if road.signals:
        ahead = conn.vehicle.getNextTLS(eid)
        if ahead:
            _, _, dist, state = ahead[0]
            signal = (ego.s + float(dist), str(state))
    foes = junction_foes(conn, road, ego.s, eid) if road.yields else ()
    return Observation(
        time=conn.simulation.getTime(),
        ego=ego,
        humans=obs(scenario.human_ids) + tuple(others),
        obstacles=obs(scenario.obstacle_ids),
        lane_end=road.lane_end,
        signal=signal,
        junction_foes=foes,
    )


def junction_foes(conn: Any, road: Corridor, s: float, ego: str) -> tuple[JunctionFoe, ...]:
    """The vehicles on the lanes with the right of way (``YieldLink.foe_lanes``) at each
    junction of ``road.yields`` whose line is ahead of the ego's front ``s`` (m, frame)
    within YIELD_RANGE, or under it; one ``lane.getLastStepVehicleIDs`` per such lane."""
    out = []
    for link in road.yields:
        if not -link.length <= link.line - s <= YIELD_RANGE:
            continue
        for lane, length in link.foe_lanes:
            for vid in conn.lane.getLastStepVehicleIDs(lane):
                if vid == ego:
                    continue
                dist = max(length - conn.vehicle.getLanePosition(vid), 0.0) if length else 0.0
                speed = conn.vehicle.getSpeed(vid)
                out.append(JunctionFoe(vid, link.line, link.length, dist, speed))
    return tuple(out)


def obstacle_distance(obs: Observation) -> float | None:
    """Distance (m) from the ego's front bumper to the nearest reason to leave its lane: the
    rear of an ego-lane obstacle not yet passed (its front ahead of the ego's rear) or the
    end of the ego's lane; None if there is neither."""
    ego = obs.ego
    ds = [o.s - o.length - ego.s for o in obs.obstacles if o.lane == 0 and o.s > ego.s - ego.length]
    if obs.lane_end is not None:
        ds.append(obs.lane_end - ego.s)
    return min(ds) if ds else None


#: How far (m, ahead and behind the ego's front bumper) the ego senses the target lane's
#: vehicles beyond the grid's window (``GridState.sensed``): about a radar's range.
SENSOR_RANGE = 100.0


def to_grid(obs: Observation, cfg: GridConfig, sensor_range: float = SENSOR_RANGE) -> GridState:
    """The planner's grid state for an observation (rounded to cells and speed steps,
    speeds clipped to the grid's); each human also carries its measured speed (in speed
    steps, unrounded) for the observation model. Target-lane humans beyond the window
    within ``sensor_range`` (m) are the state's ``sensed`` vehicles."""
    ego = obs.ego
    lat_max = cfg.lat_target_units
    ego_lat = int(np.clip(round(ego.lat / cfg.lat_unit), 0, lat_max))
    d = obstacle_distance(obs)
    obstacle_d = cfg.d_max if d is None else max(0, int(round(d / cfg.cell)))
    humans = []
    sensed = []
    for h in obs.humans:
        x = int(round((h.s - ego.s) / cfg.cell))
        if h.lane not in (0, 1):
            continue
        speed = cfg.steps(h.speed)
        v = int(np.clip(round(speed), 0, cfg.v_max))
        if abs(x) <= cfg.window_cells:
            humans.append(Human(vid=h.vid, x=x, v=v, lane=h.lane, speed=float(speed)))
        elif h.lane == 1 and abs(h.s - ego.s) <= sensor_range:
            sensed.append((x, v))
    return GridState(
        ego_v=int(np.clip(round(cfg.steps(ego.speed)), 0, cfg.v_max)),
        ego_lat=ego_lat,
        obstacle_d=obstacle_d,
        humans=tuple(humans),
        sensed=tuple(sorted(sensed)),
        sensed_range=int(sensor_range / cfg.cell),
    )
