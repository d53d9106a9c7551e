"""Observe SUMO vehicles in one longitudinal frame and map them onto the planner's grid.

Frame: SUMO's lane position (m, front bumper) on the ego lane. The scenario's road is
one edge, and netconvert gives all lanes of an edge the same length (positions on the
lanes of a bend are matched across the edge, not along either lane's own curve), so a
target-lane position is taken as it is, scaled by the ratio of the lane lengths should
they differ. Gaps across lanes are then exactly SUMO's own (``getLeftLeaders`` /
``getLeftFollowers`` plus minGap), on bends too; projecting x/y onto the ego lane's
polyline instead was off by up to ~1 m on a 50 m-radius bend. Four getters per vehicle
per step; sizes come from the scenario.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from planner.grid import GridConfig, GridState, Human
from qlk_cosim.sim.scenario import Scenario


@dataclass(frozen=True)
class Frame:
    """Per-lane factors (by lane index) from a lane position to the ego lane's frame."""

    scales: tuple[float, ...]

    @staticmethod
    def from_lengths(lengths: tuple[float, ...], ego_lane: int = 0) -> Frame:
        """Frame of an edge whose lanes (by index) have these lengths (m)."""
        return Frame(scales=tuple(lengths[ego_lane] / length for length in lengths))

    @staticmethod
    def from_conn(conn: Any, scenario: Scenario) -> Frame:
        lanes = conn.edge.getLaneNumber(scenario.edge_id)
        lengths = tuple(conn.lane.getLength(scenario.lane_id(i)) for i in range(lanes))
        return Frame.from_lengths(lengths, scenario.ego_lane)

    def s(self, lane_pos: float, lane: int) -> float:
        """Position (m) in the ego lane's frame of ``lane_pos`` on lane ``lane``."""
        return lane_pos * self.scales[lane]


@dataclass(frozen=True)
class VehicleObs:
    """One vehicle at one instant: front-bumper position s (m, ego-lane frame), speed (m/s),
    lane index, lateral offset from the ego-lane centre (m), length and width (m)."""

    vid: str
    s: float
    speed: float
    lane: int
    lat: float
    length: float
    width: float


@dataclass(frozen=True)
class Observation:
    """All role vehicles at one instant (time s)."""

    time: float
    ego: VehicleObs
    humans: tuple[VehicleObs, ...]
    obstacles: tuple[VehicleObs, ...]


def observe_vehicle(
    conn: Any, frame: Frame, vid: str, lane_width: float, size: tuple[float, float]
) -> VehicleObs:
    """Observe ``vid`` of the given (length, width); offsets assume equal lane widths."""
    v = conn.vehicle
    lane = v.getLaneIndex(vid)
    return VehicleObs(
        vid=vid,
        s=frame.s(v.getLanePosition(vid), lane),
        speed=v.getSpeed(vid),
        lane=lane,
        lat=v.getLateralLanePosition(vid) + lane * lane_width,
        length=size[0],
        width=size[1],
    )


def observe(conn: Any, scenario: Scenario, frame: Frame) -> Observation:
    """Observe the ego, the humans still in the network and the obstacles."""
    present = set(conn.vehicle.getIDList())
    w = scenario.lane_width
    sizes = scenario.sizes

    def obs(ids: tuple[str, ...]) -> tuple[VehicleObs, ...]:
        return tuple(observe_vehicle(conn, frame, v, w, sizes[v]) for v in ids if v in present)

    ego = scenario.ego_id
    return Observation(
        time=conn.simulation.getTime(),
        ego=observe_vehicle(conn, frame, ego, w, sizes[ego]),
        humans=obs(scenario.human_ids),
        obstacles=obs(scenario.obstacle_ids),
    )


def obstacle_distance(obs: Observation) -> float | None:
    """Distance (m) from the ego's front bumper to the rear of the nearest ego-lane obstacle
    not yet passed (its front ahead of the ego's rear); None if there is none."""
    ego = obs.ego
    ds = [o.s - o.length - ego.s for o in obs.obstacles if o.lane == 0 and o.s > ego.s - ego.length]
    return min(ds) if ds else None


def to_grid(obs: Observation, cfg: GridConfig) -> GridState:
    """The planner's grid state for an observation (rounded to cells, speeds clipped);
    each human also carries its measured speed (m/s) for the observation model."""
    ego = obs.ego
    lat_max = cfg.lat_target_units
    ego_lat = int(np.clip(round(ego.lat / cfg.lat_unit), 0, lat_max))
    d = obstacle_distance(obs)
    obstacle_d = cfg.d_max if d is None else max(0, int(round(d / cfg.cell)))
    humans = []
    for h in obs.humans:
        x = int(round((h.s - ego.s) / cfg.cell))
        if abs(x) > cfg.window_cells or h.lane not in (0, 1):
            continue
        v = int(np.clip(round(h.speed), 0, cfg.v_max))
        humans.append(Human(vid=h.vid, x=x, v=v, lane=h.lane, speed=float(h.speed)))
    return GridState(
        ego_v=int(np.clip(round(ego.speed), 0, cfg.v_max)),
        ego_lat=ego_lat,
        obstacle_d=obstacle_d,
        humans=tuple(humans),
    )
