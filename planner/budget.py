"""The search budget: one type from the command line and the sweep configs to the MCTS."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Budget:
    """Per decision: wall-clock ``seconds`` and/or a count of ``rollouts`` (whichever is
    reached first ends the search; a rollout count alone is reproducible).

    ``equivalent_seconds`` (s) only labels tables: the wall-clock T that a rollout count
    stands for on the measuring machine (``make rate``).
    """

    seconds: float | None = None
    rollouts: int | None = None
    equivalent_seconds: float | None = None

    def __post_init__(self) -> None:
        if self.seconds is None and self.rollouts is None:
            raise ValueError("Budget needs seconds or rollouts")
        if self.seconds is not None and not (self.seconds > 0 and math.isfinite(self.seconds)):
            raise ValueError(f"Budget.seconds must be > 0 and finite, got {self.seconds}")
        if self.rollouts is not None and self.rollouts < 1:
            raise ValueError(f"Budget.rollouts must be >= 1, got {self.rollouts}")
        if self.equivalent_seconds is not None and self.rollouts is None:
            raise ValueError("Budget.equivalent_seconds labels a rollout count only")

    @property
    def t(self) -> float | None:
        """The nominal T (s) of this budget: its seconds, or what its rollouts stand for."""
        return self.seconds if self.seconds is not None else self.equivalent_seconds

    def label(self) -> str:
        """The budget for a title: ``"8600 rollouts"`` or ``"1 s"``."""
        if self.rollouts is not None:
            return f"{self.rollouts} rollouts"
        return f"{self.seconds:g} s"
