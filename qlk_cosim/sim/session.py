"""Start and close SUMO; hand out one connection handle (libsumo module or traci Connection).

libsumo (default) runs SUMO in-process and allows one simulation at a time per process;
``backend="traci"`` runs SUMO as a subprocess; ``gui=True`` opens sumo-gui through traci.
"""

from __future__ import annotations

import inspect
import itertools
import os
import shutil
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

BACKENDS = ("libsumo", "traci")
STEP_LENGTH = 0.1  # s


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
    import traci

    label = f"qlk-{os.getpid()}-{time.monotonic_ns()}-{next(itertools.count())}"
    traci.start([sumo_binary(gui), *args], label=label)
    return Session(conn=traci.getConnection(label), backend="traci")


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
