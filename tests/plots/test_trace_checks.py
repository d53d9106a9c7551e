"""`qlk-cosim plot` refuses a trace it would draw wrongly (nan/inf values, a torn line)
and draws a trace cut at a line boundary as cut, not as a whole episode."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
from cosim_helpers import SCENARIOS

from qlk_cosim.cli import main
from qlk_cosim.plots.episode import CUT_MARKER_GID, END_MARKER_GID, plot_episode, read_trace

pytestmark = pytest.mark.sumo
ONE = str(SCENARIOS / "one_vehicle.sumocfg")


@pytest.fixture(scope="module")
def trace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("trace")
    args = ["run", "--scenario", ONE, "--planner", "scripted", "--max-time", "4"]
    assert main([*args, "--csv", str(d / "r.csv"), "--trace", str(d / "t.csv")]) == 0
    return d / "t.csv"


@pytest.fixture(scope="module")
def merged(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A whole trace of a merge at 5.3 s (scripted on one_vehicle; rows 0.3 .. 5.4 s of
    SUMO time, the clock starting at 0.1 s)."""
    d = tmp_path_factory.mktemp("merged")
    args = ["run", "--scenario", ONE, "--planner", "scripted", "--max-time", "30"]
    assert main([*args, "--csv", str(d / "r.csv"), "--trace", str(d / "t.csv")]) == 0
    tr = read_trace(d / "t.csv")
    assert tr.meta["outcome"] == "merge" and tr.time_to_merge == pytest.approx(5.3)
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
    trace, tmp_path: Path, capsys: pytest.CaptureFixture[str], column, value
) -> None:
    bad = _edited(trace, tmp_path / "bad.csv", column, 4, value)
    assert main(["plot", str(bad), "-o", str(tmp_path / "p.png")]) == 2
    err = capsys.readouterr().err
    assert f"{bad}: column {column!r}, line 4: " in err and "is not a finite number" in err
    assert not (tmp_path / "p.png").exists()


def test_plot_of_a_trace_cut_mid_line_says_it_is_torn(
    trace, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text = trace.read_text()
    torn = tmp_path / "torn.csv"
    torn.write_text(text[: len(text) - 40])
    assert main(["plot", str(torn), "-o", str(tmp_path / "p.png")]) == 2
    err = capsys.readouterr().err
    assert "the trace is torn" in err and "must hold one value" not in err


def test_plot_of_the_untouched_trace_still_draws(trace, tmp_path: Path) -> None:
    assert main(["plot", str(trace), "-o", str(tmp_path / "p.png")]) == 0
    assert (tmp_path / "p.png").read_bytes().startswith(b"\x89PNG")


def _gids(fig) -> set[str]:
    return {a.get_gid() for a in fig.axes[0].lines if a.get_gid()}


def test_plot_of_a_trace_cut_at_a_line_boundary_is_titled_as_cut_without_a_merge(
    merged, tmp_path: Path, capsys
) -> None:
    lines = merged.read_text().splitlines(keepends=True)
    cut = tmp_path / "cut.csv"
    cut.write_text("".join(lines[:21]))  # header + rows 0.3 .. 2.2 s: 2.1 s since the start
    assert main(["plot", str(cut), "-o", str(tmp_path / "p.png")]) == 0
    err = capsys.readouterr().err
    note = "trace ends at 2.1 s, cut before the merge at 5.3 s"
    assert f"warning: {cut}: {note}" in err
    assert (tmp_path / "p.png").read_bytes().startswith(b"\x89PNG")
    fig = plot_episode(read_trace(cut))
    assert note in fig.get_suptitle()
    assert _gids(fig) >= {CUT_MARKER_GID} and END_MARKER_GID["merge"] not in _gids(fig)


def test_plot_of_the_whole_merged_trace_is_not_called_cut(
    merged, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["plot", str(merged), "-o", str(tmp_path / "p.png")]) == 0
    assert "cut" not in capsys.readouterr().err
    fig = plot_episode(read_trace(merged))
    assert "cut" not in fig.get_suptitle()
    assert END_MARKER_GID["merge"] in _gids(fig) and CUT_MARKER_GID not in _gids(fig)
    one_row_short = tmp_path / "short.csv"
    one_row_short.write_text("".join(merged.read_text().splitlines(keepends=True)[:-1]))
    assert read_trace(one_row_short).cut
