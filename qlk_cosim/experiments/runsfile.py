"""The runs CSV of a sweep: locked, appended one whole row at a time, torn tails quarantined.

- Lock: an exclusive ``flock`` on the file for as long as a :class:`RunsFile` is open, so a
  second sweep on the same file fails at once (:class:`RunsFileError`) instead of doing
  every run again.
- Append: the row is formatted in memory, written with one ``write`` on an ``O_APPEND``
  descriptor and fsynced; if the write fails or is short (disk full), the file is cut
  back to its previous size, so no partial row stays behind.
- Open: a last line without its newline, or with the wrong number of fields (a crash or a
  full disk during an older append), is moved to ``<name>.torn-<n>`` with a warning; the
  run is missing again and the next sweep does it. A bad line elsewhere is an error that
  names the line.
- Older files: a header that lacks only columns this version writes (a runs CSV of an
  older version) is widened under the lock: the original is kept as
  ``<name>.pre-migration-<n>``, the rows are rewritten with the new columns empty and
  still count as done. A header with a column this version does not write is an error.
- Superseded rows (``sweep --rerun-before``): moved to ``<name>.superseded-<n>`` under the
  lock, so their runs are done again.
"""

from __future__ import annotations

import csv
import errno
import fcntl
import io
import logging
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

log = logging.getLogger(__name__)


class RunsFileError(ValueError):
    """The runs CSV is locked, has another header, or a bad row; the message names the file."""


def header_change(path: Path, old: Sequence[str], new: Sequence[str]) -> list[str]:
    """Columns of ``new`` missing from the file header ``old`` (empty: same header).

    Raises RunsFileError naming ``path`` unless ``old`` is ``new`` with columns left out
    (an older version's file): a column ``new`` lacks, or a repeated one.
    """
    if list(old) == list(new):
        return []
    extra = [c for c in old if c not in new]
    if extra or len(set(old)) != len(old):
        what = f"columns {extra}" if extra else "repeated columns"
        raise RunsFileError(
            f"{path}: header has {what} this version does not write (written by other "
            "code?); use another --out or move the file"
        )
    return [c for c in new if c not in old]


def csv_text(header: Sequence[str], rows: Sequence[Mapping[str, Any]]) -> str:
    """``rows`` as CSV text under ``header`` (header line first; absent cells empty)."""
    buf = io.StringIO(newline="")
    w = csv.DictWriter(buf, fieldnames=list(header), restval="")
    w.writeheader()
    w.writerows(rows)
    return buf.getvalue()


def free_name(path: Path, kind: str) -> Path:
    """``<name>.<kind>-<n>`` next to ``path``, the first ``n`` not taken."""
    n = 1
    while (out := path.with_name(f"{path.name}.{kind}-{n}")).exists():
        n += 1
    return out


def keep_aside(path: Path, kind: str, text: str) -> Path:
    """Write ``text`` to ``free_name(path, kind)``, fsynced; returns that path."""
    out = free_name(path, kind)
    with out.open("w", encoding="utf-8", newline="") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    return out


def keep_original(path: Path, text: str) -> Path:
    """Keep ``text`` (a file's content before it is widened) as
    ``<name>.pre-migration-<n>`` (:func:`keep_aside`)."""
    return keep_aside(path, "pre-migration", text)


def warn_widened(path: Path, missing: Sequence[str], backup: Path, note: str = "") -> None:
    """Log that ``path`` got the empty columns ``missing``, its original kept at ``backup``."""
    log.warning(
        "%s: written by an older version (no column %s); added the column(s) empty and "
        "kept the original as %s%s",
        path,
        ", ".join(missing),
        backup,
        note,
    )


def _records(text: str) -> list[tuple[int, int, list[str]]]:
    """(line number from 1, character offset, fields) of every CSV record of ``text``.

    A quoted field may span lines; an unterminated quote at the end gives a partial
    record rather than an error.
    """
    lines = io.StringIO(text, newline="").readlines()
    offsets = [0]
    for ln in lines:
        offsets.append(offsets[-1] + len(ln))
    reader = csv.reader(iter(lines))
    out: list[tuple[int, int, list[str]]] = []
    while True:
        start = reader.line_num
        try:
            fields = next(reader)
        except StopIteration:
            return out
        except csv.Error:
            out.append((start + 1, offsets[start], []))
            return out
        out.append((start + 1, offsets[start], fields))


def parse_rows(path: Path, text: str) -> tuple[list[str], list[dict[str, str]]]:
    """Header and rows of CSV ``text``; a row with a wrong field count names its line.

    Raises RunsFileError ``<path>: line N: ...`` (N counts physical lines from 1).
    """
    recs = _records(text)
    if not recs:
        return [], []
    header = recs[0][2]
    rows = []
    for line, _, fields in recs[1:]:
        if len(fields) != len(header):
            raise RunsFileError(
                f"{path}: line {line}: {len(fields)} fields, the header has {len(header)} "
                "(a torn or glued row?)"
            )
        rows.append(dict(zip(header, fields, strict=True)))
    return header, rows


def read_rows(path: str | Path) -> list[dict[str, str]]:
    """Every row of the CSV at ``path`` (RunsFileError naming a bad line)."""
    p = Path(path)
    return parse_rows(p, read_text(p))[1]


def read_text(path: Path) -> str:
    """The UTF-8 text of ``path`` (RunsFileError naming the byte that is not)."""
    try:
        return path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise RunsFileError(f"{path}: not UTF-8 text at byte {exc.start}") from exc


