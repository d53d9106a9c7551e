"""Sweep and belief-study configs from YAML, validated before any run starts.

Every error is a :class:`ConfigError` whose message names the file and the field,
e.g. ``configs/table2.yaml: budget.rollouts: must be an integer >= 1, got 0``.
Paths inside a config are relative to the current directory (the repository root
for the make targets). See ``configs/README.md`` for the format.
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

import numpy as np

from planner.budget import MAX_ROLLOUTS as MAX_BUDGET_ROLLOUTS
from planner.budget import MAX_SECONDS as MAX_BUDGET_SECONDS
from planner.budget import Budget
from qlk_cosim.experiments.runs import RunKind, RunSpec
from qlk_cosim.experiments.yaml_safe import YamlError, load_yaml
from qlk_cosim.sim.planners import (
    QLK_PLANNERS,
    PlannerOptionError,
    check_planner_kwargs,
    planner_names,
)
from qlk_cosim.sim.scenario import Scenario, ScenarioError, load_scenario

#: Which humans yield, per seed: on even seeds, both ways per seed, always, never.
YieldingMode = Literal["even-seeds", "both", "yes", "no"]
YIELDING_MODES: tuple[YieldingMode, ...] = ("even-seeds", "both", "yes", "no")
#: Planners that take a search budget unless a config says otherwise.
DEFAULT_BUDGETED = ("qlk", "qlk-noig")
#: Seeds are < 2**31 (SUMO's --seed is a C int).
SEED_LIMIT = 2**31
#: At most this many seeds (or runs per k combination) in one config.
MAX_SEEDS = 100_000


class ConfigError(ValueError):
    """A config value is missing or invalid; the message names the file and the field."""


@dataclass(frozen=True)
class PlannerEntry:
    """A planner of a sweep: registry name, column label, extra ``make_planner`` kwargs."""

    name: str
    label: str
    kwargs: tuple[tuple[str, Any], ...] = ()


@dataclass(frozen=True)
class StudyConfig:
    """What a sweep and a belief study share: the file, where the runs go, the scenarios,
    planners and budgets (a budget None: the planner takes none). ``loaded``: each
    scenario file as validated, handed to the run specs (a file not in it is loaded)."""

    path: Path
    name: str
    out: Path
    runs_file: str
    scenarios: tuple[str, ...]
    planners: tuple[PlannerEntry, ...]
    budgets: tuple[Budget | None, ...]
    loaded: Mapping[str, Scenario] = field(
        default_factory=dict, compare=False, repr=False, kw_only=True
    )

    @property
    def runs_path(self) -> Path:
        return self.out / self.runs_file

    def scenario(self, scenario_file: str) -> Scenario:
        """The Scenario of one of the config's scenario files (loaded when validated)."""
        sc = self.loaded.get(scenario_file)
        return sc if sc is not None else load_scenario(scenario_file)


@dataclass(frozen=True)
class SweepConfig(StudyConfig):
    """A lane-change sweep (Table II, anytime curve): scenarios x planners x budgets x seeds."""

    budgeted: tuple[str, ...]
    seeds: tuple[int, ...]
    yielding: YieldingMode
    max_time: float
    workers: int
    plots: int = 0  # pictures of the first N runs per cell and of every failed run
    run_on: float = 0.0  # s each episode runs on after the merge

    def specs(self) -> list[RunSpec]:
        """Every run of the sweep, in a fixed order."""
        out = []
        for sc, pl, budget in itertools.product(self.scenarios, self.planners, self.budgets):
            scenario = self.scenario(sc)
            use_budget = pl.name in self.budgeted or pl.label in self.budgeted
            for seed in self.seeds:
                for y in _yielding_values(self.yielding, seed):
                    out.append(
                        _spec(
                            "lane-change",
                            scenario,
                            sc,
                            pl,
                            seed,
                            y,
                            budget if use_budget else None,
                            self.max_time,
                            self.run_on,
                        )
                    )
        return _dedupe(out)


