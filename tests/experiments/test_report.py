"""Reports from runs CSVs (no SUMO): intervals, Table II layout, Table I, determinism."""

from __future__ import annotations

import random

import pytest

from qlk_cosim.experiments.records import write_rows
from qlk_cosim.experiments.report import (
    lane_change_table,
    read_runs,
    write_anytime,
    write_table1,
    write_table2,
)
from qlk_cosim.experiments.runs import columns
from qlk_cosim.experiments.stats import t_interval, wilson


def _row(planner: str, seed: int, n_humans: int = 1, **kw) -> dict[str, object]:
    row = dict.fromkeys(columns("lane-change"), "")
    row.update(
        run_id=f"{planner}-{n_humans}-{seed}",
        status="ok",
        kind="lane-change",
        scenario=f"s{n_humans}",
        n_humans=n_humans,
        planner=planner,
        seed=seed,
        outcome="merge",
        time_to_merge=5.0 + seed,
        collision=False,
        timeout=False,
        decisions=5,
        mean_rollouts=100,
        mean_planner_time=0.01,
        commit="abc1234",
        host="box",
    )
    row.update(kw)
    return row


def _runs() -> list[dict[str, object]]:
    rows = []
    for n in (6, 1):
        for p in ("sumo-lc", "qlk", "cv-mpc"):
            for s in range(4):
                rows.append(_row(p, s, n))
    rows.append(_row("qlk", 9, 1, outcome="collision", time_to_merge="", collision=True))
    rows.append(_row("qlk", 10, 1, outcome="timeout", time_to_merge="", timeout=True))
    rows.append(_row("qlk", 11, 1, status="error", error="boom", outcome="", time_to_merge=""))
    return rows


def test_wilson_and_t_intervals_match_textbook_values() -> None:
    w = wilson(0, 50)
    assert (w.value, w.lo) == (0.0, 0.0) and w.hi == pytest.approx(0.0713, abs=1e-4)
    w = wilson(1, 50)
    assert (w.lo, w.hi) == pytest.approx((0.00354, 0.10501), abs=1e-4)
    t = t_interval([1.0, 2.0, 3.0])
    assert t.value == 2.0 and t.hi - t.value == pytest.approx(4.3027 / 3**0.5, rel=1e-4)
    assert t_interval([]).n == 0 and wilson(0, 0).n == 0
    assert t_interval([0.1, 5.0], floor=0.0).lo == 0.0


def test_table2_rows_are_scenarios_by_metric_and_columns_planners_in_paper_order() -> None:
    t = lane_change_table([{k: str(v) for k, v in r.items()} for r in _runs()])
    assert t.scenarios == ("1 other vehicle", "6 other vehicles")
    assert t.columns == ("qlk", "cv-mpc", "sumo-lc")
    c = t.cells[("1 other vehicle", "qlk")]
    assert (c.runs, c.errors) == (6, 1)
    assert c.time_to_merge.n == 4 and c.time_to_merge.value == pytest.approx(6.5)
    assert (c.collision.value, c.timeout.value) == (pytest.approx(1 / 6), pytest.approx(1 / 6))


def test_scenarios_with_the_same_number_of_humans_get_their_own_rows() -> None:
    rows = [_row("qlk", s, 4, scenario=name) for name in ("b_road", "a_road") for s in range(2)]
    t = lane_change_table([{k: str(v) for k, v in r.items()} for r in rows + _runs()])
    assert t.scenarios == (
        "1 other vehicle (s1)",
        "4 other vehicles (a_road)",
        "4 other vehicles (b_road)",
        "6 other vehicles (s6)",
    )
    assert t.cells[("4 other vehicles (a_road)", "qlk")].runs == 2


def test_report_makes_the_same_table_again_from_the_same_runs_csv(tmp_path) -> None:
    rows = _runs()
    write_rows(tmp_path / "runs.csv", rows)
    shuffled = rows[:]
    random.Random(3).shuffle(shuffled)
    write_rows(tmp_path / "shuffled.csv", shuffled)
    a = write_table2(read_runs(tmp_path / "runs.csv"), tmp_path / "a")
    b = write_table2(read_runs(tmp_path / "runs.csv"), tmp_path / "b")
    c = write_table2(read_runs(tmp_path / "shuffled.csv"), tmp_path / "c")
    for pa, pb, pc in zip(a[:2], b[:2], c[:2], strict=True):
        assert pa.read_text() == pb.read_text() == pc.read_text()
    md = a[1].read_text()
    assert "| 1 other vehicle | time to merge (s) | 6.50 [" in md
    assert "qlk: 10 (+1 failed)" in md and "abc1234" in md


