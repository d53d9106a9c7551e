"""Table I from belief runs (no SUMO): accuracy, per type, per human, calibration."""

from __future__ import annotations

from pathlib import Path

from report_rows import belief_row, read_csv

from qlk_cosim.experiments.records import write_rows
from qlk_cosim.experiments.report import read_runs, write_table1


def test_table1_counts_each_humans_belief_and_strictly_above_one_half(tmp_path: Path) -> None:
    rows = [
        belief_row(1, "qlk", "1", "0.9", "3", 0, 1.0),
        belief_row(1, "qlk", "2", "0.5", "0", 1, 1.0),  # uniform: not accurate
        belief_row(2, "qlk", "1;2", "0.7;0.2", "4;2", 0, 1.0),
        belief_row(2, "qlk-noig", "1;2", "0.4;0.6", "4;2", 0, 1.0),
    ]
    write_rows(tmp_path / "runs.csv", rows)
    paths = write_table1(read_runs(tmp_path / "runs.csv"), tmp_path)
    detail = {(d["opponents"], d["planner"], d["true_k"]): d for d in read_csv(paths[0])}
    assert detail[("1", "qlk", "all")]["accuracy"] == "0.5"
    assert detail[("1", "qlk", "all")]["share_observed"] == "0.5"
    assert detail[("2", "qlk", "all")]["accuracy"] == "0.5"
    assert detail[("2", "qlk-noig", "1;2")]["beliefs"] == "2"
    md = paths[1].read_text()
    assert "| One | 1000 | - | 50% [" in md and "| Two | 1000 | - | 50% [" in md


def test_table1_keeps_two_scenarios_with_the_same_number_of_humans_apart(tmp_path: Path) -> None:
    rows = [
        belief_row(1, "qlk", "1", "0.9", "3", 0, 1.0) | {"scenario": "a", "scenario_file": "a"},
        belief_row(1, "qlk", "2", "0.2", "3", 1, 1.0) | {"scenario": "b", "scenario_file": "b"},
    ]
    write_rows(tmp_path / "runs.csv", rows)
    paths = write_table1(read_runs(tmp_path / "runs.csv"), tmp_path)
    acc = {d["opponents"]: d["accuracy"] for d in read_csv(paths[0]) if d["true_k"] == "all"}
    assert acc == {"1 (a)": "1", "1 (b)": "0"}
    md = paths[1].read_text()
    assert "| One (a) | 1000 | - | 100% [" in md and "| One (b) | 1000 | - | 0% [" in md


def test_table1_splits_the_beliefs_that_stayed_at_the_prior_from_those_that_moved(
    tmp_path: Path,
) -> None:
    rows = [
        belief_row(1, "qlk", "1", "0.9", "3", 0, 1.0) | {"human_lambda": "1"},
        belief_row(1, "qlk", "1", "0.51", "3", 1, 1.0) | {"human_lambda": "1"},  # stayed
        belief_row(1, "qlk", "2", "0.49", "3", 2, 1.0) | {"human_lambda": "5"},  # stayed
        belief_row(1, "qlk", "2", "0.3", "3", 3, 1.0) | {"human_lambda": "5"},  # moved, wrong
    ]
    write_rows(tmp_path / "runs.csv", rows)
    paths = write_table1(read_runs(tmp_path / "runs.csv"), tmp_path)
    types = {(d["true_k"], d["lambda"]): d for d in read_csv(paths[2])}
    assert types[("all", "all")]["share_stayed"] == "0.5"
    assert types[("all", "all")]["accuracy_stayed"] == "0.5"
    assert types[("all", "all")]["accuracy_moved"] == "0.5"
    assert types[("1", "1")]["accuracy"] == "1" and types[("2", "5")]["accuracy"] == "0"
    assert types[("2", "5")]["accuracy_moved"] == "0"
    md = paths[1].read_text()
    assert "| qlk | 2 | 5 | 2 | 0 | 0.5 | 0 | 0 |" in md
    assert "## Beliefs that stayed put" in md and "< 0.02" in md


def test_table1_gives_each_human_of_a_scenario_its_own_accuracy(tmp_path: Path) -> None:
    two = {"scenario": "two", "human_ids": "h0;h1", "human_lambda": "1;1"}
    rows = [
        belief_row(2, "qlk", "1;2", "0.5;0.9", "3;3", 0, 1.0) | two,  # h0 stayed put
        belief_row(2, "qlk", "2;1", "0.51;0.8", "3;3", 1, 1.0) | two,
    ]
    write_rows(tmp_path / "runs.csv", rows)
    paths = write_table1(read_runs(tmp_path / "runs.csv"), tmp_path)
    humans = {d["human"]: d for d in read_csv(paths[3])}
    assert (humans["h0"]["accuracy"], humans["h0"]["share_stayed"]) == ("0.5", "1")
    assert (humans["h1"]["accuracy"], humans["h1"]["share_stayed"]) == ("1", "0")
    assert "| qlk | two | h1 | 2 | 1 [" in paths[1].read_text()


