"""Low-level ego controller, run every SUMO step: PID on speed, lateral-offset tracking.

The ego's own SUMO safety and lane-change logic is off (speed mode 32, lane-change mode
0), so it can collide; the controller keeps the speed >= 0 itself. A car moves sideways
only while it moves forward: each step the lateral move is bounded by
``min(maxSpeedLat, v tan(heading_max)) * step`` (SUMO 1.28 slides a standing car
sideways on ``changeSublane`` even with ``lcMaxSpeedLatStanding=0``), the same rule as
the planner's grid.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

from planner.fields import check_fields
from planner.grid import EgoAction, GridConfig, abortable
from qlk_cosim.sim.road import Corridor

#: A safety filter: (PID acceleration m/s^2, lateral target m) -> the allowed pair.
Guard = Callable[[float, float], tuple[float, float]]


@dataclass(frozen=True)
class PidGains:
    """Speed PID gains (acceleration m/s^2 per m/s of error, per m, per m/s^2)."""

    kp: float = 2.0
    ki: float = 0.1
    kd: float = 0.0

    def __post_init__(self) -> None:
        check_fields("PidGains", {"kp": self.kp > 0, "ki": self.ki >= 0, "kd": self.kd >= 0})


@dataclass(frozen=True)
class PidState:
    """Integrator and last error of the speed PID."""

    integral: float = 0.0
    last_error: float = 0.0


@dataclass(frozen=True)
class Limits:
    """Ego actuation limits: accel, decel (m/s^2, both > 0) and lateral speed (m/s) from
    its vType; the heading limit (rad) that bounds lateral speed by forward speed."""

    accel: float
    decel: float
    max_speed_lat: float
    heading_max: float = math.pi / 2 - 1e-6

    def lateral_step(self, speed: float, step: float) -> float:
        """Largest lateral move (m) in one step of ``step`` s at forward ``speed`` m/s."""
        return min(self.max_speed_lat, max(speed, 0.0) * math.tan(self.heading_max)) * step


def read_limits(conn: Any, vid: str, heading_max: float) -> Limits:
    """Read the actuation limits of vehicle ``vid``; ``heading_max`` in rad."""
    return Limits(
        accel=conn.vehicle.getAccel(vid),
        decel=conn.vehicle.getDecel(vid),
        max_speed_lat=conn.vehicle.getMaxSpeedLat(vid),
        heading_max=heading_max,
    )


def take_over(conn: Any, vid: str) -> None:
    """Switch off SUMO's own safety checks and lane changing for ``vid``."""
    conn.vehicle.setSpeedMode(vid, 32)
    conn.vehicle.setLaneChangeMode(vid, 0)


def pid_accel(
    gains: PidGains,
    state: PidState,
    speed: float,
    target: float,
    limits: Limits,
    step: float,
) -> tuple[float, PidState]:
    """Acceleration (m/s^2) toward ``target`` speed, clipped to the limits and to v >= 0."""
    err = target - speed
    integral = state.integral + err * step
    deriv = (err - state.last_error) / step
    a = gains.kp * err + gains.ki * integral + gains.kd * deriv
    a = min(max(a, -limits.decel), limits.accel)
    if speed + a * step < 0.0:
        a = -speed / step
    if a in (limits.accel, -limits.decel):
        integral = state.integral  # anti-windup: no integration while saturated
    return a, PidState(integral=integral, last_error=err)


def lateral_offset(conn: Any, vid: str, road: Corridor) -> float:
    """Offset (m) of ``vid`` from the ego-lane centre, positive toward the target lane."""
    span = road.span(conn.vehicle.getLaneID(vid))
    lane = 0 if span is None else span.game_lane
    return road.lateral(lane, conn.vehicle.getLateralLanePosition(vid))


def lateral_command(offset: float, target: float, reach: float, tol: float = 0.01) -> float | None:
    """Lateral distance (m) to request with changeSublane this step, at most ``reach`` m;
    None within ``tol`` of the target (nothing to do)."""
    d = target - offset
    if abs(d) < tol:
        return None
    return min(max(d, -reach), reach)


