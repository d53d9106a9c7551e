"""Table II from runs CSVs (no SUMO): cells, column order, pairs, time split, determinism."""

from __future__ import annotations

import random
from pathlib import Path
from typing import Any

import pytest
from report_rows import as_text, budget_runs, read_csv
from report_rows import lane_change_row as _row

from qlk_cosim.experiments.records import write_rows
from qlk_cosim.experiments.report import lane_change_table, read_runs, write_table2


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


def test_table2_rows_are_scenarios_by_metric_and_columns_planners_in_paper_order() -> None:
    t = lane_change_table(as_text(_runs()))
    assert t.scenarios == ("1 other vehicle", "6 other vehicles")
    assert t.columns == ("qlk", "cv-mpc", "sumo-lc")
    c = t.cells[("1 other vehicle", "qlk")]
    assert (c.runs, c.errors) == (6, 1)
    assert c.time_to_merge.n == 4 and c.time_to_merge.value == pytest.approx(6.5)
    assert (c.collision.value, c.timeout.value) == (pytest.approx(1 / 6), pytest.approx(1 / 6))


def test_scenarios_with_the_same_number_of_humans_get_their_own_rows() -> None:
    rows = [_row("qlk", s, 4, scenario=name) for name in ("b_road", "a_road") for s in range(2)]
    t = lane_change_table(as_text(rows + _runs()))
    assert t.scenarios == (
        "1 other vehicle (s1)",
        "4 other vehicles (a_road)",
        "4 other vehicles (b_road)",
        "6 other vehicles (s6)",
    )
    assert t.cells[("4 other vehicles (a_road)", "qlk")].runs == 2


def test_report_makes_the_same_table_again_from_the_same_runs_csv(tmp_path: Path) -> None:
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


def test_table2_cells_count_merges_collisions_and_timeouts_separately(tmp_path: Path) -> None:
    rows = _counted_runs()
    t = lane_change_table(as_text(rows))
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
    table_csv = {(r["metric"]): r for r in read_csv(tmp_path / "table2.csv")}
    assert float(table_csv["collision_rate"]["qlk"]) == pytest.approx(2 / 7, abs=1e-4)
    assert float(table_csv["timeout_rate"]["cv-mpc"]) == pytest.approx(0.4)


def test_a_planner_with_several_budgets_gets_one_column_per_budget() -> None:
    t = lane_change_table(as_text(budget_runs()))
    small, large = "qlk @ 8000 rollouts", "qlk @ 160000 rollouts"
    assert set(t.columns) == {small, large}
    assert t.cells[("1 other vehicle", small)].time_to_merge.value == pytest.approx(9.0)
    assert t.cells[("1 other vehicle", large)].time_to_merge.value == pytest.approx(5.0)
    assert t.cells[("1 other vehicle", small)].collision.value == pytest.approx(1 / 3)
    assert t.cells[("1 other vehicle", large)].collision.value == 0.0


def test_table2_says_a_rollout_budgets_t_was_the_python_engines_not_these_runs_seconds(
    tmp_path: Path,
) -> None:
    write_table2(as_text(budget_runs()), tmp_path)
    md = (tmp_path / "table2.md").read_text()
    assert "Planner budgets per decision: qlk @ 8000 rollouts: 8000 rollouts" in md
    assert "≈" not in md
    assert "(8000 rollouts = T 0.5 s, 160000 rollouts = T 1 s) is the time the Python" in md


def test_two_scenarios_with_the_same_number_of_humans_get_separate_cells() -> None:
    a_kw = {"scenario": "merge_a", "scenario_file": "sc/merge_a.sumocfg"}
    rows = [_row("qlk", s, 2, **a_kw) for s in (0, 1)]
    rows += [
        _row("qlk", s, 2, scenario="merge_b", scenario_file="sc/merge_b.sumocfg", run_id=f"b{s}")
        for s in (0, 1, 2)
    ]
    rows += [_row("qlk", 0, 1, scenario="one", scenario_file="sc/one.sumocfg")]
    t = lane_change_table(as_text(rows))
    a, b = "2 other vehicles (merge_a)", "2 other vehicles (merge_b)"
    # Once two share a count, every scenario is named, the one with a unique count too.
    assert t.scenarios == ("1 other vehicle (one)", a, b)
    assert (t.cells[(a, "qlk")].runs, t.cells[(b, "qlk")].runs) == (2, 3)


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
    return as_text(rows)