@dataclass(frozen=True)
class BeliefConfig(StudyConfig):
    """The Table I study: ql-k humans of every k combination, lambda drawn per run."""

    k_max: int
    lambdas: tuple[float, ...]
    runs_per_combination: int
    first_seed: int
    max_time: float
    workers: int

    def specs(self) -> list[RunSpec]:
        """Every run: scenario x k combination x run x budget x planner.

        Run i of a k combination has seed ``first_seed + i`` and the lambdas drawn from
        ``default_rng([seed, *ks])``, so both planners and all budgets meet the same humans.
        """
        out = []
        for sc in self.scenarios:
            scenario = self.scenario(sc)
            n = len(scenario.humans)
            for ks in itertools.product(range(1, self.k_max + 1), repeat=n):
                for i in range(self.runs_per_combination):
                    seed = self.first_seed + i
                    rng = np.random.default_rng([seed, *ks])
                    lams = tuple(float(x) for x in rng.choice(self.lambdas, size=n))
                    for budget, pl in itertools.product(self.budgets, self.planners):
                        spec = _spec("belief", scenario, sc, pl, seed, False, budget, self.max_time)
                        out.append(replace(spec, human_k=ks, human_lambda=lams))
        return _dedupe(out)


def _spec(
    kind: RunKind,
    scenario: Scenario,
    scenario_file: str,
    pl: PlannerEntry,
    seed: int,
    yielding: bool,
    budget: Budget | None,
    max_time: float,
    run_on: float = 0.0,
) -> RunSpec:
    """One run's spec on ``scenario`` (loaded from ``scenario_file``); ``budget`` None =
    the planner takes no budget."""
    return RunSpec(
        kind=kind,
        scenario_file=scenario_file,
        n_humans=len(scenario.humans),
        label=pl.label,
        registry_name=pl.name,
        planner_kwargs=pl.kwargs,
        seed=seed,
        yielding=yielding,
        budget=budget,
        max_time=max_time,
        run_on=run_on,
        scenario=scenario,
    )


def _yielding_values(mode: YieldingMode, seed: int) -> tuple[bool, ...]:
    if mode == "even-seeds":
        return (seed % 2 == 0,)
    if mode == "both":
        return (True, False)
    return (mode == "yes",)


def _dedupe(specs: list[RunSpec]) -> list[RunSpec]:
    return list(dict.fromkeys(specs))


# ---------------------------------------------------------------- field readers
class _Reader:
    """Reads and checks fields of one YAML mapping; errors name the file and field."""

    def __init__(self, path: Path, data: Mapping[str, Any], prefix: str = "") -> None:
        self.path = path
        self.data = data
        self.prefix = prefix

    def fail(self, field: str, msg: str) -> ConfigError:
        return ConfigError(f"{self.path}: {self.prefix}{field}: {msg}")

    def check_keys(self, allowed: Sequence[str]) -> None:
        unknown = sorted(set(self.data) - set(allowed))
        if unknown:
            raise self.fail(unknown[0], f"unknown field (allowed: {', '.join(allowed)})")

    def get(self, field: str, default: Any = ..., required: bool = False) -> Any:
        if field not in self.data or self.data[field] is None:
            if required or default is ...:
                raise self.fail(field, "missing")
            return default
        return self.data[field]

    def string(self, field: str, default: str | None = None) -> str:
        v = self.get(field, default, required=default is None)
        if not isinstance(v, str) or not v:
            raise self.fail(field, f"must be a non-empty string, got {v!r}")
        return v

    def number(self, field: str, default: float | None = None, positive: bool = True) -> float:
        v = self.get(field, default, required=default is None)
        if isinstance(v, bool) or not isinstance(v, int | float) or not np.isfinite(v):
            raise self.fail(field, f"must be a number, got {v!r}")
        if positive and not v > 0:
            raise self.fail(field, f"must be > 0, got {v!r}")
        return float(v)

    def integer(
        self, field: str, default: int | None = None, minimum: int = 0, maximum: int | None = None
    ) -> int:
        v = self.get(field, default, required=default is None)
        if isinstance(v, bool) or not isinstance(v, int) or v < minimum:
            raise self.fail(field, f"must be an integer >= {minimum}, got {v!r}")
        if maximum is not None and v > maximum:
            raise self.fail(field, f"must be an integer <= {maximum}, got {v!r}")
        return v

    def sub(self, field: str, value: Any) -> _Reader:
        if not isinstance(value, Mapping):
            raise self.fail(field, f"must be a mapping, got {value!r}")
        return _Reader(self.path, value, f"{self.prefix}{field}.")