def test_a_repeated_run_id_counts_once_and_the_last_row_wins(tmp_path) -> None:
    rows = [_row("qlk", 0, status="error", error="x"), _row("qlk", 0), _row("qlk", 1)]
    write_rows(tmp_path / "runs.csv", rows)
    got = read_runs(tmp_path / "runs.csv")
    assert [r["status"] for r in got] == ["ok", "ok"]


def _belief_row(n: int, planner: str, ks: str, ps: str, obs: str, seed: int, t: float) -> dict:
    row = dict.fromkeys(columns("belief"), "")
    row.update(
        run_id=f"{planner}-{ks}-{seed}-{t}",
        status="ok",
        kind="belief",
        n_humans=n,
        planner=planner,
        seed=seed,
        budget_rollouts=int(t * 1000),
        budget_t=t,
        human_k=ks,
        p_true_k=ps,
        n_observed=obs,
    )
    return row


def test_table1_counts_each_humans_belief_and_strictly_above_one_half(tmp_path) -> None:
    rows = [
        _belief_row(1, "qlk", "1", "0.9", "3", 0, 1.0),
        _belief_row(1, "qlk", "2", "0.5", "0", 1, 1.0),  # uniform: not accurate
        _belief_row(2, "qlk", "1;2", "0.7;0.2", "4;2", 0, 1.0),
        _belief_row(2, "qlk-noig", "1;2", "0.4;0.6", "4;2", 0, 1.0),
    ]
    write_rows(tmp_path / "runs.csv", rows)
    paths = write_table1(read_runs(tmp_path / "runs.csv"), tmp_path)
    detail = {(d["opponents"], d["planner"], d["true_k"]): d for d in read_runs_plain(paths[0])}
    assert detail[("1", "qlk", "all")]["accuracy"] == "0.5"
    assert detail[("1", "qlk", "all")]["share_observed"] == "0.5"
    assert detail[("2", "qlk", "all")]["accuracy"] == "0.5"
    assert detail[("2", "qlk-noig", "1;2")]["beliefs"] == "2"
    md = paths[1].read_text()
    assert "| One | 1 | 50% [" in md and "| Two | 1 | 50% [" in md


def read_runs_plain(path) -> list[dict[str, str]]:
    import csv

    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _counted_runs() -> list[dict[str, object]]:
    """1 human, qlk: 7 ok runs = 4 merges (5, 6, 7, 9 s), 2 collisions, 1 timeout; 1 error.
    cv-mpc: 3 merges (10, 11, 12 s), 0 collisions, 2 timeouts."""
    rows = [_row("qlk", s, time_to_merge=t) for s, t in enumerate((5.0, 6.0, 7.0, 9.0))]
    rows += [
        _row("qlk", 10 + s, outcome="collision", time_to_merge="", collision=True) for s in range(2)
    ]
    rows.append(_row("qlk", 20, outcome="timeout", time_to_merge="", timeout=True))
    rows.append(_row("qlk", 30, status="error", error="x", outcome="", time_to_merge=""))
    rows += [_row("cv-mpc", s, time_to_merge=10.0 + s) for s in range(3)]
    rows += [
        _row("cv-mpc", 10 + s, outcome="timeout", time_to_merge="", timeout=True) for s in range(2)
    ]
    return rows


