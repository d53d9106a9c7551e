"""One run of a sweep: its spec, its stable id, its CSV row, and the worker that runs it.

A :class:`RunSpec` is everything that defines a run (scenario, planner and kwargs,
budget, seed, yielding, episode limit, ql-k humans); ``run_id`` hashes it, so the
same spec always has the same id and a resumed sweep can skip it. A spec made from a
validated config carries its loaded :class:`Scenario` (``RunSpec.scenario``, in this
process: a pickled spec drops it); ``execute`` loads the file only for a spec without one,
once, and hands the Scenario to everything after. ``execute`` never raises for a
failing run: it returns a row with ``status=error`` and the message.
"""

from __future__ import annotations

import hashlib
import json
import platform
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from planner.agent import QlkPlanner
from planner.budget import Budget
from qlk_cosim.experiments.inputs import files_digest, inputs_digest
from qlk_cosim.experiments.provenance import code_commit
from qlk_cosim.sim.episode import EpisodeConfig, RunResult, run
from qlk_cosim.sim.geometry import grid_config_for
from qlk_cosim.sim.gui_view import GuiOptions
from qlk_cosim.sim.metrics import Phase
from qlk_cosim.sim.planners import Planner, make_planner
from qlk_cosim.sim.qlk_humans import BeliefRecorder, QlkHumans, qlk_drivers
from qlk_cosim.sim.scenario import Scenario, load_scenario

#: A lane-change run (Table II) or a belief run (Table I: ql-k humans of given k, lambda).
RunKind = Literal["lane-change", "belief"]
KINDS: tuple[RunKind, ...] = ("lane-change", "belief")


@dataclass(frozen=True)
class RunSpec:
    """The full config of one run (s, m/s); ``human_k``/``human_lambda`` for belief runs."""

    kind: RunKind
    scenario_file: str
    n_humans: int
    label: str  # the planner's column label in tables (CSV column "planner")
    registry_name: str  # the planner's name for make_planner (CSV column "planner_name")
    planner_kwargs: tuple[tuple[str, Any], ...]
    seed: int
    yielding: bool
    budget: Budget | None  # None: the planner takes no search budget
    max_time: float
    human_k: tuple[int, ...] = ()
    human_lambda: tuple[float, ...] = ()
    #: s the episode runs on after the merge (the braking it forces is measured then)
    run_on: float = 0.0
    #: ``scenario_file`` loaded (a config loads each file once while validating); None:
    #: ``execute`` loads it. Not part of the id, equality or hash, and not pickled.
    scenario: Scenario | None = field(default=None, compare=False, repr=False)

    def resolve_scenario(self) -> Scenario:
        """The Scenario the spec carries, else ``scenario_file`` loaded (ScenarioError)."""
        return self.scenario if self.scenario is not None else load_scenario(self.scenario_file)

    def __getstate__(self) -> dict[str, Any]:
        """The pickled spec (sent to a pool worker or a Dask machine) drops the loaded
        scenario: its paths are this machine's, so the worker loads ``scenario_file`` in
        its own working directory, once, in ``execute``."""
        return {**self.__dict__, "scenario": None}

    @property
    def budget_seconds(self) -> float | None:
        return None if self.budget is None else self.budget.seconds

    @property
    def budget_rollouts(self) -> int | None:
        return None if self.budget is None else self.budget.rollouts

    @property
    def budget_t(self) -> float | None:
        """The nominal T (s): seconds, or what a rollout count stands for."""
        return None if self.budget is None else self.budget.t

    def id_fields(self) -> dict[str, Any]:
        """What ``run_id`` hashes: the spec under the runs CSV's column names (so the ids
        of every committed runs file stay what they were when it was written)."""
        return {
            "kind": self.kind,
            "scenario_file": self.scenario_file,
            "n_humans": self.n_humans,
            "planner": self.label,
            "planner_name": self.registry_name,
            "planner_kwargs": self.planner_kwargs,
            "seed": self.seed,
            "yielding": self.yielding,
            "budget_seconds": self.budget_seconds,
            "budget_rollouts": self.budget_rollouts,
            "budget_t": self.budget_t,
            "max_time": self.max_time,
            "human_k": self.human_k,
            "human_lambda": self.human_lambda,
            # only when set, so every id made before run_on existed stays what it was
            **({"run_on": self.run_on} if self.run_on else {}),
        }

    @property
    def run_id(self) -> str:
        """16 hex digits of the SHA-256 of the spec (stable across processes and machines)."""
        blob = json.dumps(self.id_fields(), sort_keys=True, default=str)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]

    def planner_kw(self) -> dict[str, Any]:
        """Keyword arguments of make_planner: the entry's kwargs plus the budget."""
        kw = dict(self.planner_kwargs)
        if self.budget is not None:
            kw["budget"] = self.budget
        return kw


