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
from collections.abc import Sequence
from dataclasses import dataclass, field

from planner.decision import Decision, DecisionInfo, Plan
from planner.grid import (
    EgoAction,
    GridConfig,
    GridState,
    lane_intervals,
    lateral_rate,
    overlap_in,
    speed_action,
    step_named,
)

_UNMERGED_PENALTY = 1000.0  # keep-lane plans rank after every feasible lane change
_COLLISION_PENALTY = 1e6


@dataclass(frozen=True)
class MpcConfig:
    """Horizon and post-merge checks (steps), safe gaps (s, m), stop margin (m), cost
    weights, reference speed v_ref (m/s; None: the grid's v_des)."""

    grid: GridConfig = field(default_factory=GridConfig)
    horizon: int = 8
    time_gap: float = 1.5
    standstill_gap: float = 3.0
    after_steps: int = 2
    stop_distance: int = 12
    v_ref: float | None = None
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
        if self.v_ref is not None and not 0 <= self.v_ref <= self.grid.mps(self.grid.v_max):
            raise ValueError("MpcConfig: need 0 <= v_ref <= the grid's top speed (m/s)")

    @property
    def ref_speed(self) -> float:
        """The reference speed (m/s)."""
        return self.grid.mps(self.grid.v_des) if self.v_ref is None else self.v_ref


#: Speed changes (m/s per step) while crossing, in the order the plans try them.
CROSSING_ACTIONS = (EgoAction.ACCEL, EgoAction.KEEP, EgoAction.DECEL)


def plan_family(c: MpcConfig, ego_v: int, ego_lat: int, signal: bool = False) -> list[Plan]:
    """The MPC's plans from an ego at speed ``ego_v`` and offset ``ego_lat`` (units).

    For each target speed v* in 0..v_max (ramped at ±1 m/s per step): a LANE_CHANGE issued
    at step t (while the ego has not committed, i.e. ``ego_lat`` <= the nudge, and
    t <= horizon − 2 − after_steps) followed by each crossing speed change, then the
    keep-lane plan; in the order :class:`ConservativeMpcPlanner` evaluates them.
    Speeds follow the grid's clipping (0..v_max); a merged ego's actions do not matter.

    ``signal`` adds, after those, the same family one step shorter behind a first
    INDICATE (a nudge at constant speed) when the ego is moving and not yet nudged.
    """
    plans = _family(c, c.horizon, ego_v, ego_lat)
    g = c.grid
    if signal and ego_v > 0 and ego_lat < g.nudge_units and c.horizon - 1 >= 2 + c.after_steps:
        lat1 = min(ego_lat + g.lat_steps[ego_v], g.nudge_units)
        for p in _family(c, c.horizon - 1, ego_v, lat1):
            t = None if p.lane_change_at is None else p.lane_change_at + 1
            plans.append(Plan((EgoAction.INDICATE, *p.actions), p.v_star, t))
    return plans


def _family(c: MpcConfig, horizon: int, ego_v: int, ego_lat: int) -> list[Plan]:
    g = c.grid
    can_issue = ego_lat <= g.nudge_units
    last_issue = horizon - 2 - c.after_steps
    plans: list[Plan] = []
    for v_star in range(g.v_max + 1):
        ramp: list[EgoAction] = []
        v = ego_v
        for _ in range(horizon):
            a = speed_action(v, v_star, g.ego_dv)
            ramp.append(a)
            v = min(max(v + g.ego_dv[a], 0), g.v_max)
        if can_issue:
            for t in range(last_issue + 1):
                for cross in CROSSING_ACTIONS:
                    rest = (cross,) * (horizon - t - 1)
                    plans.append(Plan((*ramp[:t], EgoAction.LANE_CHANGE, *rest), v_star, t))
        plans.append(Plan(tuple(ramp), v_star, None))
    return plans


def gap_deficit(
    c: MpcConfig,
    ego_x: float,
    ego_v: float,
    hx: Sequence[float],
    hv: Sequence[float],
    hlane: Sequence[int],
) -> float:
    """Sum (m) by which target-lane humans at ``hx`` (front bumpers, cells) and speeds
    ``hv`` (speed steps) violate the safe gaps around an ego at ``ego_x``, ``ego_v`` (see
    the module doc)."""
    g = c.grid
    length = g.car_length
    total = 0.0
    for x, v, lane in zip(hx, hv, hlane, strict=True):
        if lane != 1:
            continue
        rel = (x - ego_x) * g.cell
        if rel >= 0:  # ahead: its rear vs the ego's front
            need = c.time_gap * g.mps(ego_v) + c.standstill_gap
            gap = rel - length
        else:  # behind: the ego's rear vs its front
            need = c.time_gap * g.mps(v) + c.standstill_gap
            gap = -rel - length
        total += max(0.0, need - gap)
    return total