def test_table2_cells_count_merges_collisions_and_timeouts_separately(tmp_path) -> None:
    rows = _counted_runs()
    t = lane_change_table([{k: str(v) for k, v in r.items()} for r in rows])
    q = t.cells[("1 other vehicle", "qlk")]
    assert (q.runs, q.errors) == (7, 1)
    assert q.time_to_merge.n == 4 and q.time_to_merge.value == pytest.approx(6.75)
    assert q.collision.value == pytest.approx(2 / 7) and q.collision.n == 7
    assert q.timeout.value == pytest.approx(1 / 7)
    c = t.cells[("1 other vehicle", "cv-mpc")]
    assert (c.collision.value, c.timeout.value) == (0.0, pytest.approx(2 / 5))
    write_rows(tmp_path / "runs.csv", rows)
    md = write_table2(read_runs(tmp_path / "runs.csv"), tmp_path)[1].read_text()
    lines = {line.split(" | ")[1]: line for line in md.splitlines() if line.startswith("| ")}
    assert "(2/7)" in lines["collision rate"] and "(0/5)" in lines["collision rate"]
    assert "(1/7)" in lines["timeout rate"] and "(2/5)" in lines["timeout rate"]
    assert "6.75 [" in lines["time to merge (s)"] and "11.00 [" in lines["time to merge (s)"]
    table_csv = {(r["metric"]): r for r in read_runs_plain(tmp_path / "table2.csv")}
    assert float(table_csv["collision_rate"]["qlk"]) == pytest.approx(2 / 7, abs=1e-4)
    assert float(table_csv["timeout_rate"]["cv-mpc"]) == pytest.approx(0.4)


def _budget_runs() -> list[dict[str, object]]:
    """qlk at two rollout budgets (≈0.5 s and 1 s): 2 merges each, different times;
    one collision at the small budget only."""
    rows = []
    for n, t, times in ((8000, 0.5, (8.0, 10.0)), (160000, 1.0, (4.0, 6.0))):
        for s, ttm in enumerate(times):
            rows.append(
                _row("qlk", s, run_id=f"q{n}-{s}", budget_rollouts=n, budget_t=t, time_to_merge=ttm)
            )
    rows.append(
        _row(
            "qlk",
            5,
            run_id="q8000-5",
            budget_rollouts=8000,
            budget_t=0.5,
            outcome="collision",
            time_to_merge="",
            collision=True,
        )
    )
    return rows


def test_a_planner_with_several_budgets_gets_one_column_per_budget() -> None:
    t = lane_change_table([{k: str(v) for k, v in r.items()} for r in _budget_runs()])
    small, large = "qlk @ 8000 rollouts (≈0.5 s)", "qlk @ 160000 rollouts (≈1 s)"
    assert set(t.columns) == {small, large}
    assert t.cells[("1 other vehicle", small)].time_to_merge.value == pytest.approx(9.0)
    assert t.cells[("1 other vehicle", large)].time_to_merge.value == pytest.approx(5.0)
    assert t.cells[("1 other vehicle", small)].collision.value == pytest.approx(1 / 3)
    assert t.cells[("1 other vehicle", large)].collision.value == 0.0


def test_anytime_report_lists_budgets_in_order_with_their_cells(tmp_path) -> None:
    write_rows(tmp_path / "runs.csv", _budget_runs())
    paths = write_anytime(read_runs(tmp_path / "runs.csv"), tmp_path)
    assert [p.name for p in paths] == ["anytime.csv", "anytime.md", "anytime.png"]
    md = paths[1].read_text()
    header = next(line for line in md.splitlines() if line.startswith("| Scenario"))
    assert header.index("8000 rollouts") < header.index("160000 rollouts")
    ttm = next(line for line in md.splitlines() if "time to merge (s)" in line)
    assert ttm.index("9.00 [") < ttm.index("5.00 [")
    coll = next(line for line in md.splitlines() if "collision rate" in line)
    assert "(1/3)" in coll and "(0/2)" in coll
    assert paths[2].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_two_scenarios_with_the_same_number_of_humans_get_separate_cells() -> None:
    a_kw = {"scenario": "merge_a", "scenario_file": "sc/merge_a.sumocfg"}
    rows = [_row("qlk", s, 2, **a_kw) for s in (0, 1)]
    rows += [
        _row("qlk", s, 2, scenario="merge_b", scenario_file="sc/merge_b.sumocfg", run_id=f"b{s}")
        for s in (0, 1, 2)
    ]
    rows += [_row("qlk", 0, 1, scenario="one", scenario_file="sc/one.sumocfg")]
    t = lane_change_table([{k: str(v) for k, v in r.items()} for r in rows])
    a, b = "2 other vehicles (merge_a)", "2 other vehicles (merge_b)"
    # Once two share a count, every scenario is named, the one with a unique count too.
    assert t.scenarios == ("1 other vehicle (one)", a, b)
    assert (t.cells[(a, "qlk")].runs, t.cells[(b, "qlk")].runs) == (2, 3)


