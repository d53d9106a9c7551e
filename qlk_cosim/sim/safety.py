"""The controller's safety layer (issue 9), run every SUMO step between two decisions.

Safe gaps follow the longitudinal safe distance of RSS (Shalev-Shwartz, Shammah and
Shashua, "On a Formal Model of Safe and Scalable Self-driving Cars", 2017): a rear car
at ``v_r`` that may accelerate at ``a`` during its reaction time ``rho`` and then brakes
at least ``b_rear`` stays clear of a front car at ``v_f`` braking at most ``b_front`` if
the bumper gap is at least

    v_r rho + a rho^2 / 2 + (v_r + a rho)^2 / (2 b_rear) - v_f^2 / (2 b_front)   (>= 0)

plus a standstill ``margin``. Two rules use it:

- **Following** (every planner the episode drives): a vehicle ahead whose lane the ego's
  body overlaps (the obstacles too) must keep the RSS gap with the ego as the rear car
  (its reaction is the guard's own: one step plus one of margin). A traffic light on the
  ego's route that shows red, or yellow while the ego can still stop, is a standing body
  at its stop line in every lane (:func:`stop_line`): the ego stops for it as SUMO's own
  drivers do (its speed mode lets it pass signals; the planner's grid does not see them).
  Likewise a junction where the ego's link is minor, while a vehicle with the right of
  way would reach it first (:func:`yield_line`).
  The guard keeps the PID's acceleration if the gap still holds after it, else holds the
  speed, else brakes at ``ego_brake``.
- **Lane change**: while the ego crosses and its body has not yet left its own lane,
  every target-lane vehicle must keep the RSS gap: one ahead with the ego as rear car,
  one behind with the human as rear car (``human_reaction``, ``human_brake``; at least
  ``follower_gap + follower_headway * v``, ``planner.rss.rear_need``), one alongside
  always fails. On a failure the lane change is aborted: the lateral target
  becomes the nudge offset (held if the ego is not past it yet), and the episode makes
  the planner see the ego at the nudge at its next decision (``clamp_state``). Once the
  body has left its lane the change is finished (going back would not help).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from planner.grid import GridConfig, GridState
from planner.rss import SafetyConfig, rear_need, rss_gap
from qlk_cosim.sim.mapping import Observation, VehicleObs

__all__ = ["SafetyConfig", "rss_gap"]  # kept here too: the layer's parameters and gap


def _overlaps_lane(lat: float, width: float, lane: int, lane_width: float) -> bool:
    """Whether a body centred ``lat`` m from the ego-lane centre overlaps lane ``lane``."""
    lo = (lane - 0.5) * lane_width
    return lat + width / 2 > lo and lat - width / 2 < lo + lane_width


def following_accel(
    obs: Observation,
    accel: float,
    step: float,
    lane_width: float,
    cfg: SafetyConfig,
    changing: bool = False,
) -> float:
    """The ego's acceleration (m/s^2) this step: ``accel`` (the PID's) if every vehicle
    ahead in a lane the ego's body overlaps (with ``changing``, a lane change asked for,
    also in the target lane) keeps its RSS gap after the step, else 0 if that keeps it,
    else ``-cfg.ego_brake`` (and never below a stop)."""
    ego = obs.ego
    leads = [
        o
        for o in (*obs.humans, *obs.obstacles)
        if o.s - o.length > ego.s - 0.5
        and ((changing and o.lane == 1) or _overlaps_lane(ego.lat, ego.width, o.lane, lane_width))
    ]
    line = stop_line(obs, cfg)
    if line is not None:  # a standing body at the stop line, across the lanes
        leads.append(VehicleObs("signal", line, 0.0, 0, ego.lat, 0.0, 0.0))
    line = yield_line(obs, cfg)
    if line is not None:  # a standing body where the ego gives way at a junction
        leads.append(VehicleObs("junction", line, 0.0, 0, ego.lat, 0.0, 0.0))
    if not leads:
        return accel

    def holds(a: float) -> bool:
        v1 = max(ego.speed + a * step, 0.0)
        for o in leads:
            gap = o.s - o.length - ego.s - (ego.speed + v1) / 2 * step + o.speed * step
            need = rss_gap(v1, o.speed, cfg.ego_reaction, 0.0, cfg.ego_brake, cfg.lead_brake_max)
            if gap < need + cfg.margin:
                return False
        return True

    for a in (accel, min(accel, 0.0)):
        if holds(a):
            return a
    return max(-cfg.ego_brake, -ego.speed / step)


#: SUMO's signal states the ego stops for: red, red-yellow; yellow where it can still stop.
STOP_STATES = frozenset("rRu")
YELLOW_STATES = frozenset("yY")


def stop_line(obs: Observation, cfg: SafetyConfig) -> float | None:
    """The frame position (m) of a traffic light's stop line the ego must stop at: its
    next signal shows red (or red-yellow), or yellow while the ego can still stop before
    the line braking at ``cfg.ego_brake``; else None (green, or no signal ahead)."""
    if obs.signal is None:
        return None
    line, state = obs.signal
    if state in STOP_STATES:
        return line
    if state in YELLOW_STATES:
        v = obs.ego.speed
        return line if v * v / (2 * cfg.ego_brake) + cfg.margin <= line - obs.ego.s else None
    return None


#: Giving way at a junction: the ego goes only if its rear is across the junction this
#: long (s) before a foe with the right of way reaches it (SUMO's jmTimegapMinor default),
#: counting on this acceleration (m/s^2) from its speed now.
YIELD_TIME_GAP = 1.0
YIELD_ACCEL = 2.0


def yield_line(obs: Observation, cfg: SafetyConfig) -> float | None:
    """The frame position (m) of the nearest junction line where the ego must give way
    (``obs.junction_foes``): a foe with the right of way reaches the junction before the
    ego's rear is across it with ``YIELD_TIME_GAP`` to spare; None where the ego is
    already at or over the line, or can no longer stop before it braking at
    ``cfg.ego_brake`` (it goes on, as past a yellow light), or no foe is that close."""
    ego = obs.ego
    v, a = ego.speed, YIELD_ACCEL
    lines = []
    for f in obs.junction_foes:
        ahead = f.line - ego.s
        if ahead <= 0.0 or v * v / (2 * cfg.ego_brake) > ahead:
            continue  # in it, or too close to stop: committed
        d = ahead + f.length + ego.length
        t_clear = (math.sqrt(v * v + 2 * a * d) - v) / a
        if f.foe_dist / max(f.foe_speed, 0.1) < t_clear + YIELD_TIME_GAP:
            lines.append(f.line)
    return min(lines, default=None)


def lane_change_conflict(
    obs: Observation, lane_width: float, cfg: SafetyConfig, extra: float = 0.0
) -> VehicleObs | None:
    """The first target-lane vehicle (lane 1) that is closer to the ego than its RSS gap
    plus ``extra`` m (see the module docstring), or None."""
    for h in obs.humans:
        if h.lane == 1 and _too_close(obs.ego, h, cfg, extra):
            return h
    return None


def unsafe_vehicles(obs: Observation, cfg: SafetyConfig) -> tuple[str, ...]:
    """The ids of every target-lane vehicle :func:`lane_change_conflict` would name (closer
    than its RSS gap plus the margin, or alongside), in the observation's order."""
    return tuple(h.vid for h in obs.humans if h.lane == 1 and _too_close(obs.ego, h, cfg, 0.0))


