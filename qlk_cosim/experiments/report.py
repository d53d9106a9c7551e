"""Tables and plots from a runs CSV: Table II, the anytime curve, Table I.

Everything here is a function of the rows alone (no clock, no config), so the same
runs.csv always gives the same files. Rows are de-duplicated by ``run_id`` (the last
row wins); rows with ``status=error`` are counted and left out of the metrics.
Intervals are 95%: Student t for the mean time to merge over merged runs, Wilson for
rates and accuracies.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from qlk_cosim.experiments import belief_accuracy as bs
from qlk_cosim.experiments.paired import Paired, fmt_paired, paired, pairs
from qlk_cosim.experiments.records import write_rows
from qlk_cosim.experiments.runsfile import read_rows
from qlk_cosim.experiments.stats import Estimate, t_interval, wilson
from qlk_cosim.sim.metrics import Phase

Row = dict[str, str]
PLANNER_ORDER = (
    "qlk",
    "qlk-noig",
    "qlk-nosafety",
    "qlk-noig-nosafety",
    "nnmpc",
    "cv-mpc",
    "sumo-lc",
)
PLANNER_TITLES = {
    "qlk": "ours, info gain (qlk)",
    "qlk-noig": "ours, no info gain (qlk-noig)",
    "qlk-nosafety": "ours, safety off (qlk-nosafety)",
    "qlk-noig-nosafety": "ours, no info gain, safety off (qlk-noig-nosafety)",
    "nnmpc": "NNMPC, RNN-guided MPC (nnmpc)",
    "cv-mpc": "MPC, constant-velocity prediction (cv-mpc)",
    "sumo-lc": "SUMO lane-change model (sumo-lc)",
}
METRICS = (
    ("time_to_merge_s", "time to merge (s)"),
    ("collision_rate", "collision rate"),
    ("timeout_rate", "timeout rate"),
)


# ---------------------------------------------------------------- reading
def read_runs(path: str | Path) -> list[Row]:
    """Rows of a runs CSV, one per run_id (the last one wins), in file order.

    A row with the wrong number of fields raises ValueError naming its line.
    """
    rows = read_rows(path)
    last = {r["run_id"]: r for r in rows}
    return list(last.values())


def _true(x: str) -> bool:
    return x.strip().lower() in ("true", "1", "yes")


def budget_label(r: Row) -> str:
    """'200000 rollouts (≈1 s)', '1 s' or '' for a planner without a budget."""
    t = f"{float(r['budget_t']):g} s" if r.get("budget_t") else ""
    if r.get("budget_rollouts"):
        return f"{r['budget_rollouts']} rollouts" + (f" (≈{t})" if t else "")
    if r.get("budget_seconds"):
        return f"{float(r['budget_seconds']):g} s"
    return ""


def _budget_key(r: Row) -> tuple[float, float]:
    t = float(r["budget_t"]) if r.get("budget_t") else math.inf
    n = float(r["budget_rollouts"]) if r.get("budget_rollouts") else math.inf
    return (t, n)


def _scenario_title(n_humans: int) -> str:
    return f"{n_humans} other vehicle" + ("" if n_humans == 1 else "s")


def _scenario_key(r: Row) -> str:
    """What identifies a row's scenario: its file, else its name, else its number of humans."""
    return r.get("scenario_file") or r.get("scenario") or f"{r['n_humans']} humans"


def scenario_labels(rows: Iterable[Row]) -> dict[str, tuple[int, str]]:
    """Scenario key -> (number of humans, name to show with the count).

    The name is '' for every scenario when no two share a number of humans (the paper's
    Table II: 1, 2, 6 vehicles), else every scenario's name (its file if two files share
    a name), so that different scenarios with the same count get different cells and no
    cell of a mixed table goes by its count alone.
    """
    names: dict[str, tuple[int, str]] = {}
    for r in rows:
        names.setdefault(_scenario_key(r), (int(r["n_humans"]), r.get("scenario") or ""))
    if len({n for n, _ in names.values()}) == len(names):
        return {k: (n, "") for k, (n, _) in names.items()}
    stems = [stem for _, stem in names.values()]
    return {k: (n, stem if stems.count(stem) == 1 else k) for k, (n, stem) in names.items()}


def _planner_rank(label: str) -> tuple[int, str]:
    return (PLANNER_ORDER.index(label) if label in PLANNER_ORDER else len(PLANNER_ORDER), label)


