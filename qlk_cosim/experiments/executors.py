"""Sweeps on Dask distributed: an :class:`~qlk_cosim.experiments.sweep.Executor` for a cluster.

``DaskExecutor(scheduler="tcp://HOST:8786")`` submits every pending run to an existing
Dask cluster; ``DaskExecutor()`` starts a ``distributed.LocalCluster`` of ``workers``
processes with one thread each (libsumo allows one simulation per process). Dask is an
optional dependency (``pip install .[cluster]``), imported only when a run starts.

- The client (the sweep's process) alone writes the runs CSV: each future's row is
  handed to ``record`` as soon as it finishes (appended and fsynced there).
- A worker that dies mid-run (SUMO crash, OOM killer, a lost machine) makes Dask run the
  task again elsewhere; after the scheduler's ``allowed-failures`` deaths the future
  raises ``KilledWorker`` and the run becomes an error row (``CRASH_MESSAGE``). For a
  LocalCluster that count is ``allowed_failures``; a remote scheduler uses its own
  config (``distributed.scheduler.allowed-failures``, default 3), and should run with
  ``distributed.scheduler.worker-saturation: 1.0`` (``SCHEDULER_CONFIG``; README).
- Time limits run in the worker (tasks run in a worker thread, where SIGALRM cannot be
  used): after ``run_timeout`` s a ``RunTimeout`` is raised in the run's thread (an error
  row, SUMO closed on the way out); a run still going ``kill_grace`` s later ends its
  worker process, which Dask then treats as a dead worker.
- Ctrl-C (or SIGTERM) cancels the futures and closes the client (and the LocalCluster);
  every row recorded before stays.
"""

from __future__ import annotations

import ctypes
import logging
import os
import sys
import threading
import uuid
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from qlk_cosim.experiments.runs import RunSpec, error_row
from qlk_cosim.experiments.sweep import (
    CRASH_MESSAGE,
    Limits,
    Record,
    Runner,
    RunTimeout,
    timeout_message,
)

log = logging.getLogger(__name__)

#: Deaths of a run's worker that a LocalCluster's scheduler allows before KilledWorker.
ALLOWED_FAILURES = 2
ALLOWED_KEY = "distributed.scheduler.allowed-failures"
#: One task per worker thread at a time: a worker that dies then takes only its own run
#: with it (with the default saturation 1.1 a second, queued run is counted as a
#: suspect too, and can end as KilledWorker without ever having started).
SCHEDULER_CONFIG = {"distributed.scheduler.worker-saturation": 1.0}


class ClusterError(RuntimeError):
    """The Dask cluster cannot be reached or lost the runs; the message says which."""


def _raise_in(thread_id: int, exc: type[BaseException]) -> None:
    """Raise ``exc`` in the thread ``thread_id`` at its next Python bytecode."""
    ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(thread_id), ctypes.py_object(exc))


def _end_worker() -> None:
    """Exit this worker process at once (a run that does not stop; Dask reschedules it)."""
    print("qlk-cosim: a run did not stop after its time limit; ending this worker", file=sys.stderr)
    os._exit(70)


def run_remote(runner: Runner, limits: Limits, spec: RunSpec) -> dict[str, Any]:
    """Run ``runner(spec)`` in a Dask worker thread within ``limits`` (module doc)."""
    if limits.run_timeout is None:
        return runner(spec)
    me = threading.get_ident()
    soft = threading.Timer(limits.run_timeout, _raise_in, (me, RunTimeout))
    hard = threading.Timer(limits.hard or 0.0, _end_worker)
    soft.daemon = hard.daemon = True
    soft.start()
    hard.start()
    try:
        try:
            return runner(spec)
        finally:
            soft.cancel()
    except RunTimeout:
        return error_row(spec, timeout_message(limits.run_timeout))
    finally:
        hard.cancel()


@dataclass(frozen=True)
class WithCache:
    """A runner that points the Q-table cache at ``cache_dir`` in its worker first
    (``$QLK_QTABLE_CACHE``), then runs ``runner``; picklable for any executor."""

    runner: Runner
    cache_dir: str

    def __call__(self, spec: RunSpec) -> dict[str, Any]:
        from planner.levelk import CACHE_ENV

        os.environ[CACHE_ENV] = self.cache_dir
        return self.runner(spec)


@dataclass(frozen=True)
class DaskExecutor:
    """Runs on Dask distributed: the cluster at ``scheduler`` (``tcp://HOST:PORT``), or
    with ``scheduler=None`` a LocalCluster of ``workers`` processes, one thread each."""

    scheduler: str | None = None
    workers: int = 2
    allowed_failures: int = ALLOWED_FAILURES
    connect_timeout: float = 30.0  # s

    def _client(self) -> tuple[Any, Any]:
        """(client, the LocalCluster or None)."""
        import dask
        from distributed import Client, LocalCluster

        if self.scheduler is not None:
            try:
                return Client(self.scheduler, timeout=self.connect_timeout), None
            except OSError as exc:
                raise ClusterError(f"--scheduler {self.scheduler}: cannot connect ({exc})") from exc
        with dask.config.set(SCHEDULER_CONFIG | {ALLOWED_KEY: self.allowed_failures}):
            cluster = LocalCluster(
                n_workers=self.workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                silence_logs=logging.ERROR,
            )
        try:
            return Client(cluster), cluster
        except BaseException:
            cluster.close()
            raise

    def run(self, todo: Sequence[RunSpec], runner: Runner, record: Record, limits: Limits) -> None:
        from distributed import as_completed
        from distributed.scheduler import KilledWorker

        client, cluster = self._client()
        tag = uuid.uuid4().hex[:8]  # keys unique to this sweep on a shared scheduler
        futures: dict[Any, RunSpec] = {}
        try:
            for spec in todo:
                key = f"qlk-run-{spec.run_id}-{tag}"
                fut = client.submit(run_remote, runner, limits, spec, key=key, pure=False)
                futures[fut] = spec
            for fut in as_completed(list(futures)):
                spec = futures.pop(fut)
                if fut.status == "cancelled":
                    raise ClusterError(
                        f"the cluster dropped run {spec.run_id} (scheduler lost or restarted)"
                    )
                try:
                    row = fut.result()
                except KilledWorker:
                    row = error_row(spec, CRASH_MESSAGE)
                except Exception as exc:  # the runner or its pickling failed on the worker
                    row = error_row(spec, f"{type(exc).__name__}: {exc} (on a Dask worker)")
                fut.release()
                record(row)
        finally:
            if futures:
                client.cancel(list(futures))
            client.close()
            if cluster is not None:
                cluster.close()
