"""The anytime curve from a runs CSV (no SUMO): budgets in order with their cells."""

from __future__ import annotations

from pathlib import Path

from report_rows import budget_runs

from qlk_cosim.experiments.records import write_rows
from qlk_cosim.experiments.report import read_runs, write_anytime


def test_anytime_report_lists_budgets_in_order_with_their_cells(tmp_path: Path) -> None:
    write_rows(tmp_path / "runs.csv", budget_runs())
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
