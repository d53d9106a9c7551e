"""Runners for the Dask executor tests; top-level so Dask workers can import them."""

from __future__ import annotations

import os
import signal
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from qlk_cosim.experiments.runs import RunSpec, execute
from qlk_cosim.sim.session import open_session


@dataclass(frozen=True)
class KillOnce:
    """``execute``, except: the first attempt of seed 1 opens SUMO, writes its worker's pid
    to ``<folder>/pid`` and waits to be killed; every attempt of seed 2 dies at once."""

    folder: str

    def __call__(self, spec: RunSpec) -> dict[str, Any]:
        marks = Path(self.folder)
        if spec.seed == 2:
            os._exit(3)
        if spec.seed == 1 and not (marks / "started").exists():
            (marks / "started").touch()
            with open_session(spec.scenario_file, spec.seed) as session:
                session.conn.simulationStep()
                (marks / "pid.tmp").write_text(str(os.getpid()))
                (marks / "pid.tmp").rename(marks / "pid")
                while True:
                    time.sleep(0.5)
        return execute(spec)


@dataclass(frozen=True)
class DieEveryTime:
    """Appends a line to ``<folder>/attempts`` for every attempt of a run, then ends its
    worker process (a run that crashes its worker each time)."""

    folder: str

    def __call__(self, spec: RunSpec) -> dict[str, Any]:
        with open(Path(self.folder) / "attempts", "a") as f:
            f.write(f"{spec.run_id}\n")
        os._exit(3)


#: Folder of the start marks of ``dask_setup`` (unset: it does nothing).
STARTS_ENV = "QLK_TEST_DASK_STARTS"
#: ``once``: the first worker to start dies; ``always``: every worker dies.
DIE_ENV = "QLK_TEST_DASK_DIE"


def dask_setup(worker: object) -> None:
    """A worker preload (``distributed.worker.preload: [dask_helpers]``): the worker
    process kills itself while starting, as $QLK_TEST_DASK_DIE says."""
    folder, mode = os.environ.get(STARTS_ENV), os.environ.get(DIE_ENV)
    if not folder or mode not in ("once", "always"):
        return
    if mode == "once":
        try:
            os.close(os.open(Path(folder) / "died", os.O_CREAT | os.O_EXCL | os.O_WRONLY))
        except FileExistsError:
            return
    os.kill(os.getpid(), signal.SIGKILL)
