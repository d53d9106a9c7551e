"""Where Table I's beliefs fail: the ones that never moved, the true (k, lambda) and the
human behind them.

A belief that ends within ``STAY_PUT`` of the uniform prior (|P(true k) - 0.5| < 0.02)
learned next to nothing: the human acted only where the two levels' policies agree, so
whether it counts as accurate is the sign of a small drift. Splitting the accuracy into
the beliefs that moved and those that stayed put, by each human's true (k, lambda) and by
human of the scenario, tells a search that did not probe from a level model that cannot
tell the levels apart, and both from a human the ego could not influence at all.
"""

from __future__ import annotations

from bisect import bisect_right
from collections import defaultdict
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import TypeVar

from qlk_cosim.experiments.stats import Estimate, wilson

#: |P(true k) - 0.5| below which a final belief counts as having stayed put.
STAY_PUT = 0.02
#: Decisions at which the planner must have taken a human as an opponent for its belief
#: to count in Table I's opponents-only accuracy (the paper's "opponents").
OPPONENT_DECISIONS = 2

Row = dict[str, str]
K = TypeVar("K")


@dataclass(frozen=True)
class Belief:
    """One human's final belief in one run: its true level and rationality, P(true k)."""

    planner: str
    k: int
    lam: float | None  # None where the runs CSV does not give it
    p_true: float
    scenario: str = ""
    vid: str = ""  # the human's SUMO id ('' where the runs CSV does not give it)
    observed: int = 0  # how many of the human's actions the ego observed
    opponent: int | None = None  # decisions it was an opponent (None: not in the runs CSV)

    @property
    def is_opponent(self) -> bool:
        """The planner took the human as an opponent at ``OPPONENT_DECISIONS`` or more
        decisions (False where the runs CSV does not say)."""
        return self.opponent is not None and self.opponent >= OPPONENT_DECISIONS

    @property
    def moved(self) -> bool:
        return abs(self.p_true - 0.5) >= STAY_PUT

    @property
    def accurate(self) -> bool:
        return self.p_true > 0.5


def beliefs(rows: Iterable[Row]) -> list[Belief]:
    """Every human's final belief of the ok belief rows (``human_k``, ``human_lambda``,
    ``p_true_k``, ``human_ids``, ``n_observed``, ``n_opponent``: ';'-joined per human; an
    empty ``human_lambda`` or ``n_opponent`` gives None, an empty ``human_ids`` or
    ``n_observed`` '' and 0)."""
    out = []
    for r in rows:
        if r.get("status") != "ok" or r.get("kind") != "belief":
            continue
        ks = r["human_k"].split(";")
        blank = ";" * (len(ks) - 1)
        lams = (r.get("human_lambda") or blank).split(";")
        vids = (r.get("human_ids") or blank).split(";")
        seen = (r.get("n_observed") or blank).split(";")
        opp = (r.get("n_opponent") or blank).split(";")
        ps = r["p_true_k"].split(";")
        scenario = r.get("scenario", "")
        out += [
            Belief(
                r["planner"],
                int(k),
                float(lam) if lam else None,
                float(p),
                scenario,
                vid,
                int(n or 0),
                int(o) if o else None,
            )
            for k, lam, p, vid, n, o in zip(ks, lams, ps, vids, seen, opp, strict=True)
        ]
    return out


def accuracy(bs: Sequence[Belief]) -> Estimate:
    """Share of ``bs`` with P(true k) > 0.5, with its Wilson interval."""
    return wilson(sum(b.accurate for b in bs), len(bs))


def counts_opponents(bs: Sequence[Belief]) -> bool:
    """Whether every belief of ``bs`` says at how many decisions it was an opponent."""
    return bool(bs) and all(b.opponent is not None for b in bs)


def opponents(bs: Sequence[Belief]) -> list[Belief]:
    """The beliefs of humans that were an opponent (``Belief.is_opponent``)."""
    return [b for b in bs if b.is_opponent]


@dataclass(frozen=True)
class StayPut:
    """A planner's beliefs split by whether they moved: the share that stayed put and
    the accuracy of each part."""

    beliefs: int
    share_stayed: float
    accuracy_stayed: Estimate
    accuracy_moved: Estimate


def stay_put(bs: Sequence[Belief]) -> StayPut:
    stayed = [b for b in bs if not b.moved]
    moved = [b for b in bs if b.moved]
    share = len(stayed) / len(bs) if bs else float("nan")
    return StayPut(len(bs), share, accuracy(stayed), accuracy(moved))


def group_by(bs: Iterable[Belief], key: Callable[[Belief], K]) -> dict[K, list[Belief]]:
    """``bs`` grouped by ``key``, in first-seen order."""
    groups: dict[K, list[Belief]] = defaultdict(list)
    for b in bs:
        groups[key(b)].append(b)
    return dict(groups)


#: Bin edges of P(k = 1) for the calibration table; the middle bin holds the prior.
CALIBRATION_EDGES = (0.0, 0.1, 0.3, 0.45, 0.55, 0.7, 0.9, 1.0)


@dataclass(frozen=True)
class CalibrationBin:
    """The beliefs whose final P(k = 1) fell in [lo, hi) ([lo, hi] for the last bin): their
    mean P(k = 1) and the share of them whose human truly was level 1."""

    lo: float
    hi: float
    beliefs: int
    mean_p1: float
    share_k1: Estimate


#: The levels a belief's P(k = 1) can be read from (P(true k) alone gives it for two).
TWO_LEVELS = (1, 2)


def p_level1(b: Belief) -> float:
    """P(k = 1) of a belief over the two levels {1, 2}."""
    if b.k not in TWO_LEVELS:
        raise ValueError(f"P(k = 1) needs levels 1 and 2 only, got a level-{b.k} human")
    return b.p_true if b.k == 1 else 1.0 - b.p_true


def calibration(
    bs: Sequence[Belief], edges: Sequence[float] = CALIBRATION_EDGES
) -> list[CalibrationBin]:
    """Reliability of the beliefs (two levels only): per bin of P(k = 1), the mean P(k = 1)
    against the share of level-1 humans. A calibrated belief matches the two, so a miss
    comes from too little evidence, not from evidence read wrongly."""
    bins: list[list[tuple[float, Belief]]] = [[] for _ in edges[1:]]
    for b in bs:
        p = p_level1(b)
        if edges[0] <= p <= edges[-1]:  # the last bin is closed: P = 1 falls in it
            bins[min(bisect_right(edges, p), len(edges) - 1) - 1].append((p, b))
    return [
        CalibrationBin(
            lo,
            hi,
            len(sub),
            sum(p for p, _ in sub) / len(sub) if sub else float("nan"),
            wilson(sum(b.k == 1 for _, b in sub), len(sub)),
        )
        for lo, hi, sub in zip(edges, edges[1:], bins, strict=False)
    ]
