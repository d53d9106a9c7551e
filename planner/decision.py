"""What a planner returns each decision: the ego action and a typed record of why (with
the MPC's chosen :class:`Plan`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from planner.grid import EGO_ACTIONS, EgoAction

_NAN_PER_ACTION = (math.nan,) * len(EGO_ACTIONS)


@dataclass(frozen=True, slots=True)
class Plan:
    """One candidate ego plan (the MPC baselines, ``planner.baselines``): the actions of
    every step of the horizon, the target speed v* (m/s) of its keep-lane part and the
    step at which LANE_CHANGE is issued (None: the plan keeps its lane)."""

    actions: tuple[EgoAction, ...]
    v_star: int
    lane_change_at: int | None


@dataclass(frozen=True)
class DecisionInfo:
    """Why a planner chose its action; every field has a neutral default.

    Per-action tuples are indexed by :class:`EgoAction` (nan / 0 for an action the
    search did not visit).
    """

    #: Rollouts of the search (ql-k) or plans scored (MPC); None: not a searching planner.
    rollouts: int | None = None
    #: Seconds the planner spent (s); None: the episode measures the call itself.
    planner_time: float | None = None
    #: The belief over each human's level k: {human id: {k: P(k)}}.
    beliefs: dict[str, dict[int, float]] = field(default_factory=dict)
    #: ql-k search: the root was the child predicted at the last decision.
    reused: bool = False
    #: ql-k search: the humans modelled as opponents at this decision.
    opponents: tuple[str, ...] = ()
    #: ql-k search: each root action's value, visit count and estimated risk (P(collision)
    #: within the horizon; nan without the chance constraint).
    values: tuple[float, ...] = _NAN_PER_ACTION
    visits: tuple[int, ...] = (0,) * len(EGO_ACTIONS)
    risks: tuple[float, ...] = _NAN_PER_ACTION
    #: ql-k search: the chance constraint changed the choice.
    constrained: bool = False
    #: MPC: the chosen plan's cost and the plan itself.
    cost: float | None = None
    plan: Plan | None = None


@dataclass(frozen=True)
class Decision:
    """An ego action and what led to it."""

    action: EgoAction
    info: DecisionInfo = field(default_factory=DecisionInfo)
