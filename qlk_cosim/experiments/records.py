"""Tidy CSV output: append one row per run; write per-step traces."""

from __future__ import annotations

import csv
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from qlk_cosim.experiments.runsfile import (
    csv_text,
    header_change,
    keep_original,
    parse_rows,
    read_text,
    warn_widened,
)


def append_row(path: str | Path, row: Mapping[str, Any]) -> None:
    """Append ``row`` to the CSV at ``path`` (header written when the file is new).

    An existing file keeps its column order. A file written by an older version (its
    header lacks columns of ``row`` but has no column ``row`` lacks) is first rewritten
    under ``row``'s columns, the original kept as ``<name>.pre-migration-<n>``; any other
    header without all of ``row``'s columns is a ValueError naming the file.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.exists() and path.stat().st_size > 0:
        with path.open(newline="") as f:
            header = next(csv.reader(f))
        extra = set(row) - set(header)
        if extra and set(header) <= set(row):
            header = _widen(path, header, list(row))
        elif extra:
            raise ValueError(f"{path}: columns {sorted(extra)} not in the existing header")
        with path.open("a", newline="") as f:
            csv.DictWriter(f, fieldnames=header).writerow(row)
        return
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(row))
        w.writeheader()
        w.writerow(row)


def _widen(path: Path, old: list[str], header: list[str]) -> list[str]:
    """Rewrite the CSV at ``path`` under ``header`` (old rows, new cells empty), keeping
    the original as a backup; returns ``header``."""
    text = read_text(path)
    missing = header_change(path, old, header)
    rows = parse_rows(path, text)[1]
    backup = keep_original(path, text)
    tmp = path.with_name(f".{path.name}.widening")
    tmp.write_text(csv_text(header, rows), encoding="utf-8", newline="")
    os.replace(tmp, path)
    warn_widened(path, missing, backup)
    return header


def write_rows(path: str | Path, rows: Sequence[Mapping[str, Any]]) -> None:
    """Write ``rows`` (union of their keys, in first-seen order) to a new CSV at ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fields: dict[str, None] = {}
    for r in rows:
        fields.update(dict.fromkeys(r))
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(fields), restval="")
        w.writeheader()
        w.writerows(rows)
