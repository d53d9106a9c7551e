"""Golden rows: the full CSV rows of fixed runs, and one trace, equal the committed files.

Every case drives a real SUMO (libsumo) at a rollout budget, so the same code gives the
same row on any machine. A failure lists each column that changed; if the change is on
purpose, regenerate (``tests/golden_cases.py`` says how) and give the reason in the commit.
"""

from __future__ import annotations

import csv
import os

import pytest
from golden_cases import (
    ROWS_FILE,
    TRACE_CASE,
    TRACE_FILE,
    VOLATILE_TRACE_COLUMNS,
    cases,
    stable,
)

from qlk_cosim.experiments.records import write_rows
from qlk_cosim.experiments.runs import RunSpec, execute

pytestmark = [pytest.mark.sumo, pytest.mark.golden]
UPDATE = os.environ.get("QLK_UPDATE_GOLDEN") == "1"
CASES = cases()


def _read(path) -> list[dict[str, str]]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def _diff(got: dict[str, str], want: dict[str, str]) -> list[str]:
    """``column: expected -> got`` for each column that differs (absent reads as empty:
    the golden file holds lane-change and belief rows under one header)."""
    keys = sorted(set(got) | set(want))
    return [
        f"{k}: {want.get(k, '')!r} -> {got.get(k, '')!r}"
        for k in keys
        if got.get(k, "") != want.get(k, "")
    ]


def _row(label: str, spec: RunSpec) -> dict[str, str]:
    row = stable(execute(spec))
    assert row["status"] == "ok", f"{label}: {row['error']}"
    return {"case": label, **row}


@pytest.fixture(scope="module")
def expected_rows() -> dict[str, dict[str, str]]:
    if UPDATE:
        rows = [_row(label, spec) for label, spec in CASES.items()]
        ROWS_FILE.parent.mkdir(parents=True, exist_ok=True)
        write_rows(ROWS_FILE, rows)
    return {r["case"]: r for r in _read(ROWS_FILE)}


def test_golden_file_has_exactly_the_cases(expected_rows):
    assert list(expected_rows) == list(CASES)


@pytest.mark.parametrize("label", list(CASES))
def test_run_reproduces_its_golden_row(label, expected_rows):
    got = _row(label, CASES[label])
    assert not _diff(got, expected_rows[label]), "\n".join(_diff(got, expected_rows[label]))
    # The time split covers the episode's clock exactly (to the merge, or to the end).
    split = sum(float(v) for k, v in got.items() if k.startswith("t_"))
    assert split == pytest.approx(float(got["sim_time"]), abs=1e-6)


def _trace_rows(spec: RunSpec) -> list[dict[str, str]]:
    traces = []
    execute(spec, sink=lambda _spec, result: traces.append(result.trace_rows()))
    (rows,) = traces
    return [stable(r, VOLATILE_TRACE_COLUMNS) for r in rows]


def test_episode_reproduces_its_golden_trace():
    got = _trace_rows(TRACE_CASE)
    if UPDATE:
        write_rows(TRACE_FILE, got)
    want = _read(TRACE_FILE)
    assert len(got) == len(want), f"{len(want)} trace rows -> {len(got)}"
    for i, (g, w) in enumerate(zip(got, want, strict=True)):
        assert not _diff(g, w), f"step {i}: " + "; ".join(_diff(g, w))