def _load_yaml(path: str | Path) -> tuple[Path, _Reader]:
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"{p}: file not found")
    try:
        data = load_yaml(p)
    except YamlError as exc:
        raise ConfigError(str(exc)) from exc
    if not isinstance(data, Mapping):
        raise ConfigError(f"{p}: top level must be a mapping of fields")
    return p, _Reader(p, data)


def _budget(r: _Reader, field: str, value: Any) -> Budget:
    b = r.sub(field, value)
    b.check_keys(("seconds", "rollouts", "equivalent_seconds"))
    has_s, has_r = b.get("seconds", None) is not None, b.get("rollouts", None) is not None
    if has_s == has_r:
        raise r.fail(field, "give exactly one of seconds (wall clock) or rollouts (count)")
    if has_s:
        if b.get("equivalent_seconds", None) is not None:
            raise b.fail("equivalent_seconds", "only with rollouts")
        seconds = b.number("seconds")
        if seconds > MAX_BUDGET_SECONDS:
            raise b.fail(
                "seconds", f"must be <= {MAX_BUDGET_SECONDS:g} s per decision, got {seconds!r}"
            )
        return Budget(seconds=seconds)
    eq = b.get("equivalent_seconds", None)
    return Budget(
        rollouts=b.integer("rollouts", minimum=1, maximum=MAX_BUDGET_ROLLOUTS),
        equivalent_seconds=None if eq is None else b.number("equivalent_seconds"),
    )


def _budgets(r: _Reader, single_ok: bool) -> tuple[Budget | None, ...]:
    if single_ok and "budget" in r.data:
        if "budgets" in r.data:
            raise r.fail("budgets", "give budget or budgets, not both")
        return (_budget(r, "budget", r.get("budget")),)
    raw = r.get("budgets", required=True)
    if not isinstance(raw, list) or not raw:
        raise r.fail("budgets", f"must be a non-empty list of budgets, got {raw!r}")
    return tuple(_budget(r, f"budgets[{i}]", b) for i, b in enumerate(raw))


def _sweep_budgets(
    r: _Reader, planners: tuple[PlannerEntry, ...], budgeted: tuple[str, ...]
) -> tuple[Budget | None, ...]:
    """budget/budgets; optional only when no planner of the sweep takes a budget (then
    the one budget None: the planner takes none)."""
    if "budget" in r.data or "budgets" in r.data or any(p.name in budgeted for p in planners):
        return _budgets(r, single_ok=True)
    return (None,)


def _planners(r: _Reader) -> tuple[PlannerEntry, ...]:
    raw = r.get("planners", required=True)
    if not isinstance(raw, list) or not raw:
        raise r.fail("planners", f"must be a non-empty list, got {raw!r}")
    known = planner_names()
    out = []
    for i, item in enumerate(raw):
        field = f"planners[{i}]"
        if isinstance(item, str):
            name, label, kwargs = item, item, {}
        else:
            p = r.sub(field, item)
            p.check_keys(("name", "label", "kwargs"))
            name = p.string("name")
            label = p.string("label", name)
            kwargs = p.get("kwargs", {})
            if not isinstance(kwargs, Mapping):
                raise p.fail("kwargs", f"must be a mapping, got {kwargs!r}")
        if name not in known:
            raise r.fail(field, f"unknown planner {name!r} (known: {', '.join(known)})")
        try:
            check_planner_kwargs(name, dict(kwargs))
        except PlannerOptionError as exc:
            raise r.fail(f"{field}.kwargs" + (f".{exc.key}" if exc.key else ""), exc.why) from exc
        out.append(PlannerEntry(name, label, tuple(sorted(freeze(dict(kwargs)).items()))))
    labels = [p.label for p in out]
    dup = sorted({x for x in labels if labels.count(x) > 1})
    if dup:
        raise r.fail("planners", f"duplicate label(s) {dup}; give each entry a label")
    return tuple(out)


