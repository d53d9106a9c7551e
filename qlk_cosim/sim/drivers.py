"""Human behaviours in the target lane, applied every SUMO step (and every decision).

- ``IdmDriver`` (aggressive): SUMO's IDM tracking its target speed; never yields: it
  keeps closing on its leader while the ego nudges (SUMO's sublane model, at
  ``--lateral-resolution 0.25``, does not brake for an ego that stays in its own lane).
  It reacts to the ego once the ego's body overlaps its lane: SUMO itself follows only
  leaders whose *bodies* overlap laterally (ego offset >= 1.7 m on 3.5 m lanes), so
  while the ego's body is in the human's lane ahead of it but beside its body, the
  driver commands SUMO's own IDM follow speed for the ego (``lane_intrusion_gap``).
- ``YieldingDriver``: IDM, plus an explicit rule: while the ego is nudging or crossing
  (not yet merged) and is at most ``yield_range`` m ahead of it, it slows below the
  ego's speed to open a gap.
- ``QlkDriver``: every decision period samples ACCEL/DECEL/KEEP (±1 m/s) from a
  pluggable ``policy(state) -> probabilities`` and tracks that speed.

All humans have SUMO's lane changing off (``setLaneChangeMode(h, 0)``) and the
route files set ``lcCooperative``/``lcCooperativeSpeed``/``lcSpeedGain`` to 0, so the
behaviour is ours and reproducible.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from planner.grid import GridState, HumanAction
from qlk_cosim.sim.mapping import Observation

#: A ql-k policy: grid state -> probabilities over HumanAction (ACCEL, DECEL, KEEP).
HumanPolicy = Callable[[GridState], "Sequence[float] | np.ndarray"]


class Driver(Protocol):
    """A human driver: configured once, then called every decision and every step."""

    vid: str

    def setup(self, conn: Any) -> None: ...

    def on_decision(self, state: GridState, rng: np.random.Generator) -> None: ...

    def on_step(self, conn: Any, obs: Observation) -> None: ...


@dataclass(frozen=True)
class HumanParams:
    """Per-episode human parameters: target speed (m/s), desired gap (m), IDM tau (s)."""

    target_speed: float
    gap: float
    tau: float = 0.5


def configure_idm(conn: Any, vid: str, p: HumanParams) -> None:
    """Lane changes off; IDM desired speed = target; minGap so that the steady-state gap
    at the target speed (minGap + tau·v) equals ``p.gap``."""
    conn.vehicle.setLaneChangeMode(vid, 0)
    conn.vehicle.setMaxSpeed(vid, max(p.target_speed, 0.1))
    conn.vehicle.setMinGap(vid, max(0.5, p.gap - p.tau * p.target_speed))


def lane_intrusion_gap(
    obs: Observation, vid: str, lane_width: float, ego_width: float, human_width: float
) -> float | None:
    """Bumper gap (m, >= 0) from human ``vid``'s front to the ego's rear while the ego's
    body overlaps the human's lane, the ego's front is ahead of the human's front and the
    two bodies do not overlap laterally (then SUMO's car following sees the ego itself);
    None otherwise. Lanes of equal ``lane_width`` (m); offsets from the ego-lane centre.
    """
    human = next((h for h in obs.humans if h.vid == vid), None)
    if human is None:
        return None
    ego = obs.ego
    lane_right = (human.lane - 0.5) * lane_width
    in_lane = ego.lat + ego_width / 2 > lane_right and ego.lat - ego_width / 2 < (
        lane_right + lane_width
    )
    beside_body = abs(ego.lat - human.lat) >= (ego_width + human_width) / 2
    if not (in_lane and beside_body and ego.s > human.s):
        return None
    return max(ego.s - ego.length - human.s, 0.0)


class IdmDriver:
    """Aggressive human: IDM toward its target speed, never yields; follows the ego once
    the ego's body overlaps its lane ahead of it (``lane_intrusion_gap``)."""

    def __init__(self, vid: str, params: HumanParams) -> None:
        self.vid = vid
        self.params = params
        self.commanded = False  # a speed is set through TraCI (else SUMO's IDM alone)
        self._lane_width: float | None = None  # m, read once from SUMO

    def setup(self, conn: Any) -> None:
        configure_idm(conn, self.vid, self.params)

    def on_decision(self, state: GridState, rng: np.random.Generator) -> None:
        pass

    def follow_ego_speed(self, conn: Any, obs: Observation) -> float | None:
        """SUMO's IDM follow speed (m/s) behind an ego intruding into the lane, else None."""
        if self._lane_width is None:
            self._lane_width = conn.lane.getWidth(conn.vehicle.getLaneID(self.vid))
        me = next(h for h in obs.humans if h.vid == self.vid)
        gap = lane_intrusion_gap(obs, self.vid, self._lane_width, obs.ego.width, me.width)
        if gap is None:
            return None
        speed = conn.vehicle.getSpeed(self.vid)
        net = max(gap - conn.vehicle.getMinGap(self.vid), 0.0)  # SUMO's gap excludes minGap
        ego = obs.ego
        decel = conn.vehicle.getDecel(ego.vid)
        return float(conn.vehicle.getFollowSpeed(self.vid, speed, net, ego.speed, decel, ego.vid))

    def command(self, conn: Any, speed: float | None) -> None:
        """Set ``speed`` (m/s) through TraCI, or hand back to SUMO's IDM when None."""
        if speed is not None:
            conn.vehicle.setSpeed(self.vid, max(speed, 0.0))
        elif self.commanded:
            conn.vehicle.setSpeed(self.vid, -1)
        self.commanded = speed is not None

    def on_step(self, conn: Any, obs: Observation) -> None:
        if any(h.vid == self.vid for h in obs.humans):
            self.command(conn, self.follow_ego_speed(conn, obs))


def yield_rule_fires(
    obs: Observation,
    vid: str,
    yield_range: float,
    nudge_tol: float,
    merged_lat: float,
    ego_length: float,
    min_ego_speed: float = 1.0,
) -> bool:
    """Whether human ``vid`` should yield to a nudging or crossing ego (offset in
    [nudge_tol, merged_lat)).

    It yields (opens a gap) when the ego is ahead of it (the ego's front bumper
    ego_length..yield_range m ahead of the human's), and drops back when the ego is
    alongside (-2 m..ego_length) and moving (>= min_ego_speed m/s). Alongside a standing
    ego it drives on: stopping there would only block both.
    """
    human = next((h for h in obs.humans if h.vid == vid), None)
    if human is None:
        return False
    ego = obs.ego
    if not nudge_tol <= ego.lat < merged_lat:
        return False
    dx = ego.s - human.s
    if ego_length <= dx <= yield_range:
        return True
    return -2.0 <= dx < ego_length and ego.speed >= min_ego_speed


class YieldingDriver(IdmDriver):
    """IDM human that slows down to let a nudging or crossing ego in.

    ``merged_lat`` (m): the ego offset from which it counts as merged (the scenario's lane
    width minus the merge tolerance); ``ego_length`` (m) from the scenario.
    """

    def __init__(
        self,
        vid: str,
        params: HumanParams,
        *,
        merged_lat: float,
        ego_length: float,
        yield_range: float = 15.0,
        nudge_tol: float = 0.4,
        speed_margin: float = 1.5,
    ) -> None:
        super().__init__(vid, params)
        self.yield_range = yield_range
        self.nudge_tol = nudge_tol
        self.merged_lat = merged_lat
        self.ego_length = ego_length
        self.speed_margin = speed_margin
        self.yielding = False

    def on_step(self, conn: Any, obs: Observation) -> None:
        if not any(h.vid == self.vid for h in obs.humans):
            return
        fire = yield_rule_fires(
            obs, self.vid, self.yield_range, self.nudge_tol, self.merged_lat, self.ego_length
        )
        speeds = [self.follow_ego_speed(conn, obs)]
        if fire:
            speeds.append(max(0.0, obs.ego.speed - self.speed_margin))
        wanted = [v for v in speeds if v is not None]
        self.command(conn, min(wanted) if wanted else None)  # None: back to IDM
        self.yielding = fire


HUMAN_DV = {HumanAction.ACCEL: 1.0, HumanAction.DECEL: -1.0, HumanAction.KEEP: 0.0}


def sample_action(probs: Sequence[float] | np.ndarray, rng: np.random.Generator) -> HumanAction:
    """Sample a HumanAction from probabilities over (ACCEL, DECEL, KEEP)."""
    p = np.asarray(probs, dtype=float)
    if p.shape != (3,) or np.any(p < 0) or not np.isfinite(p).all() or p.sum() <= 0:
        raise ValueError(f"policy must return 3 non-negative probabilities, got {probs!r}")
    return HumanAction(int(rng.choice(3, p=p / p.sum())))


class QlkDriver:
    """Human driven by a policy over (ACCEL, DECEL, KEEP): ± one speed step
    (``speed_unit`` m/s) per decision period.

    The target speed is tracked with ``setSpeed`` under SUMO's default speed mode, so the
    human still never drives into its leader; it stays in 0..``v_max`` m/s (the grid's).
    """

    def __init__(
        self, vid: str, policy: HumanPolicy, v_max: float, speed_unit: float = 1.0
    ) -> None:
        self.vid = vid
        self.policy = policy
        self.v_max = v_max
        self.speed_unit = speed_unit
        self.target: float | None = None
        self.last_action: HumanAction | None = None

    def setup(self, conn: Any) -> None:
        conn.vehicle.setLaneChangeMode(self.vid, 0)
        unit = self.speed_unit
        self.target = float(round(conn.vehicle.getSpeed(self.vid) / unit) * unit)

    def on_decision(self, state: GridState, rng: np.random.Generator) -> None:
        if state.human(self.vid) is None or self.target is None:
            return
        a = sample_action(self.policy(state), rng)
        self.last_action = a
        dv = HUMAN_DV[a] * self.speed_unit
        self.target = float(np.clip(self.target + dv, 0.0, self.v_max))

    def on_step(self, conn: Any, obs: Observation) -> None:
        """Track the target speed while the human is on the road (one that reached its
        route's end is gone from SUMO, and a command to it would fail)."""
        if self.target is not None and any(h.vid == self.vid for h in obs.humans):
            conn.vehicle.setSpeed(self.vid, self.target)


@dataclass(frozen=True)
class FaultParams:
    """A fault-injected human (issue 9), once per episode while the ego crosses (its
    offset in [``crossing_lat``, merged)): ``brake``: a human ahead of the ego (its rear
    within ``reach`` m ahead of the ego's front) brakes at ``brake`` m/s^2 for
    ``duration`` s; ``accelerate``: a human behind or beside the ego (its front within
    ``reach`` m behind the ego's front) stops yielding and speeds up by ``boost`` m/s at
    its accel, SUMO's own car following still on (it still brakes for bodies in its lane).
    """

    kind: str
    brake: float = 6.0  # m/s^2, a human's emergencyDecel
    boost: float = 3.0  # m/s
    duration: float = 2.0  # s
    reach: float = 15.0  # m
    crossing_lat: float = 0.75  # m, past the nudge (0.5 m): the lane change has begun
    step: float = 0.1  # s, the SUMO step


#: Speed modes during a fault: all checks but the deceleration limit (hard brake), and
#: SUMO's default (all checks on) while accelerating.
_BRAKE_SPEED_MODE = 31 & ~4
_DEFAULT_SPEED_MODE = 31


class FaultDriver:
    """A human driver (``base``) that misbehaves once while the ego crosses (see
    :class:`FaultParams`); otherwise it is ``base``. ``fired_at``: SUMO time (s) of the
    fault, None if it never fired."""

    def __init__(self, base: IdmDriver, params: FaultParams, merged_lat: float) -> None:
        self.base = base
        self.vid = base.vid
        self.params = params
        self.merged_lat = merged_lat
        self.fired_at: float | None = None
        self._target: float | None = None

    def setup(self, conn: Any) -> None:
        self.base.setup(conn)

    def on_decision(self, state: GridState, rng: np.random.Generator) -> None:
        self.base.on_decision(state, rng)

    def _triggers(self, obs: Observation) -> bool:
        me = next((h for h in obs.humans if h.vid == self.vid), None)
        ego = obs.ego
        p = self.params
        if me is None or not p.crossing_lat <= ego.lat < self.merged_lat:
            return False
        if p.kind == "brake":
            return 0.0 <= me.s - me.length - ego.s <= p.reach
        return 0.0 <= ego.s - me.s <= p.reach

    def on_step(self, conn: Any, obs: Observation) -> None:
        p = self.params
        if self.fired_at is None and self._triggers(obs):
            self.fired_at = obs.time
            speed = conn.vehicle.getSpeed(self.vid)
            self._target = speed + p.boost
            if p.kind == "brake":
                conn.vehicle.setSpeedMode(self.vid, _BRAKE_SPEED_MODE)
        if self.fired_at is None or obs.time - self.fired_at >= p.duration - 1e-9:
            if self._target is not None:  # the fault is over: back to the base driver
                self._target = None
                conn.vehicle.setSpeedMode(self.vid, _DEFAULT_SPEED_MODE)
                self.base.commanded = True
            self.base.on_step(conn, obs)
            return
        if not any(h.vid == self.vid for h in obs.humans):
            return
        if p.kind == "brake":
            speed = conn.vehicle.getSpeed(self.vid)
            conn.vehicle.setSpeed(self.vid, max(speed - p.brake * p.step, 0.0))
        else:
            conn.vehicle.setSpeed(self.vid, self._target)
        self.base.commanded = True
