"""Runners for the Dask executor tests; top-level so Dask workers can import them."""

from __future__ import annotations

import os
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
