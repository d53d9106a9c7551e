"""Run many specs in worker processes; append each finished row to runs.csv at once.

- Executors: ``run_specs`` hands the pending specs to an :class:`Executor`, which runs
  them somewhere and gives each finished row back to this process, the only writer of
  runs.csv. :class:`ProcessPool` (below, the default) runs them on this machine;
  ``qlk_cosim.experiments.executors.DaskExecutor`` on a Dask cluster.
- Workers: a spawn-context process pool (libsumo allows one simulation per process;
  each worker runs its episodes one after the other). Workers ignore SIGINT; the
  parent handles Ctrl-C (and SIGTERM), keeps every row already written and stops the
  workers.
- Resumable: rows are keyed by ``run_id``; specs whose id is already in runs.csv are
  skipped (error rows too, unless ``retry_errors``: then they move to
  ``runs.csv.retried-<n>`` and their runs go again, one row per run).
- A failing run is a row with ``status=error``. A worker that dies (a crash inside
  SUMO) breaks the pool: the runs that were in flight are then re-run one by one, each
  in a fresh worker; the one whose worker dies again is recorded as an error row, the
  others keep their real rows, and the sweep goes on with a new pool.
- Worker processes that cannot start (refused by the system, or each one exiting before
  its first run, checked with a no-op in a fresh worker) raise ``WorkerStartError``:
  one message naming that, not a crash row for every run.
- Workers exit when the parent dies (even by kill -9): a parent-death signal on Linux
  and a thread polling ``os.getppid()``; the resource tracker then exits too.
- A run longer than ``run_timeout`` (s) is stopped by SIGALRM in its worker and recorded
  as an error row; a worker that does not stop is killed after ``kill_grace`` s more.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures import TimeoutError as FuturesTimeout
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from typing import Any, Protocol

from tqdm import tqdm

from qlk_cosim.experiments.runs import RunSpec, columns, error_row, execute
from qlk_cosim.experiments.runsfile import RunsFile
from qlk_cosim.experiments.supersede import Stale


@dataclass(frozen=True)
class SweepOutcome:
    """Counts of one sweep invocation."""

    total: int
    skipped: int  # already in runs.csv
    done: int  # finished now (ok or error)
    errors: int  # of those, status=error
    interrupted: bool = False
    crashed: int = 0  # runs whose worker process died (recorded as error rows)
    superseded: int = 0  # rows of older code moved out to be run again (``stale``)
    superseded_to: Path | None = None  # where those rows were kept
    retried: int = 0  # error rows moved out to be run again (``retry_errors``)
    retried_to: Path | None = None  # where those rows were kept


#: How often a worker checks that its parent is alive (s).
PARENT_POLL = 0.5
_PR_SET_PDEATHSIG = 1


def _die_with_parent() -> None:
    """Ask Linux to SIGKILL this process when its parent dies (no-op elsewhere)."""
    if not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):
        pass


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(PARENT_POLL)
    os._exit(1)


def _init_worker(parent: int) -> None:
    """Worker initializer: ignore Ctrl-C (the parent handles it); exit when the parent dies.

    The kernel's parent-death signal covers hangs inside C code; the polling thread covers
    other platforms and a parent that died before the signal was armed.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent()
    if os.getppid() != parent:
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()


def _raise_interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def _stop_workers(pool: ProcessPoolExecutor) -> None:
    """Cancel pending runs and end the pool's own worker processes (by their pids), then
    wait for the pool's manager thread: one still closing its wake-up pipe when the
    interpreter exits races the exit hook of ``concurrent.futures``, which then writes to
    the closed pipe and prints a traceback ("Bad file descriptor") after our own one-line
    error (seen once in a clean-clone run of the suite on a busy machine)."""
    procs = list((getattr(pool, "_processes", None) or {}).values())
    manager = getattr(pool, "_executor_manager_thread", None)
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(timeout=5)
    if manager is not None:
        manager.join(timeout=5)


def pending(specs: Iterable[RunSpec], done_ids: set[str]) -> list[RunSpec]:
    """Specs not yet in runs.csv, in order, without duplicates."""
    seen: set[str] = set()
    out = []
    for s in specs:
        rid = s.run_id
        if rid not in done_ids and rid not in seen:
            seen.add(rid)
            out.append(s)
    return out


Runner = Callable[[RunSpec], dict[str, Any]]
#: Takes a finished row in the sweep's process (appends it to runs.csv).
Record = Callable[[Mapping[str, Any]], None]


@dataclass(frozen=True)
class Limits:
    """Per-run wall-clock limit (s, None: none) and the grace (s) before a hung run's
    worker is killed."""

    run_timeout: float | None
    kill_grace: float

    @property
    def hard(self) -> float | None:
        """Seconds after which a run still going has its worker killed (None: never)."""
        return None if self.run_timeout is None else self.run_timeout + self.kill_grace


class Executor(Protocol):
    """Runs specs and gives every finished row to ``record``, in the calling process.

    ``run`` returns when every spec has a row; it lets KeyboardInterrupt through after
    stopping its workers (the rows recorded until then are kept by the caller).
    """

    def run(
        self, todo: Sequence[RunSpec], runner: Runner, record: Record, limits: Limits
    ) -> None: ...


