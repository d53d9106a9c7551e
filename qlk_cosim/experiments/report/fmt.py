"""Numbers and Markdown for the reports: CSV cells, intervals, tables, sections."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

from qlk_cosim.experiments.stats import Estimate


def num(x: float, digits: int = 4) -> str:
    return "" if math.isnan(x) else f"{round(x, digits):g}"


def fmt_time(e: Estimate) -> str:
    if e.n == 0:
        return "– (no merge)"
    if e.n == 1:
        return f"{e.value:.2f} (n=1)"
    return f"{e.value:.2f} [{e.lo:.2f}, {e.hi:.2f}] (n={e.n})"


def fmt_rate(e: Estimate) -> str:
    if e.n == 0:
        return "–"
    k = round(e.value * e.n)
    return f"{100 * e.value:.0f}% [{100 * e.lo:.1f}, {100 * e.hi:.1f}] ({k}/{e.n})"


def md_table(header: Sequence[str], rows: Iterable[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return lines


def provenance(commits: Sequence[str], hosts: Sequence[str]) -> list[str]:
    return [
        f"Runs from commit(s) {', '.join(commits) or '?'} on host(s) {', '.join(hosts) or '?'}.",
    ]


def section(title: str, text: str) -> list[str]:
    """A markdown section's heading and its explaining paragraph."""
    return [f"## {title}", "", text, ""]