def test_table1_keeps_two_scenarios_with_the_same_number_of_humans_apart(tmp_path) -> None:
    rows = [
        _belief_row(1, "qlk", "1", "0.9", "3", 0, 1.0) | {"scenario": "a", "scenario_file": "a"},
        _belief_row(1, "qlk", "2", "0.2", "3", 1, 1.0) | {"scenario": "b", "scenario_file": "b"},
    ]
    write_rows(tmp_path / "runs.csv", rows)
    paths = write_table1(read_runs(tmp_path / "runs.csv"), tmp_path)
    acc = {d["opponents"]: d["accuracy"] for d in read_runs_plain(paths[0]) if d["true_k"] == "all"}
    assert acc == {"1 (a)": "1", "1 (b)": "0"}
    md = paths[1].read_text()
    assert "| One (a) | 1 | 100% [" in md and "| One (b) | 1 | 0% [" in md


def _ablation_runs() -> list[dict[str, str]]:
    """1 human, seeds 0..4: qlk merges in 6, 7, 8, 9 s and collides on seed 4; qlk-nosafety
    merges in 5, 5, 6 s on seeds 0..2, times out on seed 3 and merges on seed 4."""
    rows = [_row("qlk", s, time_to_merge=6.0 + s) for s in range(4)]
    rows.append(_row("qlk", 4, outcome="collision", time_to_merge="", collision=True))
    rows += [_row("qlk-nosafety", s, time_to_merge=t) for s, t in enumerate((5.0, 5.0, 6.0))]
    rows.append(
        _row("qlk-nosafety", 3, outcome="timeout", time_to_merge="", timeout=True, max_time=60.0)
    )
    rows.append(_row("qlk-nosafety", 4, time_to_merge=4.0))
    return [{k: str(v) for k, v in r.items()} for r in rows]


def test_safety_cost_is_paired_on_the_seeds_both_columns_merged(tmp_path) -> None:
    t = lane_change_table(_ablation_runs())
    p = t.paired[("1 other vehicle", "qlk")]
    assert (p.reference, p.seeds) == ("qlk-nosafety", 3)  # seeds 0, 1, 2
    assert p.ratio == pytest.approx(21.0 / 16.0)
    assert p.diff.value == pytest.approx(5.0 / 3) and p.diff.lo < p.diff.value < p.diff.hi
    assert set(t.paired) == {("1 other vehicle", "qlk")}
    write_rows(tmp_path / "runs.csv", _ablation_runs())
    paths = write_table2(read_runs(tmp_path / "runs.csv"), tmp_path)
    assert "1.312 x, +1.67 s [" in paths[1].read_text()
    row, _ = read_runs_plain(tmp_path / "table2_paired.csv")
    assert (row["column"], row["seeds"], row["ratio"]) == ("qlk", "3", "1.3125")
    assert row["timeouts"] == "left_out"


def test_a_timeout_counts_as_the_episode_limit_in_the_at_limit_pairs(tmp_path) -> None:
    t = lane_change_table(_ablation_runs())
    p = t.paired_at_limit[("1 other vehicle", "qlk")]
    # seed 3 now pairs qlk's 9 s with the 60 s limit; seed 4 (qlk collided) stays out
    assert (p.seeds, p.timeouts_at_limit) == (4, True)
    assert p.ratio == pytest.approx(30.0 / 76.0)
    assert p.diff.value == pytest.approx((1 + 2 + 2 - 51) / 4)
    write_rows(tmp_path / "runs.csv", _ablation_runs())
    paths = write_table2(read_runs(tmp_path / "runs.csv"), tmp_path)
    assert "0.395 x, -11.50 s [" in paths[1].read_text()
    _, row = read_runs_plain(tmp_path / "table2_paired.csv")
    assert (row["timeouts"], row["seeds"]) == ("at_limit", "4")