SPEC_COLUMNS = (
    "run_id",
    "status",
    "error",
    "kind",
    "scenario",
    "scenario_file",
    "n_humans",
    "planner",
    "planner_name",
    "planner_kwargs",
    "seed",
    "yielding",
    "budget_seconds",
    "budget_rollouts",
    "budget_t",
    "max_time",
    "run_on",
)
#: Columns of ``RunResult.row()`` kept in runs.csv; any other key goes into ``extra``.
RESULT_COLUMNS = (
    "backend",
    "outcome",
    "time_to_merge",
    "merged_at",
    "collision",
    "collision_at",
    "collision_type",
    "collision_with",
    "timeout",
    "min_gap",
    "interventions",
    "aborts",
    "merge_speed",
    "human_brake_max",
    "stream_speed",
    *(f"t_{p}" for p in Phase),
    "human_brake_signal",
    "human_brake_cross",
    "decisions",
    "mean_rollouts",
    "mean_planner_time",
    "sim_time",
    "wall_time",
    "sumo_time",
)
#: Belief runs: per human, ';'-separated in scenario order.
#: ``n_opponent``: the decisions at which the planner took the human as an opponent.
BELIEF_COLUMNS = (
    "human_ids",
    "human_k",
    "human_lambda",
    "p_true_k",
    "n_observed",
    "accurate",
    "n_opponent",
)
#: ``inputs``: the scenario's files and a digest of each when the run was made
#: (``qlk_cosim.experiments.inputs``; a resumed sweep stops if they changed).
PROVENANCE_COLUMNS = ("extra", "commit", "host", "finished_at", "inputs")


def columns(kind: str) -> tuple[str, ...]:
    """The fixed header of a runs CSV holding runs of ``kind``."""
    belief = BELIEF_COLUMNS if kind == "belief" else ()
    return SPEC_COLUMNS + RESULT_COLUMNS + belief + PROVENANCE_COLUMNS


def _fmt(x: Any) -> str:
    return "" if x is None else str(x)


def _base_row(spec: RunSpec, inputs: str) -> dict[str, Any]:
    """The spec's columns and provenance; ``inputs``: the digest of its scenario's files."""
    return {
        "run_id": spec.run_id,
        "status": "ok",
        "error": "",
        "kind": spec.kind,
        "scenario": Path(spec.scenario_file).stem,
        "scenario_file": spec.scenario_file,
        "n_humans": spec.n_humans,
        "planner": spec.label,
        "planner_name": spec.registry_name,
        "planner_kwargs": json.dumps(dict(spec.planner_kwargs), sort_keys=True),
        "seed": spec.seed,
        "yielding": spec.yielding,
        "budget_seconds": _fmt(spec.budget_seconds),
        "budget_rollouts": _fmt(spec.budget_rollouts),
        "budget_t": _fmt(spec.budget_t),
        "max_time": spec.max_time,
        "run_on": spec.run_on,
        "commit": code_commit(),
        "host": platform.node(),
        "inputs": inputs,
    }


#: Called in the worker with a run's spec and result (its trace recorded); see execute.
TraceSink = Callable[[RunSpec, RunResult], None]


@dataclass(frozen=True)
class SumoView:
    """How a run opens SUMO: ``backend`` and, with ``gui``, a sumo-gui window with
    ``gui_options`` (traci). The row is the same either way, bar its ``backend``."""

    backend: str = "libsumo"
    gui: bool = False
    gui_options: GuiOptions | None = None


SWEEP_VIEW = SumoView()


def spec_planner(spec: RunSpec, scenario: Scenario) -> Planner:
    """The planner of ``spec`` on ``scenario``'s grid, with the spec's kwargs and budget."""
    grid = grid_config_for(scenario)
    return make_planner(spec.registry_name, spec.seed, grid=grid, **spec.planner_kw())


def _lane_change(
    spec: RunSpec, scenario: Scenario, sink: TraceSink | None, view: SumoView
) -> dict[str, Any]:
    planner = spec_planner(spec, scenario)
    cfg = EpisodeConfig(
        max_time=spec.max_time,
        yielding=spec.yielding,
        trace=sink is not None,
        run_on=spec.run_on,
    )
    result = run(
        scenario,
        planner,
        spec.label,
        spec.seed,
        cfg,
        view.backend,
        view.gui,
        gui_options=view.gui_options,
    )
    if sink is not None:
        sink(spec, result)
    return result.row()


