"""The belief study's pieces: ql-k driven humans and a probe that counts what the ego saw.

The humans play ``planner.policy.human_policy`` from the planner's own Q tables, with a
true level k and rationality lambda each (``QlkDriver``: one ±1 m/s action per
decision while the human is in the planner's window, constant speed outside it).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from planner.agent import QlkPlanner
from planner.grid import GridConfig, GridState
from planner.levelk import QTables
from planner.policy import human_policy
from planner.rss import SafetyConfig
from qlk_cosim.sim.control import PidGains
from qlk_cosim.sim.drivers import Driver, QlkDriver
from qlk_cosim.sim.planners import (
    Decision,
    pid_gains_of,
    planner_grid,
    safety_config_of,
    safety_on,
)
from qlk_cosim.sim.randomize import Draw
from qlk_cosim.sim.scenario import Scenario


@dataclass(frozen=True)
class _Policy:
    """pi(ACCEL, DECEL, KEEP) of one ql-k human (picklable, unlike a lambda)."""

    tables: QTables
    vid: str
    k: int
    lam: float

    def __call__(self, state: GridState) -> np.ndarray:
        return human_policy(self.tables, state, self.vid, self.k, self.lam)


@dataclass(frozen=True)
class QlkHumans:
    """Driver factory: the scenario's humans, in order, as ql-k agents with (k, lambda)."""

    tables: QTables
    ks: tuple[int, ...]
    lambdas: tuple[float, ...]

    def __call__(self, scenario: Scenario, d: Draw) -> list[Driver]:
        if not len(self.ks) == len(self.lambdas) == len(scenario.humans):
            raise ValueError(
                f"{scenario.name}: {len(scenario.humans)} humans but {len(self.ks)} levels"
                f" and {len(self.lambdas)} lambdas"
            )
        return [
            QlkDriver(
                h.vid,
                _Policy(self.tables, h.vid, k, lam),
                v_max=self.tables.cfg.mps(float(self.tables.cfg.v_max)),
                speed_unit=self.tables.cfg.speed_unit,
            )
            for h, k, lam in zip(scenario.humans, self.ks, self.lambdas, strict=True)
        ]


def qlk_drivers(tables: QTables, ks: Sequence[int], lambdas: Sequence[float]) -> QlkHumans:
    """The driver factory of a belief run."""
    return QlkHumans(tables, tuple(ks), tuple(float(x) for x in lambdas))


class BeliefRecorder:
    """Wraps a ql-k planner; counts, per human, the decisions at which the planner could
    observe its action (in the target lane of the grid at this and the previous decision,
    which is when ``QlkPlanner`` updates its belief), and those at which the planner took it
    as an opponent (``opponent``: in the decision's ``opponents``)."""

    def __init__(self, planner: QlkPlanner) -> None:
        self.planner = planner
        self.observed: dict[str, int] = {}
        self.opponent: dict[str, int] = {}
        self._prev: set[str] = set()

    def reset(self) -> None:
        self.planner.reset()
        self.observed = {}
        self.opponent = {}
        self._prev = set()

    @property
    def grid(self) -> GridConfig | None:
        """The wrapped planner's grid config."""
        return planner_grid(self.planner)

    @property
    def safety(self) -> bool:
        """The wrapped planner's safety switch (``planners.safety_on``)."""
        return safety_on(self.planner)

    @property
    def safety_config(self) -> SafetyConfig | None:
        """The wrapped planner's safety-layer parameters (None: the episode's)."""
        return safety_config_of(self.planner)

    @property
    def pid_gains(self) -> PidGains | None:
        """The wrapped planner's speed-controller gains (None: the episode's)."""
        return pid_gains_of(self.planner)

    def act(self, state: GridState) -> Decision:
        now = {h.vid for h in state.humans if h.lane == 1}
        for vid in now & self._prev:
            self.observed[vid] = self.observed.get(vid, 0) + 1
        self._prev = now
        decision = self.planner.act(state)
        for vid in decision.info.opponents:
            self.opponent[vid] = self.opponent.get(vid, 0) + 1
        return decision

    def final_belief(self, vid: str) -> dict[int, float]:
        """The planner's belief over k for ``vid`` after its last decision."""
        return dict(self.planner.belief_k(vid))