# ---------------------------------------------------------------- lane-change metrics
@dataclass(frozen=True)
class Cell:
    """Table II metrics of one group of runs."""

    runs: int
    errors: int
    time_to_merge: Estimate
    collision: Estimate
    timeout: Estimate
    #: min_gap (m) of every ok run that did not collide, sorted (issue 9).
    min_gaps: tuple[float, ...] = ()
    #: Safety-layer interventions per episode (mean over ok runs); None in runs CSVs
    #: written before the column existed.
    interventions: float | None = None
    #: Mean s per phase (``sim.metrics.Phase``) over the merged ok runs (it sums to the
    #: mean time to merge), and lane changes aborted per decision over all ok runs;
    #: None in runs CSVs written before the columns existed (issue 25).
    phases: dict[str, float] | None = None
    aborts_per_decision: float | None = None

    def metric(self, key: str) -> Estimate:
        return {
            "time_to_merge_s": self.time_to_merge,
            "collision_rate": self.collision,
            "timeout_rate": self.timeout,
        }[key]


def cell(rows: Sequence[Row]) -> Cell:
    ok = [r for r in rows if r["status"] == "ok"]
    ttm = [float(r["time_to_merge"]) for r in ok if r["outcome"] == "merge"]
    n = len(ok)
    gaps = sorted(float(r["min_gap"]) for r in ok if not _true(r["collision"]) and r["min_gap"])
    iv = [float(r["interventions"]) for r in ok if r.get("interventions", "") != ""]
    phases, per_decision = _time_split(ok)
    return Cell(
        runs=n,
        errors=len(rows) - n,
        time_to_merge=t_interval(ttm, floor=0.0),
        collision=wilson(sum(_true(r["collision"]) for r in ok), n),
        timeout=wilson(sum(_true(r["timeout"]) for r in ok), n),
        min_gaps=tuple(gaps),
        interventions=sum(iv) / len(iv) if iv else None,
        phases=phases,
        aborts_per_decision=per_decision,
    )


#: The runs CSV's columns of the time split, in Phase order.
PHASE_COLUMNS = tuple(f"t_{p}" for p in Phase)
PHASE_TITLES = ("standing", "in lane", "at the nudge", "crossing", "after an abort")


def _time_split(ok: Sequence[Row]) -> tuple[dict[str, float] | None, float | None]:
    """Mean s per phase over the merged runs of ``ok``, and aborts per decision."""
    have = [r for r in ok if all(r.get(c, "") != "" for c in (*PHASE_COLUMNS, "aborts"))]
    if not have:
        return None, None
    merged = [r for r in have if r["outcome"] == "merge"]
    phases = {
        c: sum(float(r[c]) for r in merged) / len(merged) if merged else math.nan
        for c in PHASE_COLUMNS
    }
    decisions = sum(float(r["decisions"] or 0) for r in have)
    aborts = sum(float(r["aborts"]) for r in have)
    return phases, aborts / decisions if decisions > 0 else math.nan


def _quantile(xs: Sequence[float], q: float) -> float:
    """The q-quantile (0..1) of sorted ``xs`` by linear interpolation (nan if empty)."""
    if not xs:
        return math.nan
    i = q * (len(xs) - 1)
    lo = int(math.floor(i))
    hi = min(lo + 1, len(xs) - 1)
    return xs[lo] + (xs[hi] - xs[lo]) * (i - lo)


def safety_summary(c: Cell) -> str:
    """Minimum gaps (m: min / 10th percentile / median over runs without a collision) and
    interventions per episode, for the safety table."""
    g = c.min_gaps
    if not g:
        gaps = "-"
    else:
        q = [_quantile(g, x) for x in (0.0, 0.1, 0.5)]
        gaps = " / ".join("inf" if math.isinf(v) else f"{v:.2f}" for v in q)
    iv = "-" if c.interventions is None else f"{c.interventions:.2f}"
    return f"{gaps}; {iv}"


def _columns(rows: Sequence[Row]) -> dict[str, list[Row]]:
    """Rows by table column: the planner label, plus the budget if a planner has several."""
    budgets: dict[str, set[str]] = defaultdict(set)
    for r in rows:
        budgets[r["planner"]].add(budget_label(r))
    cols: dict[str, list[Row]] = defaultdict(list)
    for r in rows:
        p = r["planner"]
        cols[p if len(budgets[p]) == 1 else f"{p} @ {budget_label(r)}"].append(r)
    return cols


