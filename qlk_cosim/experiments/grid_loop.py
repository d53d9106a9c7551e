"""Closed loop on the grid model alone: the ego planner against simulated ql-k humans.

The world keeps absolute positions (m); each step it shows the planner the ego-centred
:class:`GridState` (humans within the window), applies the planner's action and each
human's action sampled from its true ql-k policy, and stops at a merge, a collision, a
failure (within d_fail of the obstacle unmerged) or after ``max_steps``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.grid import EgoAction, GridState, Human, step_named
from planner.outcome import Outcome
from planner.policy import pair_policy


@dataclass(frozen=True)
class TrueHuman:
    """A simulated human: front-bumper x (m, world frame), speed (m/s), level k, lambda."""

    vid: str
    x: int
    v: int
    k: int
    lam: float


@dataclass(frozen=True)
class StepRecord:
    t: int
    action: EgoAction
    ego_v: int
    ego_lat: int
    obstacle_d: int
    human_actions: dict[str, int]
    beliefs: dict[str, dict[int, float]]
    rollouts: int


@dataclass(frozen=True)
class ClosedLoopResult:
    outcome: Outcome  # a failure (the grid's timeout rule) and the step limit: TIMEOUT
    steps: int
    records: tuple[StepRecord, ...]
    final_beliefs: dict[str, dict[int, float]]


def _visible(humans, hx, hv, ex: int, ev: int, lat: int, d: int, window: int) -> GridState:
    """The ego-centred grid state: the humans within ``window`` m of the ego."""
    seen = tuple(
        Human(h.vid, x - ex, v, 1)
        for h, x, v in zip(humans, hx, hv, strict=True)
        if abs(x - ex) <= window
    )
    return GridState(ev, lat, d, seen)


def run_closed_loop(
    planner,
    humans: tuple[TrueHuman, ...],
    rng: np.random.Generator,
    ego_v: int = 0,
    obstacle_d: int = 60,
    max_steps: int = 40,
    stop_on_merge: bool = True,
) -> ClosedLoopResult:
    """Run one grid episode. ``planner`` has ``reset()``, ``act(GridState)``, ``tables``."""
    cfg = planner.config.grid
    tables = planner.tables
    planner.reset()
    ex, ev, lat, d = 0, ego_v, 0, obstacle_d
    hx = [h.x for h in humans]
    hv = [h.v for h in humans]
    records = []
    outcome = Outcome.TIMEOUT
    w = cfg.window_cells
    for t in range(max_steps):
        state = _visible(humans, hx, hv, ex, ev, lat, d, w)
        decision = planner.act(state)
        acts = []
        for h, x, v in zip(humans, hx, hv, strict=True):
            p = pair_policy(tables, h.k, h.lam, lat, ev, x - ex, v, d)
            acts.append(int(rng.choice(3, p=p)))
        a = decision.action
        out = step_named(
            cfg, ex, ev, lat, d, tuple(hx), tuple(hv), (1,) * len(humans), a, tuple(acts)
        )
        ex, ev, lat, d = out.ego_x, out.ego_v, out.ego_lat, out.obstacle_d
        hx, hv = list(out.hx), list(out.hv)
        records.append(
            StepRecord(
                t,
                a,
                ev,
                lat,
                d,
                {h.vid: ac for h, ac in zip(humans, acts, strict=True)},
                decision.info.beliefs,
                decision.info.rollouts,
            )
        )
        if out.collision:
            outcome = Outcome.COLLISION
            break
        if out.failed:
            outcome = Outcome.TIMEOUT
            break
        if out.merged and stop_on_merge:
            outcome = Outcome.MERGE
            break
    # One last observation so the final human actions enter the beliefs.
    planner.observe_last(_visible(humans, hx, hv, ex, ev, lat, d, w))
    final = {h.vid: planner.belief_k(h.vid) for h in humans}
    return ClosedLoopResult(outcome, len(records), tuple(records), final)
