"""Reading a runs CSV for the reports: one row per run id, and `report` of a CSV it
cannot tabulate says what is wrong and where (exit 2, one line, nothing written)."""

from __future__ import annotations

from report_rows import lane_change_row

from qlk_cosim.cli import main
from qlk_cosim.experiments.records import write_rows
from qlk_cosim.experiments.report import read_runs


def _runs_file(path, **cells: object) -> None:
    """A runs CSV of one merged run (run_id abc) and ``cells`` changed in a second run."""
    write_rows(path, [lane_change_row("qlk", 0, run_id="abc"), lane_change_row("qlk", 1, **cells)])


def _refused(runs, capsys) -> str:
    """``report`` of ``runs`` exits 2 with one line and writes nothing; that line."""
    assert main(["report", str(runs)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert list(runs.parent.iterdir()) == [runs]
    return err


def test_a_repeated_run_id_counts_once_and_the_last_row_wins(tmp_path) -> None:
    rows = [
        lane_change_row("qlk", 0, status="error", error="x"),
        lane_change_row("qlk", 0),
        lane_change_row("qlk", 1),
    ]
    write_rows(tmp_path / "runs.csv", rows)
    got = read_runs(tmp_path / "runs.csv")
    assert [r["status"] for r in got] == ["ok", "ok"]


def test_report_on_another_programs_csv_says_it_is_not_a_runs_file(tmp_path, capsys) -> None:
    other = tmp_path / "other.csv"
    other.write_text("name,value\na,1\n")
    err = _refused(other, capsys)
    assert f"{other}: not a runs CSV of sweep, anytime or belief (no column run_id" in err


def test_report_names_row_run_id_and_column_of_a_non_numeric_cell(tmp_path, capsys) -> None:
    runs = tmp_path / "runs.csv"
    _runs_file(runs, run_id="def", min_gap="abc")
    err = _refused(runs, capsys)
    assert f"{runs}: row 2 (run_id def), column 'min_gap': 'abc' is not a number" in err
