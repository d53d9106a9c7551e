"""Real second processes for the tests: one that holds a Q-table cache lock and does
nothing else (a stuck builder), and reading a child's output up to a known line."""

from __future__ import annotations

import contextlib
import os
import select
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import IO

#: Takes the lock of the cache file argv[1] as a builder does, says so, and sleeps.
_HOLD = """
import sys, time
from pathlib import Path
from planner.levelk import _build_lock
with _build_lock(Path(sys.argv[1])):
    print("locked", flush=True)
    time.sleep(600)
"""
ROOT = Path(__file__).resolve().parent.parent


def read_until(stream: IO[bytes], text: str, timeout: float = 120.0) -> str:
    """What ``stream`` (a child's binary pipe) gives until ``text`` appears in it, it
    ends, or ``timeout`` s pass."""
    got = b""
    deadline = time.monotonic() + timeout
    while text.encode() not in got:
        left = deadline - time.monotonic()
        if left <= 0 or not select.select([stream], [], [], left)[0]:
            break
        chunk = os.read(stream.fileno(), 4096)
        if not chunk:
            break
        got += chunk
    return got.decode()


@contextlib.contextmanager
def lock_held(cache_file: Path) -> Iterator[subprocess.Popen]:
    """A live process holding the build lock of ``cache_file`` (killed at the end)."""
    proc = subprocess.Popen(
        [sys.executable, "-c", _HOLD, str(cache_file)], stdout=subprocess.PIPE, cwd=ROOT
    )
    try:
        assert proc.stdout is not None
        said = read_until(proc.stdout, "locked")
        assert "locked" in said, f"the holder did not take the lock: {said!r}"
        yield proc
    finally:
        proc.kill()
        proc.wait(timeout=60)
