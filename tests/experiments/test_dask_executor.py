"""Sweeps on a real Dask LocalCluster (processes, one thread each): the same rows as the
process pool, and a worker killed mid-run leaves a rerun or an error row, never a lost
or a duplicated one; the LocalCluster lets in only its own client, a TLS scheduler is
reached with the certificate files given, and a worker that dies while starting leaves
the others to do the runs."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from cosim_helpers import SCENARIOS
from dask_helpers import DIE_ENV, STARTS_ENV, DieEveryTime, KillOnce
from golden_cases import VOLATILE_COLUMNS

from planner.budget import Budget
from planner.levelk import QTables
from qlk_cosim.experiments.executors import ClusterError, DaskExecutor, TlsFiles, WithCache
from qlk_cosim.experiments.runs import RunSpec, execute
from qlk_cosim.experiments.runsfile import read_rows
from qlk_cosim.experiments.sweep import CRASH_MESSAGE, run_specs

pytest.importorskip("distributed")
pytest.importorskip("cryptography")
pytestmark = pytest.mark.sumo

import dask  # noqa: E402
from distributed import LocalCluster  # noqa: E402
from distributed.security import Security  # noqa: E402
from sweep_helpers import fake_ok  # noqa: E402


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


def _sweep(specs: list[RunSpec], runs: Path, runner, executor: DaskExecutor):
    return run_specs(specs, runs, 1, progress=False, runner=runner, executor=executor)


def test_local_pool_and_dask_local_cluster_give_the_same_rows(
    tmp_path: Path, tables: QTables, qtable_cache: Path
):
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


def test_a_worker_killed_mid_run_gives_a_rerun_or_an_error_row_never_a_lost_one(tmp_path: Path):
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


#: Another process tries to run code on the cluster at argv[1] with the certificates of
#: argv[2] (none, or Dask's temporary ones of another cluster); prints "ran" or "refused".
INTRUDER = """
import asyncio, os, sys
from distributed import Client
from distributed.security import Security

async def attempt(address, security):
    try:
        async with Client(address, security=security, asynchronous=True, timeout=5) as c:
            await c.run(os.getpid)
    except Exception:
        return "refused"
    return "ran"

security = Security.temporary() if sys.argv[2] == "other" else None
print(asyncio.run(attempt(sys.argv[1], security)))
"""


def _intrude(address: str, certificates: str) -> str:
    done = subprocess.run(
        [sys.executable, "-c", INTRUDER, address, certificates],
        capture_output=True,
        text=True,
        timeout=120,
    )
    return done.stdout.strip().splitlines()[-1]


def test_a_local_cluster_lets_in_only_the_sweeps_own_client():
    client, cluster = DaskExecutor(workers=1).connect()
    try:
        address = cluster.scheduler_address
        workers = list(client.scheduler_info()["workers"])
        assert address.startswith("tls://127.0.0.1:")
        assert list(client.run(os.getpid).values())  # its own client runs code
        assert _intrude(address, "none") == "refused"  # no certificate
        assert _intrude(address, "other") == "refused"  # certificates of another cluster
        assert _intrude(address.replace("tls://", "tcp://"), "none") == "refused"
        assert _intrude(workers[0], "other") == "refused"  # a worker, directly
    finally:
        client.close()
        cluster.close()


def test_a_run_that_kills_its_worker_is_tried_allowed_failures_plus_one_times(tmp_path: Path):
    specs = [_spec("one_vehicle", "scripted", 0)]
    out = _sweep(
        specs,
        tmp_path / "runs.csv",
        DieEveryTime(str(tmp_path)),
        DaskExecutor(workers=1, allowed_failures=1),
    )
    attempts = (tmp_path / "attempts").read_text().splitlines()
    assert attempts == [specs[0].run_id] * 2  # the first try and 1 allowed failure
    assert (out.done, out.errors, out.crashed) == (1, 1, 1)


def _pem_files(folder: Path, security: Security) -> TlsFiles:
    """The in-memory certificates of ``security`` written as the files a user gives."""
    files = TlsFiles(str(folder / "ca.pem"), str(folder / "cert.pem"), str(folder / "key.pem"))
    # distributed declares Security's fields only as __slots__, without types.
    Path(files.ca_file).write_text(security.tls_ca_file)  # type: ignore[attr-defined]
    Path(files.cert).write_text(security.tls_client_cert)  # type: ignore[attr-defined]
    Path(files.key).write_text(security.tls_client_key)  # type: ignore[attr-defined]
    return files


def test_a_tls_scheduler_is_reached_with_the_certificate_files_given(tmp_path: Path):
    security = Security.temporary()  # the scheduler's and workers' certificates
    files = _pem_files(tmp_path, security)
    specs = [_spec("one_vehicle", "scripted", s) for s in (0, 1)]
    with LocalCluster(
        n_workers=1,
        threads_per_worker=1,
        host="127.0.0.1",
        dashboard_address=None,
        security=security,
    ) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tls://127.0.0.1:")
        with pytest.raises(ClusterError, match=f"--scheduler {address}: "):
            DaskExecutor(scheduler=address, connect_timeout=5).check()  # no certificates
        out = _sweep(
            specs, tmp_path / "runs.csv", fake_ok, DaskExecutor(scheduler=address, tls=files)
        )
    assert (out.done, out.errors) == (2, 0)
    assert {r["status"] for r in read_rows(tmp_path / "runs.csv")} == {"ok"}


def test_a_tcp_dask_scheduler_passes_the_handshake_check():
    with LocalCluster(n_workers=1, threads_per_worker=1, dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tcp://127.0.0.1:")
        DaskExecutor(scheduler=address).check()  # Dask's handshake: no error


def test_a_worker_that_dies_while_starting_leaves_the_others_to_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
):
    monkeypatch.setenv(STARTS_ENV, str(tmp_path))
    monkeypatch.setenv(DIE_ENV, "once")
    specs = [_spec("one_vehicle", "scripted", s) for s in (0, 1, 2)]
    with dask.config.set({"distributed.worker.preload": ["dask_helpers"]}):
        out = _sweep(specs, tmp_path / "runs.csv", fake_ok, DaskExecutor(workers=2))
    assert (tmp_path / "died").exists()  # one worker did die
    assert (out.done, out.errors) == (3, 0)
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        "qlk-cosim: warning: 1 of 2 Dask workers died while starting; the sweep goes on with 1"
    ]


def test_no_worker_started_is_a_cluster_error(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    monkeypatch.setenv(STARTS_ENV, str(tmp_path))
    monkeypatch.setenv(DIE_ENV, "always")
    specs = [_spec("one_vehicle", "scripted", 0)]
    with (
        dask.config.set({"distributed.worker.preload": ["dask_helpers"]}),
        pytest.raises(ClusterError, match="--cluster local: none of the 1 Dask workers started"),
    ):
        _sweep(specs, tmp_path / "runs.csv", fake_ok, DaskExecutor(workers=1))
