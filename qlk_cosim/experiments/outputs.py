"""Checks that output locations can be written, made before any run starts.

Each check raises :class:`OutputError` naming the option and the path, e.g.
``--trace: out/t.csv is a directory``; nothing is created.
"""

from __future__ import annotations

import csv
import os
from pathlib import Path


class OutputError(ValueError):
    """An output path cannot be written; the message names the option and the path."""


def _existing_ancestor(path: Path) -> Path:
    p = path.absolute()
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def _check_parent(p: Path, what: str) -> None:
    base = _existing_ancestor(p)
    if not base.is_dir():
        raise OutputError(f"{what}: {p}: {base} is a file, not a folder")
    if not os.access(base, os.W_OK | os.X_OK):
        raise OutputError(f"{what}: {p}: {base} is not writable")


def check_dir(path: str | Path, what: str) -> None:
    """``path`` is, or can be created as, a writable folder."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise OutputError(f"{what}: {p} exists and is not a folder")
    _check_parent(p, what)


def check_file(path: str | Path, what: str) -> None:
    """``path`` is, or can be created as, a writable regular file."""
    p = Path(path)
    if p.is_dir():
        raise OutputError(f"{what}: {p} is a directory")
    if p.exists():
        if not os.access(p, os.W_OK):
            raise OutputError(f"{what}: {p} is not writable")
        return
    _check_parent(p, what)


def check_run_csv(path: str | Path, what: str = "--csv") -> None:
    """A ``run`` CSV: writable, and not a sweep's runs file (those rows need a run id)."""
    check_file(path, what)
    p = Path(path)
    if not p.is_file() or p.stat().st_size == 0:
        return
    try:
        with p.open(newline="", encoding="utf-8") as f:
            header = next(csv.reader(f), [])
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise OutputError(f"{what}: {p}: cannot read its header ({exc})") from exc
    if "run_id" in header:
        raise OutputError(
            f"{what}: {p} is a sweep's runs file (it has run_id); write run rows elsewhere"
        )
