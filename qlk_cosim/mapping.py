"""Observe SUMO vehicles in one longitudinal frame and map them onto the planner's grid.

Frame: the lane position of the ego lane (lane 0). Vehicles on the other lane of a
curved edge are projected through x/y onto the ego lane's shape, so gaps between lanes
are consistent. Positions are front bumpers (SUMO's getPosition), in m.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from planner.grid import GridConfig, GridState, Human
from qlk_cosim.control import lateral_offset
from qlk_cosim.scenario import Scenario


@dataclass(frozen=True)
class Frame:
    """Polyline of the ego lane (m) with cumulative lengths and the lane-length scale."""

    points: np.ndarray  # (n, 2)
    cum: np.ndarray  # (n,) geometric length along the polyline up to each point
    scale: float  # SUMO lane length / geometric length

    @staticmethod
    def from_shape(shape: list[tuple[float, float]], lane_length: float) -> Frame:
        pts = np.asarray(shape, dtype=float)
        seg = np.hypot(*np.diff(pts, axis=0).T)
        cum = np.concatenate([[0.0], np.cumsum(seg)])
        return Frame(points=pts, cum=cum, scale=lane_length / cum[-1])

    @staticmethod
    def from_conn(conn: Any, lane_id: str) -> Frame:
        return Frame.from_shape(list(conn.lane.getShape(lane_id)), conn.lane.getLength(lane_id))

    def project(self, x: float, y: float) -> float:
        """Lane position (m, in the ego lane's frame) of the point nearest to (x, y)."""
        a = self.points[:-1]
        d = self.points[1:] - a
        seg2 = np.einsum("ij,ij->i", d, d)
        t = np.clip(np.einsum("ij,ij->i", np.array([x, y]) - a, d) / seg2, 0.0, 1.0)
        foot = a + d * t[:, None]
        i = int(np.argmin(np.hypot(*(foot - [x, y]).T)))
        return float((self.cum[i] + t[i] * np.sqrt(seg2[i])) * self.scale)


@dataclass(frozen=True)
class VehicleObs:
    """One vehicle at one instant: front-bumper position s (m, ego-lane frame), speed (m/s)."""

    vid: str
    s: float
    speed: float
    lane: int
    lat: float  # offset from the ego-lane centre (m)
    length: float


@dataclass(frozen=True)
class Observation:
    """All role vehicles at one instant (time s)."""

    time: float
    ego: VehicleObs
    humans: tuple[VehicleObs, ...]
    obstacles: tuple[VehicleObs, ...]


def observe_vehicle(conn: Any, frame: Frame, vid: str, lane_width: float) -> VehicleObs:
    x, y = conn.vehicle.getPosition(vid)
    return VehicleObs(
        vid=vid,
        s=frame.project(x, y),
        speed=conn.vehicle.getSpeed(vid),
        lane=conn.vehicle.getLaneIndex(vid),
        lat=lateral_offset(conn, vid, lane_width),
        length=conn.vehicle.getLength(vid),
    )


def observe(conn: Any, scenario: Scenario, frame: Frame) -> Observation:
    """Observe the ego, the humans still in the network and the obstacles."""
    present = set(conn.vehicle.getIDList())
    w = scenario.lane_width

    def obs(ids: tuple[str, ...]) -> tuple[VehicleObs, ...]:
        return tuple(observe_vehicle(conn, frame, v, w) for v in ids if v in present)

    return Observation(
        time=conn.simulation.getTime(),
        ego=observe_vehicle(conn, frame, scenario.ego_id, w),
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
    """The planner's grid state for an observation (rounded to cells, speeds clipped)."""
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
        humans.append(Human(vid=h.vid, x=x, v=v, lane=h.lane))
    return GridState(
        ego_v=int(np.clip(round(ego.speed), 0, cfg.v_max)),
        ego_lat=ego_lat,
        obstacle_d=obstacle_d,
        humans=tuple(humans),
    )
