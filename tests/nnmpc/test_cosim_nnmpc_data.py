"""NNMPC training data from real SUMO: tuning seeds only, reproducible, with run-on."""

from __future__ import annotations

from pathlib import Path

import pytest
from cosim_helpers import SCENARIOS

from qlk_cosim.cli import main
from qlk_cosim.nnmpc.data import COLUMNS, samples
from qlk_cosim.sim.episode import EpisodeConfig, run
from qlk_cosim.sim.planners import make_planner

pytestmark = pytest.mark.sumo


def test_data_is_reproducible_from_the_seeds_and_cuts_into_windows(tmp_path: Path) -> None:
    args = ["--seeds", "1000-1001", "--scenarios", str(SCENARIOS / "two_vehicles.sumocfg")]
    assert main(["nnmpc-data", "--out", str(tmp_path / "a.csv"), *args]) == 0
    assert main(["nnmpc-data", "--out", str(tmp_path / "b.csv"), *args]) == 0
    text = (tmp_path / "a.csv").read_text()
    assert text == (tmp_path / "b.csv").read_text()
    assert text.splitlines()[0] == ",".join(COLUMNS)
    s = samples(tmp_path / "a.csv")
    assert len(s) > 10 and set(s.episode) == {0, 1}
    assert s.mask[:, 0].all()  # every window has at least the next step observed


def test_protocol_seeds_are_refused_for_data(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["nnmpc-data", "--out", str(tmp_path / "a.csv"), "--seeds", "99-1000"]) == 2
    assert "--seeds: data seeds must be >= 1000 (got 99)" in capsys.readouterr().err
    assert not (tmp_path / "a.csv").exists()


def test_run_on_keeps_the_merge_result_and_extends_the_trace() -> None:
    cfg = SCENARIOS / "one_vehicle.sumocfg"
    plain = run(cfg, make_planner("cv-mpc", 0), "cv-mpc", 0, EpisodeConfig(trace=True)).episode
    longer = run(
        cfg, make_planner("cv-mpc", 0), "cv-mpc", 0, EpisodeConfig(trace=True, run_on=3.0)
    ).episode
    assert plain.outcome == longer.outcome == "merge"
    assert (plain.time_to_merge, plain.min_gap) == (longer.time_to_merge, longer.min_gap)
    assert len(longer.trace) == len(plain.trace) + 30
