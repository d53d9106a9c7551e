"""Tables and plots from a runs CSV: Table II, the anytime curve, Table I.

Everything here is a function of the rows alone (no clock, no config), so the same
runs.csv always gives the same files. Rows are de-duplicated by ``run_id`` (the last
row wins); rows with ``status=error`` are counted and left out of the metrics.
Intervals are 95%: Student t for the mean time to merge over merged runs, Wilson for
rates and accuracies.

Modules: ``rows`` (reading and checking a runs CSV, labels), ``lane_change`` (the
metrics Table II and the anytime curve share), ``table2``, ``anytime``, ``table1`` (one
per report), ``fmt`` (numbers and Markdown), ``plots`` (the pictures) and ``files`` (the
name of every file a report writes, which the output checks read).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from qlk_cosim.experiments.report.anytime import write_anytime
from qlk_cosim.experiments.report.fmt import fmt_rate, fmt_time
from qlk_cosim.experiments.report.lane_change import (
    METRICS,
    PHASE_COLUMNS,
    PHASE_TITLES,
    Cell,
    Table,
    cell,
    lane_change_table,
    planner_speed,
    safety_summary,
    table_csv_rows,
)
from qlk_cosim.experiments.report.rows import (
    PLANNER_ORDER,
    PLANNER_TITLES,
    Row,
    budget_label,
    read_runs,
    scenario_labels,
)
from qlk_cosim.experiments.report.table1 import (
    READ_POINT,
    BeliefCell,
    belief_calibration_markdown,
    belief_calibration_rows,
    belief_cell,
    belief_human_markdown,
    belief_human_rows,
    belief_type_markdown,
    belief_type_rows,
    write_table1,
)
from qlk_cosim.experiments.report.table2 import (
    paired_csv_rows,
    paired_markdown,
    table_markdown,
    time_split_csv_rows,
    time_split_markdown,
    write_table2,
)

__all__ = [
    "METRICS",
    "PHASE_COLUMNS",
    "PHASE_TITLES",
    "PLANNER_ORDER",
    "PLANNER_TITLES",
    "READ_POINT",
    "BeliefCell",
    "Cell",
    "Row",
    "Table",
    "belief_calibration_markdown",
    "belief_calibration_rows",
    "belief_cell",
    "belief_human_markdown",
    "belief_human_rows",
    "belief_type_markdown",
    "belief_type_rows",
    "budget_label",
    "cell",
    "fmt_rate",
    "fmt_time",
    "lane_change_table",
    "paired_csv_rows",
    "paired_markdown",
    "planner_speed",
    "read_runs",
    "safety_summary",
    "scenario_labels",
    "table_csv_rows",
    "table_markdown",
    "time_split_csv_rows",
    "time_split_markdown",
    "write_anytime",
    "write_report",
    "write_table1",
    "write_table2",
]


def write_report(
    rows: Sequence[Row], out: str | Path, kind: str = "auto", reference: str | None = None
) -> list[Path]:
    """Dispatch: ``table1`` for belief runs, ``anytime`` or ``table2`` for lane-change runs
    (``reference``: the column Table II pairs every other with, ``lane_change_table``)."""
    if kind == "auto":
        kind = "table1" if any(r.get("kind") == "belief" for r in rows) else "table2"
    if kind == "table1":
        return write_table1(rows, out)
    if kind == "anytime":
        return write_anytime(rows, out)
    return write_table2(rows, out, reference=reference)
