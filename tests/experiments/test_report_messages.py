"""`report` on a CSV it cannot tabulate says what is wrong and where (exit 2)."""

from __future__ import annotations

import csv

from qlk_cosim.cli import main
from qlk_cosim.experiments.runs import columns


def _runs_file(path, **cells: str) -> None:
    header = columns("lane-change")
    row = dict.fromkeys(header, "")
    row.update(run_id="abc", status="ok", kind="lane-change", scenario="one_vehicle")
    row.update(planner="qlk", planner_name="qlk", seed="0", outcome="merge", min_gap="1.0")
    row.update(cells)
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=header)
        w.writeheader()
        w.writerow(row)


def test_report_on_another_programs_csv_says_it_is_not_a_runs_file(tmp_path, capsys) -> None:
    other = tmp_path / "other.csv"
    other.write_text("name,value\na,1\n")
    assert main(["report", str(other)]) == 2
    err = capsys.readouterr().err
    assert f"{other}: not a runs CSV of sweep, anytime or belief (no column run_id" in err


def test_report_names_row_run_id_and_column_of_a_non_numeric_cell(tmp_path, capsys) -> None:
    runs = tmp_path / "runs.csv"
    _runs_file(runs, min_gap="abc")
    assert main(["report", str(runs)]) == 2
    err = capsys.readouterr().err
    assert f"{runs}: row 1 (run_id abc), column 'min_gap': 'abc' is not a number" in err