def freeze(v: Any) -> Any:
    """Lists become tuples (hashable run specs); mappings keep their keys."""
    if isinstance(v, Mapping):
        return {str(k): freeze(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return tuple(freeze(x) for x in v)
    return v


def _scenarios(r: _Reader) -> tuple[tuple[str, ...], dict[str, Scenario]]:
    """The scenario files as listed and each one loaded (once per file, however it is
    spelt: a memo of this validation keyed by the resolved path)."""
    raw = r.get("scenarios", required=True)
    if not isinstance(raw, list) or not raw:
        raise r.fail("scenarios", f"must be a non-empty list of .sumocfg paths, got {raw!r}")
    memo: dict[Path, Scenario] = {}
    loaded: dict[str, Scenario] = {}
    for i, sc in enumerate(raw):
        if not isinstance(sc, str):
            raise r.fail(f"scenarios[{i}]", f"must be a path, got {sc!r}")
        key = Path(sc).resolve()
        if key not in memo:
            try:
                memo[key] = load_scenario(sc)
            except ScenarioError as exc:
                raise r.fail(f"scenarios[{i}]", str(exc)) from exc
        loaded[sc] = memo[key]
    return tuple(raw), loaded


def _seeds(r: _Reader) -> tuple[int, ...]:
    raw = r.get("seeds", required=True)
    if isinstance(raw, list):
        if not raw or len(raw) > MAX_SEEDS or any(not _is_seed(s) for s in raw):
            raise r.fail(
                "seeds",
                f"must be a list of 1..{MAX_SEEDS} integers in 0..{SEED_LIMIT - 1}, got {raw!r}",
            )
        return tuple(raw)
    s = r.sub("seeds", raw)
    s.check_keys(("first", "count"))
    first = s.integer("first", 0, maximum=SEED_LIMIT - 1)
    count = s.integer("count", minimum=1, maximum=min(MAX_SEEDS, SEED_LIMIT - first))
    return tuple(range(first, first + count))


def _is_seed(s: Any) -> bool:
    return isinstance(s, int) and not isinstance(s, bool) and 0 <= s < SEED_LIMIT


def _budgeted(r: _Reader, planners: tuple[PlannerEntry, ...]) -> tuple[str, ...]:
    """budgeted_planners: names or labels of this sweep's planners that take a budget."""
    raw = r.get("budgeted_planners", None)
    if raw is None:
        return DEFAULT_BUDGETED
    if not isinstance(raw, list) or not all(isinstance(x, str) for x in raw):
        raise r.fail("budgeted_planners", f"must be a list of planner names, got {raw!r}")
    by_key = {p.name: p for p in planners} | {p.label: p for p in planners}
    for i, x in enumerate(raw):
        if x not in by_key:
            known = ", ".join(sorted(by_key))
            msg = f"{x!r} is not a planner of this sweep ({known})"
            raise r.fail(f"budgeted_planners[{i}]", msg)
        if by_key[x].name not in QLK_PLANNERS:
            raise r.fail(f"budgeted_planners[{i}]", f"planner {x!r} takes no budget")
    return tuple(raw)


def _yielding(r: _Reader) -> YieldingMode:
    """yielding: a mode, or a YAML boolean (yes/no/true/false) for the modes yes and no."""
    v = r.get("yielding", "even-seeds")
    if isinstance(v, bool):
        return "yes" if v else "no"
    for mode in YIELDING_MODES:
        if v == mode:
            return mode
    raise r.fail("yielding", f"must be one of {', '.join(YIELDING_MODES)}, got {v!r}")


def _workers(r: _Reader) -> int:
    return r.integer("workers", os.cpu_count() or 1, minimum=1)


#: Fields of both a sweep and a belief config.
COMMON_KEYS = (
    "name",
    "out",
    "runs_file",
    "scenarios",
    "planners",
    "budgets",
    "max_time",
    "workers",
)


def load_sweep(path: str | Path) -> SweepConfig:
    """Read and validate a sweep config (raises ConfigError)."""
    p, r = _load_yaml(path)
    r.check_keys(
        (*COMMON_KEYS, "budget", "budgeted_planners", "seeds", "yielding", "plots", "run_on")
    )
    planners = _planners(r)
    budgeted = _budgeted(r, planners)
    yielding = _yielding(r)
    name = r.string("name", p.stem)
    out = Path(r.string("out", "results"))
    runs_file = r.string("runs_file", "runs.csv")
    scenarios, loaded = _scenarios(r)
    return SweepConfig(
        path=p,
        name=name,
        out=out,
        runs_file=runs_file,
        scenarios=scenarios,
        loaded=loaded,
        planners=planners,
        budgets=_sweep_budgets(r, planners, budgeted),
        budgeted=budgeted,
        seeds=_seeds(r),
        yielding=yielding,
        max_time=r.number("max_time", 60.0),
        workers=_workers(r),
        plots=r.integer("plots", 0, minimum=0),
        run_on=_run_on(r),
    )


def _run_on(r: _Reader) -> float:
    """``run_on``: s (>= 0, below max_time) each episode goes on after the merge."""
    v = r.number("run_on", 0.0, positive=False)
    if v < 0:
        raise r.fail("run_on", f"must be a number of seconds >= 0, got {v!r}")
    return v


def _check_belief_planners(r: _Reader, planners: tuple[PlannerEntry, ...], k_max: int) -> None:
    """Belief planners hold beliefs (ql-k) over levels up to at least ``k_max``."""
    from planner.agent import PlannerConfig

    for i, pl in enumerate(planners):
        if pl.name not in QLK_PLANNERS:
            raise r.fail(
                f"planners[{i}]",
                f"{pl.name!r} holds no beliefs; a belief study needs {' or '.join(QLK_PLANNERS)}",
            )
        tables_k = dict(pl.kwargs).get("k_max", PlannerConfig().k_max)
        if k_max > tables_k:
            raise r.fail("k_max", f"{k_max} exceeds the k_max {tables_k} of planners[{i}]")


def load_belief(path: str | Path) -> BeliefConfig:
    """Read and validate a belief-study config (raises ConfigError)."""
    p, r = _load_yaml(path)
    r.check_keys((*COMMON_KEYS, "k_max", "lambdas", "runs_per_combination", "first_seed"))
    lambdas = r.get("lambdas", [1.0, 3.0, 5.0])
    if (
        not isinstance(lambdas, list)
        or not lambdas
        or any(
            isinstance(x, bool) or not isinstance(x, int | float) or not 0 < x < np.inf
            for x in lambdas
        )
    ):
        raise r.fail(
            "lambdas", f"must be a non-empty list of numbers > 0 (finite), got {lambdas!r}"
        )
    scenarios, loaded = _scenarios(r)
    for i, sc in enumerate(scenarios):
        if not 1 <= len(loaded[sc].humans) <= 2:
            raise r.fail(f"scenarios[{i}]", "a belief scenario needs 1 or 2 humans")
    planners = _planners(r)
    k_max = r.integer("k_max", 2, minimum=1)
    _check_belief_planners(r, planners, k_max)
    first_seed = r.integer("first_seed", 0, maximum=SEED_LIMIT - 1)
    runs = min(MAX_SEEDS, SEED_LIMIT - first_seed)
    return BeliefConfig(
        path=p,
        name=r.string("name", p.stem),
        out=Path(r.string("out", "results")),
        runs_file=r.string("runs_file", "runs_belief.csv"),
        scenarios=scenarios,
        loaded=loaded,
        planners=planners,
        budgets=_budgets(r, single_ok=False),
        k_max=k_max,
        lambdas=tuple(float(x) for x in lambdas),
        runs_per_combination=r.integer("runs_per_combination", minimum=1, maximum=runs),
        first_seed=first_seed,
        max_time=r.number("max_time", 60.0),
        workers=_workers(r),
    )
