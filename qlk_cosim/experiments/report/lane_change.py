"""The metrics of lane-change runs that Table II and the anytime curve show: one
:class:`Cell` per scenario and planner column, gathered in a :class:`Table`."""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

from qlk_cosim.experiments.paired import Paired, paired, pairs
from qlk_cosim.experiments.report.fmt import fmt_rate, fmt_time, num
from qlk_cosim.experiments.report.rows import (
    Row,
    budget_key,
    budget_label,
    distinct,
    is_true,
    planner_columns,
    planner_rank,
    python_engine_note,
    scenario_key,
    scenario_labels,
    scenario_title,
)
from qlk_cosim.experiments.stats import Estimate, t_interval, wilson
from qlk_cosim.sim.metrics import Phase

METRICS = (
    ("time_to_merge_s", "time to merge (s)"),
    ("collision_rate", "collision rate"),
    ("timeout_rate", "timeout rate"),
)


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
    #: The ego's speed (m/s) as it crossed into the target lane, over the ok runs that
    #: crossed, and the hardest braking (m/s^2) it forced on the human following it:
    #: mean and max over the ok runs; None in runs CSVs without the columns (issue 33).
    merge_speed: Estimate | None = None
    forced_brake: tuple[float, float] | None = None
    #: That braking's mean while the ego signalled (its body wholly in its own lane) and
    #: once its body overlapped the target lane, over the ok runs; None without the
    #: columns (runs written before them).
    brake_split: tuple[float, float] | None = None
    #: The mean over the runs that crossed beside humans of the ego's crossing speed over
    #: the target lane's mean speed near it (``stream_speed``); None without the column.
    stream_ratio: float | None = None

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
    gaps = sorted(float(r["min_gap"]) for r in ok if not is_true(r["collision"]) and r["min_gap"])
    iv = [float(r["interventions"]) for r in ok if r.get("interventions", "") != ""]
    phases, per_decision = _time_split(ok)
    speeds = [float(r["merge_speed"]) for r in ok if r.get("merge_speed", "") != ""]
    brakes = [float(r["human_brake_max"]) for r in ok if r.get("human_brake_max", "") != ""]
    split = [
        (float(r["human_brake_signal"]), float(r["human_brake_cross"]))
        for r in ok
        if r.get("human_brake_signal", "") != "" and r.get("human_brake_cross", "") != ""
    ]
    ratios = [
        float(r["merge_speed"]) / float(r["stream_speed"])
        for r in ok
        if r.get("merge_speed", "") != "" and r.get("stream_speed", "") not in ("", "0", "0.0")
    ]
    return Cell(
        runs=n,
        errors=len(rows) - n,
        time_to_merge=t_interval(ttm, floor=0.0),
        collision=wilson(sum(is_true(r["collision"]) for r in ok), n),
        timeout=wilson(sum(is_true(r["timeout"]) for r in ok), n),
        min_gaps=tuple(gaps),
        interventions=sum(iv) / len(iv) if iv else None,
        phases=phases,
        aborts_per_decision=per_decision,
        merge_speed=t_interval(speeds, floor=0.0) if speeds else None,
        forced_brake=(sum(brakes) / len(brakes), max(brakes)) if brakes else None,
        brake_split=(
            (sum(s for s, _ in split) / len(split), sum(c for _, c in split) / len(split))
            if split
            else None
        ),
        stream_ratio=sum(ratios) / len(ratios) if ratios else None,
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
    #: What the rollout budgets' T stood for (``rows.python_engine_note``; '' if none).
    budget_note: str = ""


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
        n, name = labels[scenario_key(r)]
        title = scenario_title(n) + (f" ({name})" if name else "")
        by_sc[title].append(r)
        n_of[title] = (n, name)
    scenarios = tuple(sorted(by_sc, key=lambda s: n_of[s]))
    cols = planner_columns(rows)

    def col_key(c: str) -> tuple:
        first = cols[c][0]
        return (planner_rank(first["planner"]), budget_key(first))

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
    commits, hosts = distinct(rows, "commit"), distinct(rows, "host")
    note = python_engine_note(rows)
    return Table(
        scenarios, columns, cells, commits, hosts, budgets, speed, pair_cells, at_limit, note
    )


def speed_line(t: Table) -> str:
    parts = []
    for c in t.columns:
        rps, spd = t.speed[c]
        if not math.isnan(spd):
            rate = "" if math.isnan(rps) or rps == 0 else f"{rps:,.0f} rollouts/s, "
            parts.append(f"{c}: {rate}{spd:.3g} s/decision")
    return "Measured planner speed (pooled over decisions): " + "; ".join(parts) + "."


def fmt_metric(key: str, e: Estimate) -> str:
    return fmt_time(e) if key == "time_to_merge_s" else fmt_rate(e)


def metric_rows(t: Table) -> list[list[str]]:
    """Markdown cells of the metrics: per scenario (named on its first line) and metric,
    the metric's name and each column's formatted estimate."""
    body = []
    for s in t.scenarios:
        for i, (key, name) in enumerate(METRICS):
            body.append(
                [s if i == 0 else "", name]
                + [fmt_metric(key, t.cells[(s, c)].metric(key)) for c in t.columns]
            )
    return body


def table_csv_rows(t: Table) -> list[dict[str, str]]:
    """The paper's layout: one row per scenario x metric; per column value, lo, hi, n."""
    out = []
    for s in t.scenarios:
        for key, _ in METRICS:
            row = {"scenario": s, "metric": key}
            for c in t.columns:
                e = t.cells[(s, c)].metric(key)
                row.update(
                    {c: num(e.value), f"{c}_lo": num(e.lo), f"{c}_hi": num(e.hi)}
                    | {f"{c}_n": str(e.n)}
                )
            out.append(row)
    return out
