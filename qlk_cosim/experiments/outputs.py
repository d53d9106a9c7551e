"""Checks that output locations can be written, made before any run starts.

Each check raises :class:`OutputError` naming the option and the path, e.g.
``--trace: out/t.csv is a directory``. Writability is tried, not read from permission
bits (root "may write" to /proc and /sys): a missing file is created and removed again,
a missing folder is probed by a temporary folder made and removed in its nearest
existing ancestor; nothing is left behind. An existing file is never taken over by an
output of another kind (:func:`check_kind`), and no two outputs of one command may be
the same file (:func:`check_distinct`).
"""

from __future__ import annotations

import csv
import os
import tempfile
from collections.abc import Iterable, Mapping
from pathlib import Path


class OutputError(ValueError):
    """An output path cannot be written; the message names the option and the path."""


def _existing_ancestor(path: Path) -> Path:
    p = path.absolute()
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def _reason(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


def _probe_folder(base: Path, p: Path, what: str) -> None:
    """Make and remove a temporary folder in the existing folder ``base``."""
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".qlk-probe-", dir=base))
    except OSError as exc:
        raise OutputError(f"{what}: {p}: {base} is not writable ({_reason(exc)})") from None


def _check_parent(p: Path, what: str) -> None:
    base = _existing_ancestor(p)
    if not base.is_dir():
        raise OutputError(f"{what}: {p}: {base} is a file, not a folder")
    if not os.access(base, os.W_OK | os.X_OK):
        raise OutputError(f"{what}: {p}: {base} is not writable")
    if base == p.absolute().parent:
        return  # the file itself is probed by the caller
    _probe_folder(base, p, what)


def check_dir(path: str | Path, what: str) -> None:
    """``path`` is, or can be created as, a writable folder (tried: a probe is made)."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise OutputError(f"{what}: {p} exists and is not a folder")
    if p.is_dir():
        if not os.access(p, os.W_OK | os.X_OK):
            raise OutputError(f"{what}: {p} is not writable")
        try:
            fd, name = tempfile.mkstemp(prefix=".qlk-probe-", dir=p)
            os.close(fd)
            os.unlink(name)
        except OSError as exc:
            raise OutputError(f"{what}: {p} is not writable ({_reason(exc)})") from None
        return
    _check_parent(p, what)
    if _existing_ancestor(p) == p.absolute().parent:
        _probe_folder(p.absolute().parent, p, what)


def check_file(path: str | Path, what: str) -> None:
    """``path`` is, or can be created as, a writable regular file (tried: an existing
    file is opened for appending, a missing one created and removed)."""
    p = Path(path)
    try:
        is_dir = p.is_dir()
    except OSError as exc:  # e.g. a symlink loop
        raise OutputError(f"{what}: {p}: {_reason(exc)}") from None
    if is_dir:
        raise OutputError(f"{what}: {p} is a directory")
    if p.exists():
        if not os.access(p, os.W_OK):
            raise OutputError(f"{what}: {p} is not writable")
        try:
            with p.open("ab"):
                pass
        except OSError as exc:
            raise OutputError(f"{what}: {p} is not writable ({_reason(exc)})") from None
        return
    if p.is_symlink():
        raise OutputError(f"{what}: {p} is a broken symbolic link")
    _check_parent(p, what)
    if _existing_ancestor(p) != p.absolute().parent:
        return  # its folder is still to be made; the probe folder was made and removed
    try:
        fd = os.open(p, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
    except OSError as exc:
        raise OutputError(f"{what}: {p} cannot be created ({_reason(exc)})") from None
    os.close(fd)
    os.unlink(p)


#: Columns that mark a file written by this package (see :func:`file_kind`).
_TRACE_MARK = ("time", "ego_x", "ego_lat")
_IMAGE_MAGIC = (b"\x89PNG", b"%PDF", b"<?xml", b"<svg")


def file_kind(path: str | Path) -> str:
    """What an existing file holds: "empty", "runs file" (a sweep's: run_id), "trace"
    (``run --trace``), "run rows" (``run --csv``: outcome, no run_id), "image", or
    "other" (anything else, e.g. a report's table)."""
    p = Path(path)
    try:
        with p.open("rb") as f:
            head = f.read(65536)
    except OSError:
        return "other"
    if not head.strip():
        return "empty"
    if head.startswith(_IMAGE_MAGIC):
        return "image"
    try:
        first = head.decode("utf-8").splitlines()[0]
        header = next(csv.reader([first]), [])
    except (UnicodeDecodeError, IndexError, csv.Error):
        return "other"
    if "run_id" in header:
        return "runs file"
    if all(c in header for c in _TRACE_MARK):
        return "trace"
    if "outcome" in header and "planner" in header:
        return "run rows"
    return "other"


_DESCRIBED = {
    "runs file": "a sweep's runs file",
    "trace": "an episode trace",
    "run rows": "a file of run rows (run --csv)",
    "image": "an image",
    "other": "a file of another kind (a table, or not written by qlk-cosim)",
}


def check_kind(path: str | Path, what: str, allowed: Iterable[str]) -> None:
    """An existing non-empty file at ``path`` must be of a kind in ``allowed``
    (:func:`file_kind`): an output never replaces results of another kind."""
    p = Path(path)
    if not p.is_file():
        return
    kind = file_kind(p)
    if kind == "empty" or kind in set(allowed):
        return
    raise OutputError(
        f"{what}: {p} exists and is {_DESCRIBED[kind]}; it would be overwritten: "
        "choose another path (or move that file away)"
    )


def _identity(path: str | Path) -> tuple[int, int] | str:
    p = Path(path)
    try:
        st = p.stat()
        return (st.st_dev, st.st_ino)
    except OSError:
        return os.path.realpath(p)


def check_distinct(outputs: Mapping[str, str | Path | None]) -> None:
    """No two outputs of one command (option -> path; None: not given) are one file."""
    seen: dict[tuple[int, int] | str, str] = {}
    for what, path in outputs.items():
        if path is None or path == "":
            continue
        key = _identity(path)
        if key in seen:
            raise OutputError(
                f"{what}: {path} is also the {seen[key]} of this command; one would "
                "overwrite the other: give each output its own path"
            )
        seen[key] = what


def check_run_csv(path: str | Path, what: str = "--csv") -> None:
    """A ``run`` CSV: writable, and not a sweep's runs file (those rows need a run id),
    a trace or another file that does not hold run rows."""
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
    check_kind(p, what, ("run rows",))


def bad_image_path(path: str, flag: str) -> str:
    """The error message for an image path the figure cannot be saved as, else ""."""
    from qlk_cosim.plots.episode import image_formats

    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in image_formats():
        return f"{flag}: {path}: unknown image format {suffix!r} (use .png, .pdf or .svg)"
    return ""