def test_table1_counts_only_humans_that_were_opponents_at_two_decisions_beside_every_human(
    tmp_path: Path,
) -> None:
    two = {"scenario": "two", "human_ids": "h0;h1", "human_lambda": "1;1"}
    rows = [  # h1 was an opponent at one decision only: left out of the opponents figure
        belief_row(2, "qlk", "1;2", "0.9;0.5", "3;3", 0, 1.0) | two | {"n_opponent": "4;1"},
        belief_row(2, "qlk", "2;1", "0.8;0.3", "3;3", 1, 1.0) | two | {"n_opponent": "2;2"},
    ]
    write_rows(tmp_path / "runs.csv", rows)
    paths = write_table1(read_runs(tmp_path / "runs.csv"), tmp_path)
    d = next(d for d in read_csv(paths[0]) if d["true_k"] == "all")
    assert (d["opponent_beliefs"], d["accuracy_opponents"]) == ("3", "0.6667")
    assert (d["beliefs"], d["accuracy"], d["share_opponent"]) == ("4", "0.5", "0.75")
    assert d["share_runs_all_opponents"] == "0.5"  # the second run only
    md = paths[1].read_text()
    assert "| Two | 1000 | 67% [" in md and "(2/3) | 50% [" in md
    humans = {h["human"]: h for h in read_csv(paths[3])}
    assert (humans["h0"]["share_opponent"], humans["h1"]["share_opponent"]) == ("1", "0.5")


def test_table1_lists_its_budgets_from_smallest_to_largest(tmp_path: Path) -> None:
    rows = [
        belief_row(1, "qlk", "1", "0.9", "3", 0, t)  # 2000 rollouts sorts before 500 as text
        for t in (2.0, 0.5, 1.0)
    ]
    write_rows(tmp_path / "runs.csv", rows)
    md = write_table1(read_runs(tmp_path / "runs.csv"), tmp_path)[1].read_text()
    assert "measured time: 500 rollouts; 1000 rollouts; 2000 rollouts." in md


def test_table1_states_rollouts_per_decision_and_calls_their_t_the_python_engines(
    tmp_path: Path,
) -> None:
    rows = [
        belief_row(1, "qlk", "1", "0.9", "3", 0, 1.0) | {"decisions": 4, "mean_planner_time": 0.07}
    ]
    write_rows(tmp_path / "runs.csv", rows)
    md = write_table1(read_runs(tmp_path / "runs.csv"), tmp_path)[1].read_text()
    assert "| # Opponents | rollouts per decision |" in md and "T (s)" not in md
    assert "1000 rollouts (0.07 s per decision)" in md
    assert "1000 rollouts = T 1 s) is the time the Python search engine took" in md


def test_table1_calibration_sets_each_bins_mean_belief_beside_the_share_of_level1_humans(
    tmp_path: Path,
) -> None:
    rows = [
        belief_row(1, "qlk", "1", "0.95", "3", 0, 1.0),  # P(k=1) 0.95
        belief_row(1, "qlk", "2", "0.2", "3", 1, 1.0),  # P(k=1) 0.8, a level-2 human
        belief_row(1, "qlk", "1", "0.75", "3", 2, 1.0),  # P(k=1) 0.75
        belief_row(1, "qlk", "2", "1", "3", 3, 1.0),  # P(k=1) 0: the first bin
        belief_row(1, "qlk", "1", "1", "3", 4, 1.0),  # P(k=1) 1: the last bin, closed
    ]
    write_rows(tmp_path / "runs.csv", rows)
    paths = write_table1(read_runs(tmp_path / "runs.csv"), tmp_path)
    cal = {(d["p_k1_lo"], d["p_k1_hi"]): d for d in read_csv(paths[4])}
    assert sum(int(d["beliefs"]) for d in cal.values()) == 5
    assert (cal[("0.7", "0.9")]["beliefs"], cal[("0.7", "0.9")]["share_k1"]) == ("2", "0.5")
    assert cal[("0.7", "0.9")]["mean_p_k1"] == "0.775"
    assert (cal[("0.9", "1")]["beliefs"], cal[("0.9", "1")]["share_k1"]) == ("2", "1")
    assert (cal[("0", "0.1")]["beliefs"], cal[("0", "0.1")]["share_k1"]) == ("1", "0")
    assert cal[("0.45", "0.55")]["share_k1"] == ""  # empty bin
    md = paths[1].read_text()
    assert "## Calibration of the beliefs" in md
    assert "| qlk | [0.9, 1] | 2 | 0.975 | 1 [" in md and "| qlk | [0.45, 0.55) | 0 | - | - |" in md


def test_table1_has_no_calibration_when_a_human_is_above_level_2(tmp_path: Path) -> None:
    rows = [belief_row(1, "qlk", "3", "0.6", "3", 0, 1.0)]
    write_rows(tmp_path / "runs.csv", rows)
    paths = write_table1(read_runs(tmp_path / "runs.csv"), tmp_path)
    assert len(paths) == 4 and "Calibration" not in paths[1].read_text()
