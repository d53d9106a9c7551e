"""`qlk-cosim plot` refuses a trace it would draw wrongly: nan/inf values, a torn line."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
from cosim_helpers import SCENARIOS

from qlk_cosim.cli import main

pytestmark = pytest.mark.sumo
ONE = str(SCENARIOS / "one_vehicle.sumocfg")


@pytest.fixture(scope="module")
def trace(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("trace")
    args = ["run", "--scenario", ONE, "--planner", "scripted", "--max-time", "4"]
    assert main([*args, "--csv", str(d / "r.csv"), "--trace", str(d / "t.csv")]) == 0
    return d / "t.csv"


def _edited(src: Path, dst: Path, column: str, line: int, value: str) -> Path:
    with src.open(newline="") as f:
        rows = list(csv.DictReader(f))
    rows[line - 2][column] = value
    with dst.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return dst


@pytest.mark.parametrize(
    "column,value", [("ego_lat", "nan"), ("ego_x", "inf"), ("ego_speed", "-inf"), ("h0_x", "inf")]
)
def test_plot_of_a_trace_with_a_non_finite_value_exits_2_naming_column_and_line(
    trace, tmp_path, capsys, column, value
) -> None:
    bad = _edited(trace, tmp_path / "bad.csv", column, 4, value)
    assert main(["plot", str(bad), "-o", str(tmp_path / "p.png")]) == 2
    err = capsys.readouterr().err
    assert f"{bad}: column {column!r}, line 4: " in err and "is not a finite number" in err
    assert not (tmp_path / "p.png").exists()


def test_plot_of_a_trace_cut_mid_line_says_it_is_torn(trace, tmp_path, capsys) -> None:
    text = trace.read_text()
    torn = tmp_path / "torn.csv"
    torn.write_text(text[: len(text) - 40])
    assert main(["plot", str(torn), "-o", str(tmp_path / "p.png")]) == 2
    err = capsys.readouterr().err
    assert "the trace is torn" in err and "must hold one value" not in err


def test_plot_of_the_untouched_trace_still_draws(trace, tmp_path) -> None:
    assert main(["plot", str(trace), "-o", str(tmp_path / "p.png")]) == 0
    assert (tmp_path / "p.png").read_bytes().startswith(b"\x89PNG")
