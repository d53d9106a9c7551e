"""Rows of runs CSVs for the report tests (no SUMO): lane-change and belief rows."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

from qlk_cosim.experiments.runs import columns


def lane_change_row(planner: str, seed: int, n_humans: int = 1, **kw: Any) -> dict[str, Any]:
    """A merged ok run of ``planner`` (time to merge 5 + seed s, 5 decisions); ``kw``
    overrides any cell."""
    row: dict[str, Any] = dict.fromkeys(columns("lane-change"), "")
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


def belief_row(
    n: int, planner: str, ks: str, ps: str, obs: str, seed: int, t: float
) -> dict[str, Any]:
    """A belief run: ``n`` humans of levels ``ks`` ('1;2'), P(true k) ``ps``, actions
    observed ``obs``, at budget ``t`` s (t x 1000 rollouts)."""
    row: dict[str, Any] = dict.fromkeys(columns("belief"), "")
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


def as_text(rows: list[dict[str, Any]]) -> list[dict[str, str]]:
    """``rows`` as a runs CSV gives them back: every cell a string."""
    return [{k: str(v) for k, v in r.items()} for r in rows]


def read_csv(path: str | Path) -> list[dict[str, str]]:
    """The rows of a table the report wrote."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def budget_runs() -> list[dict[str, Any]]:
    """qlk at two rollout budgets (labelled T 0.5 s and 1 s): 2 merges each, different times;
    one collision at the small budget only."""
    rows = []
    for n, t, times in ((8000, 0.5, (8.0, 10.0)), (160000, 1.0, (4.0, 6.0))):
        for s, ttm in enumerate(times):
            rows.append(
                lane_change_row(
                    "qlk", s, run_id=f"q{n}-{s}", budget_rollouts=n, budget_t=t, time_to_merge=ttm
                )
            )
    rows.append(
        lane_change_row(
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
