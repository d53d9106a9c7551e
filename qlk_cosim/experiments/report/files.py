"""The name of every file a report writes, in one registry: the writers build their
paths from it (:meth:`ReportFiles.path`) and the output checks read it, so no table
can be written over a runs file or a file of another kind without the checks knowing
its name."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from qlk_cosim.experiments.outputs import OutputError, check_distinct, check_kind


@dataclass(frozen=True)
class ReportFiles:
    """The files of one report kind: ``stem`` followed by each part's suffix."""

    stem: str
    #: Part -> what follows the stem in its file name, e.g. "paired" -> "_paired.csv".
    parts: Mapping[str, str]

    def path(self, out: str | Path, part: str, stem: str | None = None) -> Path:
        """The file of ``part`` in ``out`` (``stem``: instead of the default stem)."""
        return Path(out) / f"{stem or self.stem}{self.parts[part]}"

    def names(self) -> tuple[str, ...]:
        """Every file name of this report with its default stem."""
        return tuple(self.stem + suffix for suffix in self.parts.values())


TABLE2 = ReportFiles(
    "table2",
    {
        "csv": ".csv",
        "md": ".md",
        "png": ".png",
        "paired": "_paired.csv",
        "time_split": "_time_split.csv",
        "time_split_png": "_time_split.png",
    },
)
ANYTIME = ReportFiles("anytime", {"csv": ".csv", "md": ".md", "png": ".png"})
TABLE1 = ReportFiles(
    "table1",
    {
        "csv": ".csv",
        "md": ".md",
        "types": "_types.csv",
        "humans": "_humans.csv",
        "calibration": "_calibration.csv",
    },
)
#: Report kind (``qlk-cosim report --kind``) -> its files.
REPORTS = {"table2": TABLE2, "anytime": ANYTIME, "table1": TABLE1}


def report_outputs(out: str | Path, kind: str) -> dict[str, Path]:
    """The report's files in ``out`` for ``kind`` ("auto": every kind's), by name."""
    kinds = list(REPORTS) if kind == "auto" else [kind]
    return {f"table {n}": Path(out) / n for k in kinds for n in REPORTS[k].names()}


def check_report_outputs(out: str | Path, kind: str, inputs: Mapping[str, Path]) -> None:
    """The tables a report writes into ``out`` overwrite neither ``inputs`` (what ->
    path, e.g. the runs file) nor an existing file that is not a table."""
    tables = report_outputs(out, kind)
    check_distinct({**inputs, **tables})
    for what, p in tables.items():
        check_kind(p, what, ("other", "image"))


def check_not_report_name(path: str | Path, what: str) -> None:
    """OutputError unless ``path``'s name differs from every file any report writes
    (compared without case, as a case-insensitive file system would): a runs file so
    named would be overwritten by the report of its own folder."""
    name = Path(path).name
    for kind, files in REPORTS.items():
        if name.casefold() in (n.casefold() for n in files.names()):
            raise OutputError(
                f"{what}: {path} is named like a file the {kind} report writes "
                "into its folder; the report would overwrite it: rename the runs file"
            )
