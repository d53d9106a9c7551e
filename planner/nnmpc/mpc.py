"""``NnMpcPlanner`` (registry name ``nnmpc``): the plans of the constant-velocity MPC
(:func:`planner.baselines.plan_family`) scored on the GRU's prediction of every
target-lane human's response to each plan.

Per decision: append the grid state to a short history (``HISTORY`` states, cleared by
``reset``); roll every plan out for the ego alone on the grid dynamics; predict each
target-lane human's positions over the horizon for every plan in one batched numpy
forward pass; humans in the ego lane go on at constant velocity. The constraints
(no collision, analytic over each step; safe gaps from the lane-change step through
``after_steps`` steps after the merge) and the objective (time not merged, speed
tracking, comfort) are those of :func:`planner.baselines.plan_cost`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from planner.baselines import (
    MpcConfig,
    Plan,
    Rollout,
    best_plan,
    ego_rollout,
    human_arrays,
    plan_family,
    rollout_with,
)
from planner.decision import Decision, DecisionInfo
from planner.grid import GridState
from planner.nnmpc.features import HISTORY, HORIZON, human_history
from planner.nnmpc.gru import DEFAULT_WEIGHTS, GruPredictor, load_weights


@dataclass(frozen=True)
class NnMpcConfig(MpcConfig):
    """The MPC's settings (:class:`MpcConfig`), the predictor's weights file ("" =
    the committed ``planner/nnmpc_weights.npz``; horizon <= the predictor's 8 steps) and
    ``signal``: also score plans that nudge first (:func:`plan_family`), so the ego may
    signal when the predictions say a driver will open a gap for it. Off by default: the
    paper compares against an NNMPC that "lacks the ability to ... signal a lane-changing
    intention" (Dai et al., Sec. VI-C); ``signal: true`` is the cooperation-exploiting
    variant."""

    weights: str = ""
    signal: bool = False

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.horizon > HORIZON:
            raise ValueError(f"NnMpcConfig: horizon must be <= {HORIZON} (the predictor's)")


class NnMpcPlanner:
    """Enumerative MPC on learned, plan-dependent predictions; deterministic."""

    def __init__(self, config: NnMpcConfig | None = None) -> None:
        self.config = config or NnMpcConfig()
        self._states: list[GridState] = []

    @cached_property
    def predictor(self) -> GruPredictor:
        w = load_weights(self.config.weights or DEFAULT_WEIGHTS)
        return GruPredictor(w, self.config.grid)

    def reset(self) -> None:
        """Forget the history of observed states (a new episode)."""
        self._states = []

    def _predicted(
        self, state: GridState, egos: list[tuple[list, list, list, list, list]]
    ) -> list[tuple[list[tuple[float, ...]], list[tuple[float, ...]]]]:
        """Per plan: positions and speeds of every human at instants 0..H."""
        c = self.config
        g = c.grid
        hx, hv, hlane = human_arrays(state)
        n_h = len(hx)
        steps = c.horizon + 1
        # Cells; one speed step moves one cell per period.
        base_x = np.array(hx, dtype=float)[None, :] + np.outer(np.arange(steps), hv)
        m = len(egos)
        px = np.repeat(base_x[None], m, axis=0)  # (M, H+1, n): constant velocity
        lane1 = [i for i in range(n_h) if hlane[i] == 1]
        if lane1:
            hist = np.stack([human_history(self._states, state.humans[i].vid, g) for i in lane1])
            plan = np.empty((m, HORIZON, 3))
            for j, (x, v, lat, _d, _hit) in enumerate(egos):
                xs = np.array(x[1:], dtype=float) * g.cell  # the predictor's m and m/s
                vs = g.mps(np.array(v[1:], dtype=float))
                ls = np.array(lat[1:], dtype=float) * g.lat_unit
                pad = HORIZON - len(xs)  # hold speed and offset beyond the MPC horizon
                if pad:
                    xs = np.concatenate([xs, xs[-1] + vs[-1] * g.dt * np.arange(1, pad + 1)])
                    vs = np.concatenate([vs, np.full(pad, vs[-1])])
                    ls = np.concatenate([ls, np.full(pad, ls[-1])])
                plan[j] = np.stack([xs, vs, ls], axis=1)
            disp = self.predictor.displacements_for_plans(hist, plan)[:, :, : c.horizon]
            x0 = np.array([hx[i] for i in lane1], dtype=float)
            px[:, 1:, lane1] = x0[None, None, :] + disp.transpose(0, 2, 1) / g.cell
        pv = np.empty_like(px)
        pv[:, 0] = np.array(hv, dtype=float)
        pv[:, 1:] = np.maximum(np.diff(px, axis=1), 0.0)  # speed steps
        return [([tuple(r) for r in px[j]], [tuple(r) for r in pv[j]]) for j in range(m)]

    def score(self, state: GridState) -> tuple[list[Plan], list[Rollout]]:
        """Every plan with its rollout on the predictions (the state is added to the
        history first, as in ``act``)."""
        c = self.config
        self._states = [*self._states, state][-HISTORY:]
        plans = plan_family(c, state.ego_v, state.ego_lat, c.signal)
        egos = [ego_rollout(c.grid, p, state.ego_v, state.ego_lat, state.obstacle_d) for p in plans]
        hlane = tuple(h.lane for h in state.humans)
        preds = self._predicted(state, egos)
        rollouts = [
            rollout_with(c, e, px, pv, hlane) for e, (px, pv) in zip(egos, preds, strict=True)
        ]
        return plans, rollouts

    def act(self, state: GridState) -> Decision:
        """First action of the cheapest plan that is safe on the predictions."""
        t0 = time.perf_counter()
        plans, rollouts = self.score(state)
        i, cost = best_plan(self.config, plans, rollouts)
        info = DecisionInfo(
            rollouts=len(plans), planner_time=time.perf_counter() - t0, cost=cost, plan=plans[i]
        )
        return Decision(plans[i].actions[0], info)
