"""Replaying rows of a runs CSV: the spec rebuilt from the row, the run again, the check."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
from golden_cases import cases
from process_helpers import ROOT

from planner.budget import Budget
from qlk_cosim.cli import main
from qlk_cosim.experiments.records import append_row, write_rows
from qlk_cosim.experiments.replay import (
    ReplayError,
    differences,
    find_rows,
    spec_from_row,
)
from qlk_cosim.experiments.runs import RunSpec, _base_row, execute

RESULTS = ROOT / "results"


def _spec(**kw) -> RunSpec:
    base = dict(
        kind="lane-change",
        scenario_file="sumo_scenarios/one_vehicle.sumocfg",
        n_humans=1,
        label="qlk-x",
        registry_name="qlk",
        planner_kwargs=(),
        seed=3,
        yielding=True,
        budget=Budget(rollouts=400),
        max_time=30.0,
    )
    base.update(kw)
    return RunSpec(**base)  # type: ignore[arg-type]


def _row(spec: RunSpec) -> dict[str, str]:
    """The spec's columns as the runs CSV holds them (all text; a belief run's humans as
    ``runs._belief`` writes them)."""
    row = {k: "" if v is None else str(v) for k, v in _base_row(spec, "").items()}
    if spec.kind == "belief":
        row["human_k"] = ";".join(str(k) for k in spec.human_k)
        row["human_lambda"] = ";".join(f"{lam:g}" for lam in spec.human_lambda)
    return row


@pytest.mark.parametrize(
    "spec",
    [
        _spec(),
        _spec(planner_kwargs=(("phi", 5.0), ("safety", False)), yielding=False),
        _spec(planner_kwargs=(("k_max", 2), ("lambdas", (0.5, 1.0, 3.0)))),
        _spec(budget=Budget(rollouts=86000, equivalent_seconds=1.0), run_on=5.0),
        _spec(budget=Budget(seconds=0.5)),
        _spec(label="sumo-lc", registry_name="sumo-lc", budget=None, max_time=60),
        _spec(kind="belief", human_k=(1, 2), human_lambda=(3.0, 0.5), n_humans=2),
    ],
    ids=["plain", "kwargs", "nested-kwargs", "nominal-T-run-on", "seconds", "no-budget", "belief"],
)
def test_spec_rebuilt_from_its_row_is_the_spec_that_made_it(spec) -> None:
    assert spec_from_row(_row(spec), Path("runs.csv")) == spec


def test_every_committed_runs_row_rebuilds_to_its_own_run_id() -> None:
    files = [
        p
        for p in sorted(RESULTS.rglob("runs*.csv"))
        if p.suffix == ".csv" and "run_id" in p.open().readline()
    ]
    assert len(files) >= 10  # the protocols' and the tuning studies' runs files
    for path in files:
        with path.open(newline="") as f:
            for row in csv.DictReader(f):
                assert spec_from_row(row, path).run_id == row["run_id"]


def test_a_row_whose_spec_was_edited_cannot_be_replayed_and_the_message_names_it() -> None:
    row = _row(_spec())
    row["seed"] = "4"
    with pytest.raises(ReplayError, match=r"runs.csv: run [0-9a-f]{16}: its spec columns"):
        spec_from_row(row, Path("runs.csv"))
    row = _row(_spec())
    row["planner_kwargs"] = "{phi"
    with pytest.raises(ReplayError, match="planner_kwargs: not JSON"):
        spec_from_row(row, Path("runs.csv"))
    row = _row(_spec())
    row["max_time"] = "long"
    with pytest.raises(ReplayError, match="max_time: not a number: 'long'"):
        spec_from_row(row, Path("runs.csv"))


def test_rows_are_found_by_a_unique_prefix_and_a_bad_id_names_the_file(tmp_path) -> None:
    a, b = _spec(seed=1), _spec(seed=2)
    runs = tmp_path / "runs.csv"
    write_rows(runs, [_row(a), _row(b)])
    assert find_rows(runs, [a.run_id[:6]])[0]["seed"] == "1"
    with pytest.raises(ReplayError, match=r"runs.csv: no row has run_id 'ffffffff' \(2 runs"):
        find_rows(runs, ["ffffffff"])
    with pytest.raises(ReplayError, match="give 4 or more"):
        find_rows(runs, ["ab"])
    with pytest.raises(ReplayError, match="no such runs file"):
        find_rows(tmp_path / "none.csv", [a.run_id])
    other = tmp_path / "trace.csv"
    write_rows(other, [{"time": 0.1}])
    with pytest.raises(ReplayError, match="not a runs CSV"):
        find_rows(other, [a.run_id])


def test_a_newer_column_left_empty_is_unrecorded_and_a_moved_outcome_differs() -> None:
    recorded = {"kind": "lane-change", "status": "ok", "outcome": "merge", "time_to_merge": "3.4"}
    recorded["human_brake_signal"] = ""
    replayed = {**recorded, "human_brake_signal": 0.5}
    diff, unrecorded = differences(recorded, replayed)
    assert not diff and unrecorded == ["human_brake_signal"]
    diff, _ = differences(recorded, {**replayed, "time_to_merge": 3.5})
    assert [(d.column, d.recorded, d.replayed) for d in diff] == [("time_to_merge", "3.4", "3.5")]
    timeout = {**recorded, "outcome": "timeout", "time_to_merge": ""}
    diff, _ = differences(timeout, replayed)
    # with the outcome moved, an empty cell is not taken as an unrecorded column
    assert {d.column for d in diff} == {"outcome", "time_to_merge", "human_brake_signal"}


def test_error_rows_compare_without_the_source_line_of_the_error() -> None:
    recorded = {"kind": "lane-change", "status": "error", "error": "ValueError: x (at a.py:10)"}
    assert differences(recorded, {**recorded, "error": "ValueError: x (at a.py:12)"})[0] == []
    assert differences(recorded, {**recorded, "error": "KeyError: y (at a.py:10)"})[0] != []


def test_replay_without_a_row_or_with_one_row_flags_for_several_exits_2(tmp_path, capsys) -> None:
    runs = tmp_path / "runs.csv"
    write_rows(runs, [_row(_spec(seed=1)), _row(_spec(seed=2))])
    assert main(["replay", str(runs)]) == 2
    assert "give the RUN_ID" in capsys.readouterr().err
    assert main(["replay", str(runs), "--sample", "2", "--plot", "x.png"]) == 2
    assert "--plot: for one row only; 2 rows given" in capsys.readouterr().err
    assert main(["replay", str(runs), "--sample", "0"]) == 2
    assert main(["replay", str(runs), "--sample", "1", "--planner", "nope"]) == 2
    assert "--planner: no rows of ['nope']" in capsys.readouterr().err


@pytest.mark.sumo
def test_replay_reproduces_a_sweep_row_and_names_the_column_an_edit_moved(
    tmp_path, capsys, monkeypatch
) -> None:
    monkeypatch.chdir(ROOT)
    spec = cases()["two_vehicles-qlk-0"]
    runs = tmp_path / "runs.csv"
    append_row(runs, execute(spec))
    assert main(["replay", str(runs), spec.run_id[:8], "--plot", str(tmp_path / "p.png")]) == 0
    out = capsys.readouterr().out
    assert "same: every outcome column equals the row's" in out
    assert (tmp_path / "p.png").stat().st_size > 0
    with runs.open(newline="") as f:
        (row,) = list(csv.DictReader(f))
    row["min_gap"] = str(float(row["min_gap"]) + 1.0)
    write_rows(runs, [row])
    assert main(["replay", str(runs), spec.run_id]) == 1
    assert "DIFFERS in 1 column(s):\n    min_gap" in capsys.readouterr().out


@pytest.mark.sumo
def test_replay_of_a_belief_row_reproduces_its_beliefs(tmp_path, capsys, monkeypatch) -> None:
    monkeypatch.chdir(ROOT)
    spec = cases()["one_vehicle-belief-k1"]
    runs = tmp_path / "runs.csv"
    append_row(runs, execute(spec))
    assert main(["replay", str(runs), spec.run_id]) == 0
    assert "same: every outcome column" in capsys.readouterr().out
