"""Replay rows of a runs CSV: rebuild each row's run spec, run it again, compare.

A row names everything that defines its run (the spec columns), so it can be run
again exactly as the sweep ran it (``runs.execute``) and its outcome columns checked
against what the file holds. :func:`spec_from_row` rebuilds the :class:`RunSpec` and
checks that its ``run_id`` is the row's (a spec that hashes to another id is not the
row's run); :func:`differences` lists the outcome columns that differ. Timing columns
(wall clock, SUMO's share, the planner's seconds) and provenance are not compared.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from planner.budget import Budget
from qlk_cosim.experiments.runs import (
    BELIEF_COLUMNS,
    KINDS,
    RESULT_COLUMNS,
    RunSpec,
)
from qlk_cosim.experiments.runsfile import RunsFileError, read_rows
from qlk_cosim.experiments.sweep_config import freeze

#: Columns that are measured time, not outcome (they differ run to run) or name the SUMO
#: interface used (a sumo-gui replay runs through traci; its outcome is the same).
NOT_COMPARED = frozenset({"backend", "wall_time", "sumo_time", "mean_planner_time"})
#: Outcome columns compared, in the runs CSV's order.
COMPARED: tuple[str, ...] = (
    "status",
    "error",
    *(c for c in RESULT_COLUMNS if c not in NOT_COMPARED),
    *BELIEF_COLUMNS,
)
_WHERE = re.compile(r" \(at [^()]*:\d+\)$")


class ReplayError(ValueError):
    """A row that cannot be found or rebuilt; the message names the file and the field."""


def find_rows(path: Path, wanted: Sequence[str]) -> list[dict[str, str]]:
    """The rows of the runs CSV at ``path`` whose ``run_id`` is, or starts with, each of
    ``wanted`` (a unique prefix of 4 or more characters); the last row of an id repeated.

    ReplayError naming the file for a missing file, a file that is not a runs CSV, an id
    no row has, or a prefix that several ids share.
    """
    rows = load_rows(path)
    by_id: dict[str, dict[str, str]] = {}
    for row in rows:
        by_id[row["run_id"]] = row
    out = []
    for want in wanted:
        if len(want) < 4:
            raise ReplayError(f"{path}: run id {want!r}: give 4 or more of its characters")
        hits = [i for i in by_id if i.startswith(want)]
        if not hits:
            raise ReplayError(f"{path}: no row has run_id {want!r} ({len(by_id)} runs in it)")
        if len(hits) > 1:
            shown = ", ".join(sorted(hits)[:5])
            raise ReplayError(f"{path}: run id {want!r} fits {len(hits)} rows ({shown}, ...)")
        out.append(by_id[hits[0]])
    return out


def load_rows(path: Path) -> list[dict[str, str]]:
    """Every row of the runs CSV at ``path``; ReplayError if it is missing or no runs CSV."""
    if not path.is_file():
        raise ReplayError(f"{path}: no such runs file")
    try:
        rows = read_rows(path)
    except RunsFileError as exc:
        raise ReplayError(str(exc)) from exc
    if rows and "run_id" not in rows[0]:
        raise ReplayError(f"{path}: not a runs CSV (no column run_id)")
    return rows


def _number(text: str, path: Path, run_id: str, field: str) -> int | float:
    """A CSV cell written as str(int) or str(float), back as that type."""
    try:
        return int(text) if re.fullmatch(r"-?\d+", text) else float(text)
    except ValueError:
        raise ReplayError(f"{path}: run {run_id}: {field}: not a number: {text!r}") from None


def _budgets(row: Mapping[str, str], num: Any) -> list[Budget | None]:
    """The budgets the row's three budget cells can stand for (the id tells which)."""
    sec = num("budget_seconds") if row.get("budget_seconds") else None
    rol = num("budget_rollouts") if row.get("budget_rollouts") else None
    t = num("budget_t") if row.get("budget_t") else None
    if sec is None and rol is None:
        return [None]
    out: list[Budget | None] = [Budget(seconds=sec, rollouts=None if rol is None else int(rol))]
    if rol is not None and t is not None:
        out.insert(0, Budget(seconds=sec, rollouts=int(rol), equivalent_seconds=t))
    return out