def test_safety_cost_is_paired_on_the_seeds_both_columns_merged(tmp_path: Path) -> None:
    t = lane_change_table(_ablation_runs())
    p = t.paired[("1 other vehicle", "qlk")]
    assert (p.reference, p.seeds) == ("qlk-nosafety", 3)  # seeds 0, 1, 2
    assert p.ratio == pytest.approx(21.0 / 16.0)
    assert p.diff.value == pytest.approx(5.0 / 3) and p.diff.lo < p.diff.value < p.diff.hi
    assert set(t.paired) == {("1 other vehicle", "qlk")}
    write_rows(tmp_path / "runs.csv", _ablation_runs())
    paths = write_table2(read_runs(tmp_path / "runs.csv"), tmp_path)
    assert "1.312 x, +1.67 s [" in paths[1].read_text()
    row, _ = read_csv(tmp_path / "table2_paired.csv")
    assert (row["column"], row["seeds"], row["ratio"]) == ("qlk", "3", "1.3125")
    assert row["timeouts"] == "left_out"


def test_a_timeout_counts_as_the_episode_limit_in_the_at_limit_pairs(tmp_path: Path) -> None:
    t = lane_change_table(_ablation_runs())
    p = t.paired_at_limit[("1 other vehicle", "qlk")]
    # seed 3 now pairs qlk's 9 s with the 60 s limit; seed 4 (qlk collided) stays out
    assert (p.seeds, p.timeouts_at_limit) == (4, True)
    assert p.ratio == pytest.approx(30.0 / 76.0)
    assert p.diff.value == pytest.approx((1 + 2 + 2 - 51) / 4)
    write_rows(tmp_path / "runs.csv", _ablation_runs())
    paths = write_table2(read_runs(tmp_path / "runs.csv"), tmp_path)
    assert "0.395 x, -11.50 s [" in paths[1].read_text()
    _, row = read_csv(tmp_path / "table2_paired.csv")
    assert (row["timeouts"], row["seeds"]) == ("at_limit", "4")


def test_report_pairs_every_column_with_the_one_named_and_refuses_an_unknown_one(
    tmp_path: Path, capsys
) -> None:
    from qlk_cosim.cli import main

    t = lane_change_table(_ablation_runs(), reference="qlk")
    assert set(t.paired) == {("1 other vehicle", "qlk-nosafety")}
    assert t.paired[("1 other vehicle", "qlk-nosafety")].ratio == pytest.approx(16.0 / 21.0)
    write_rows(tmp_path / "runs.csv", _ablation_runs())
    assert main(["report", str(tmp_path / "runs.csv"), "--paired", "nope"]) == 2
    err = capsys.readouterr().err
    assert "--paired: no column 'nope'" in err and str(tmp_path / "runs.csv") in err


def test_a_table_without_ablation_columns_has_no_paired_section(tmp_path: Path) -> None:
    write_rows(tmp_path / "runs.csv", _counted_runs())
    paths = write_table2(read_runs(tmp_path / "runs.csv"), tmp_path)
    assert len(paths) == 3 and "Paired" not in paths[1].read_text()


def test_time_split_averages_each_phase_over_merged_runs_and_counts_aborts(tmp_path: Path) -> None:
    split: dict[str, Any] = dict(
        t_standing=1.0, t_in_lane=2.0, t_at_nudge=0.5, t_crossing=1.5, t_after_abort=0
    )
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


def test_table2_shows_the_merge_speed_and_the_forced_braking_only_when_the_runs_have_them(
    tmp_path,
) -> None:
    from qlk_cosim.experiments.report.table2 import table_markdown

    plain = table_markdown(lane_change_table(as_text(_runs())), "T")
    assert "What a merge does to the stream" not in plain
    rows = [
        _row("qlk", s, 1, merge_speed=4.0 + s, human_brake_max=[0.5, 2.5, 0.0][s]) for s in range(3)
    ]
    md = table_markdown(lane_change_table(as_text(rows)), "T")
    assert "What a merge does to the stream" in md
    assert "| 1 other vehicle | 5.00 [" in md and "(n=3); 1.00 / 2.50 |" in md
    assert "(signalling" not in md  # runs without the split columns


def test_table2_splits_the_forced_braking_where_the_runs_record_the_split() -> None:
    from qlk_cosim.experiments.report.table2 import table_markdown

    rows = [
        _row(
            "qlk",
            s,
            1,
            merge_speed=4.0,
            human_brake_max=[0.5, 2.5][s],
            human_brake_signal=[0.5, 1.5][s],
            human_brake_cross=[0.0, 2.5][s],
        )
        for s in range(2)
    ]
    md = table_markdown(lane_change_table(as_text(rows)), "T")
    assert "1.50 / 2.50 (signalling 1.00, crossing 1.25) |" in md
