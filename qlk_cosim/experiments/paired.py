"""Paired time-to-merge comparisons: a column against a reference on the same seeds.

Two planner columns of one sweep run the same seeds (same humans, same draws), so the
cost of a feature (the safety layer: ``qlk`` against ``qlk-nosafety``) is measured on
the seeds where both merged: the ratio of the mean times (column / reference) and the
mean paired difference (s) with its 95% t-interval. Runs that collided or timed out in
either column are left out of the pair (their counts are in the main table).

Leaving timeouts out favours the column that times out more: its hardest seeds drop
out of the pair. ``timeouts_at_limit=True`` keeps them, a timed-out run counting as the
episode limit (its ``max_time``, s), so that a seed one column merged and the other gave
up on weighs against the one that gave up; runs that collided are still left out.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from qlk_cosim.experiments.stats import Estimate, t_interval

Row = Mapping[str, str]

#: Label suffix of an ablation column; ``X`` is paired with ``X`` + this when both exist.
ABLATION_SUFFIX = "-nosafety"


@dataclass(frozen=True)
class Paired:
    """``column`` against ``reference`` in one scenario, over ``seeds`` both merged."""

    column: str
    reference: str
    seeds: int
    ratio: float  # mean time to merge of column / of reference (nan without seeds)
    diff: Estimate  # mean paired difference (s), column minus reference
    timeouts_at_limit: bool = False  # timed-out runs counted as max_time, not left out


def pairs(columns: Sequence[str], reference: str | None = None) -> list[tuple[str, str]]:
    """(column, reference) pairs: every other column against ``reference`` if given,
    else every ``X`` that has an ``X-nosafety`` column against it."""
    if reference is not None:
        if reference not in columns:
            raise ValueError(f"--paired: no column {reference!r} (columns: {', '.join(columns)})")
        return [(c, reference) for c in columns if c != reference]
    return [(c, c + ABLATION_SUFFIX) for c in columns if c + ABLATION_SUFFIX in columns]


def _merge_times(rows: Sequence[Row], timeouts_at_limit: bool) -> dict[tuple[str, str], float]:
    field = {"merge": "time_to_merge"} | ({"timeout": "max_time"} if timeouts_at_limit else {})
    return {
        (r["seed"], r.get("yielding", "")): float(r[field[r["outcome"]]])
        for r in rows
        if r["status"] == "ok" and r["outcome"] in field
    }


def paired(
    column: str,
    reference: str,
    rows: Sequence[Row],
    ref_rows: Sequence[Row],
    timeouts_at_limit: bool = False,
) -> Paired:
    """Compare the runs ``rows`` of ``column`` with ``ref_rows`` of ``reference``; with
    ``timeouts_at_limit`` a timed-out run counts as its episode limit (s)."""
    a = _merge_times(rows, timeouts_at_limit)
    b = _merge_times(ref_rows, timeouts_at_limit)
    common = sorted(set(a) & set(b))
    ta = [a[k] for k in common]
    tb = [b[k] for k in common]
    ratio = sum(ta) / sum(tb) if common and sum(tb) > 0 else float("nan")
    diff = t_interval([x - y for x, y in zip(ta, tb, strict=True)])
    return Paired(column, reference, len(common), ratio, diff, timeouts_at_limit)


def fmt_paired(p: Paired) -> str:
    """'1.13 x, +1.02 s [0.61, 1.43] (49 seeds)'; '-' without common seeds."""
    if p.seeds == 0:
        return "-"
    d = p.diff
    interval = "" if p.seeds < 2 else f" [{d.lo:+.2f}, {d.hi:+.2f}]"
    return f"{p.ratio:.3f} x, {d.value:+.2f} s{interval} ({p.seeds} seeds)"