def spec_from_row(row: Mapping[str, str], path: Path) -> RunSpec:
    """The RunSpec of ``row`` (a row of the runs CSV at ``path``), checked to hash to its
    ``run_id``; ReplayError naming the field that cannot be read or, if no spec fits, the
    id."""
    run_id = row.get("run_id", "")

    def num(field: str) -> Any:
        return _number(row.get(field, ""), path, run_id, field)

    kind = row.get("kind", "")
    if kind not in KINDS:
        raise ReplayError(f"{path}: run {run_id}: kind: must be one of {KINDS}, got {kind!r}")
    try:
        kwargs = freeze(json.loads(row.get("planner_kwargs") or "{}"))
    except json.JSONDecodeError as exc:
        raise ReplayError(f"{path}: run {run_id}: planner_kwargs: not JSON ({exc})") from None
    if not isinstance(kwargs, dict):
        raise ReplayError(f"{path}: run {run_id}: planner_kwargs: not a mapping: {kwargs!r}")
    if row.get("yielding") not in ("True", "False"):
        raise ReplayError(
            f"{path}: run {run_id}: yielding: not True/False: {row.get('yielding')!r}"
        )
    ks: tuple[int, ...] = ()
    lams: tuple[float, ...] = ()
    if kind == "belief":
        try:
            ks = tuple(int(x) for x in row.get("human_k", "").split(";") if x)
            lams = tuple(float(x) for x in row.get("human_lambda", "").split(";") if x)
        except ValueError:
            raise ReplayError(f"{path}: run {run_id}: human_k / human_lambda unreadable") from None
    run_on = num("run_on") if row.get("run_on") else 0.0
    for budget in _budgets(row, num):
        spec = RunSpec(
            kind=kind,  # checked against KINDS above
            scenario_file=row.get("scenario_file", ""),
            n_humans=int(num("n_humans")),
            label=row.get("planner", ""),
            registry_name=row.get("planner_name", ""),
            planner_kwargs=tuple(sorted(kwargs.items())),
            seed=int(num("seed")),
            yielding=row["yielding"] == "True",
            budget=budget,
            max_time=num("max_time"),
            human_k=ks,
            human_lambda=lams,
            run_on=run_on,
        )
        if spec.run_id == run_id:
            return spec
    raise ReplayError(
        f"{path}: run {run_id}: its spec columns do not hash to its run_id (edited by hand, "
        "or a value the CSV does not keep exactly); it cannot be replayed as it was run"
    )


def _cell(v: Any) -> str:
    """A value as the runs CSV writes it."""
    return "" if v is None else str(v)


def _outcome(col: str, text: str) -> str:
    return _WHERE.sub("", text) if col == "error" else text


@dataclass(frozen=True)
class Difference:
    """One outcome column whose replayed value differs from the recorded one."""

    column: str
    recorded: str
    replayed: str


def differences(
    recorded: Mapping[str, str], replayed: Mapping[str, Any]
) -> tuple[list[Difference], list[str]]:
    """(outcome columns that differ, columns the row does not record).

    A column the recorded row leaves empty while the replay, with the same status and
    outcome, fills it was added to the runs format after the row was written (e.g.
    ``human_brake_signal``; a widened file holds it empty): not recorded, not a
    difference. Error messages are compared without the source line they end with.
    """
    same_end = all(recorded.get(c, "") == _cell(replayed.get(c)) for c in ("status", "outcome"))
    diff, unrecorded = [], []
    for col in COMPARED:
        if col in BELIEF_COLUMNS and recorded.get("kind") != "belief":
            continue
        old = _outcome(col, recorded.get(col, ""))
        new = _outcome(col, _cell(replayed.get(col)))
        if old == new:
            continue
        if old == "" and same_end:
            unrecorded.append(col)
            continue
        diff.append(Difference(col, old, new))
    return diff, unrecorded


def describe(row: Mapping[str, str]) -> str:
    """One line naming a row's run: scenario, planner, seed, yielding, budget, commit."""
    kw = row.get("planner_kwargs") or "{}"
    budget = (
        f"{row['budget_rollouts']} rollouts"
        if row.get("budget_rollouts")
        else f"{row['budget_seconds']} s"
        if row.get("budget_seconds")
        else "no budget"
    )
    who = row.get("planner", "")
    if row.get("planner_name") != who or kw != "{}":
        who += f" ({row.get('planner_name', '')}" + ("" if kw == "{}" else f" {kw}") + ")"
    ks = (
        f", k {row['human_k']}, lambda {row['human_lambda']}" if row.get("kind") == "belief" else ""
    )
    return (
        f"{row.get('run_id', '')}: {row.get('scenario', '')} {who}, seed {row.get('seed', '')}, "
        f"yielding {row.get('yielding', '')}{ks}, {budget}; made at {row.get('commit') or '?'}"
    )
