"""Table II: lane-changing performance per scenario and planner, with its safety,
paired-comparison and time-split ("Where the time goes") parts."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

from qlk_cosim.experiments.paired import Paired, fmt_paired
from qlk_cosim.experiments.records import write_rows
from qlk_cosim.experiments.report.files import TABLE2
from qlk_cosim.experiments.report.fmt import fmt_time, md_table, num, provenance, section
from qlk_cosim.experiments.report.lane_change import (
    PHASE_COLUMNS,
    PHASE_TITLES,
    Table,
    lane_change_table,
    metric_rows,
    safety_summary,
    speed_line,
    table_csv_rows,
)
from qlk_cosim.experiments.report.plots import plot_bars, plot_time_split
from qlk_cosim.experiments.report.rows import PLANNER_TITLES, Row


def paired_markdown(t: Table) -> list[str]:
    """The paired comparisons as a Markdown section ([] when there are none)."""
    cols = list(dict.fromkeys(c for _, c in t.paired))
    if not cols:
        return []
    refs = {c: t.paired[(t.scenarios[0], c)].reference for c in cols}
    header = ["Scenario", *[f"{PLANNER_TITLES.get(c, c)} vs {refs[c]}" for c in cols]]

    def body(group: dict[tuple[str, str], Paired]) -> list[list[str]]:
        return [[s] + [fmt_paired(group[(s, c)]) for c in cols] for s in t.scenarios]

    return [
        "Paired time to merge (the seeds on which both columns merged: ratio of the mean "
        "times, column / reference, and the mean difference in s with its 95% "
        "t-interval):",
        "",
        *md_table(header, body(t.paired)),
        "",
        "The same pairs with a timed-out run counted as the episode limit instead of left "
        "out (so a seed that one column merged and the other gave up on counts against the "
        "one that gave up; runs that collided are still left out):",
        "",
        *md_table(header, body(t.paired_at_limit)),
        "",
    ]


def paired_csv_rows(t: Table) -> list[dict[str, str]]:
    """One row per scenario x paired column x timeout treatment (``timeouts``: left_out
    or at_limit): reference, seeds, ratio, diff, lo, hi."""
    return [
        {
            "scenario": s,
            "column": c,
            "reference": p.reference,
            "timeouts": "at_limit" if p.timeouts_at_limit else "left_out",
            "seeds": str(p.seeds),
            "ratio": num(p.ratio),
            "diff_s": num(p.diff.value),
            "diff_lo": num(p.diff.lo),
            "diff_hi": num(p.diff.hi),
        }
        for group in (t.paired, t.paired_at_limit)
        for (s, c), p in group.items()
    ]


def table_markdown(t: Table, title: str) -> str:
    """Table II as Markdown: rows scenario x metric, columns planners."""
    header = ["Scenario", "Metric", *[PLANNER_TITLES.get(c, c) for c in t.columns]]
    body = metric_rows(t)
    lines = [f"# {title}", ""] + md_table(header, body) + [""]
    safety = [[s] + [safety_summary(t.cells[(s, c)]) for c in t.columns] for s in t.scenarios]
    lines += [
        "Minimum gap (m; min / 10th percentile / median over the runs without a collision; "
        "bumper to bumper to any vehicle the ego's body overlaps laterally) and safety-layer "
        "interventions per episode (mean; - where the runs CSV has no such column):",
        "",
        *md_table(header[:1] + header[2:], safety),
        "",
        *paired_markdown(t),
        *merge_effect_markdown(t),
        *time_split_markdown(t),
    ]
    runs = ", ".join(
        f"{c}: {sum(t.cells[(s, c)].runs for s in t.scenarios)}"
        + (f" (+{e} failed)" if (e := sum(t.cells[(s, c)].errors for s in t.scenarios)) else "")
        for c in t.columns
    )
    budgets = ", ".join(f"{c}: {b}" for c, b in t.budgets.items() if b) or "none"
    lines += [
        "Time to merge: mean over merged runs, 95% t-interval [lo, hi], n merged runs. "
        "Rates: share of runs, 95% Wilson interval [lo, hi] in %, (count/runs). "
        "Collision and timeout as in the paper's note (timeout: within 10 m of the stopped "
        "vehicle, 15 s standing, or the episode limit). Error runs are left out.",
        "",
        f"Runs per planner: {runs}. Planner budgets per decision: {budgets}.",
        *(["", t.budget_note] if t.budget_note else []),
        "",
        speed_line(t),
        "",
        *provenance(t.commits, t.hosts),
        "",
    ]
    return "\n".join(lines)


def merge_effect_markdown(t: Table) -> list[str]:
    """The ego's speed as it crosses into the target lane and the braking it forces on
    the human behind, per cell ([] when the runs CSV has neither column)."""
    if not any(c.merge_speed or c.forced_brake for c in t.cells.values()):
        return []

    def fmt(s: str, col: str) -> str:
        c = t.cells[(s, col)]
        v = "-" if c.merge_speed is None else fmt_time(c.merge_speed)
        b = "-" if c.forced_brake is None else f"{c.forced_brake[0]:.2f} / {c.forced_brake[1]:.2f}"
        if c.brake_split is not None:
            b += f" (signalling {c.brake_split[0]:.2f}, crossing {c.brake_split[1]:.2f})"
        r = "" if c.stream_ratio is None else f" ({100 * c.stream_ratio:.0f} % of the stream)"
        return f"{v}{r}; {b}"

    header = ["Scenario", *[PLANNER_TITLES.get(c, c) for c in t.columns]]
    body = [[s] + [fmt(s, c) for c in t.columns] for s in t.scenarios]
    return [
        "What a merge does to the stream: the ego's speed (m/s) as its centre crosses into "
        "the target lane (mean, 95% t-interval, n runs that crossed; in brackets the mean "
        "ratio to the target-lane humans' mean speed within 50 m of it then), and the hardest "
        "braking (m/s²) of the human following the ego while it signals or crosses (mean / "
        "max over the runs; the episode's run-on after the merge included; in brackets, in "
        "runs that record them, the means of that braking while the ego's body was still "
        "wholly in its own lane and once it overlapped the target lane):",
        "",
        *md_table(header, body),
        "",
    ]


def time_split_markdown(t: Table) -> list[str]:
    """'Where the time goes': per scenario and column, the mean s in each phase of the
    merged runs and the aborts per decision ([] when the runs CSV has no split)."""
    if all(t.cells[(s, c)].phases is None for s in t.scenarios for c in t.columns):
        return []
    lines = section(
        "Where the time goes",
        "Mean seconds of the merged runs in each phase until the merge (they add up to "
        "the mean time to merge): standing in the ego lane; moving in it short of the "
        "nudge; at the nudge (signalling, waiting); crossing toward the target lane; from "
        "a safety-layer abort until back at the nudge. Aborts: lane changes the safety "
        "layer aborted, per decision over all runs.",
    )
    header = ["Scenario", "Planner", *PHASE_TITLES, "to merge", "aborts / decision"]
    body = []
    for s in t.scenarios:
        for i, c in enumerate(t.columns):
            cl = t.cells[(s, c)]
            if cl.phases is None:
                body.append([s if i == 0 else "", PLANNER_TITLES.get(c, c)] + ["-"] * 7)
                continue
            times = [cl.phases[k] for k in PHASE_COLUMNS]
            body.append(
                [s if i == 0 else "", PLANNER_TITLES.get(c, c)]
                + [f"{x:.2f}" for x in times]
                + [f"{sum(times):.2f}", f"{cl.aborts_per_decision:.3f}"]
            )
    return lines + md_table(header, body) + [""]


def time_split_csv_rows(t: Table) -> list[dict[str, str]]:
    """The time split as tidy rows: scenario, planner column, each phase (s), aborts."""
    out = []
    for s in t.scenarios:
        for c in t.columns:
            cl = t.cells[(s, c)]
            if cl.phases is None:
                continue
            row = {"scenario": s, "planner": c}
            row |= {k: num(cl.phases[k]) for k in PHASE_COLUMNS}
            row["aborts_per_decision"] = num(cl.aborts_per_decision or math.nan)
            out.append(row)
    return out


def write_table2(
    rows: Sequence[Row], out: str | Path, stem: str = TABLE2.stem, reference: str | None = None
) -> list[Path]:
    """Write ``stem``.csv/.md/.png (Table II layout) into ``out``, ``stem``_paired.csv
    when there are paired comparisons (``lane_change_table``), and ``stem``_time_split
    .csv/.png when the runs have the time split; returns the paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t = lane_change_table(rows, reference)
    paths = [TABLE2.path(out, part, stem) for part in ("csv", "md", "png")]
    write_rows(paths[0], table_csv_rows(t))
    paths[1].write_text(table_markdown(t, "Table II: lane-changing performance"))
    plot_bars(t, paths[2], "Lane-changing performance")
    if t.paired:
        paths.append(TABLE2.path(out, "paired", stem))
        write_rows(paths[-1], paired_csv_rows(t))
    if split := time_split_csv_rows(t):
        paths.append(TABLE2.path(out, "time_split", stem))
        write_rows(paths[-1], split)
        paths.append(TABLE2.path(out, "time_split_png", stem))
        plot_time_split(t, paths[-1])
    return paths