@dataclass(frozen=True)
class Targets:
    """What the planner asked for: target speed (m/s) and lateral offset (m)."""

    speed: float = 0.0
    lateral: float = 0.0


def apply(
    conn: Any,
    vid: str,
    targets: Targets,
    pid: PidState,
    gains: PidGains,
    limits: Limits,
    road: Corridor,
    step: float,
    guard: Guard | None = None,
) -> PidState:
    """One controller step: set the acceleration and the lateral move; return the PID state.

    ``guard`` (the safety layer, ``qlk_cosim.sim.safety``) may lower the acceleration and
    change the lateral target; the PID does not integrate while the guard holds it back.
    """
    speed = conn.vehicle.getSpeed(vid)
    a, new_pid = pid_accel(gains, pid, speed, targets.speed, limits, step)
    lateral = targets.lateral
    if guard is not None:
        a_safe, lateral = guard(a, lateral)
        if a_safe < a:
            new_pid = replace(new_pid, integral=pid.integral)
            a = max(a_safe, -speed / step)
    pid = new_pid
    conn.vehicle.setAcceleration(vid, a, step)
    reach = limits.lateral_step(speed, step)
    offset = lateral_offset(conn, vid, road)
    d = lateral_command(offset, lateral, reach)
    side = road.side  # SUMO's lateral moves are positive to the left
    if d is not None:
        if reach > 0.0 and abs(d) >= reach - 1e-9:
            # Longer than one step: ask for the whole move at the lateral speed this step
            # allows. SUMO's sublane model, asked for one step's reach at a time, can
            # settle at a crawl (0.17 m/s at 6 m/s forward speed, seen after an aborted
            # lane change); a longer request it follows at its lateral speed limit.
            conn.vehicle.setMaxSpeedLat(vid, reach / step)
            conn.vehicle.changeSublane(vid, side * (lateral - offset))
        else:
            conn.vehicle.changeSublane(vid, side * d)  # 0.0 at standstill cancels a pending move
    return pid


def next_targets(
    targets: Targets, action: EgoAction, ego_lat: int, cfg: GridConfig, stream_v: int = -1
) -> Targets:
    """Controller targets after an ego action, as the grid moves the ego from its observed
    offset ``ego_lat`` (grid units): speed up or down by the grid's steps
    (``cfg.ego_dv``, speed steps of ``cfg.speed_unit`` m/s); a nudge; a lane change (at
    the speed held, or under ``cfg.lane_change_speed`` "match" speeding up toward the
    target lane's stream speed ``stream_v``, speed steps, -1 unknown: ``v_des``),
    which past the nudge goes on under every action but INDICATE, which aborts it back to
    the nudge while the body is still in its own lane (``planner.grid.lateral_target``).
    Otherwise the ego holds the offset the grid sees (a lane change that a standing ego
    could not start is dropped, as in the grid)."""
    speed = targets.speed
    if action in (EgoAction.ACCEL, EgoAction.DECEL):
        speed = min(max(speed + cfg.mps(cfg.ego_dv[action]), 0.0), cfg.mps(float(cfg.v_max)))
    elif action == EgoAction.LANE_CHANGE and cfg.ego_matches:
        v = min(max(round(cfg.steps(speed)), 0), cfg.v_max)
        dv = cfg.ego_speed_change(action, v, stream_v)
        if dv > 0:
            speed = float(cfg.mps(min(v + dv, cfg.v_max)))
    if action == EgoAction.INDICATE and abortable(cfg, ego_lat):
        lateral = cfg.nudge
    elif action == EgoAction.LANE_CHANGE or ego_lat > cfg.nudge_units:
        lateral = cfg.lane_width
    elif action == EgoAction.INDICATE:
        lateral = cfg.nudge
    else:
        lateral = ego_lat * cfg.lat_unit
    return Targets(speed=speed, lateral=lateral)
