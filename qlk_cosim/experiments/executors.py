"""Sweeps on Dask distributed: an :class:`~qlk_cosim.experiments.sweep.Executor` for a cluster.

``DaskExecutor(scheduler="tcp://HOST:8786")`` submits every pending run to an existing
Dask cluster; ``DaskExecutor()`` starts a ``distributed.LocalCluster`` of ``workers``
processes with one thread each (libsumo allows one simulation per process). Dask is an
optional dependency (``pip install .[cluster]``), imported only when a run starts.

- A LocalCluster listens on 127.0.0.1 with TLS and certificates made for it alone
  (``Security.temporary()``): no other client, of this user or another, can connect to
  its scheduler or workers and run code there. A worker that dies while starting is
  left out with one warning line; none started is a ``ClusterError``.
- A ``tls://`` scheduler is reached with the certificate files of :class:`TlsFiles`
  (else Dask's ``distributed.comm.tls`` config). Before connecting, :func:`probe` checks
  that a Dask server answers at the address (it speaks first: an 8-byte frame length),
  so a service that is not Dask gives a ``ClusterError`` within ``connect_timeout`` s
  instead of a hang or an attempt to allocate what its bytes read as a length.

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

import contextlib
import ctypes
import logging
import os
import re
import resource
import socket
import ssl
import sys
import threading
import uuid
from collections.abc import Iterator, Sequence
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


#: Most LocalCluster workers per core (more would only wait for the cores).
WORKERS_PER_CORE = 8
#: File descriptors one LocalCluster worker holds in the sweep's process (9 measured:
#: its nanny's pipes and connections), and those kept for everything else.
FDS_PER_WORKER = 16
FDS_RESERVED = 256
#: Seconds a scheduler has to answer: to accept the connection and send its handshake
#: (a Dask server does at once), and to finish connecting the client.
CONNECT_TIMEOUT = 10.0
NO_TLS_FILES = (
    "no TLS certificates: give --tls-ca-file, --tls-cert and --tls-key (or Dask's "
    "distributed.comm.tls config)"
)
#: Longest first frame (bytes) a Dask server's handshake may announce.
MAX_HANDSHAKE = 1 << 20


class ClusterError(RuntimeError):
    """The Dask cluster cannot be reached or lost the runs; the message says which."""


def max_local_workers() -> int:
    """Most workers of a LocalCluster here: ``WORKERS_PER_CORE`` per core, and as many as
    the open-file limit (``RLIMIT_NOFILE``, ``ulimit -n``) leaves room for."""
    cores = os.cpu_count() or 1
    soft, _ = resource.getrlimit(resource.RLIMIT_NOFILE)
    by_cores = cores * WORKERS_PER_CORE
    if soft == resource.RLIM_INFINITY:
        return by_cores
    return max(1, min(by_cores, (soft - FDS_RESERVED) // FDS_PER_WORKER))


_ADDRESS = re.compile(r"(tcp|tls)://(\[[0-9A-Fa-f:.]+\]|[^\s/:\[\]@]+):(\d{1,5})")


def parse_scheduler(address: str) -> tuple[str, str, int]:
    """(scheme, host, port) of ``tcp://HOST:PORT`` or ``tls://HOST:PORT``; ValueError
    saying what is wrong otherwise."""
    m = _ADDRESS.fullmatch(address)
    if m is None or not 0 < int(m[3]) < 65536:
        raise ValueError(
            f"{address!r} is not a Dask scheduler address (tcp://HOST:PORT or tls://HOST:PORT)"
        )
    return m[1], m[2].strip("[]"), int(m[3])


@dataclass(frozen=True)
class TlsFiles:
    """PEM files of a TLS scheduler's certificate authority and of this client's
    certificate and key (``dask scheduler --tls-ca-file/--tls-cert/--tls-key``)."""

    ca_file: str
    cert: str
    key: str

    def security(self) -> Any:
        from distributed.security import Security

        return Security(
            tls_ca_file=self.ca_file,
            tls_client_cert=self.cert,
            tls_client_key=self.key,
            require_encryption=True,
        )


def _recv_exactly(sock: socket.socket, n: int) -> bytes:
    data = b""
    while len(data) < n:
        chunk = sock.recv(n - len(data))
        if not chunk:
            break
        data += chunk
    return data


def probe(address: str, security: Any, timeout: float) -> None:
    """ClusterError naming ``--scheduler`` and ``address`` unless a Dask server answers
    there within ``timeout`` s: it sends its handshake first, an 8-byte little-endian
    length then the frames (read here: the length only, never the frames)."""
    scheme, host, port = parse_scheduler(address)
    what = f"--scheduler {address}"
    ctx = security.get_connection_args("client").get("ssl_context")
    if scheme == "tls" and ctx is None:
        raise ClusterError(f"{what}: {NO_TLS_FILES}")
    try:
        with socket.create_connection((host, port), timeout=timeout) as raw:
            sock = raw
            if ctx is not None:
                sock = ctx.wrap_socket(raw, server_hostname=None)
            head = _recv_exactly(sock, 8)
    except TimeoutError:
        raise ClusterError(
            f"{what}: no Dask handshake within {timeout:g} s (not a Dask scheduler?)"
        ) from None
    except ssl.SSLError as exc:
        raise ClusterError(
            f"{what}: TLS handshake failed ({exc.reason or exc}): not a TLS scheduler, or "
            "one of other certificates"
        ) from None
    except OSError as exc:
        raise ClusterError(f"{what}: cannot connect ({exc.strerror or exc})") from None
    size = int.from_bytes(head, "little")
    if len(head) < 8 or not 0 < size <= MAX_HANDSHAKE:
        raise ClusterError(
            f"{what}: answered {head!r}, not a Dask handshake (not a Dask scheduler?)"
        )


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Keep Dask's and asyncio's log lines about workers that failed to start to
    ourselves (they are summed up in one warning)."""
    loggers = [logging.getLogger(n) for n in ("distributed", "asyncio")]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        for lg, level in zip(loggers, levels, strict=True):
            lg.setLevel(level)