def stop_violation(c: MpcConfig, v: int, d: float) -> float:
    """Metres by which braking one speed step per period from ``v`` steps, ``d`` cells
    before the obstacle, ends inside the stop margin."""
    brake = v * (v - 1) // 2  # cells, semi-implicit Euler: (v-1) + (v-2) + ... + 0
    return max(0.0, c.stop_distance - (d - brake) * c.grid.cell)


def speed_cost(c: MpcConfig, v_before: int, v_after: int) -> float:
    """Comfort and speed-tracking cost of one step from v_before to v_after (speed steps;
    the weights are per (m/s)² and per m/s)."""
    g = c.grid
    dev = g.mps(v_after) - c.ref_speed
    return c.speed_weight * dev**2 + c.effort_weight * g.mps(abs(v_after - v_before))


@dataclass(frozen=True, slots=True)
class Rollout:
    """A plan rolled out over the horizon: per instant k = 0..H (0 = now) the ego's
    x (m), v (m/s), lateral units and obstacle distance (m); per step into instant k
    (index 0 unused) collision, merged and failed flags; per instant the gap deficit (m,
    :func:`gap_deficit`) of the predicted target-lane humans."""

    x: tuple[float, ...]
    v: tuple[int, ...]
    lat: tuple[int, ...]
    d: tuple[float, ...]
    collision: tuple[bool, ...]
    merged: tuple[bool, ...]
    failed: tuple[bool, ...]
    deficit: tuple[float, ...]


def ego_rollout(g: GridConfig, plan: Plan, ego_v: int, ego_lat: int, obstacle_d: int):
    """The ego alone under ``plan`` on the grid dynamics: lists x, v, lat, d (instants
    0..H) and the obstacle-collision flags of each step (index 0 False)."""
    x, v, lat, d = [0], [ego_v], [ego_lat], [obstacle_d]
    hit = [False]
    for a in plan.actions:
        out = step_named(g, x[-1], v[-1], lat[-1], d[-1], (), (), (), int(a), ())
        x.append(out.ego_x)
        v.append(out.ego_v)
        lat.append(out.ego_lat)
        d.append(out.obstacle_d)
        hit.append(out.collision)
    return x, v, lat, d, hit


def human_collision(
    g: GridConfig,
    ego: tuple[float, float, int, int, int],
    hx0: Sequence[float],
    hx1: Sequence[float],
    hlane: Sequence[int],
) -> bool:
    """Whether the ego's step ``ego`` = (x0, x1, lat0, lat1, v1) meets a human moving
    from hx0 to hx1 (front bumpers, m) in a lane the ego occupies during the step;
    the analytic check of :func:`planner.grid.step_raw` for given human motions."""
    x0, x1, lat0, lat1, v1 = ego
    rate = lateral_rate(g, lat0, lat1, v1)
    tau_in, tau_out = lane_intervals(g, lat0, lat1, rate)
    length = g.contact_cells
    for a, b, lane in zip(hx0, hx1, hlane, strict=True):
        t0, t1 = (tau_in, 1.0) if lane == 1 else (0.0, tau_out)
        if overlap_in(a - x0, b - x1, t0, t1, -length, length):
            return True
    return False


def rollout_with(
    c: MpcConfig,
    ego: tuple[list, list, list, list, list],
    hx: Sequence[Sequence[float]],
    hv: Sequence[Sequence[float]],
    hlane: tuple[int, ...],
) -> Rollout:
    """A :class:`Rollout` from an :func:`ego_rollout` and predicted humans: hx[k][i],
    hv[k][i] (m, m/s) of human i at instant k = 0..H."""
    g = c.grid
    x, v, lat, d, hit = ego
    collision = [False]
    merged = [False]
    failed = [False]
    for k in range(1, len(x)):
        crash = hit[k] or human_collision(
            g, (x[k - 1], x[k], lat[k - 1], lat[k], v[k]), hx[k - 1], hx[k], hlane
        )
        m = lat[k] >= g.merge_units
        collision.append(crash)
        merged.append(m)
        failed.append((not m) and (not crash) and d[k] < g.d_fail_cells)
    deficit = tuple(gap_deficit(c, x[k], v[k], hx[k], hv[k], hlane) for k in range(len(x)))
    return Rollout(
        tuple(x),
        tuple(v),
        tuple(lat),
        tuple(d),
        tuple(collision),
        tuple(merged),
        tuple(failed),
        deficit,
    )


