"""A resumed sweep does not reuse rows made from scenario files that changed since:
it stops (exit 2) naming the file, or runs them again with --rerun-changed."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
from cosim_helpers import copy_scenario, edit_file

from qlk_cosim.cli import main
from qlk_cosim.experiments.inputs import changed_files, inputs_digest

pytestmark = pytest.mark.sumo


def _setup(tmp: Path) -> tuple[Path, Path, Path]:
    (tmp / "sc").mkdir()
    scenario = copy_scenario(tmp / "sc")
    cfg = tmp / "cfg.yaml"
    cfg.write_text(
        f"out: {tmp / 'out'}\nscenarios: [{scenario}]\nplanners: [scripted]\nmax_time: 3\n"
        "seeds: [0]\nworkers: 1\n"
    )
    return cfg, scenario, tmp / "out" / "runs.csv"


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def test_each_row_records_the_digest_of_every_scenario_file(tmp_path: Path) -> None:
    cfg, scenario, runs = _setup(tmp_path)
    assert main(["sweep", str(cfg), "--no-progress"]) == 0
    (row,) = _rows(runs)
    names = [item.split(":")[0] for item in row["inputs"].split(";")]
    assert names == ["one_vehicle.sumocfg", "road.net.xml", "one.rou.xml"]
    assert row["inputs"] == inputs_digest(scenario)


@pytest.mark.parametrize("edited", ["one.rou.xml", "road.net.xml", "one_vehicle.sumocfg"])
def test_resume_after_a_scenario_file_edit_exits_2_naming_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], edited
) -> None:
    cfg, scenario, runs = _setup(tmp_path)
    assert main(["sweep", str(cfg), "--no-progress"]) == 0
    before = runs.read_bytes()
    path = scenario.parent / edited
    path.write_text(path.read_text() + "<!-- edited -->\n")
    capsys.readouterr()
    assert main(["sweep", str(cfg), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert f"1 rows of this config were made from other scenario files: {path} changed" in err
    assert "--rerun-changed" in err
    assert runs.read_bytes() == before


def test_rerun_changed_runs_the_edited_scenarios_rows_again_and_keeps_the_old(
    tmp_path: Path, capsys
) -> None:
    cfg, scenario, runs = _setup(tmp_path)
    assert main(["sweep", str(cfg), "--no-progress"]) == 0
    (old,) = _rows(runs)
    edit_file(scenario.parent / "one.rou.xml", 'departPos="92.00"', 'departPos="90.00"')
    capsys.readouterr()
    assert main(["sweep", str(cfg), "--no-progress", "--rerun-changed"]) == 0
    err = capsys.readouterr().err
    assert "1 runs: 0 already done, 1 run now" in err
    (new,) = _rows(runs)
    assert new["run_id"] == old["run_id"] and new["inputs"] != old["inputs"]
    assert _rows(Path(f"{runs}.superseded-1")) == [old]


def test_resume_of_unchanged_scenario_skips_its_rows(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cfg, _, runs = _setup(tmp_path)
    assert main(["sweep", str(cfg), "--no-progress"]) == 0
    capsys.readouterr()
    assert main(["sweep", str(cfg), "--no-progress"]) == 0
    assert "1 runs: 1 already done, 0 run now" in capsys.readouterr().err


def test_changed_files_names_added_dropped_and_edited_files() -> None:
    assert changed_files("a:1;b:2", "a:1;b:3;c:4") == ["b", "c"]
    assert changed_files("a:1;b:2", "a:1") == ["b"]
    assert changed_files("", "a:1") == []  # a row of an older version: not recorded
