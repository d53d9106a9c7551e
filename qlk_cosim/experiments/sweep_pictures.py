"""Pictures of a sweep's episodes: the first N runs of each cell and every failed run.

With a sweep's ``plots: N`` (or ``--plots N``), the worker runner is an
:class:`EpisodePlots`: it runs the spec like ``runs.execute`` with the trace recorded
and, for a run among the first N of its cell (scenario x planner label x budget, in
the sweep's order: by seed) or one that collided or timed out, writes
``<folder>/<run_id>.csv`` (its trace) and ``<folder>/<run_id>.png`` (its picture).
The runs CSV rows are the same as without plots; a picture that fails to draw is a
warning on stderr, never an error row. With plots off the sweep uses ``execute`` and
records no trace.

A sweep never overwrites a file it did not write (:func:`foreign_picture`, checked before
any run): ``<run_id>.csv`` / ``.png`` in the folder count as this sweep's when its runs
file has a row of that run (a resume skips it: nothing is redrawn unless the run is done
again on purpose), or when the CSV is a trace of that very run (its ``run_id`` column
names it: a run whose row an interrupt cut off) and the picture is the one beside it;
a symbolic link never does.
"""

from __future__ import annotations

import csv
import io
import sys
from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from planner.outcome import FAILURES
from qlk_cosim.experiments.records import write_rows
from qlk_cosim.experiments.runs import RunSpec, execute
from qlk_cosim.sim.episode import RunResult


def cell_key(spec: RunSpec) -> tuple[Any, ...]:
    """The table cell of a run: scenario, planner label, budget."""
    return (spec.scenario_file, spec.label, spec.budget_seconds, spec.budget_rollouts)


def first_per_cell(specs: Sequence[RunSpec], n: int) -> frozenset[str]:
    """Run ids of the first ``n`` specs of each cell, in the order given."""
    taken: dict[tuple[Any, ...], int] = defaultdict(int)
    ids = set()
    for s in specs:
        key = cell_key(s)
        if taken[key] < n:
            taken[key] += 1
            ids.add(s.run_id)
    return frozenset(ids)


def budget_label(spec: RunSpec) -> str:
    """The budget of a run for a picture's title ("" when the planner takes none)."""
    return "" if spec.budget is None else spec.budget.label()


@dataclass(frozen=True)
class EpisodePlots:
    """A picklable sweep runner that also saves traces and pictures (see module doc)."""

    folder: str
    first: frozenset[str]

    def __call__(self, spec: RunSpec) -> dict[str, Any]:
        return execute(spec, sink=self.save)

    def wanted(self, spec: RunSpec, outcome: str) -> bool:
        return spec.run_id in self.first or outcome in FAILURES

    def save(self, spec: RunSpec, result: RunResult) -> None:
        """Write the trace and picture of the run if it is wanted."""
        if not self.wanted(spec, result.episode.outcome):
            return
        from qlk_cosim.plots.episode import save_episode_plot, trace_from_rows

        base = Path(self.folder) / spec.run_id
        try:
            rows = result.trace_rows(budget=budget_label(spec), run_id=spec.run_id)
            write_rows(base.with_suffix(".csv"), rows)
            save_episode_plot(trace_from_rows(rows, str(base.with_suffix(".csv"))), f"{base}.png")
        except Exception as exc:  # a picture never costs the run its row
            print(f"qlk-cosim: warning: {spec.run_id}: no picture ({exc})", file=sys.stderr)


def plots_folder(runs_path: str | Path) -> Path:
    """Where a sweep's pictures go: ``plots/`` next to its runs CSV."""
    return Path(runs_path).parent / "plots"


def recorded_ids(runs: Path) -> set[str]:
    """Run ids of the rows of the runs file ``runs`` (none when it is missing or not
    a runs file; a torn or bad line is skipped: its run is done again)."""
    try:
        text = runs.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return set()
    reader = csv.reader(io.StringIO(text, newline=""))
    ids: set[str] = set()
    try:
        header = next(reader, [])
        if "run_id" not in header:
            return ids
        i = header.index("run_id")
        ids.update(rec[i] for rec in reader if len(rec) == len(header))
    except csv.Error:
        pass
    return ids


def traced_run(path: Path) -> str | None:
    """The ``run_id`` of the trace CSV at ``path`` (its first row's; None: not a
    sweep's trace, unreadable, or a symbolic link)."""
    if path.is_symlink():
        return None
    try:
        with path.open(newline="", encoding="utf-8") as f:
            row = next(csv.DictReader(f), None)
    except (OSError, UnicodeDecodeError, csv.Error):
        return None
    return None if row is None else row.get("run_id")


def foreign_picture(folder: Path, run_ids: Iterable[str], runs: Path) -> tuple[Path, str] | None:
    """The first file of ``folder`` that a picture of one of ``run_ids`` would
    overwrite and that this sweep (runs file ``runs``) did not write (see module doc),
    with its run id; None when there is none."""
    if not folder.is_dir():
        return None
    done = recorded_ids(runs)
    for rid in run_ids:
        if rid in done:
            continue
        trace, image = folder / f"{rid}.csv", folder / f"{rid}.png"
        ours = traced_run(trace) == rid
        for p in (trace, image):
            if (p.exists() or p.is_symlink()) and (p.is_symlink() or not ours):
                return p, rid
    return None
