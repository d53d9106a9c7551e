"""Runners for sweep tests; top-level so spawned workers can import them."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path
from typing import Any

from qlk_cosim.experiments.runs import RunSpec, error_row, execute


def crash_on_seed_one(spec: RunSpec) -> dict[str, Any]:
    """Like ``execute``, but the worker process dies abruptly for seed 1 (a SUMO crash)."""
    if spec.seed == 1:
        os._exit(3)
    return execute(spec)


def fake_ok(spec: RunSpec) -> dict[str, Any]:
    """A finished ``ok`` row without running SUMO (for tests of the runs file and the pool)."""
    row = error_row(spec, "")
    row.update(status="ok", outcome="merge", time_to_merge=5.0, collision=False, timeout=False)
    return row


def sleep_forever(spec: RunSpec) -> dict[str, Any]:
    """Write this worker's pid into the folder $QLK_TEST_PIDS, then hang (a stuck run)."""
    (Path(os.environ["QLK_TEST_PIDS"]) / str(os.getpid())).touch()
    while True:
        time.sleep(1)


def hang_on_seed_one(spec: RunSpec) -> dict[str, Any]:
    """``fake_ok``, but the run of seed 1 hangs (in Python: the alarm can stop it)."""
    while spec.seed == 1:
        time.sleep(1)
    return fake_ok(spec)


def hang_deaf_on_seed_one(spec: RunSpec) -> dict[str, Any]:
    """Like ``hang_on_seed_one`` with SIGALRM ignored (like a hang inside C code)."""
    if spec.seed == 1:
        signal.signal(signal.SIGALRM, signal.SIG_IGN)
    return hang_on_seed_one(spec)