#: Error message of a run whose worker process died.
CRASH_MESSAGE = "worker process died during this run (a crash inside SUMO?)"
#: Seconds a new worker process may take to start and answer (it imports the package).
START_TIMEOUT = 120.0


class WorkerStartError(RuntimeError):
    """The worker processes cannot start (the system refused them, or each one exits
    before its first run); the message says which."""


def _cannot_start(cause: str) -> WorkerStartError:
    return WorkerStartError(f"the sweep's worker processes cannot start: {cause}")


def _new_pool(workers: int) -> ProcessPoolExecutor:
    try:
        return ProcessPoolExecutor(
            max_workers=workers,
            mp_context=multiprocessing.get_context("spawn"),
            initializer=_init_worker,
            initargs=(os.getpid(),),
        )
    except OSError as exc:  # no semaphores (/dev/shm), no pipes left
        raise _cannot_start(f"{exc.strerror or exc}") from None


def _submit(pool: ProcessPoolExecutor, fn: Callable[..., Any], *args: Any) -> Future:
    """``pool.submit``; the pool starts its processes at the first one, so an OSError
    here (e.g. a broken pipe to a process that exited at once) is theirs, not the runs
    file's."""
    try:
        return pool.submit(fn, *args)
    except OSError as exc:
        raise _cannot_start(
            f"a new worker process exited at once or was refused ({exc.strerror or exc}); "
            "its own message, if any, is above"
        ) from None


#: Default per-run wall-clock limit (s); a longer run becomes an error row.
RUN_TIMEOUT = 1800.0
#: Time (s) past the limit after which a worker that did not stop is killed.
KILL_GRACE = 30.0


class RunTimeout(BaseException):
    """A run exceeded its wall-clock limit (raised in the worker by SIGALRM).

    Not an Exception, so ``execute`` lets it through (SUMO is closed on the way out).
    """


def timeout_message(seconds: float) -> str:
    return f"run exceeded the wall-clock limit of {seconds:g} s (--run-timeout)"


def _hung_message(seconds: float) -> str:
    return f"run still going after {seconds:g} s, past --run-timeout; its worker was killed"


def _on_alarm(signum: int, frame: object) -> None:
    raise RunTimeout


