"""The planner protocol the episode loop drives, scripted planners, and the name registry.

A planner has ``reset()`` and ``act(state: GridState) -> Decision``; ``Decision.info``
may carry ``rollouts`` (int), ``planner_time`` (s) and ``beliefs`` ({human id: {k: p}}).
Planners are created by name with ``make_planner(name, seed, **kw)``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

from planner.grid import EgoAction, GridState


@dataclass(frozen=True)
class Decision:
    """An ego action and what the planner reports about it."""

    action: EgoAction
    info: dict[str, Any] = field(default_factory=dict)


class Planner(Protocol):
    def reset(self) -> None: ...

    def act(self, state: GridState) -> Decision: ...


def _speed_action(v: int, cruise: int) -> EgoAction:
    if v < cruise:
        return EgoAction.ACCEL
    if v > cruise:
        return EgoAction.DECEL
    return EgoAction.KEEP


@dataclass
class KeepLanePlanner:
    """Drives straight at ``cruise`` m/s and never changes lane."""

    cruise: int = 5

    def reset(self) -> None:
        pass

    def act(self, state: GridState) -> Decision:
        return Decision(_speed_action(state.ego_v, self.cruise))


@dataclass
class AlwaysMergePlanner:
    """Requests the lane change at once, then holds ``cruise`` m/s."""

    cruise: int = 5

    def reset(self) -> None:
        pass

    def act(self, state: GridState) -> Decision:
        if state.ego_lat == 0:
            return Decision(EgoAction.LANE_CHANGE)
        return Decision(_speed_action(state.ego_v, self.cruise))


@dataclass
class GapMergePlanner:
    """Scripted placeholder: cruise, indicate, change lane when the target lane is free.

    Free means no target-lane human whose front bumper is within [-rear_gap, front_gap]
    m of the ego's front bumper. Slows down when the obstacle is near and no gap is free.
    """

    cruise: int = 5
    rear_gap: int = 10
    front_gap: int = 8
    brake_distance: int = 25

    def reset(self) -> None:
        pass

    def act(self, state: GridState) -> Decision:
        blocked = any(h.lane == 1 and -self.rear_gap <= h.x <= self.front_gap for h in state.humans)
        if state.ego_lat == 0:
            return Decision(EgoAction.INDICATE)
        if not blocked and state.ego_lat <= 1:
            return Decision(EgoAction.LANE_CHANGE)
        if blocked and state.obstacle_d <= self.brake_distance and state.ego_v > 0:
            return Decision(EgoAction.DECEL)
        return Decision(_speed_action(state.ego_v, self.cruise))


def _scripted(cls: type) -> Callable[..., Planner]:
    def factory(seed: int, **kw: Any) -> Planner:
        return cls(**kw)

    return factory


def _qlk(phi: float | None) -> Callable[..., Planner]:
    """ql-k planner factory; ``phi=None`` keeps the default information-gain weight.

    Keyword arguments: ``budget_seconds`` (s), ``budget_rollouts`` (count), and any
    ``MctsConfig`` field (``horizon``, ``gamma``, ``c_uct``, ``phi``...).
    """

    def factory(seed: int, **kw: Any) -> Planner:
        from dataclasses import fields, replace

        from planner.agent import PlannerConfig, QlkPlanner
        from planner.mcts import MctsConfig

        base = PlannerConfig()
        mcts_names = {f.name for f in fields(MctsConfig)}
        mcts_kw = {k: kw.pop(k) for k in list(kw) if k in mcts_names}
        if phi is not None:
            mcts_kw["phi"] = phi
        cfg = replace(base, mcts=replace(base.mcts, **mcts_kw), **kw)
        return QlkPlanner(cfg, seed=seed)

    return factory


def _factories() -> dict[str, Callable[..., Planner]]:
    """Registered planner names -> ``factory(seed, **kw)``."""
    return {
        "qlk": _qlk(None),
        "qlk-noig": _qlk(0.0),
        "keep-lane": _scripted(KeepLanePlanner),
        "always-merge": _scripted(AlwaysMergePlanner),
        "scripted": _scripted(GapMergePlanner),
    }


def planner_names() -> tuple[str, ...]:
    return tuple(sorted(_factories()))


def make_planner(name: str, seed: int, **kw: Any) -> Planner:
    """Create the planner registered as ``name``; scripted planners ignore ``seed``.

    Raises KeyError naming the unknown planner and the known ones.
    """
    factories = _factories()
    if name not in factories:
        raise KeyError(f"planner: unknown name {name!r} (known: {', '.join(planner_names())})")
    return factories[name](seed=seed, **kw)