def test_report_pairs_every_column_with_the_one_named_and_refuses_an_unknown_one(
    tmp_path, capsys
) -> None:
    from qlk_cosim.cli import main

    t = lane_change_table(_ablation_runs(), reference="qlk")
    assert set(t.paired) == {("1 other vehicle", "qlk-nosafety")}
    assert t.paired[("1 other vehicle", "qlk-nosafety")].ratio == pytest.approx(16.0 / 21.0)
    write_rows(tmp_path / "runs.csv", _ablation_runs())
    assert main(["report", str(tmp_path / "runs.csv"), "--paired", "nope"]) == 2
    err = capsys.readouterr().err
    assert "--paired: no column 'nope'" in err and str(tmp_path / "runs.csv") in err


def test_a_table_without_ablation_columns_has_no_paired_section(tmp_path) -> None:
    write_rows(tmp_path / "runs.csv", _counted_runs())
    paths = write_table2(read_runs(tmp_path / "runs.csv"), tmp_path)
    assert len(paths) == 3 and "Paired" not in paths[1].read_text()


def test_table1_splits_the_beliefs_that_stayed_at_the_prior_from_those_that_moved(
    tmp_path,
) -> None:
    rows = [
        _belief_row(1, "qlk", "1", "0.9", "3", 0, 1.0) | {"human_lambda": "1"},
        _belief_row(1, "qlk", "1", "0.51", "3", 1, 1.0) | {"human_lambda": "1"},  # stayed
        _belief_row(1, "qlk", "2", "0.49", "3", 2, 1.0) | {"human_lambda": "5"},  # stayed
        _belief_row(1, "qlk", "2", "0.3", "3", 3, 1.0) | {"human_lambda": "5"},  # moved, wrong
    ]
    write_rows(tmp_path / "runs.csv", rows)
    paths = write_table1(read_runs(tmp_path / "runs.csv"), tmp_path)
    types = {(d["true_k"], d["lambda"]): d for d in read_runs_plain(paths[2])}
    assert types[("all", "all")]["share_stayed"] == "0.5"
    assert types[("all", "all")]["accuracy_stayed"] == "0.5"
    assert types[("all", "all")]["accuracy_moved"] == "0.5"
    assert types[("1", "1")]["accuracy"] == "1" and types[("2", "5")]["accuracy"] == "0"
    assert types[("2", "5")]["accuracy_moved"] == "0"
    md = paths[1].read_text()
    assert "| qlk | 2 | 5 | 2 | 0 | 0.5 | 0 | 0 |" in md
    assert "## Beliefs that stayed put" in md and "< 0.02" in md


def test_table1_gives_each_human_of_a_scenario_its_own_accuracy(tmp_path) -> None:
    two = {"scenario": "two", "human_ids": "h0;h1", "human_lambda": "1;1"}
    rows = [
        _belief_row(2, "qlk", "1;2", "0.5;0.9", "3;3", 0, 1.0) | two,  # h0 stayed put
        _belief_row(2, "qlk", "2;1", "0.51;0.8", "3;3", 1, 1.0) | two,
    ]
    write_rows(tmp_path / "runs.csv", rows)
    paths = write_table1(read_runs(tmp_path / "runs.csv"), tmp_path)
    humans = {d["human"]: d for d in read_runs_plain(paths[3])}
    assert (humans["h0"]["accuracy"], humans["h0"]["share_stayed"]) == ("0.5", "1")
    assert (humans["h1"]["accuracy"], humans["h1"]["share_stayed"]) == ("1", "0")
    assert "| qlk | two | h1 | 2 | 1 [" in paths[1].read_text()


def test_table1_lists_its_budgets_from_smallest_to_largest(tmp_path) -> None:
    rows = [
        _belief_row(1, "qlk", "1", "0.9", "3", 0, t)  # 2000 rollouts sorts before 500 as text
        for t in (2.0, 0.5, 1.0)
    ]
    write_rows(tmp_path / "runs.csv", rows)
    md = write_table1(read_runs(tmp_path / "runs.csv"), tmp_path)[1].read_text()
    assert "Budgets: 500 rollouts (≈0.5 s); 1000 rollouts (≈1 s); 2000 rollouts (≈2 s)." in md