def _limited(runner: Runner, seconds: float, spec: RunSpec) -> dict[str, Any]:
    """Run ``runner(spec)`` in a worker with a SIGALRM after ``seconds``: an error row then."""
    old = signal.signal(signal.SIGALRM, _on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        return runner(spec)
    except RunTimeout:
        return error_row(spec, timeout_message(seconds))
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def _run_alone(spec: RunSpec, runner: Runner, hard_limit: float | None) -> dict[str, Any]:
    """Run one spec in a fresh single worker; a dying or hung worker gives an error row."""
    pool = _new_pool(1)
    try:
        try:  # a worker that cannot even start breaks every run: not a crash of this one
            _submit(pool, os.getpid).result(timeout=START_TIMEOUT)
        except (BrokenProcessPool, FuturesTimeout):
            raise _cannot_start(
                "a new worker process exited before its first run (its own message, if "
                "any, is above)"
            ) from None
        return _submit(pool, runner, spec).result(timeout=hard_limit)
    except BrokenProcessPool:
        return error_row(spec, CRASH_MESSAGE)
    except FuturesTimeout:
        return error_row(spec, _hung_message(hard_limit or 0.0))
    finally:
        _stop_workers(pool)


def _next_deadline(
    started: Mapping[Future, float], in_flight: Mapping[Future, RunSpec], hard: float | None
) -> float | None:
    """Seconds until the first run in flight passes ``hard`` (None: no limit)."""
    if hard is None or not in_flight:
        return None
    return max(0.0, min(started[f] for f in in_flight) + hard - time.monotonic())


def _overdue(
    started: Mapping[Future, float], in_flight: Mapping[Future, RunSpec], hard: float | None
) -> list[Future]:
    if hard is None:
        return []
    now = time.monotonic()
    return [f for f in in_flight if now - started[f] >= hard and not f.done()]


def run_specs(
    specs: Sequence[RunSpec],
    runs_path: str | Path,
    workers: int,
    retry_errors: bool = False,
    progress: bool = True,
    desc: str = "runs",
    runner: Runner = execute,
    run_timeout: float | None = RUN_TIMEOUT,
    kill_grace: float = KILL_GRACE,
    stale: Stale | None = None,
    executor: Executor | None = None,
) -> SweepOutcome:
    """Run the specs missing from ``runs_path`` on ``executor`` (default: a
    :class:`ProcessPool` of ``workers`` processes; see module doc).

    ``runner`` executes one spec in a worker (a picklable top-level function). A run
    longer than ``run_timeout`` s (None: no limit) is stopped in its worker and recorded
    as an error row; if its worker does not stop within ``kill_grace`` s more, the pool
    is killed, the run recorded as an error and the other runs in flight done again.
    ``stale`` picks, from the file's rows, run ids to move out and run again
    (:meth:`RunsFile.supersede`).
    """
    if not specs:
        return SweepOutcome(0, 0, 0, 0)
    kinds = {s.kind for s in specs}
    if len(kinds) != 1:
        raise ValueError(f"one kind of run per runs file, got {sorted(kinds)}")
    with RunsFile(runs_path, columns(kinds.pop())) as runs:
        limits = Limits(run_timeout, kill_grace)
        old = stale(runs.rows()) if stale is not None else set()
        kept = runs.supersede(old)
        ids = {s.run_id for s in specs}

        def errored(r: Mapping[str, str]) -> bool:
            return r["status"] != "ok" and r["run_id"] in ids

        # one row per run: the error rows move aside, and their runs go again
        failed = sum(map(errored, runs.rows())) if retry_errors else 0
        failed_to = runs.set_aside(errored, "retried") if failed else None
        executor = executor or ProcessPool(workers)
        out = _run_locked(specs, runs, executor, retry_errors, progress, desc, runner, limits)
        return replace(
            out,
            superseded=len(old),
            superseded_to=kept,
            retried=failed,
            retried_to=failed_to,
        )


def _run_locked(
    specs: Sequence[RunSpec],
    runs: RunsFile,
    executor: Executor,
    retry_errors: bool,
    progress: bool,
    desc: str,
    runner: Runner,
    limits: Limits,
) -> SweepOutcome:
    """run_specs on an open, locked runs file."""
    todo = pending(specs, runs.finished_ids(include_errors=not retry_errors))
    unique = len({s.run_id for s in specs})
    skipped = unique - len(todo)
    done = errors = crashed = 0
    interrupted = False
    recorded: set[str] = set()
    bar = tqdm(total=len(todo), desc=desc, unit="run", disable=not progress, file=sys.stderr)

    def record(row: Mapping[str, Any]) -> None:
        nonlocal done, errors, crashed
        if row["run_id"] in recorded:  # a run done twice (a rerun after a lost worker)
            return
        recorded.add(row["run_id"])
        runs.append(row)
        done += 1
        errors += row["status"] != "ok"
        crashed += row["error"] == CRASH_MESSAGE
        bar.update(1)
        bar.set_postfix(errors=errors)

    # SIGTERM (kill) stops a sweep like Ctrl-C; a background job may have SIGINT ignored.
    old_term = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        if todo:
            executor.run(todo, runner, record, limits)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        signal.signal(signal.SIGTERM, old_term)
        bar.close()
    return SweepOutcome(len(todo) + skipped, skipped, done, errors, interrupted, crashed=crashed)


@dataclass(frozen=True)
class ProcessPool:
    """The default executor: ``workers`` spawned processes on this machine (module doc)."""

    workers: int

    def run(self, todo: Sequence[RunSpec], runner: Runner, record: Record, limits: Limits) -> None:
        if limits.run_timeout is not None:
            runner = partial(_limited, runner, limits.run_timeout)
        _pool_loop(todo, runner, record, self.workers, limits.hard)


def _pool_loop(
    todo: Sequence[RunSpec],
    runner: Runner,
    record: Record,
    workers: int,
    hard_limit: float | None,
) -> None:
    """Run ``todo`` on a process pool; ``hard_limit`` (s) kills a hung worker."""
    clean = False
    n_workers = max(1, min(workers, len(todo) or 1))
    queue = deque(todo)
    in_flight: dict[Future, RunSpec] = {}
    started: dict[Future, float] = {}
    pool = _new_pool(n_workers)
    try:
        while queue or in_flight:
            broken = False
            while queue and len(in_flight) < n_workers:
                spec = queue.popleft()
                try:
                    fut = _submit(pool, runner, spec)
                    in_flight[fut], started[fut] = spec, time.monotonic()
                except BrokenProcessPool:  # a worker died since the last wait
                    queue.appendleft(spec)
                    broken = True
                    break
            if not broken:
                timeout = _next_deadline(started, in_flight, hard_limit)
                finished, _ = wait(in_flight, timeout=timeout, return_when=FIRST_COMPLETED)
                for fut in finished:
                    try:
                        row = fut.result()
                    except BrokenProcessPool:
                        broken = True
                        continue
                    del in_flight[fut], started[fut]
                    record(row)
            hung = [] if broken else _overdue(started, in_flight, hard_limit)
            if hung:
                for fut in hung:
                    record(error_row(in_flight.pop(fut), _hung_message(hard_limit or 0.0)))
                queue.extendleft(reversed(list(in_flight.values())))  # done again
                in_flight.clear()
                _stop_workers(pool)
                pool = _new_pool(n_workers)
            if broken:
                suspects = list(in_flight.values())
                in_flight.clear()
                _stop_workers(pool)
                for spec in suspects:
                    record(_run_alone(spec, runner, hard_limit))
                pool = _new_pool(n_workers)
        clean = True
    finally:
        if clean:
            pool.shutdown(wait=True)
        else:  # interrupted, or a row could not be written: stop at once
            _stop_workers(pool)
