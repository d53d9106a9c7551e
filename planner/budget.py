"""The search budget: one type from the command line and the sweep configs to the MCTS."""

from __future__ import annotations

from dataclasses import dataclass

#: Largest wall-clock budget (s) and rollout count per decision: far past any budget the
#: experiments use, but finite, so a typo cannot run for hours.
MAX_SECONDS = 60.0
MAX_ROLLOUTS = 10**8


def budget_range_error(seconds: float | None, rollouts: int | None) -> str:
    """Why a budget per decision is out of range ('' if fine)."""
    if seconds is not None and not 0 < seconds <= MAX_SECONDS:
        return f"seconds must be in (0, {MAX_SECONDS:g}] s per decision, got {seconds:g}"
    if rollouts is not None and not 1 <= rollouts <= MAX_ROLLOUTS:
        return f"rollouts must be in 1..{MAX_ROLLOUTS:.0e} per decision, got {rollouts}"
    return ""


@dataclass(frozen=True)
class Budget:
    """Per decision: wall-clock ``seconds`` and/or a count of ``rollouts`` (whichever is
    reached first ends the search; a rollout count alone is reproducible).

    ``equivalent_seconds`` (s) only labels tables: the T a rollout count stood for on the
    Python search engine (about 86,000 rollouts/s on the measuring machine); the compiled
    engine runs the count in a small fraction of it (``make rate``), so the tables give
    the count and the measured seconds, never this T as the runs' time.
    """

    seconds: float | None = None
    rollouts: int | None = None
    equivalent_seconds: float | None = None

    def __post_init__(self) -> None:
        if self.seconds is None and self.rollouts is None:
            raise ValueError("Budget needs seconds or rollouts")
        if why := budget_range_error(self.seconds, self.rollouts):
            raise ValueError(f"Budget.{why}")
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