@dataclass(frozen=True)
class Table:
    """Cells by (scenario title, column); scenarios and columns in display order."""

    scenarios: tuple[str, ...]
    columns: tuple[str, ...]
    cells: dict[tuple[str, str], Cell]
    commits: tuple[str, ...]
    hosts: tuple[str, ...]
    budgets: dict[str, str]
    speed: dict[str, tuple[float, float]]  # column -> (rollouts/s, mean s per decision)
    #: Paired time-to-merge comparisons by (scenario, column) (``qlk_cosim.experiments.paired``).
    paired: dict[tuple[str, str], Paired] = field(default_factory=dict)
    #: The same pairs with timed-out runs counted as the episode limit.
    paired_at_limit: dict[tuple[str, str], Paired] = field(default_factory=dict)


def planner_speed(rows: Iterable[Row]) -> tuple[float, float]:
    """Pooled over decisions of ok runs: (rollouts per second of search, s per decision)."""
    n = t = r = 0.0
    for row in rows:
        if row["status"] != "ok" or not row.get("decisions"):
            continue
        d = float(row["decisions"])
        n += d
        t += d * float(row["mean_planner_time"] or 0)
        r += d * float(row["mean_rollouts"] or 0)
    return (r / t if t > 0 else math.nan, t / n if n > 0 else math.nan)


def lane_change_table(rows: Sequence[Row], reference: str | None = None) -> Table:
    """Table II: group by scenario (ordered by number of humans) and planner column.

    Paired comparisons (``qlk_cosim.experiments.paired.pairs``): every column against ``reference``
    if given, else each column against its ``-nosafety`` ablation where there is one.
    """
    rows = [r for r in rows if r.get("kind", "lane-change") == "lane-change"]
    if not rows:
        raise ValueError("no lane-change runs in the CSV")
    by_sc: dict[str, list[Row]] = defaultdict(list)
    n_of: dict[str, tuple[int, str]] = {}
    labels = scenario_labels(rows)
    for r in rows:
        n, name = labels[_scenario_key(r)]
        title = _scenario_title(n) + (f" ({name})" if name else "")
        by_sc[title].append(r)
        n_of[title] = (n, name)
    scenarios = tuple(sorted(by_sc, key=lambda s: n_of[s]))
    cols = _columns(rows)

    def col_key(c: str) -> tuple:
        first = cols[c][0]
        return (_planner_rank(first["planner"]), _budget_key(first))

    columns = tuple(sorted(cols, key=col_key))
    cells = {}
    groups: dict[tuple[str, str], list[Row]] = {}
    for c in columns:
        ids = {r["run_id"] for r in cols[c]}
        for s in scenarios:
            groups[(s, c)] = [r for r in by_sc[s] if r["run_id"] in ids]
            cells[(s, c)] = cell(groups[(s, c)])
    pair_cells, at_limit = (
        {
            (s, c): paired(c, ref, groups[(s, c)], groups[(s, ref)], timeouts_at_limit=lim)
            for c, ref in pairs(columns, reference)
            for s in scenarios
        }
        for lim in (False, True)
    )
    budgets = {c: budget_label(cols[c][0]) for c in columns}
    speed = {c: planner_speed(cols[c]) for c in columns}
    commits, hosts = _distinct(rows, "commit"), _distinct(rows, "host")
    return Table(scenarios, columns, cells, commits, hosts, budgets, speed, pair_cells, at_limit)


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
        *_md_table(header, body(t.paired)),
        "",
        "The same pairs with a timed-out run counted as the episode limit instead of left "
        "out (so a seed that one column merged and the other gave up on counts against the "
        "one that gave up; runs that collided are still left out):",
        "",
        *_md_table(header, body(t.paired_at_limit)),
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
            "ratio": _num(p.ratio),
            "diff_s": _num(p.diff.value),
            "diff_lo": _num(p.diff.lo),
            "diff_hi": _num(p.diff.hi),
        }
        for group in (t.paired, t.paired_at_limit)
        for (s, c), p in group.items()
    ]


def _speed_line(t: Table) -> str:
    parts = []
    for c in t.columns:
        rps, spd = t.speed[c]
        if not math.isnan(spd):
            rate = "" if math.isnan(rps) or rps == 0 else f"{rps:,.0f} rollouts/s, "
            parts.append(f"{c}: {rate}{spd:.3g} s/decision")
    return "Measured planner speed (pooled over decisions): " + "; ".join(parts) + "."


def _distinct(rows: Iterable[Row], key: str) -> tuple[str, ...]:
    return tuple(sorted({r.get(key, "") for r in rows} - {""}))


def _num(x: float, digits: int = 4) -> str:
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


def _fmt_metric(key: str, e: Estimate) -> str:
    return fmt_time(e) if key == "time_to_merge_s" else fmt_rate(e)


