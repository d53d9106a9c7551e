"""Model-side baselines for the Table II comparison.

:class:`ConservativeMpcPlanner` (registry name ``cv-mpc``) stands in for the paper's
NNMPC (Bae et al. 2020), which predicts the humans with a trained RNN that we do not
have. It is *not* NNMPC: it predicts every human at constant velocity and runs a small
enumerative MPC on the planner's own grid dynamics (:func:`planner.grid.step_raw`).

Plans (horizon ``H`` decision periods of ``grid.dt`` s): a target speed ``v*`` that the
ego ramps toward at ±1 m/s per step, optionally a LANE_CHANGE issued at step ``t`` and a
speed change (±1 or 0 m/s per step) while crossing. Cost: ``wait_weight`` per step not
merged plus ``speed_weight`` per (m/s)² of deviation from ``v_ref`` and ``effort_weight``
per m/s of speed change. Hard constraint for a lane change: every target-lane human
ahead keeps a gap (bumper to bumper, m) >= ``time_gap``·v_ego + ``standstill_gap`` and
every one behind keeps >= ``time_gap``·v_human + ``standstill_gap``, from the step it
is issued through the crossing and ``after_steps`` steps after the merge; no collision,
no failure. Plans that keep the lane cost more than any feasible lane change; among them the
planner prefers the one that can still stop ``stop_distance`` m before the obstacle and
ends with the smallest gap deficit (so it lines up with a gap or waits for the humans
to pass). It never nudges (INDICATE): it does not signal its intention.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from planner.agent import Decision
from planner.grid import EgoAction, GridConfig, GridState, step_raw

_KEEP_HUMAN = 2  # HumanAction.KEEP: constant-velocity prediction
_UNMERGED_PENALTY = 1000.0  # keep-lane plans rank after every feasible lane change
_COLLISION_PENALTY = 1e6


@dataclass(frozen=True)
class MpcConfig:
    """Horizon and post-merge checks (steps), safe gaps (s, m), stop margin (m), cost
    weights, reference speed v_ref (m/s)."""

    grid: GridConfig = field(default_factory=GridConfig)
    horizon: int = 8
    time_gap: float = 1.5
    standstill_gap: float = 3.0
    after_steps: int = 2
    stop_distance: int = 12
    v_ref: int = 5
    wait_weight: float = 1.0
    speed_weight: float = 0.02
    effort_weight: float = 0.05
    deficit_weight: float = 0.1
    stop_weight: float = 10.0

    def __post_init__(self) -> None:
        if self.after_steps < 0 or self.horizon < 2 + self.after_steps:
            raise ValueError("MpcConfig: need horizon >= 2 + after_steps >= 2 (crossing + after)")
        if self.time_gap < 0 or self.standstill_gap < 0:
            raise ValueError("MpcConfig: time_gap and standstill_gap must be >= 0")
        if not 0 <= self.v_ref <= self.grid.v_max:
            raise ValueError("MpcConfig: need 0 <= v_ref <= grid.v_max")


@dataclass(frozen=True, slots=True)
class _Sim:
    """One predicted instant: ego x, v, lateral units, obstacle distance; humans."""

    x: int
    v: int
    lat: int
    d: int
    hx: tuple[int, ...]
    hv: tuple[int, ...]


def _speed_action(v: int, target: int) -> EgoAction:
    if v < target:
        return EgoAction.ACCEL
    if v > target:
        return EgoAction.DECEL
    return EgoAction.KEEP


class ConservativeMpcPlanner:
    """Constant-velocity prediction + enumerative MPC with conservative safe gaps.

    Deterministic (no randomness); ``act`` evaluates about (v_max + 1)·(3·(H − 2) + 1)
    plans, each rolled out with :func:`planner.grid.step_raw`.
    """

    def __init__(self, config: MpcConfig | None = None) -> None:
        self.config = config or MpcConfig()

    def reset(self) -> None:
        """Nothing to forget: the planner is memoryless."""

    # -- constraints -------------------------------------------------------------------
    def _gap_deficit(self, s: _Sim, hlane: tuple[int, ...]) -> float:
        """Sum (m) by which target-lane humans violate the safe gaps around the ego at s."""
        c = self.config
        length = c.grid.car_length
        total = 0.0
        for x, v, lane in zip(s.hx, s.hv, hlane, strict=True):
            if lane != 1:
                continue
            rel = x - s.x
            if rel >= 0:  # ahead: its rear vs the ego's front
                need = c.time_gap * s.v + c.standstill_gap
                gap = rel - length
            else:  # behind: the ego's rear vs its front
                need = c.time_gap * v + c.standstill_gap
                gap = -rel - length
            total += max(0.0, need - gap)
        return total

    def _stop_violation(self, s: _Sim) -> float:
        """Metres by which braking at 1 m/s per step from s ends inside the stop margin."""
        brake = s.v * (s.v - 1) // 2  # semi-implicit Euler: (v-1) + (v-2) + ... + 0
        return max(0.0, self.config.stop_distance - (s.d - brake))

    def _step(self, s: _Sim, action: EgoAction, hlane: tuple[int, ...]):
        x, v, lat, d, hx, hv, _r, collision, merged, failed = step_raw(
            self.config.grid,
            s.x,
            s.v,
            s.lat,
            s.d,
            s.hx,
            s.hv,
            hlane,
            int(action),
            (_KEEP_HUMAN,) * len(s.hx),
        )
        return _Sim(x, v, lat, d, hx, hv), collision, merged, failed

    def _speed_cost(self, v_before: int, v_after: int) -> float:
        c = self.config
        return c.speed_weight * (v_after - c.v_ref) ** 2 + c.effort_weight * abs(v_after - v_before)

    # -- planning ----------------------------------------------------------------------
    def _lane_change_cost(
        self, start: _Sim, t: int, cross: EgoAction, hlane: tuple[int, ...]
    ) -> float | None:
        """Cost of issuing LANE_CHANGE at step t from ``start``; None if unsafe."""
        c = self.config
        if self._gap_deficit(start, hlane) > 0:
            return None
        s = start
        cost = 0.0
        merged_at: int | None = None
        for k in range(t, c.horizon):
            action = EgoAction.LANE_CHANGE if k == t else cross
            nxt, collision, merged, failed = self._step(s, action, hlane)
            if collision or failed or self._gap_deficit(nxt, hlane) > 0:
                return None
            if merged_at is None:
                cost += c.wait_weight + self._speed_cost(s.v, nxt.v)
                if merged:
                    merged_at = k
            elif k - merged_at >= c.after_steps:
                return cost
            s = nxt
        return None  # the crossing and the checks after it do not fit in the horizon

    def act(self, state: GridState) -> Decision:
        """Best first action of the cheapest plan (see the module docstring)."""
        t0 = time.perf_counter()
        c = self.config
        g = c.grid
        hlane = tuple(h.lane for h in state.humans)
        root = _Sim(
            0,
            state.ego_v,
            state.ego_lat,
            state.obstacle_d,
            tuple(h.x for h in state.humans),
            tuple(h.v for h in state.humans),
        )
        can_issue = state.ego_lat <= g.nudge_units  # not yet committed to a lane change
        crossing_actions = (EgoAction.ACCEL, EgoAction.KEEP, EgoAction.DECEL)
        best: tuple[float, EgoAction] | None = None  # (cost, first action); first wins ties
        plans = 0
        for v_star in range(g.v_max + 1):
            s = root
            prefix = 0.0  # cost of the keep-lane steps so far
            first = _speed_action(root.v, v_star)
            worst_stop = 0.0
            crashed = False
            for k in range(c.horizon):
                if can_issue and k <= c.horizon - 2 - c.after_steps and not crashed:
                    for cross in crossing_actions:
                        cost = self._lane_change_cost(s, k, cross, hlane)
                        plans += 1
                        if cost is None:
                            continue
                        total = prefix + cost
                        action = EgoAction.LANE_CHANGE if k == 0 else first
                        if best is None or total < best[0]:
                            best = (total, action)
                nxt, collision, merged, failed = self._step(s, _speed_action(s.v, v_star), hlane)
                prefix += c.wait_weight if s.lat < g.merge_units else 0.0
                prefix += self._speed_cost(s.v, nxt.v)
                crashed = crashed or collision
                worst_stop = max(worst_stop, self._stop_violation(nxt))
                s = nxt
            plans += 1
            done = s.lat >= g.merge_units  # only when already crossing at the root
            keep_cost = prefix + (0.0 if done and not crashed else _UNMERGED_PENALTY)
            keep_cost += c.stop_weight * worst_stop + c.deficit_weight * self._gap_deficit(s, hlane)
            keep_cost += _COLLISION_PENALTY if crashed else 0.0
            if best is None or keep_cost < best[0]:
                best = (keep_cost, first)
        assert best is not None
        seconds = time.perf_counter() - t0
        return Decision(best[1], {"rollouts": plans, "planner_time": seconds, "cost": best[0]})
