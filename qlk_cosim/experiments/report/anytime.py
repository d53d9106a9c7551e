"""The anytime curve: Table II's metrics against the planner budget."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from qlk_cosim.experiments.records import write_rows
from qlk_cosim.experiments.report.files import ANYTIME
from qlk_cosim.experiments.report.fmt import md_table, provenance
from qlk_cosim.experiments.report.lane_change import (
    lane_change_table,
    metric_rows,
    speed_line,
    table_csv_rows,
)
from qlk_cosim.experiments.report.plots import plot_curve
from qlk_cosim.experiments.report.rows import Row, planner_rank


def write_anytime(rows: Sequence[Row], out: str | Path, stem: str = ANYTIME.stem) -> list[Path]:
    """Metrics against the planner budget: ``stem``.csv/.md/.png in ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t = lane_change_table(rows)
    paths = [ANYTIME.path(out, part, stem) for part in ("csv", "md", "png")]
    write_rows(paths[0], table_csv_rows(t))
    header = ["Scenario", "Metric", *[t.budgets[c] or c for c in t.columns]]
    body = metric_rows(t)
    planners = sorted({r["planner"] for r in rows}, key=planner_rank)
    lines = [f"# Anytime curve: {', '.join(planners)} against the planner budget", ""]
    lines += md_table(header, body)
    lines += ["", "Columns: planner budget per decision (rollout counts, or seconds of wall "]
    lines[-1] += "clock). Intervals as in Table II."
    lines += ["", t.budget_note] if t.budget_note else []
    lines += ["", speed_line(t)]
    lines += ["", *provenance(t.commits, t.hosts), ""]
    paths[1].write_text("\n".join(lines))
    plot_curve(t, rows, paths[2])
    return paths
