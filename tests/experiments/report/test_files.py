"""The registry of the files a report writes: complete (every writer's file is in it),
and read by the output checks, so no runs file is ever written over by a report."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from cosim_helpers import SCENARIOS
from report_rows import belief_row, lane_change_row

from qlk_cosim.cli import main
from qlk_cosim.experiments.records import write_rows
from qlk_cosim.experiments.report import read_runs, write_anytime, write_table1, write_table2
from qlk_cosim.experiments.report.files import REPORTS

#: (kind, file name) of every file a report may write.
NAMES = [(kind, name) for kind, files in REPORTS.items() for name in files.names()]
SPLIT: dict[str, Any] = dict(
    t_standing=1.0, t_in_lane=2.0, t_at_nudge=0.5, t_crossing=1.5, t_after_abort=0
)


def _lane_change_runs() -> list[dict[str, object]]:
    """qlk and its ablation on two seeds, with the time split: every part of Table II."""
    return [
        lane_change_row(p, s, aborts=0, **SPLIT) for p in ("qlk", "qlk-nosafety") for s in (0, 1)
    ]


def _belief_runs() -> list[dict[str, object]]:
    """Humans of levels 1 and 2 only: every part of Table I, its calibration too."""
    return [belief_row(1, "qlk", k, "0.9", "3", s, 1.0) for s, k in enumerate("12")]


def test_every_file_a_report_writes_is_named_in_the_registry(tmp_path: Path) -> None:
    write_rows(tmp_path / "lc.csv", _lane_change_runs())
    write_rows(tmp_path / "belief.csv", _belief_runs())
    lane_change, belief = read_runs(tmp_path / "lc.csv"), read_runs(tmp_path / "belief.csv")
    written = {
        "table2": write_table2(lane_change, tmp_path / "t2"),
        "anytime": write_anytime(lane_change, tmp_path / "any"),
        "table1": write_table1(belief, tmp_path / "t1"),
    }
    assert written.keys() == REPORTS.keys()
    for kind, paths in written.items():
        assert sorted(p.name for p in paths) == sorted(REPORTS[kind].names())
        assert sorted(p.name for p in paths[0].parent.iterdir()) == sorted(REPORTS[kind].names())


def _sweep_config(tmp_path: Path, runs_file: str):
    """A sweep config of one scripted run into tmp_path/out, its runs file ``runs_file``."""
    cfg = tmp_path / "cfg.yaml"
    one = SCENARIOS / "one_vehicle.sumocfg"
    cfg.write_text(
        f"out: {tmp_path / 'out'}\nscenarios: [{one}]\nplanners: [scripted]\nseeds: [0]\n"
        f"max_time: 3\nruns_file: {runs_file}\n"
    )
    return cfg


@pytest.mark.parametrize("runs_file", [name for _, name in NAMES] + ["sub/table2_paired.csv"])
def test_a_runs_file_named_like_a_report_file_is_refused_before_any_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], runs_file
) -> None:
    cfg = _sweep_config(tmp_path, runs_file)
    assert main(["sweep", str(cfg), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{cfg}: runs_file" in err
    out = tmp_path / "out"
    assert not out.exists() or not any(out.rglob("*"))


def test_a_runs_file_named_like_a_report_file_in_another_case_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
):
    cfg = _sweep_config(tmp_path, "Table2_Time_Split.CSV")
    assert main(["sweep", str(cfg), "--no-progress"]) == 2
    assert "is named like a file the table2 report writes" in capsys.readouterr().err


@pytest.mark.parametrize("kind,name", NAMES)
def test_report_of_a_runs_file_named_like_its_own_output_never_writes_over_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], kind, name
) -> None:
    runs = tmp_path / name
    write_rows(runs, _belief_runs() if kind == "table1" else _lane_change_runs())
    before = runs.read_bytes()
    for which in (kind, "auto"):
        assert main(["report", str(runs), "--kind", which]) == 2
        assert "is also the runs CSV of this command" in capsys.readouterr().err
    assert runs.read_bytes() == before
    assert list(tmp_path.iterdir()) == [runs]