def table_csv_rows(t: Table) -> list[dict[str, str]]:
    """The paper's layout: one row per scenario x metric; per column value, lo, hi, n."""
    out = []
    for s in t.scenarios:
        for key, _ in METRICS:
            row = {"scenario": s, "metric": key}
            for c in t.columns:
                e = t.cells[(s, c)].metric(key)
                row.update(
                    {c: _num(e.value), f"{c}_lo": _num(e.lo), f"{c}_hi": _num(e.hi)}
                    | {f"{c}_n": str(e.n)}
                )
            out.append(row)
    return out


def _md_table(header: Sequence[str], rows: Iterable[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return lines


def _provenance(commits: Sequence[str], hosts: Sequence[str]) -> list[str]:
    return [
        f"Runs from commit(s) {', '.join(commits) or '?'} on host(s) {', '.join(hosts) or '?'}.",
    ]


def table_markdown(t: Table, title: str) -> str:
    """Table II as Markdown: rows scenario x metric, columns planners."""
    header = ["Scenario", "Metric", *[PLANNER_TITLES.get(c, c) for c in t.columns]]
    body = []
    for s in t.scenarios:
        for i, (key, name) in enumerate(METRICS):
            body.append(
                [s if i == 0 else "", name]
                + [_fmt_metric(key, t.cells[(s, c)].metric(key)) for c in t.columns]
            )
    lines = [f"# {title}", ""] + _md_table(header, body) + [""]
    safety = [[s] + [safety_summary(t.cells[(s, c)]) for c in t.columns] for s in t.scenarios]
    lines += [
        "Minimum gap (m; min / 10th percentile / median over the runs without a collision; "
        "bumper to bumper to any vehicle the ego's body overlaps laterally) and safety-layer "
        "interventions per episode (mean; - where the runs CSV has no such column):",
        "",
        *_md_table(header[:1] + header[2:], safety),
        "",
        *paired_markdown(t),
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
        f"Runs per planner: {runs}. Planner budgets: {budgets}.",
        "",
        _speed_line(t),
        "",
        *_provenance(t.commits, t.hosts),
        "",
    ]
    return "\n".join(lines)


def time_split_markdown(t: Table) -> list[str]:
    """'Where the time goes': per scenario and column, the mean s in each phase of the
    merged runs and the aborts per decision ([] when the runs CSV has no split)."""
    if all(t.cells[(s, c)].phases is None for s in t.scenarios for c in t.columns):
        return []
    lines = _section(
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
    return lines + _md_table(header, body) + [""]


def time_split_csv_rows(t: Table) -> list[dict[str, str]]:
    """The time split as tidy rows: scenario, planner column, each phase (s), aborts."""
    out = []
    for s in t.scenarios:
        for c in t.columns:
            cl = t.cells[(s, c)]
            if cl.phases is None:
                continue
            row = {"scenario": s, "planner": c}
            row |= {k: _num(cl.phases[k]) for k in PHASE_COLUMNS}
            row["aborts_per_decision"] = _num(cl.aborts_per_decision or math.nan)
            out.append(row)
    return out


def _plot_bars(t: Table, path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(METRICS), figsize=(4.2 * len(METRICS), 3.6))
    width = 0.8 / max(1, len(t.columns))
    for ax, (key, name) in zip(axes, METRICS, strict=True):
        for j, c in enumerate(t.columns):
            es = [t.cells[(s, c)].metric(key) for s in t.scenarios]
            scale = 1.0 if key == "time_to_merge_s" else 100.0
            vals = [0.0 if math.isnan(e.value) else scale * e.value for e in es]
            err = [  # >= 0: a rounding error must not make matplotlib refuse the bars
                [0.0 if math.isnan(e.lo) else max(0.0, scale * (e.value - e.lo)) for e in es],
                [0.0 if math.isnan(e.hi) else max(0.0, scale * (e.hi - e.value)) for e in es],
            ]
            xs = [i + (j - (len(t.columns) - 1) / 2) * width for i in range(len(t.scenarios))]
            ax.bar(xs, vals, width, yerr=err, capsize=3, label=c)
        ax.set_xticks(range(len(t.scenarios)), t.scenarios, fontsize=8)
        ax.set_ylabel(name if key == "time_to_merge_s" else f"{name} (%)")
        ax.set_title(name)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"{title} (95% CI)")
    fig.tight_layout()
    fig.savefig(path, dpi=120, metadata={"Software": None})
    plt.close(fig)


def _plot_time_split(t: Table, path: Path) -> None:
    """'Where the time goes' as a picture: per scenario, one stacked bar per planner
    column (mean s of the merged runs in each phase; columns without a split are left
    out)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(t.scenarios)
    fig, axes = plt.subplots(1, n, figsize=(4.6 * n, 0.45 * len(t.columns) + 2.0), squeeze=False)
    for ax, s in zip(axes[0], t.scenarios, strict=True):
        cols = [c for c in t.columns if t.cells[(s, c)].phases is not None]
        left = [0.0] * len(cols)
        for k, name in zip(PHASE_COLUMNS, PHASE_TITLES, strict=True):
            widths = [t.cells[(s, c)].phases[k] for c in cols]  # type: ignore[index]
            ax.barh(range(len(cols)), widths, left=left, label=name)
            left = [a + b for a, b in zip(left, widths, strict=True)]
        ax.set_yticks(range(len(cols)), cols, fontsize=8)
        ax.invert_yaxis()
        ax.set_xlabel("mean time until the merge (s)")
        ax.set_title(s, fontsize=10)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8)
    fig.suptitle("Where the time goes (merged runs)")
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    fig.savefig(path, dpi=120, metadata={"Software": None})
    plt.close(fig)


def write_table2(
    rows: Sequence[Row], out: str | Path, stem: str = "table2", reference: str | None = None
) -> list[Path]:
    """Write ``stem``.csv/.md/.png (Table II layout) into ``out``, ``stem``_paired.csv
    when there are paired comparisons (``lane_change_table``), and ``stem``_time_split
    .csv/.png when the runs have the time split; returns the paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t = lane_change_table(rows, reference)
    paths = [out / f"{stem}.csv", out / f"{stem}.md", out / f"{stem}.png"]
    write_rows(paths[0], table_csv_rows(t))
    paths[1].write_text(table_markdown(t, "Table II: lane-changing performance"))
    _plot_bars(t, paths[2], "Lane-changing performance")
    if t.paired:
        paths.append(out / f"{stem}_paired.csv")
        write_rows(paths[-1], paired_csv_rows(t))
    if split := time_split_csv_rows(t):
        paths.append(out / f"{stem}_time_split.csv")
        write_rows(paths[-1], split)
        paths.append(out / f"{stem}_time_split.png")
        _plot_time_split(t, paths[-1])
    return paths


# ---------------------------------------------------------------- anytime curve
def write_anytime(rows: Sequence[Row], out: str | Path, stem: str = "anytime") -> list[Path]:
    """Metrics against the planner budget: ``stem``.csv/.md/.png in ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t = lane_change_table(rows)
    paths = [out / f"{stem}.csv", out / f"{stem}.md", out / f"{stem}.png"]
    write_rows(paths[0], table_csv_rows(t))
    header = ["Scenario", "Metric", *[t.budgets[c] or c for c in t.columns]]
    body = []
    for s in t.scenarios:
        for i, (key, name) in enumerate(METRICS):
            body.append(
                [s if i == 0 else "", name]
                + [_fmt_metric(key, t.cells[(s, c)].metric(key)) for c in t.columns]
            )
    planners = sorted({r["planner"] for r in rows}, key=_planner_rank)
    lines = [f"# Anytime curve: {', '.join(planners)} against the planner budget", ""]
    lines += _md_table(header, body)
    lines += ["", "Columns: planner budget per decision (rollout counts; ≈ T on the machine "]
    lines[-1] += "that measured the equivalence, see results/README.md). Intervals as in Table II."
    lines += ["", _speed_line(t)]
    lines += ["", *_provenance(t.commits, t.hosts), ""]
    paths[1].write_text("\n".join(lines))
    _plot_curve(t, rows, paths[2])
    return paths


def _plot_curve(t: Table, rows: Sequence[Row], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = _columns(rows)
    xs = []
    for c in t.columns:
        r = cols[c][0]
        x = r.get("budget_t") or r.get("budget_seconds") or r.get("budget_rollouts") or "nan"
        xs.append(float(x))
    unit = "T (s, or its rollout equivalent)" if any(r.get("budget_t") for r in rows) else ""
    fig, axes = plt.subplots(1, len(METRICS), figsize=(4.2 * len(METRICS), 3.6))
    for ax, (key, name) in zip(axes, METRICS, strict=True):
        scale = 1.0 if key == "time_to_merge_s" else 100.0
        for s in t.scenarios:
            es = [t.cells[(s, c)].metric(key) for c in t.columns]
            ys = [scale * e.value for e in es]
            err = [  # >= 0: a rounding error must not make matplotlib refuse the bars
                [0.0 if math.isnan(e.lo) else max(0.0, scale * (e.value - e.lo)) for e in es],
                [0.0 if math.isnan(e.hi) else max(0.0, scale * (e.hi - e.value)) for e in es],
            ]
            ax.errorbar(xs, ys, yerr=err, marker="o", capsize=3, label=s)
        ax.set_xscale("log")
        ax.set_xlabel(unit or "budget")
        ax.set_ylabel(name if key == "time_to_merge_s" else f"{name} (%)")
        ax.set_title(name)
    axes[0].legend(fontsize=7)
    fig.suptitle("Anytime curve (95% CI)")
    fig.tight_layout()
    fig.savefig(path, dpi=120, metadata={"Software": None})
    plt.close(fig)


# ---------------------------------------------------------------- Table I
READ_POINT = (
    "Accuracy is read once per run, at the end of the episode (merge, collision or "
    "timeout), from the ego's belief after its last decision: a human's belief is "
    "accurate if it gives P(k = true k) > 0.5 (the uniform prior, 0.5, is not). Every "
    "human of the scenario counts (each is an opponent at some point of the interaction), "
    "so a two-opponent run adds two beliefs; the average over k combinations equals the "
    "pooled share because every combination has the same number of runs. 'observed' is "
    "the mean number of the human's actions the ego observed (the human was in the "
    "planner's 40 m window at two consecutive decisions); 'moved' is the mean |P(true k) "
    "− 0.5|. The Wilson interval treats beliefs as independent."
)


@dataclass(frozen=True)
class BeliefCell:
    accuracy: Estimate
    mean_p_true: float
    mean_observed: float
    share_observed: float
    mean_moved: float


def belief_cell(rows: Sequence[Row]) -> BeliefCell:
    items = bs.beliefs(rows)
    n = len(items)
    if n == 0:
        return BeliefCell(wilson(0, 0), math.nan, math.nan, math.nan, math.nan)
    return BeliefCell(
        accuracy=bs.accuracy(items),
        mean_p_true=sum(b.p_true for b in items) / n,
        mean_observed=sum(b.observed for b in items) / n,
        share_observed=sum(b.observed > 0 for b in items) / n,
        mean_moved=sum(abs(b.p_true - 0.5) for b in items) / n,
    )


def _t_label(r: Row) -> str:
    if r.get("budget_t"):
        return f"{float(r['budget_t']):g}"
    return budget_label(r)


def _opponents_title(n: tuple[int, str], names: dict[int, str]) -> str:
    """'One', 'Two', ... plus the scenario name when two scenarios share the count."""
    return names.get(n[0], str(n[0])) + (f" ({n[1]})" if n[1] else "")


def write_table1(rows: Sequence[Row], out: str | Path, stem: str = "table1") -> list[Path]:
    """Table I (belief accuracy): ``stem``.csv (per k combination), ``stem``.md,
    ``stem``_types.csv (per planner and true (k, lambda), ``belief_type_rows``) and
    ``stem``_humans.csv (per planner, scenario and human, ``belief_human_rows``) and, where
    every human is of level 1 or 2, ``stem``_calibration.csv (``belief_calibration_rows``)."""
    rows = [r for r in rows if r.get("kind") == "belief"]
    if not rows:
        raise ValueError("no belief runs in the CSV")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    groups: dict[tuple[tuple[int, str], str, str], list[Row]] = defaultdict(list)
    budget_of: dict[str, tuple[float, float]] = {}
    labels = scenario_labels(rows)
    for r in rows:
        groups[(labels[_scenario_key(r)], _t_label(r), r["planner"])].append(r)
        budget_of[_t_label(r)] = _budget_key(r)
    opps = sorted({g[0] for g in groups})
    ts = sorted({g[1] for g in groups}, key=lambda t: budget_of[t])
    planners = sorted({g[2] for g in groups}, key=_planner_rank)
    detail: list[dict[str, Any]] = []
    for (n, t, p), rs in sorted(
        groups.items(), key=lambda kv: (kv[0][0], budget_of[kv[0][1]], _planner_rank(kv[0][2]))
    ):
        combos = sorted({r["human_k"] for r in rs})
        for combo in [*combos, "all"]:
            sub = rs if combo == "all" else [r for r in rs if r["human_k"] == combo]
            c = belief_cell(sub)
            detail.append(
                {
                    "opponents": n[0] if not n[1] else f"{n[0]} ({n[1]})",
                    "T_s": t,
                    "planner": p,
                    "true_k": combo,
                    "runs": sum(r["status"] == "ok" for r in sub),
                    "errors": sum(r["status"] != "ok" for r in sub),
                    "beliefs": c.accuracy.n,
                    "accuracy": _num(c.accuracy.value),
                    "accuracy_lo": _num(c.accuracy.lo),
                    "accuracy_hi": _num(c.accuracy.hi),
                    "mean_p_true_k": _num(c.mean_p_true),
                    "mean_observed": _num(c.mean_observed, 2),
                    "share_observed": _num(c.share_observed),
                    "mean_moved": _num(c.mean_moved),
                }
            )
    paths = [out / f"{stem}.csv", out / f"{stem}.md"]
    write_rows(paths[0], detail)
    names = {1: "One", 2: "Two"}
    main_rows = []
    for n in opps:
        for i, t in enumerate(ts):
            cells = [belief_cell(groups.get((n, t, p), [])) for p in planners]
            main_rows.append(
                [_opponents_title(n, names) if i == 0 else "", t]
                + [fmt_rate(c.accuracy) for c in cells]
            )
    header = ["# Opponents", "T (s)", *[PLANNER_TITLES.get(p, p) for p in planners]]
    lines = ["# Table I: belief accuracy", ""] + _md_table(header, main_rows)
    lines += ["", READ_POINT, "", "## Per k combination", ""]
    drows = [
        [
            str(d["opponents"]),
            d["T_s"],
            d["planner"],
            d["true_k"].replace(";", ","),
            d["accuracy"],
            d["mean_p_true_k"],
            d["mean_observed"],
            d["share_observed"],
            d["mean_moved"],
            str(d["beliefs"]),
        ]
        for d in detail
    ]
    dheader = ["opp.", "T (s)", "planner", "true k", "accuracy", "mean P(true k)"]
    dheader += ["observed", "share observed", "moved", "beliefs"]
    lines += _md_table(dheader, drows)
    type_rows = belief_type_rows(rows)
    human_rows = belief_human_rows(rows)
    paths += [out / f"{stem}_types.csv", out / f"{stem}_humans.csv"]
    write_rows(paths[2], type_rows)
    write_rows(paths[3], human_rows)
    lines += ["", *belief_type_markdown(type_rows), "", *belief_human_markdown(human_rows)]
    calibration_rows = belief_calibration_rows(rows)
    if calibration_rows:
        paths.append(out / f"{stem}_calibration.csv")
        write_rows(paths[4], calibration_rows)
        lines += ["", *belief_calibration_markdown(calibration_rows)]
    by_label = {budget_label(r): _budget_key(r) for r in rows}
    budgets = sorted(by_label, key=lambda b: by_label[b])
    lines += ["", f"Budgets: {'; '.join(budgets)}."]
    lines += ["", *_provenance(_distinct(rows, "commit"), _distinct(rows, "host")), ""]
    paths[1].write_text("\n".join(lines))
    return paths


def belief_type_rows(rows: Sequence[Row]) -> list[dict[str, str]]:
    """Per planner, pooled over opponents and budgets: every belief ('all'), then each
    true (k, lambda); the accuracy, the share that stayed put (``belief_stats``) and the
    accuracy of the beliefs that stayed put and of those that moved."""
    out = []
    groups = bs.group_by(bs.beliefs(rows), lambda b: b.planner)
    for planner in sorted(groups, key=_planner_rank):
        items = groups[planner]
        kinds = sorted(
            {(b.k, b.lam) for b in items}, key=lambda t: (t[0], math.inf if t[1] is None else t[1])
        )
        for key in [None, *kinds]:
            sub = items if key is None else [b for b in items if (b.k, b.lam) == key]
            acc = bs.accuracy(sub)
            sp = bs.stay_put(sub)
            out.append(
                {
                    "planner": planner,
                    "true_k": "all" if key is None else str(key[0]),
                    "lambda": "all" if key is None else "" if key[1] is None else f"{key[1]:g}",
                    "beliefs": str(len(sub)),
                    "accuracy": _num(acc.value),
                    "share_stayed": _num(sp.share_stayed),
                    "accuracy_stayed": _num(sp.accuracy_stayed.value),
                    "accuracy_moved": _num(sp.accuracy_moved.value),
                }
            )
    return out


def belief_human_rows(rows: Sequence[Row]) -> list[dict[str, str]]:
    """Per planner, scenario and human id (pooled over k, lambda and budgets): accuracy
    and the share of beliefs that stayed put. Where a human starts decides whether the
    ego can influence it at all, which no search changes."""
    groups = bs.group_by(bs.beliefs(rows), lambda b: (b.planner, b.scenario, b.vid))
    out = []
    for key in sorted(groups, key=lambda t: (_planner_rank(t[0]), t[1], t[2])):
        sub = groups[key]
        acc = bs.accuracy(sub)
        out.append(
            {
                "planner": key[0],
                "scenario": key[1],
                "human": key[2],
                "beliefs": str(len(sub)),
                "accuracy": _num(acc.value),
                "accuracy_lo": _num(acc.lo),
                "accuracy_hi": _num(acc.hi),
                "share_stayed": _num(bs.stay_put(sub).share_stayed),
            }
        )
    return out


def belief_calibration_rows(rows: Sequence[Row]) -> list[dict[str, str]]:
    """Per planner and bin of the final P(k = 1) (``belief_stats.calibration``, pooled over
    opponents and budgets): the mean P(k = 1) and the share of level-1 humans with its
    Wilson interval. Empty unless every human is of level 1 or 2."""
    items = bs.beliefs(rows)
    if not items or any(b.k not in bs.TWO_LEVELS for b in items):
        return []
    groups = bs.group_by(items, lambda b: b.planner)
    return [
        {
            "planner": planner,
            "p_k1_lo": f"{c.lo:g}",
            "p_k1_hi": f"{c.hi:g}",
            "beliefs": str(c.beliefs),
            "mean_p_k1": _num(c.mean_p1),
            "share_k1": _num(c.share_k1.value),
            "share_k1_lo": _num(c.share_k1.lo),
            "share_k1_hi": _num(c.share_k1.hi),
        }
        for planner in sorted(groups, key=_planner_rank)
        for c in bs.calibration(groups[planner])
    ]


def _section(title: str, text: str) -> list[str]:
    """A markdown section's heading and its explaining paragraph."""
    return [f"## {title}", "", text, ""]


def belief_calibration_markdown(calibration_rows: Sequence[dict[str, str]]) -> list[str]:
    """The '## Calibration' section of Table I from ``belief_calibration_rows``."""
    lines = _section(
        "Calibration of the beliefs",
        "Pooled over opponents and budgets: the beliefs binned by their final P(k = 1), "
        "against the share of them whose human truly was level 1 (95% Wilson interval). "
        "Where the two agree the beliefs are calibrated: a belief that ends near 0.5 "
        "had too little evidence, not evidence read the wrong way.",
    )
    header = ["planner", "P(k = 1)", "beliefs", "mean P(k = 1)", "share level 1"]
    top = f"{bs.CALIBRATION_EDGES[-1]:g}"
    body = [
        [d["planner"], f"[{d['p_k1_lo']}, {d['p_k1_hi']}" + ("]" if d["p_k1_hi"] == top else ")")]
        + [d["beliefs"], d["mean_p_k1"] or "-"]
        + [f"{d['share_k1']} [{d['share_k1_lo']}, {d['share_k1_hi']}]" if d["share_k1"] else "-"]
        for d in calibration_rows
    ]
    return lines + _md_table(header, body)


def belief_type_markdown(type_rows: Sequence[dict[str, str]]) -> list[str]:
    """The '## Beliefs that stayed put' section of Table I from ``belief_type_rows``."""
    lines = _section(
        "Beliefs that stayed put, and the true (k, λ) behind the misses",
        f"Pooled over opponents and budgets. A belief stayed put if it ended within "
        f"{bs.STAY_PUT:g} of the prior (|P(true k) − 0.5| < {bs.STAY_PUT:g}): the human "
        "acted only where the levels' policies agree, so its 'accuracy' says only which "
        "way a small drift went. Accuracy as above; '-' where a part is empty or the runs "
        "CSV gives no λ.",
    )
    header = ["planner", "true k", "λ", "beliefs", "accuracy", "stayed put"]
    header += ["accuracy (stayed)", "accuracy (moved)"]
    body = [
        [d["planner"], d["true_k"], d["lambda"], d["beliefs"], d["accuracy"]]
        + [d["share_stayed"], d["accuracy_stayed"], d["accuracy_moved"]]
        for d in type_rows
    ]
    return lines + _md_table(header, [[c or "-" for c in r] for r in body])


def belief_human_markdown(human_rows: Sequence[dict[str, str]]) -> list[str]:
    """The '## Per human' section of Table I from ``belief_human_rows``."""
    lines = _section(
        "Per human of each scenario",
        "Pooled over k, λ and budgets: each human's accuracy (95% Wilson interval) and the "
        "share of its beliefs that stayed put. A human that starts beside or just behind "
        "the standing ego can pass it before the ego signals; its belief then cannot move, "
        "whoever drives.",
    )
    header = ["planner", "scenario", "human", "beliefs", "accuracy", "stayed put"]
    body = [
        [d["planner"], d["scenario"] or "-", d["human"] or "-", d["beliefs"]]
        + [f"{d['accuracy']} [{d['accuracy_lo']}, {d['accuracy_hi']}]", d["share_stayed"]]
        for d in human_rows
    ]
    return lines + _md_table(header, body)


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