def _too_close(ego: VehicleObs, h: VehicleObs, cfg: SafetyConfig, extra: float) -> bool:
    """Whether target-lane vehicle ``h`` is closer to the ego than its RSS gap plus the
    margin and ``extra`` (m), or alongside it."""
    ahead = h.s - h.length - ego.s
    behind = ego.s - ego.length - h.s
    if ahead >= 0:
        need = rss_gap(ego.speed, h.speed, cfg.ego_reaction, 0.0, cfg.ego_brake, cfg.lead_brake_max)
        gap = ahead
    elif behind >= 0:
        need = rear_need(cfg, h.speed, ego.speed)
        gap = behind
    else:
        return True  # alongside
    return gap < need + cfg.margin + extra


def gap_unsafe(obs: Observation, lane_width: float, cfg: SafetyConfig) -> bool:
    """The planner's unsafe-gap flag at a decision: a lane change asked for now would be
    aborted at once. The plain RSS margin, as the first abort of a decision period uses:
    the hysteresis holds only after an abort within a period, and each decision starts
    one afresh (:func:`filter_step`'s ``aborted``)."""
    return lane_change_conflict(obs, lane_width, cfg) is not None


def crossing(obs: Observation, target_lat: float, grid: GridConfig) -> bool:
    """The ego is asked to change lane (a lateral target beyond the nudge, to its left)
    and its body has not yet left its own lane."""
    lat = obs.ego.lat
    return (
        target_lat > grid.nudge + 1e-6
        and target_lat > lat + 1e-6
        and lat + 1e-9 < grid.lane_width / 2 + obs.ego.width / 2
    )


def retreat_target(obs: Observation, grid: GridConfig) -> float:
    """Lateral target (m) of an aborted lane change: the nudge offset, from either side.
    An ego not yet at the nudge goes on to it (the nudge stays in its own lane): like a
    driver who keeps signalling at the lane edge, it shows its intention, which a
    yielding human answers by opening a gap; holding the offset instead left an ego that
    was aborted at once standing at 0 m, unseen, while the planner asked again."""
    return grid.nudge


def clamp_state(state: GridState, grid: GridConfig) -> GridState:
    """The planner's view after an aborted lane change: the ego at most at the nudge,
    where the retreat is going (the grid's own abort, INDICATE, leads there too)."""
    if state.ego_lat <= grid.nudge_units:
        return state
    return replace(state, ego_lat=grid.nudge_units)


@dataclass(frozen=True)
class StepSafety:
    """What the safety layer did in one step: the acceleration it allows (m/s^2), the
    lateral target (m) it allows, and its interventions ("brake", "abort")."""

    accel: float
    lateral: float
    events: tuple[str, ...] = ()


def filter_step(
    obs: Observation,
    accel: float,
    lateral: float,
    step: float,
    grid: GridConfig,
    cfg: SafetyConfig,
    aborted: bool,
) -> StepSafety:
    """Filter the controller's acceleration ``accel`` (m/s^2) and lateral target
    ``lateral`` (m) for this step. ``aborted``: a lane change was aborted earlier in this
    decision period (it resumes only with ``cfg.hysteresis`` m more than every gap
    needs). While a lane change is asked for, the following rule also holds the ego
    behind the target-lane vehicle ahead, so a held lane change opens its own gap."""
    events = []
    lat_target = lateral
    changing = crossing(obs, lateral, grid)
    extra = cfg.hysteresis if aborted else 0.0
    if changing and lane_change_conflict(obs, grid.lane_width, cfg, extra) is not None:
        lat_target = retreat_target(obs, grid)
        events.append("abort")
    a = following_accel(obs, accel, step, grid.lane_width, cfg, changing)
    if a < accel - 1e-9:
        events.append("brake")
    return StepSafety(a, lat_target, tuple(events))