def plan_cost(c: MpcConfig, plan: Plan, r: Rollout) -> float | None:
    """The MPC objective of ``plan`` on its rollout; None if it is a lane change that
    breaks a constraint (collision, failure, a gap deficit from the step it is issued
    through ``after_steps`` steps after the merge, or a merge too late to check).

    Lane change: ``wait_weight`` + speed cost per step until merged. Keep lane: the same
    per unmerged step, plus the unmerged penalty, the stop-margin and final gap-deficit
    terms and a collision penalty (see the module docstring).
    """
    g = c.grid
    t = plan.lane_change_at
    prefix = 0.0
    for k in range(c.horizon if t is None else t):
        prefix += c.wait_weight if r.lat[k] < g.merge_units else 0.0
        prefix += speed_cost(c, r.v[k], r.v[k + 1])
    if t is None:
        crashed = any(r.collision[1:])
        worst_stop = max(
            [0.0, *(stop_violation(c, r.v[k], r.d[k]) for k in range(1, c.horizon + 1))]
        )
        done = r.lat[c.horizon] >= g.merge_units
        cost = prefix + (0.0 if done and not crashed else _UNMERGED_PENALTY)
        cost += c.stop_weight * worst_stop + c.deficit_weight * r.deficit[c.horizon]
        return cost + (_COLLISION_PENALTY if crashed else 0.0)
    if any(r.collision[1 : t + 1]) or r.deficit[t] > 0:
        return None
    cost = 0.0
    merged_at: int | None = None
    for k in range(t, c.horizon):
        if r.collision[k + 1] or r.failed[k + 1] or r.deficit[k + 1] > 0:
            return None
        if merged_at is None:
            cost += c.wait_weight + speed_cost(c, r.v[k], r.v[k + 1])
            if r.merged[k + 1]:
                merged_at = k
        elif k - merged_at >= c.after_steps:
            return prefix + cost
    return None  # the crossing and the checks after it do not fit in the horizon


def best_plan(
    c: MpcConfig, plans: Sequence[Plan], rollouts: Sequence[Rollout]
) -> tuple[int, float]:
    """Index and cost of the cheapest feasible plan (the first of equal costs)."""
    best: tuple[int, float] | None = None
    for i, (plan, r) in enumerate(zip(plans, rollouts, strict=True)):
        cost = plan_cost(c, plan, r)
        if cost is not None and (best is None or cost < best[1]):
            best = (i, cost)
    assert best is not None  # keep-lane plans are always feasible
    return best


def human_arrays(state: GridState) -> tuple[tuple[float, ...], tuple[float, ...], tuple[int, ...]]:
    """Positions (m), speeds (m/s) and lanes of the state's humans."""
    hs = state.humans
    return tuple(h.x for h in hs), tuple(h.v for h in hs), tuple(h.lane for h in hs)


class ConservativeMpcPlanner:
    """Constant-velocity prediction + enumerative MPC with conservative safe gaps.

    Deterministic (no randomness); ``act`` scores the :func:`plan_family` plans, about
    (v_max + 1)·(3·(H − 1 − after_steps) + 1), each rolled out on the grid dynamics
    with every human at constant velocity.
    """

    def __init__(self, config: MpcConfig | None = None) -> None:
        self.config = config or MpcConfig()

    def reset(self) -> None:
        """Nothing to forget: the planner is memoryless."""

    def act(self, state: GridState) -> Decision:
        """First action of the cheapest plan (see the module docstring)."""
        t0 = time.perf_counter()
        c = self.config
        g = c.grid
        hx, hv, hlane = human_arrays(state)
        steps = range(c.horizon + 1)
        px = [tuple(x + k * v for x, v in zip(hx, hv, strict=True)) for k in steps]
        pv = [hv] * (c.horizon + 1)
        plans = plan_family(c, state.ego_v, state.ego_lat)
        rollouts = [
            rollout_with(
                c, ego_rollout(g, p, state.ego_v, state.ego_lat, state.obstacle_d), px, pv, hlane
            )
            for p in plans
        ]
        i, cost = best_plan(c, plans, rollouts)
        seconds = time.perf_counter() - t0
        info = DecisionInfo(rollouts=len(plans), planner_time=seconds, cost=cost, plan=plans[i])
        return Decision(plans[i].actions[0], info)
