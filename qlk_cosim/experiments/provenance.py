"""Provenance of a run: the commit of the code that made it."""

from __future__ import annotations

import subprocess
from functools import cache
from pathlib import Path

#: Paths whose changes do not make a checkout dirty: the outputs a sweep writes itself
#: (a resumed sweep rewrites results/table2/runs.csv while it runs).
OUTPUT_PATHS = ("results",)
#: The checkout this package runs from.
CODE_ROOT = Path(__file__).resolve().parents[2]  # the repository (qlk_cosim/experiments/..)


def commit_of(root: Path) -> str:
    """Short commit of the git checkout at ``root``, with ``+dirty`` when tracked files
    outside OUTPUT_PATHS differ from it; "" outside a checkout."""
    excludes = [f":(exclude){p}" for p in OUTPUT_PATHS]
    try:
        sha = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=root, capture_output=True, text=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no", "--", ".", *excludes],
            cwd=root,
            capture_output=True,
            text=True,
        ).stdout.strip()
    except OSError:
        return ""
    return sha + ("+dirty" if dirty and sha else "")


@cache
def code_commit() -> str:
    """Short commit of this package's checkout (see ``commit_of``)."""
    return commit_of(CODE_ROOT)