def _start_workers(cluster: Any, n: int) -> int:
    """Start ``n`` workers on ``cluster`` (a LocalCluster without any); drop those that
    failed to start; the number that run."""
    import gc

    from distributed.core import Status

    for _ in range(n):
        cluster.worker_spec.update(cluster.new_worker_spec())
    with _quiet():
        with contextlib.suppress(Exception):  # some workers failed: counted below
            cluster.sync(cluster._correct_state)
        gc.collect()  # the failed starts' tasks, logged (quietly) when collected
    for name, worker in list(cluster.workers.items()):
        if worker.status != Status.running:
            del cluster.workers[name]
            cluster.worker_spec.pop(name, None)
    return len(cluster.workers)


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
    """Runs on Dask distributed: the cluster at ``scheduler`` (``tcp://HOST:PORT`` or
    ``tls://HOST:PORT`` with ``tls``), or with ``scheduler=None`` a LocalCluster of
    ``workers`` processes, one thread each, only this process can connect to."""

    scheduler: str | None = None
    workers: int = 2
    allowed_failures: int = ALLOWED_FAILURES
    connect_timeout: float = CONNECT_TIMEOUT  # s
    tls: TlsFiles | None = None

    def _security(self) -> Any:
        from distributed.security import Security

        return self.tls.security() if self.tls is not None else Security()

    def has_tls(self) -> bool:
        """Whether this client has TLS certificates (``tls``, else Dask's config)."""
        return self._security().get_connection_args("client").get("ssl_context") is not None

    def check(self) -> None:
        """ClusterError unless the scheduler answers as a Dask server (module doc);
        nothing to check for a LocalCluster."""
        if self.scheduler is not None:
            probe(self.scheduler, self._security(), self.connect_timeout)

    def connect(self) -> tuple[Any, Any]:
        """(a client, the LocalCluster it started or None); ClusterError if it cannot."""
        import dask
        from distributed import Client

        if self.scheduler is None:
            return self._local_client()
        self.check()
        timeouts = {"distributed.comm.timeouts.connect": f"{self.connect_timeout}s"}
        try:
            with dask.config.set(timeouts):
                client = Client(
                    self.scheduler, security=self._security(), timeout=self.connect_timeout
                )
            return client, None
        except Exception as exc:  # any failure to connect is one line
            raise ClusterError(
                f"--scheduler {self.scheduler}: cannot connect ({type(exc).__name__}: {exc})"
            ) from None

    def _local_client(self) -> tuple[Any, Any]:
        """A client of a new TLS LocalCluster of ``workers`` workers (module doc)."""
        import dask
        from distributed import Client, LocalCluster
        from distributed.security import Security

        security = Security.temporary()  # certificates of this cluster alone, in memory
        with dask.config.set(SCHEDULER_CONFIG | {ALLOWED_KEY: self.allowed_failures}):
            cluster = LocalCluster(
                n_workers=0,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=None,
                silence_logs=logging.ERROR,
                security=security,
            )
            try:
                started = _start_workers(cluster, self.workers)
                if started == 0:
                    raise ClusterError(
                        f"--cluster local: none of the {self.workers} Dask workers started "
                        "(each worker process died while starting)"
                    )
                if started < self.workers:
                    print(
                        f"qlk-cosim: warning: {self.workers - started} of {self.workers} Dask "
                        f"workers died while starting; the sweep goes on with {started}",
                        file=sys.stderr,
                    )
                return Client(cluster, security=security), cluster
            except BaseException:
                cluster.close()
                raise

    def run(self, todo: Sequence[RunSpec], runner: Runner, record: Record, limits: Limits) -> None:
        from distributed import as_completed
        from distributed.scheduler import KilledWorker

        client, cluster = self.connect()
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
