"""The ego-step tuning runner: tuning seeds only, rows appended and resumed, a summary."""

from __future__ import annotations

import csv

import pytest

from qlk_cosim.experiments.ego_tuning import main


def test_protocol_seeds_are_refused_with_exit_2(tmp_path, capsys) -> None:
    assert main(["--out", str(tmp_path), "--first-seed", "0"]) == 2
    assert "--first-seed must be >= 1000" in capsys.readouterr().err
    assert not (tmp_path / "runs.csv").exists()


@pytest.mark.sumo
def test_each_variant_gets_a_row_and_a_rerun_adds_none(tmp_path) -> None:
    args = ["--out", str(tmp_path), "--variants", "a3b2", "sumo-lc", "--scenarios"]
    args += ["one_vehicle", "--seeds", "1", "--rollouts", "300", "--workers", "1"]
    assert main(args) == 0
    rows = list(csv.DictReader((tmp_path / "runs.csv").open()))
    assert sorted((r["variant"], r["planner"], r["seed"]) for r in rows) == [
        ("a3b2", "qlk", "1000"),
        ("sumo-lc", "sumo-lc", "1000"),
    ]
    text = (tmp_path / "summary.md").read_text()
    assert "| one_vehicle | a3b2 | 1 |" in text and "| one_vehicle | sumo-lc | 1 |" in text
    assert main(args) == 0
    assert len(list(csv.DictReader((tmp_path / "runs.csv").open()))) == 2


@pytest.mark.parametrize(
    ("flags", "named"),
    [
        (["--rollouts", "0"], "--rollouts must be in 1.."),
        (["--seeds", "0"], "--seeds must be >= 1"),
        (["--workers", "0"], "--workers must be >= 1"),
    ],
)
def test_a_bad_count_exits_2_with_one_line_naming_the_flag(tmp_path, capsys, flags, named):
    assert main(["--out", str(tmp_path / "et"), *flags]) == 2
    err = capsys.readouterr().err
    assert named in err and len(err.splitlines()) == 1
    assert not (tmp_path / "et").exists()


def test_an_out_folder_that_cannot_be_made_exits_2_naming_out(tmp_path, capsys) -> None:
    assert main(["--out", "/proc/et"]) == 2
    err = capsys.readouterr().err
    assert "--out: /proc" in err and len(err.splitlines()) == 1
    (tmp_path / "f").write_text("x")
    assert main(["--out", str(tmp_path / "f")]) == 2
    assert "--out:" in capsys.readouterr().err