def torn_tail(text: str, n_fields: int) -> tuple[int, int] | None:
    """(line, character offset) of an incomplete last row, or None if it is whole.

    Incomplete: no newline at the end, or a field count other than ``n_fields``.
    """
    recs = _records(text)
    if len(recs) < 2:
        return None
    line, offset, fields = recs[-1]
    if text.endswith("\n") and len(fields) == n_fields:
        return None
    return line, offset


def _cell(x: Any) -> str:
    return "" if x is None else str(x)


class RunsFile:
    """An open, exclusively locked runs CSV with a fixed header (use as a context manager)."""

    def __init__(self, path: str | Path, header: Sequence[str]) -> None:
        self.path = Path(path)
        self.header = list(header)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._fd = os.open(self.path, os.O_RDWR | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            self._lock()
            self._rows = self._load()
        except BaseException:
            os.close(self._fd)
            raise

    def _lock(self) -> None:
        try:
            fcntl.flock(self._fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise
            raise RunsFileError(
                f"{self.path}: in use by another sweep (the file is locked); "
                "wait for it to finish or use another --out"
            ) from None

    def _load(self) -> list[dict[str, str]]:
        text = read_text(self.path)
        if not text:
            return []
        first = next(csv.reader(io.StringIO(text, newline="")), [])
        missing = header_change(self.path, first, self.header)
        torn = torn_tail(text, len(first))
        if torn is not None:
            text = self._quarantine(text, *torn)
        rows = parse_rows(self.path, text)[1]
        if missing:
            self._widen(text, rows, missing)
        return [{c: r.get(c, "") for c in self.header} for r in rows]

    def _widen(self, text: str, rows: list[dict[str, str]], missing: list[str]) -> None:
        """Rewrite the file under this version's header, the original kept as a backup."""
        backup = keep_original(self.path, text)
        self._rewrite(rows)
        note = (
            f". Its {len(rows)} rows are kept and count as done unless the sweep's "
            "--rerun-before, --rerun-changed or --retry-errors selects them; move the "
            "file to run them all again"
        )
        warn_widened(self.path, missing, backup, note)

    def _rewrite(self, rows: Sequence[Mapping[str, Any]]) -> None:
        """Replace the file's content by ``rows`` under this version's header, fsynced."""
        data = csv_text(self.header, rows).encode("utf-8")
        os.ftruncate(self._fd, 0)
        view = memoryview(data)
        while view:
            view = view[os.write(self._fd, view) :]
        os.fsync(self._fd)

    def supersede(self, ids: set[str]) -> Path | None:
        """Move the rows whose run id is in ``ids`` to ``<name>.superseded-<n>`` (the first
        ``n`` not taken, written and fsynced first), so they count as not done; returns
        that path, or None when no row matched."""
        return self.set_aside(lambda r: r["run_id"] in ids, "superseded")

    def set_aside(self, out: Callable[[Mapping[str, str]], bool], why: str) -> Path | None:
        """Move the rows for which ``out`` holds to ``<name>.<why>-<n>`` (as
        :meth:`supersede`); returns that path, or None when no row matched."""
        old = [r for r in self._rows if out(r)]
        if not old:
            return None
        kept = keep_aside(self.path, why, csv_text(self.header, old))
        self._rows = [r for r in self._rows if not out(r)]
        self._rewrite(self._rows)
        return kept

    def _quarantine(self, text: str, line: int, cut: int) -> str:
        keep = text[:cut].encode("utf-8")
        q = free_name(self.path, "torn")
        q.write_text(text[cut:], encoding="utf-8", newline="")
        os.ftruncate(self._fd, len(keep))
        os.fsync(self._fd)
        log.warning(
            "%s: line %d is an incomplete row (an interrupted append); moved it to %s, "
            "its run will be done again",
            self.path,
            line,
            q,
        )
        return text[:cut]

    def rows(self) -> list[dict[str, str]]:
        """The rows read when opening plus those appended since."""
        return list(self._rows)

    def finished_ids(self, include_errors: bool = True) -> set[str]:
        return {r["run_id"] for r in self._rows if include_errors or r.get("status") == "ok"}

    def append(self, row: Mapping[str, Any]) -> None:
        """Write ``row`` (header first if the file is empty) as one fsynced write.

        On a failed or short write the file is cut back to its size before, then the
        OSError is raised.
        """
        unknown = set(row) - set(self.header)
        if unknown:
            raise ValueError(f"{self.path}: columns {sorted(unknown)} not in the header")
        buf = io.StringIO(newline="")
        w = csv.DictWriter(buf, fieldnames=self.header, restval="")
        size = os.fstat(self._fd).st_size
        if size == 0:
            w.writeheader()
        w.writerow(row)
        data = buf.getvalue().encode("utf-8")
        try:
            written = os.write(self._fd, data)
            if written != len(data):
                msg = f"short write, {written} of {len(data)} bytes (disk full?)"
                raise OSError(errno.ENOSPC, msg)
            os.fsync(self._fd)
        except OSError:
            os.ftruncate(self._fd, size)
            raise
        self._rows.append({c: _cell(row.get(c)) for c in self.header})

    def close(self) -> None:
        if self._fd >= 0:
            os.close(self._fd)  # releases the lock
            self._fd = -1

    def __enter__(self) -> RunsFile:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