def test_table1_calibration_sets_each_bins_mean_belief_beside_the_share_of_level1_humans(
    tmp_path,
) -> None:
    rows = [
        _belief_row(1, "qlk", "1", "0.95", "3", 0, 1.0),  # P(k=1) 0.95
        _belief_row(1, "qlk", "2", "0.2", "3", 1, 1.0),  # P(k=1) 0.8, a level-2 human
        _belief_row(1, "qlk", "1", "0.75", "3", 2, 1.0),  # P(k=1) 0.75
        _belief_row(1, "qlk", "2", "1", "3", 3, 1.0),  # P(k=1) 0: the first bin
        _belief_row(1, "qlk", "1", "1", "3", 4, 1.0),  # P(k=1) 1: the last bin, closed
    ]
    write_rows(tmp_path / "runs.csv", rows)
    paths = write_table1(read_runs(tmp_path / "runs.csv"), tmp_path)
    cal = {(d["p_k1_lo"], d["p_k1_hi"]): d for d in read_runs_plain(paths[4])}
    assert sum(int(d["beliefs"]) for d in cal.values()) == 5
    assert (cal[("0.7", "0.9")]["beliefs"], cal[("0.7", "0.9")]["share_k1"]) == ("2", "0.5")
    assert cal[("0.7", "0.9")]["mean_p_k1"] == "0.775"
    assert (cal[("0.9", "1")]["beliefs"], cal[("0.9", "1")]["share_k1"]) == ("2", "1")
    assert (cal[("0", "0.1")]["beliefs"], cal[("0", "0.1")]["share_k1"]) == ("1", "0")
    assert cal[("0.45", "0.55")]["share_k1"] == ""  # empty bin
    md = paths[1].read_text()
    assert "## Calibration of the beliefs" in md
    assert "| qlk | [0.9, 1] | 2 | 0.975 | 1 [" in md and "| qlk | [0.45, 0.55) | 0 | - | - |" in md


def test_table1_has_no_calibration_when_a_human_is_above_level_2(tmp_path) -> None:
    rows = [_belief_row(1, "qlk", "3", "0.6", "3", 0, 1.0)]
    write_rows(tmp_path / "runs.csv", rows)
    paths = write_table1(read_runs(tmp_path / "runs.csv"), tmp_path)
    assert len(paths) == 4 and "Calibration" not in paths[1].read_text()


def test_time_split_averages_each_phase_over_merged_runs_and_counts_aborts(tmp_path) -> None:
    split = dict(t_standing=1.0, t_in_lane=2.0, t_at_nudge=0.5, t_crossing=1.5, t_after_abort=0)
    rows = [
        _row("qlk", 0, aborts=1, **split),
        _row("qlk", 1, aborts=0, **{**split, "t_at_nudge": 2.5}),
        # a timeout's time is not in the merged means, but its aborts count
        _row("qlk", 2, outcome="timeout", time_to_merge="", timeout=True, aborts=3, **split),
        _row("sumo-lc", 0),  # a runs CSV written before the split: no numbers, '-'
    ]
    write_rows(tmp_path / "runs.csv", rows)
    rows = read_runs(tmp_path / "runs.csv")
    t = lane_change_table(rows)
    qlk = t.cells[(t.scenarios[0], "qlk")]
    assert qlk.phases is not None
    assert qlk.phases["t_at_nudge"] == pytest.approx(1.5)
    assert sum(qlk.phases.values()) == pytest.approx(6.0)  # (5 + 7) / 2
    assert qlk.aborts_per_decision == pytest.approx(4 / 15)  # 3 runs x 5 decisions
    assert t.cells[(t.scenarios[0], "sumo-lc")].phases is None
    paths = write_table2(rows, tmp_path)
    md = (tmp_path / "table2.md").read_text()
    assert "## Where the time goes" in md and "| 1.00 | 2.00 | 1.50 | 1.50 | 0.00 | 6.00 |" in md
    assert tmp_path / "table2_time_split.csv" in paths
    picture = tmp_path / "table2_time_split.png"
    assert picture in paths and picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
