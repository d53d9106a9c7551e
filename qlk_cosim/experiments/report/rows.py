"""Reading a runs CSV for the reports: rows by run id, their scenario, planner column
and budget labels, and the check that refuses a file the tables cannot be built from."""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Iterable, Sequence
from pathlib import Path

from planner.outcome import Outcome
from qlk_cosim.experiments.runsfile import read_rows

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


def read_runs(path: str | Path) -> list[Row]:
    """Rows of a runs CSV, one per run_id (the last one wins), in file order.

    A row with the wrong number of fields raises ValueError naming its line.
    """
    rows = read_rows(path)
    last = {r["run_id"]: r for r in rows}
    return list(last.values())


def is_true(x: str) -> bool:
    return x.strip().lower() in ("true", "1", "yes")


def budget_label(r: Row) -> str:
    """A row's budget per decision: '86000 rollouts', '1 s wall clock' or '' for a
    planner without a budget. A rollout count is never shown as seconds: what it stood
    for is ``python_engine_note``'s."""
    if r.get("budget_rollouts"):
        return f"{r['budget_rollouts']} rollouts"
    if r.get("budget_seconds"):
        return f"{float(r['budget_seconds']):g} s wall clock"
    return ""


#: Rollouts per second of the Python search engine on the measuring machine: the rate at
#: which the configs' ``equivalent_seconds`` (the runs CSV's ``budget_t``) were set.
PYTHON_ENGINE_RATE = 86_000


def python_engine_note(rows: Iterable[Row]) -> str:
    """The sentence a table needs when its rollout budgets carry a T (``budget_t``): that
    T is the Python engine's, not the seconds these runs took ('' without one)."""
    pairs = sorted(
        {
            (int(r["budget_rollouts"]), float(r["budget_t"]))
            for r in rows
            if r.get("budget_rollouts") and r.get("budget_t")
        }
    )
    if not pairs:
        return ""
    said = ", ".join(f"{n} rollouts = T {t:g} s" for n, t in pairs)
    return (
        f"Budgets are rollouts per decision. The protocol's T ({said}) is the time the "
        f"Python search engine took for them on the measuring machine (about "
        f"{PYTHON_ENGINE_RATE:,} rollouts/s); the compiled engine, the default, runs about "
        "9.6 M rollouts/s there (results/rate/README.md). The seconds per decision these "
        "runs took are the planner's measured time."
    )


def budget_key(r: Row) -> tuple[float, float]:
    t = float(r["budget_t"]) if r.get("budget_t") else math.inf
    n = float(r["budget_rollouts"]) if r.get("budget_rollouts") else math.inf
    return (t, n)


def scenario_title(n_humans: int) -> str:
    return f"{n_humans} other vehicle" + ("" if n_humans == 1 else "s")


def scenario_key(r: Row) -> str:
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
        names.setdefault(scenario_key(r), (int(r["n_humans"]), r.get("scenario") or ""))
    if len({n for n, _ in names.values()}) == len(names):
        return {k: (n, "") for k, (n, _) in names.items()}
    stems = [stem for _, stem in names.values()]
    return {k: (n, stem if stems.count(stem) == 1 else k) for k, (n, stem) in names.items()}


def planner_rank(label: str) -> tuple[int, str]:
    return (PLANNER_ORDER.index(label) if label in PLANNER_ORDER else len(PLANNER_ORDER), label)


def planner_columns(rows: Sequence[Row]) -> dict[str, list[Row]]:
    """Rows by table column: the planner label, plus the budget if a planner has several."""
    budgets: dict[str, set[str]] = defaultdict(set)
    for r in rows:
        budgets[r["planner"]].add(budget_label(r))
    cols: dict[str, list[Row]] = defaultdict(list)
    for r in rows:
        p = r["planner"]
        cols[p if len(budgets[p]) == 1 else f"{p} @ {budget_label(r)}"].append(r)
    return cols


def distinct(rows: Iterable[Row], key: str) -> tuple[str, ...]:
    return tuple(sorted({r.get(key, "") for r in rows} - {""}))


#: Columns of a runs CSV that the tables read as numbers (empty cells allowed).
NUMERIC_COLUMNS = (
    "seed",
    "n_humans",
    "budget_seconds",
    "budget_rollouts",
    "budget_t",
    "max_time",
    "run_on",
    "time_to_merge",
    "merge_speed",
    "human_brake_max",
    "human_brake_signal",
    "human_brake_cross",
    "stream_speed",
    "merged_at",
    "collision_at",
    "min_gap",
    "interventions",
    "decisions",
    "mean_rollouts",
    "mean_planner_time",
    "sim_time",
)
#: The outcomes a row may have (a row of a failed run, status error, has none).
OUTCOMES = tuple(o.value for o in Outcome)


def _check_row(r: Row) -> tuple[str, str, str] | None:
    """(column, cell, what it should be) of the first cell of ``r`` the tables cannot
    read, else None: a numeric column that is not a number, an outcome other than
    ``OUTCOMES`` ('' only with status error), a merged run without a finite time."""
    for c in NUMERIC_COLUMNS:
        cell = r.get(c) or ""
        if cell == "":
            continue
        try:
            float(cell)
        except ValueError:
            return c, cell, "a number"
    outcome = r.get("outcome") or ""
    if outcome not in OUTCOMES and (outcome or r.get("status") == "ok"):
        return "outcome", outcome, f"one of {', '.join(OUTCOMES)}"
    ttm = r.get("time_to_merge") or ""
    if outcome == Outcome.MERGE and not (ttm and math.isfinite(float(ttm))):
        return "time_to_merge", ttm, "a finite number of seconds (the run merged)"
    return None


#: Spec columns a runs CSV written before they existed lacks (``run_on``: such runs went
#: on for 0 s after the merge); such a file is still reported.
LATER_SPEC_COLUMNS = frozenset({"run_on"})


def check_runs_rows(path: Path, rows: list[Row]) -> None:
    """ValueError naming the file (and row, run id and column) unless ``rows`` are a
    runs CSV's that the tables can read: the spec columns present, the numeric columns
    numbers, each outcome known and each merged run's time to merge finite."""
    from qlk_cosim.experiments.runs import SPEC_COLUMNS

    if not rows:
        return
    missing = [c for c in SPEC_COLUMNS if c not in rows[0] and c not in LATER_SPEC_COLUMNS]
    if missing:
        raise ValueError(
            f"{path}: not a runs CSV of sweep, anytime or belief (no column "
            f"{', '.join(missing[:3])}{'...' if len(missing) > 3 else ''}); rows of "
            "`run --csv` and traces cannot be reported"
        )
    for i, r in enumerate(rows, start=1):
        if bad := _check_row(r):
            c, cell, should = bad
            raise ValueError(
                f"{path}: row {i} (run_id {r['run_id']}), column {c!r}: {cell!r} is not {should}"
            )
