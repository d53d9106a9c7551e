"""Planner benchmark: rollouts per second, value-iteration time, decision latency.

Run: ``.venv/bin/python -m bench.bench_planner``. Rollouts/s are measured from a fresh
tree (budget by count, H = 4) in a set of contested states, one and two opponents; the
figure depends on the state (terminal nodes end rollouts early), so each state is shown.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from typing import Any

from planner.agent import PlannerConfig, QlkPlanner
from planner.budget import Budget
from planner.grid import GridConfig, GridState, Human
from planner.levelk import build_tables, load_or_build

ONE_OPPONENT = (
    GridState(0, 0, 100, (Human("a", -8, 3),)),
    GridState(2, 0, 40, (Human("a", -6, 3),)),
    GridState(3, 1, 30, (Human("a", -3, 4),)),
)
TWO_OPPONENTS = (
    GridState(0, 0, 100, (Human("a", -8, 3), Human("b", 4, 3))),
    GridState(2, 0, 40, (Human("a", -6, 3), Human("b", 7, 3))),
    GridState(3, 1, 30, (Human("a", -4, 4), Human("b", 8, 4), Human("c", -16, 3))),
)


def rollouts_per_second(
    tables, states, rollouts: int, repeats: int = 3, **options: Any
) -> list[float]:
    """Best-of-``repeats`` rollouts/s from a fresh tree in each state; ``options``:
    PlannerConfig fields."""
    cfg = PlannerConfig(budget=Budget(rollouts=rollouts), **options)
    out = []
    for s in states:
        best = 0.0
        for seed in range(repeats):
            p = QlkPlanner(cfg, seed=seed, tables=tables)
            t0 = time.perf_counter()
            d = p.act(s)
            best = max(best, (d.info.rollouts or 0) / (time.perf_counter() - t0))
        out.append(best)
    return out


def value_iteration_times() -> dict[str, float]:
    cfg = GridConfig()
    t0 = time.perf_counter()
    build_tables(cfg, 2)
    cold = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as d:
        load_or_build(cfg, 2, d)
        t0 = time.perf_counter()
        load_or_build(cfg, 2, d)
        warm = time.perf_counter() - t0
    return {"cold_s": cold, "warm_s": warm}


def decision_latency(tables, seconds: float = 0.1, decisions: int = 10) -> dict[str, Any]:
    """Wall time of ``act`` at a time budget, over a short closed sequence of states."""
    cfg = PlannerConfig(budget=Budget(seconds=seconds))
    p = QlkPlanner(cfg, seed=0, tables=tables)
    walls = []
    for i in range(decisions):
        s = GridState(2, 0, 40, (Human("a", -6 + i % 3, 3), Human("b", 7, 3)))
        t0 = time.perf_counter()
        p.act(s)
        walls.append(time.perf_counter() - t0)
    return {
        "budget_s": seconds,
        "mean_s": statistics.mean(walls),
        "max_s": max(walls),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.bench_planner", description=__doc__)
    ap.add_argument("--rollouts", type=int, default=20000, help="rollouts per search")
    args = ap.parse_args(argv)
    vi = value_iteration_times()
    print(
        f"value iteration (k_max=2): cold {vi['cold_s']:.2f} s, warm (cache) {vi['warm_s']:.3f} s"
    )
    tables = load_or_build(GridConfig(), 2)
    for name, states in (("1 opponent", ONE_OPPONENT), ("2 opponents", TWO_OPPONENTS)):
        # side by side: the in-tree belief gate on (the default) and off, interleaved
        rates = {True: [], False: []}
        for s in states:
            for gated in (True, False):
                rates[gated] += rollouts_per_second(tables, (s,), args.rollouts, gate_in_tree=gated)
        for gated in (True, False):
            shown = ", ".join(f"{r:,.0f}" for r in rates[gated])
            label = "in-tree gate on " if gated else "in-tree gate off"
            print(
                f"rollouts/s, H=4, {name}, {label}: min {min(rates[gated]):,.0f} "
                f"(per state: {shown})"
            )
        ratio = [a / b for a, b in zip(rates[True], rates[False], strict=True)]
        print(f"  on/off per state: {', '.join(f'{r:.2f}' for r in ratio)}")
    lat = decision_latency(tables)
    print(
        f"decision latency at T={lat['budget_s']} s: mean {lat['mean_s'] * 1000:.1f} ms, "
        f"max {lat['max_s'] * 1000:.1f} ms"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
