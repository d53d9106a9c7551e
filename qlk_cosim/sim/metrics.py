"""Episode metrics as small pure functions over per-step observations (m, m/s, s).

Geometry comes from the scenario: ``lane_width`` (m) is the width of both lanes, so the
target-lane centre is ``lane_width`` to the left of the ego-lane centre; vehicle widths
are in the observations.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Protocol

from planner.grid import GridConfig
from qlk_cosim.sim.mapping import Observation

#: Merged = the ego's centre within this distance (m) of the target-lane centre (the
#: grid model's own merge tolerance).
MERGE_TOL: float = GridConfig.merge_tol


@dataclass(frozen=True)
class MetricsConfig:
    """Thresholds: merge tolerance (m), timeout distance (m) and standstill time (s)."""

    merge_tol: float = MERGE_TOL
    timeout_distance: float = 10.0
    timeout_stopped: float = 15.0
    stopped_speed: float = 0.1


class SumoCollision(Protocol):
    """What ``simulation.getCollisions()`` returns per collision (libsumo and traci)."""

    collider: str
    victim: str
    type: str


@dataclass(frozen=True)
class Contact:
    """One collision involving the ego: the other vehicle and SUMO's type."""

    time: float
    other: str
    kind: str  # "rear-end" | "side" | SUMO's raw type
    ego_is_collider: bool


def merged(obs: Observation, lane_width: float, cfg: MetricsConfig) -> bool:
    """The ego's centre is within merge_tol laterally of the target-lane centre."""
    return abs(obs.ego.lat - lane_width) <= cfg.merge_tol


def in_ego_lane(obs: Observation, lane_width: float) -> bool:
    """The ego's centre has not crossed the lane boundary (offset below lane_width / 2)."""
    return obs.ego.lat < lane_width / 2


class Phase(StrEnum):
    """What the ego is doing in a step, for the split of an episode's time (issue 25)."""

    STANDING = "standing"  # in its lane, slower than the stopped speed
    IN_LANE = "in_lane"  # moving in its lane short of the nudge (speeding up, cruising)
    AT_NUDGE = "at_nudge"  # moving at the nudge offset: signalling, waiting for a gap
    CROSSING = "crossing"  # past the nudge toward the target lane, until the merge
    AFTER_ABORT = "after_abort"  # from a safety abort until the ego is back at the nudge


#: A lateral offset within this distance (m) of the nudge counts as at the nudge.
NUDGE_BAND = 0.25


def phase(obs: Observation, nudge: float, retreating: bool, cfg: MetricsConfig) -> Phase:
    """The ego's phase after a step (``nudge``: the grid's nudge offset, m; ``retreating``:
    the safety layer aborted a lane change and the ego is not back at the nudge)."""
    if retreating:
        return Phase.AFTER_ABORT
    lat = obs.ego.lat
    if lat > nudge + NUDGE_BAND:
        return Phase.CROSSING
    if obs.ego.speed < cfg.stopped_speed:
        return Phase.STANDING
    return Phase.AT_NUDGE if lat >= nudge - NUDGE_BAND else Phase.IN_LANE


def _kind(raw: str) -> str:
    return {"collision": "rear-end", "frontal": "rear-end", "side": "side"}.get(raw, raw)


def ego_contacts(
    time: float, collisions: Iterable[SumoCollision], ego_id: str
) -> tuple[Contact, ...]:
    """Contacts of the ego among SUMO's ``simulation.getCollisions()`` (collider or victim)."""
    out = []
    for c in collisions:
        collider, victim = c.collider, c.victim
        if ego_id in (collider, victim):
            out.append(
                Contact(
                    time=time,
                    other=victim if collider == ego_id else collider,
                    kind=_kind(c.type),
                    ego_is_collider=collider == ego_id,
                )
            )
    return tuple(out)


def min_gap(obs: Observation) -> float:
    """Smallest longitudinal bumper gap (m) between the ego and any vehicle whose body
    overlaps it laterally (|Δlat| < half the sum of their widths); inf if none."""
    ego = obs.ego
    best = math.inf
    for o in (*obs.humans, *obs.obstacles):
        if abs(o.lat - ego.lat) >= (o.width + ego.width) / 2:
            continue
        gap = o.s - o.length - ego.s if o.s >= ego.s else ego.s - ego.length - o.s
        best = min(best, max(gap, 0.0))
    return best


def timed_out_near_obstacle(
    obs: Observation, obstacle_d: float | None, lane_width: float, cfg: MetricsConfig
) -> bool:
    """Within timeout_distance of the obstacle without having merged."""
    return (
        obstacle_d is not None
        and obstacle_d <= cfg.timeout_distance
        and not merged(obs, lane_width, cfg)
    )


def stopped_time(
    prev: float, obs: Observation, step: float, lane_width: float, cfg: MetricsConfig
) -> float:
    """Updated time (s) the ego has been standing still in the ego lane."""
    if obs.ego.speed < cfg.stopped_speed and in_ego_lane(obs, lane_width):
        return prev + step
    return 0.0


#: The ego counts as a leader of the target lane's humans from this offset (m) toward it
#: on: it has begun to nudge or to cross (``NUDGE_BAND`` below the 0.5 m nudge).
SIGNALLING_LAT = 0.25


#: Distance (m) ahead and behind the ego within which target-lane humans make the stream.
STREAM_REACH = 50.0


@dataclass
class MergeWatch:
    """What tells a merge that fits into the stream from one that forces it open (issue
    33), updated every step: the ego's speed (m/s) in the step its centre first crossed
    into the target lane (None until then), and the hardest braking (m/s^2, >= 0) of the
    target-lane human that follows the ego (behind it, no other human between) while the
    ego signals or crosses; ``stream_speed``: the mean speed (m/s) of the target-lane
    humans within :data:`STREAM_REACH` m of the ego in that crossing step (None if none).
    That braking split by where the ego's body was in the step: ``brake_signal`` while it
    was still wholly in its own lane (the ego signalling or starting to cross: what a
    yielding human answers), ``brake_cross`` once it overlapped the target lane (what a
    cut-in forces); ``human_brake`` is the larger of the two."""

    merge_speed: float | None = None
    stream_speed: float | None = None
    brake_signal: float = 0.0
    brake_cross: float = 0.0
    speeds: dict[str, float] = field(default_factory=dict)  # humans' speeds, last step

    @property
    def human_brake(self) -> float:
        """The follower's hardest braking (m/s^2) while the ego signals or crosses."""
        return max(self.brake_signal, self.brake_cross)

    def update(self, obs: Observation, lane_width: float, step: float) -> None:
        """Account for one step of ``step`` s ending in ``obs``."""
        ego = obs.ego
        if self.merge_speed is None and not in_ego_lane(obs, lane_width):
            self.merge_speed = ego.speed
            near = [h.speed for h in obs.humans if h.lane == 1 and abs(h.s - ego.s) <= STREAM_REACH]
            self.stream_speed = sum(near) / len(near) if near else None
        behind = [h for h in obs.humans if h.lane == 1 and h.s < ego.s]
        follower = max(behind, key=lambda h: h.s, default=None)
        before = None if follower is None else self.speeds.get(follower.vid)
        if follower is not None and before is not None and ego.lat >= SIGNALLING_LAT:
            b = (before - follower.speed) / step
            if ego.lat + 0.5 * ego.width <= 0.5 * lane_width:
                self.brake_signal = max(self.brake_signal, b)
            else:
                self.brake_cross = max(self.brake_cross, b)
        self.speeds = {h.vid: h.speed for h in obs.humans}
