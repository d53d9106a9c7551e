"""Reading a runs CSV for the reports: one row per run id, and `report` of a CSV it
cannot tabulate says what is wrong and where (exit 2, one line, nothing written)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from report_rows import lane_change_row

from qlk_cosim.cli import main
from qlk_cosim.experiments.records import write_rows
from qlk_cosim.experiments.report import read_runs
from qlk_cosim.experiments.report.rows import check_runs_rows


def _runs_file(path: Path, **cells: Any) -> None:
    """A runs CSV of one merged run (run_id abc) and ``cells`` changed in a second run."""
    write_rows(path, [lane_change_row("qlk", 0, run_id="abc"), lane_change_row("qlk", 1, **cells)])


def _refused(runs, capsys: pytest.CaptureFixture[str]) -> str:
    """``report`` of ``runs`` exits 2 with one line and writes nothing; that line."""
    assert main(["report", str(runs)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert list(runs.parent.iterdir()) == [runs]
    return err


def test_a_repeated_run_id_counts_once_and_the_last_row_wins(tmp_path: Path) -> None:
    rows = [
        lane_change_row("qlk", 0, status="error", error="x"),
        lane_change_row("qlk", 0),
        lane_change_row("qlk", 1),
    ]
    write_rows(tmp_path / "runs.csv", rows)
    got = read_runs(tmp_path / "runs.csv")
    assert [r["status"] for r in got] == ["ok", "ok"]


def test_report_on_another_programs_csv_says_it_is_not_a_runs_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    other = tmp_path / "other.csv"
    other.write_text("name,value\na,1\n")
    err = _refused(other, capsys)
    assert f"{other}: not a runs CSV of sweep, anytime or belief (no column run_id" in err


def test_report_reads_a_runs_file_written_before_the_run_on_column(tmp_path: Path) -> None:
    rows = [lane_change_row("qlk", s) for s in (0, 1)]
    for r in rows:
        del r["run_on"]
    write_rows(tmp_path / "runs.csv", rows)
    assert main(["report", str(tmp_path / "runs.csv")]) == 0
    assert "| time to merge (s) |" in (tmp_path / "table2.md").read_text()


def test_report_names_row_run_id_and_column_of_a_non_numeric_cell(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    runs = tmp_path / "runs.csv"
    _runs_file(runs, run_id="def", min_gap="abc")
    err = _refused(runs, capsys)
    assert f"{runs}: row 2 (run_id def), column 'min_gap': 'abc' is not a number" in err


@pytest.mark.parametrize("time", ["nan", "inf", "-inf", "NaN", ""])
def test_report_refuses_a_merged_run_without_a_finite_time_to_merge(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], time
):
    runs = tmp_path / "runs.csv"
    _runs_file(runs, run_id="def", time_to_merge=time)
    err = _refused(runs, capsys)
    assert f"{runs}: row 2 (run_id def), column 'time_to_merge': {time!r} is not a finite" in err


@pytest.mark.parametrize("outcome", ["banana", "Merge", " merge", ""])
def test_report_refuses_an_outcome_other_than_merge_collision_or_timeout(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], outcome
) -> None:
    runs = tmp_path / "runs.csv"
    _runs_file(runs, run_id="def", outcome=outcome, time_to_merge="")
    err = _refused(runs, capsys)
    assert (
        f"{runs}: row 2 (run_id def), column 'outcome': {outcome!r} is not one of merge, "
        "collision, timeout" in err
    )


def test_failed_runs_without_outcome_and_unmerged_runs_without_time_are_read(
    tmp_path: Path,
) -> None:
    rows = [
        lane_change_row("qlk", 0, status="error", error="boom", outcome="", time_to_merge=""),
        lane_change_row("qlk", 1, outcome="collision", time_to_merge="", collision=True),
        lane_change_row("qlk", 2, outcome="timeout", time_to_merge="", timeout=True),
        lane_change_row("qlk", 3, min_gap="inf"),  # no vehicle ever beside: an infinite gap
    ]
    write_rows(tmp_path / "runs.csv", rows)
    check_runs_rows(tmp_path / "runs.csv", read_runs(tmp_path / "runs.csv"))
    assert main(["report", str(tmp_path / "runs.csv")]) == 0