@dataclass(frozen=True)
class BeliefSetup:
    """What a belief run drives: its scenario, the ql-k planner, the ql-k humans of the
    spec's (k, lambda) and the episode config (no yielding rule: the humans are ql-k)."""

    scenario: Scenario
    planner: QlkPlanner
    drivers: QlkHumans
    cfg: EpisodeConfig


def belief_setup(spec: RunSpec, scenario: Scenario) -> BeliefSetup:
    """The pieces of belief run ``spec`` on its loaded ``scenario``; TypeError if its
    planner holds no beliefs."""
    planner = spec_planner(spec, scenario)
    if not isinstance(planner, QlkPlanner):
        raise TypeError(f"planner {spec.registry_name!r} has no ql-k tables and beliefs")
    drivers = qlk_drivers(planner.tables, spec.human_k, spec.human_lambda)
    return BeliefSetup(
        scenario, planner, drivers, EpisodeConfig(max_time=spec.max_time, yielding=False)
    )


def _belief(spec: RunSpec, scenario: Scenario, view: SumoView) -> dict[str, Any]:
    b = belief_setup(spec, scenario)
    probe = BeliefRecorder(b.planner)
    row = run(
        b.scenario,
        probe,
        spec.label,
        spec.seed,
        b.cfg,
        view.backend,
        view.gui,
        make_drivers=b.drivers,
        gui_options=view.gui_options,
    ).row()
    ids = b.scenario.human_ids
    p_true = [probe.final_belief(v).get(k, 0.0) for v, k in zip(ids, spec.human_k, strict=True)]
    row.update(
        human_ids=";".join(ids),
        human_k=";".join(str(k) for k in spec.human_k),
        human_lambda=";".join(f"{lam:g}" for lam in spec.human_lambda),
        p_true_k=";".join(f"{p:.6f}" for p in p_true),
        n_observed=";".join(str(probe.observed.get(v, 0)) for v in ids),
        accurate=";".join(str(int(p > 0.5)) for p in p_true),
        n_opponent=";".join(str(probe.opponent.get(v, 0)) for v in ids),
    )
    return row


def error_row(spec: RunSpec, message: str) -> dict[str, Any]:
    """The CSV row of a run that failed outside ``execute`` (e.g. its worker died)."""
    row = _base_row(spec, inputs_digest(spec.scenario or spec.scenario_file))
    row.update(status="error", error=message, finished_at=time.strftime("%Y-%m-%dT%H:%M:%S"))
    return {c: row.get(c, "") for c in columns(spec.kind)}


def execute(
    spec: RunSpec, sink: TraceSink | None = None, view: SumoView = SWEEP_VIEW
) -> dict[str, Any]:
    """Run ``spec`` in this process and return its CSV row (status ok or error).

    The scenario is the one the spec carries or, without one, its file loaded here once.
    ``sink`` (lane-change runs): the episode records its trace and ``sink(spec, result)``
    gets it before the row is returned; the row is the same as without. ``view``: how
    SUMO is opened (a sweep: libsumo, no window).
    """
    try:
        scenario = spec.resolve_scenario()
    except Exception as exc:  # a scenario that does not load: the row says why
        row = _base_row(spec, files_digest([Path(spec.scenario_file)]))
        return _finish(spec, row, {}, exc)
    row = _base_row(spec, inputs_digest(scenario))
    try:
        if spec.kind == "belief":
            result = _belief(spec, scenario, view)
        else:
            result = _lane_change(spec, scenario, sink, view)
    except Exception as exc:  # a failing run is recorded; the sweep goes on
        return _finish(spec, row, {}, exc)
    return _finish(spec, row, result, None)


def _finish(
    spec: RunSpec, row: dict[str, Any], result: dict[str, Any], exc: Exception | None
) -> dict[str, Any]:
    """The CSV row: ``row`` with ``result``'s columns (the rest in ``extra``), or the
    error ``exc`` and where it was raised."""
    if exc is not None:
        last = traceback.extract_tb(exc.__traceback__)[-1]
        where = f"{Path(last.filename).name}:{last.lineno}"
        row.update(status="error", error=f"{type(exc).__name__}: {exc} (at {where})")
    known = set(columns(spec.kind))
    extra = {k: v for k, v in result.items() if k not in known and k not in row}
    row.update({k: v for k, v in result.items() if k in known and k not in row})
    row["extra"] = json.dumps(extra, sort_keys=True, default=str) if extra else ""
    row["finished_at"] = time.strftime("%Y-%m-%dT%H:%M:%S")
    return {c: row.get(c, "") for c in columns(spec.kind)}
