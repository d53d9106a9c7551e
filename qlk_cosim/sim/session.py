"""Start and close SUMO; hand out one connection handle (libsumo module or traci Connection).

libsumo (default) runs SUMO in-process and allows one simulation at a time per process;
``backend="traci"`` runs SUMO as a subprocess; ``gui=True`` opens sumo-gui through traci.
"""

from __future__ import annotations

import inspect
import itertools
import os
import shutil
import subprocess
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

BACKENDS = ("libsumo", "traci")
STEP_LENGTH = 0.1  # s
CONNECT_EVERY = 0.05  # s between tries to connect to a SUMO that is starting
START_WAIT = 60.0  # s a SUMO we started may take to listen (a big network loads slowly)
START_PORT_TRIES = 3  # SUMO started on a fresh free port when it exits before listening


class ConnectError(OSError):
    """Nothing accepted a TraCI connection at the address within the wait."""


def sumo_binary(gui: bool = False) -> str:
    """Path of the sumo (or sumo-gui) binary from the eclipse-sumo package, else from PATH."""
    name = "sumo-gui" if gui else "sumo"
    try:
        import sumo

        cand = Path(sumo.SUMO_HOME) / "bin" / name
        if cand.is_file():
            return str(cand)
    except ImportError:
        pass
    found = shutil.which(name)
    if found is None:
        raise RuntimeError(f"cannot find the {name} binary (install eclipse-sumo)")
    return found


def sumo_args(sumocfg: Path, seed: int, extra: Sequence[str] = ()) -> list[str]:
    """Command-line options (without the binary) that every run uses."""
    return [
        "-c",
        str(sumocfg),
        "--seed",
        str(seed),
        "--step-length",
        str(STEP_LENGTH),
        "--lateral-resolution",
        "0.25",
        "--collision.action",
        "warn",
        "--collision.mingap-factor",
        "0",
        "--time-to-teleport",
        "-1",
        "--no-step-log",
        "true",
        "--no-warnings",
        "true",
        "--duration-log.disable",
        "true",
        *extra,
    ]


@dataclass
class Session:
    """An open SUMO simulation; ``conn`` has the TraCI domains (vehicle, simulation, ...)."""

    conn: Any
    backend: str
    step_length: float = STEP_LENGTH
    _closed: bool = field(default=False, repr=False)

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self.conn.close()

    def __enter__(self) -> Session:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def open_session(
    sumocfg: str | Path,
    seed: int,
    backend: str = "libsumo",
    gui: bool = False,
    extra_args: Sequence[str] = (),
) -> Session:
    """Start SUMO on ``sumocfg`` with ``seed``; ``gui`` implies the traci backend."""
    if backend not in BACKENDS:
        raise ValueError(f"backend: {backend!r} not in {BACKENDS}")
    args = sumo_args(Path(sumocfg), seed, extra_args)
    if gui:
        backend = "traci"
        args += ["--start", "--quit-on-end"]
    if backend == "libsumo":
        import libsumo

        libsumo.start([sumo_binary(False), *args])
        return Session(conn=libsumo, backend="libsumo")
    label = f"qlk-{os.getpid()}-{time.monotonic_ns()}-{next(itertools.count())}"
    return Session(conn=_start_traci([sumo_binary(gui), *args], label), backend="traci")


def connect(
    port: int,
    label: str,
    host: str = "localhost",
    wait: float = START_WAIT,
    proc: subprocess.Popen | None = None,
) -> Any:
    """A traci connection to SUMO at ``host:port`` stored under ``label``, tried every
    CONNECT_EVERY s for up to ``wait`` s without traci's own "Retrying" lines.

    ConnectError when nothing accepted it; traci's TraCIException when ``proc`` (the
    SUMO we started) exited first.
    """
    import traci

    deadline = time.monotonic() + wait
    while True:
        try:  # numRetries=0: one try, traci prints nothing
            return traci.connect(port, numRetries=0, host=host, proc=proc, label=label)
        except traci.FatalTraCIError:
            if time.monotonic() >= deadline:
                raise ConnectError(
                    f"nothing accepted a connection at {host}:{port} in {wait:g} s"
                ) from None
        time.sleep(CONNECT_EVERY)


def _start_traci(cmd: list[str], label: str, tries: int = START_PORT_TRIES) -> Any:
    """Start SUMO (``cmd`` without --remote-port) on a free port and connect to it, as
    ``traci.start`` does but without its retry lines and 1 s waits."""
    import traci
    from sumolib.miscutils import getFreeSocketPort

    port = getFreeSocketPort()
    proc = subprocess.Popen([*cmd, "--remote-port", str(port)])
    try:
        return connect(port, label, proc=proc)
    except traci.TraCIException:  # it exited before listening: the port taken?
        if tries <= 1:
            raise
    except BaseException:  # no connection (ConnectError) or interrupted: stop it
        proc.kill()
        proc.wait()
        raise
    return _start_traci(cmd, label, tries - 1)


class TimedConnection:
    """Wrap a connection so that every call into SUMO adds its duration to ``seconds``."""

    def __init__(self, conn: Any) -> None:
        self._conn = conn
        self.seconds = 0.0
        self.calls = 0

    def __getattr__(self, name: str) -> Any:
        target = getattr(self._conn, name)
        if inspect.isroutine(target):
            return self._wrap(target)
        return _TimedDomain(target, self)

    def _wrap(self, fn: Any) -> Any:
        def timed(*a: Any, **kw: Any) -> Any:
            t0 = time.perf_counter()
            try:
                return fn(*a, **kw)
            finally:
                self.seconds += time.perf_counter() - t0
                self.calls += 1

        return timed


class _TimedDomain:
    def __init__(self, domain: Any, owner: TimedConnection) -> None:
        self._domain = domain
        self._owner = owner

    def __getattr__(self, name: str) -> Any:
        target = getattr(self._domain, name)
        return self._owner._wrap(target) if inspect.isroutine(target) else target
