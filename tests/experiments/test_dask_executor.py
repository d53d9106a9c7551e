"""Sweeps on a real Dask LocalCluster (processes, one thread each): the same rows as the
process pool, and a worker killed mid-run leaves a rerun or an error row, never a lost
or a duplicated one."""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

import pytest
from cosim_helpers import SCENARIOS
from dask_helpers import KillOnce
from golden_cases import VOLATILE_COLUMNS

from planner.budget import Budget
from qlk_cosim.experiments.executors import DaskExecutor, WithCache
from qlk_cosim.experiments.runs import RunSpec, execute
from qlk_cosim.experiments.runsfile import read_rows
from qlk_cosim.experiments.sweep import CRASH_MESSAGE, run_specs

pytest.importorskip("distributed")
pytestmark = pytest.mark.sumo


def _spec(scenario: str, planner: str, seed: int, rollouts: int | None = None) -> RunSpec:
    return RunSpec(
        kind="lane-change",
        scenario_file=str(SCENARIOS / f"{scenario}.sumocfg"),
        n_humans=0,
        label=planner,
        registry_name=planner,
        planner_kwargs=(),
        seed=seed,
        yielding=seed % 2 == 0,
        budget=None if rollouts is None else Budget(rollouts=rollouts),
        max_time=20.0,
    )


def _stable(rows: list[dict[str, str]]) -> dict[str, dict[str, str]]:
    return {r["run_id"]: {k: v for k, v in r.items() if k not in VOLATILE_COLUMNS} for r in rows}


def test_local_pool_and_dask_local_cluster_give_the_same_rows(tmp_path, tables, qtable_cache):
    specs = [_spec("one_vehicle", "scripted", s) for s in (0, 1)]
    specs += [_spec("two_vehicles", "qlk", s, rollouts=300) for s in (0, 1)]
    runner = WithCache(execute, str(qtable_cache))  # the session's tables, on every worker
    pool = run_specs(specs, tmp_path / "pool.csv", 2, progress=False, runner=runner)
    dask = run_specs(
        specs,
        tmp_path / "dask.csv",
        2,
        progress=False,
        runner=runner,
        executor=DaskExecutor(workers=2),
    )
    assert (pool.done, pool.errors, dask.done, dask.errors) == (4, 0, 4, 0)
    a, b = _stable(read_rows(tmp_path / "pool.csv")), _stable(read_rows(tmp_path / "dask.csv"))
    assert a == b
    assert {r["status"] for r in a.values()} == {"ok"}
    assert {r["planner"] for r in a.values()} == {"scripted", "qlk"}


def _kill_when_started(folder: Path, seconds: float = 120.0) -> None:
    pid_file = folder / "pid"
    end = time.monotonic() + seconds
    while not pid_file.exists():
        assert time.monotonic() < end, "the run to kill did not start"
        time.sleep(0.1)
    os.kill(int(pid_file.read_text()), signal.SIGKILL)


def test_a_worker_killed_mid_run_gives_a_rerun_or_an_error_row_never_a_lost_one(tmp_path):
    specs = [_spec("one_vehicle", "scripted", s) for s in (0, 1, 2, 3)]
    marks = tmp_path / "marks"
    marks.mkdir()
    killer = threading.Thread(target=_kill_when_started, args=(marks,), daemon=True)
    killer.start()
    runs = tmp_path / "runs.csv"
    out = run_specs(
        specs,
        runs,
        2,
        progress=False,
        runner=KillOnce(str(marks)),
        executor=DaskExecutor(workers=2, allowed_failures=1),
    )
    killer.join(timeout=5)
    rows = read_rows(runs)
    by_seed = {int(r["seed"]): r for r in rows}
    assert len(rows) == len(specs) == len({r["run_id"] for r in rows})  # none lost, none twice
    assert by_seed[1]["status"] == "ok"  # killed mid-run, rescheduled, done again
    assert (by_seed[2]["status"], by_seed[2]["error"]) == ("error", CRASH_MESSAGE)
    assert by_seed[0]["status"] == by_seed[3]["status"] == "ok"
    assert (out.done, out.errors, out.crashed) == (4, 1, 1)
    again = run_specs(specs, runs, 2, progress=False, executor=DaskExecutor(workers=2))
    assert (again.skipped, again.done) == (4, 0)  # resume by run id, as with the pool
    assert read_rows(runs) == rows
