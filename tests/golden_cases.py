"""The golden runs: a few seeds of every scenario and planner at small rollout budgets.

``tests/experiments/test_golden_rows.py`` runs each case and compares its full CSV row (all but the
wall-clock and provenance columns) and one per-step trace with the files committed in
``tests/golden/``. They pin behaviour: a change that moves any Table II number shows up as
a test diff. To accept a deliberate change, regenerate them and say why in the commit::

    QLK_UPDATE_GOLDEN=1 .venv/bin/python -m pytest tests/experiments/test_golden_rows.py
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from cosim_helpers import CONFIGS

from planner.budget import Budget
from qlk_cosim.experiments.runs import RunKind, RunSpec

GOLDEN = Path(__file__).resolve().parent / "golden"
ROWS_FILE = GOLDEN / "rows.csv"
TRACE_FILE = GOLDEN / "trace_two_vehicles_qlk_seed2.csv"

#: Columns that measure the machine (s of wall clock) or the provenance, not behaviour.
VOLATILE_COLUMNS = frozenset(
    {"wall_time", "mean_planner_time", "sumo_time", "commit", "host", "finished_at", "inputs"}
)
#: Trace columns that measure the machine.
VOLATILE_TRACE_COLUMNS = frozenset({"planner_time"})

ROLLOUTS = 400  # per decision: small, so the whole set runs in well under a minute
SCENARIOS = (*CONFIGS, "faults_brake", "faults_accel")
BASELINES = ("sumo-lc", "cv-mpc", "nnmpc", "scripted", "qlk-noig")


def _spec(
    scenario: str,
    planner: str,
    seed: int,
    yielding: bool,
    kind: RunKind = "lane-change",
    n_humans: int = 0,
    human_k: tuple[int, ...] = (),
    human_lambda: tuple[float, ...] = (),
    rollouts: int | None = ROLLOUTS,
    max_time: float = 30.0,
) -> RunSpec:
    qlk = planner.startswith("qlk")
    return RunSpec(
        kind=kind,
        scenario_file=f"sumo_scenarios/{scenario}.sumocfg",
        n_humans=n_humans,
        label=planner,
        registry_name=planner,
        planner_kwargs=(),
        seed=seed,
        yielding=yielding,
        budget=Budget(rollouts=rollouts) if qlk and rollouts else None,
        max_time=max_time,
        human_k=human_k,
        human_lambda=human_lambda,
    )


def cases() -> dict[str, RunSpec]:
    """Case label -> spec, in a fixed order."""
    out: dict[str, RunSpec] = {}
    for sc in SCENARIOS:
        for seed, yielding in ((0, True), (1, False)):
            out[f"{sc}-qlk-{seed}"] = _spec(sc, "qlk", seed, yielding)
    for sc in ("two_vehicles", "narrow_bend", "dense_stream"):
        for name in BASELINES:
            out[f"{sc}-{name}-0"] = _spec(sc, name, 0, True)
    for k in (1, 2):
        out[f"one_vehicle-belief-k{k}"] = _spec(
            "one_vehicle", "qlk", 3, False, "belief", 1, (k,), (1.0,), max_time=20.0
        )
    out["two_vehicles-belief-k12"] = _spec(
        "two_vehicles", "qlk", 4, False, "belief", 2, (1, 2), (3.0, 0.5), max_time=20.0
    )
    return out


TRACE_CASE = _spec("two_vehicles", "qlk", 2, True)


def stable(row: dict[str, Any], volatile: frozenset[str] = VOLATILE_COLUMNS) -> dict[str, str]:
    """``row`` as the strings a CSV holds, without the ``volatile`` columns."""
    return {k: "" if v is None else str(v) for k, v in row.items() if k not in volatile}
