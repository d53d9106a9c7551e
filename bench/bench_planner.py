"""Planner benchmark: rollouts per second, value-iteration time, decision latency.

Run: ``.venv/bin/python -m bench.bench_planner``. Rollouts/s are measured from a fresh
tree (budget by count, H = 4) in a set of contested states, one and two opponents, for
both search engines in the same run (``MctsConfig.engine``) with their ratio; the
figure depends on the state (terminal nodes end rollouts early), so each state is shown.
Also: the first decision's extra cost in a fresh process (the compiled engine loaded from
its on-disk cache, and compiled from cold), and the decision latency at T = 0.1 s.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from planner.agent import PlannerConfig, QlkPlanner
from planner.budget import Budget
from planner.grid import GridConfig, GridState, Human
from planner.levelk import build_tables, load_or_build
from planner.mcts import MctsConfig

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


#: The grid's contact test alone: no prediction of the safety layer, no forecast leaf
#: (the default before 186f634), to show what the default's leaf costs.
CONTACT = {"rss_abort": False, "gap_forecast": 0}
#: The forecast leaf's constant-speed ego alone (the default before 72c09fb), to show
#: what the default's second forecast (forecast_match, forecast_either) costs.
KEEP_SPEED = {"forecast_match": False}


def rollouts_per_second(
    tables,
    states,
    rollouts: int,
    repeats: int = 3,
    engine: str = "compiled",
    mcts: dict[str, Any] | None = None,
    **options: Any,
) -> list[float]:
    """Best-of-``repeats`` rollouts/s from a fresh tree in each state with search engine
    ``engine``; ``mcts``: MctsConfig fields; ``options``: PlannerConfig fields."""
    m = MctsConfig(engine=engine, **(mcts or {}))
    cfg = PlannerConfig(grid=tables.cfg, mcts=m, budget=Budget(rollouts=rollouts), **options)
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


def decision_latency(
    tables, seconds: float = 0.1, decisions: int = 10, engine: str = "compiled"
) -> dict[str, Any]:
    """Wall time of ``act`` at a time budget, over a short closed sequence of states
    (from the planner's first decision: building it loaded the compiled engine)."""
    cfg = PlannerConfig(mcts=MctsConfig(engine=engine), budget=Budget(seconds=seconds))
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
        "max_overshoot_s": max(walls) - seconds,
    }


def first_decisions(rollouts: int = 2000, decisions: int = 4) -> list[float]:
    """Wall times (s) of building a planner and its first decision, ``decisions`` times
    in this process (rollout budget): the first pays for loading (or compiling) the
    compiled engine."""
    tables = load_or_build(GridConfig(), 2)
    cfg = PlannerConfig(budget=Budget(rollouts=rollouts))
    state = GridState(2, 0, 40, (Human("a", -6, 3), Human("b", 7, 3)))
    walls = []
    for seed in range(decisions):
        t0 = time.perf_counter()
        QlkPlanner(cfg, seed=seed, tables=tables).act(state)
        walls.append(time.perf_counter() - t0)
    return walls


def fresh_process_first_decision(cache_dir: str | None = None) -> dict[str, float]:
    """``first_decisions`` in a new Python process: the extra cost (s) of its first
    decision over the mean of the later ones (the import of the engine module included),
    with the engine's on-disk cache (``cache_dir``: a NUMBA_CACHE_DIR, e.g. an empty one
    for a cold compile; None: the default cache)."""
    env = dict(os.environ)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    code = (
        "import json, time; t0 = time.perf_counter(); import planner.mcts_compiled; "
        "imp = time.perf_counter() - t0; from bench.bench_planner import first_decisions; "
        "print(json.dumps([imp] + first_decisions()))"
    )
    root = Path(__file__).resolve().parent.parent
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, cwd=root, capture_output=True, text=True, check=True
    )
    imp, first, *later = json.loads(out.stdout.strip().splitlines()[-1])
    return {"extra_s": imp + first - statistics.mean(later), "later_s": statistics.mean(later)}


def committed_grids() -> dict[GridConfig, list[str]]:
    """Each distinct grid of the committed scenarios (``sumo_scenarios/``) and the names of
    the scenarios on it."""
    from qlk_cosim.sim.geometry import grid_config_for
    from qlk_cosim.sim.scenario import load_scenario

    root = Path(__file__).resolve().parent.parent / "sumo_scenarios"
    grids: dict[GridConfig, list[str]] = {}
    for f in sorted(root.glob("*.sumocfg")):
        grids.setdefault(grid_config_for(load_scenario(f)), []).append(f.stem)
    return grids


def two_opponent_states(g: GridConfig) -> dict[str, GridState]:
    """The benchmark's two 2-opponent states on grid ``g``: the ego in its lane far from
    the obstacle, and at the nudge half-way to it, the humans at the road's speed."""
    v = g.v_des
    return {
        "in lane, far": GridState(v, 0, g.d_max, (Human("a", -6, v), Human("b", 7, v))),
        "at the nudge": GridState(v, 1, g.d_max // 2, (Human("a", -4, v), Human("b", 8, v))),
    }


def road_grids(rollouts: int = 20000, protocol_rollouts: int = 86000) -> list[str]:
    """One line per distinct grid of the committed scenarios (``sumo_scenarios/``): its
    units and size, the Q tables' build (s, 0 if cached) and largest table (MB), the
    compiled engine's rollouts/s with 2 opponents and the wall time of a decision at the
    protocols' rollout budget."""
    from planner.pairspace import PairSpace
    from qlk_cosim.sim.geometry import table_bytes

    lines = []
    for g, names in committed_grids().items():
        t0 = time.perf_counter()
        tables = load_or_build(g, 2)
        built = time.perf_counter() - t0
        two = tuple(two_opponent_states(g).values())
        rates = rollouts_per_second(tables, two, rollouts)
        contact = rollouts_per_second(tables, two, rollouts, mcts=CONTACT)
        cfg = PlannerConfig(grid=g, budget=Budget(rollouts=protocol_rollouts))
        p = QlkPlanner(cfg, seed=0, tables=tables)
        t0 = time.perf_counter()
        p.act(two[0])
        decision = time.perf_counter() - t0
        lines.append(
            f"{g.speed_unit:g} m/s steps, {g.cell:g} m cells, top {g.mps(g.v_max):g} m/s, "
            f"window ±{g.half_window:g} m, {PairSpace.build(g).size:,} pair states, "
            f"largest table {table_bytes(g) / 2**20:.0f} MB, value iteration {built:.1f} s "
            f"(0: cached), {min(rates):,.0f} rollouts/s (2 opponents, min of 2 states; "
            f"contact grid {min(contact):,.0f}), "
            f"decision at {protocol_rollouts:,} rollouts {decision * 1000:.0f} ms: "
            f"{', '.join(names)}"
        )
    return lines


def _rates(label: str, rates: list[float]) -> str:
    shown = ", ".join(f"{r:,.0f}" for r in rates)
    return f"{label}: min {min(rates):,.0f} (per state: {shown})"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.bench_planner", description=__doc__)
    ap.add_argument("--rollouts", type=int, default=20000, help="rollouts per search")
    args = ap.parse_args(argv)
    vi = value_iteration_times()
    print(
        f"value iteration (k_max=2): cold {vi['cold_s']:.2f} s, warm (cache) {vi['warm_s']:.3f} s"
    )
    with tempfile.TemporaryDirectory() as d:
        cold = fresh_process_first_decision(d)
    warm = fresh_process_first_decision()
    print(
        f"first decision in a fresh process (2,000 rollouts, later ones "
        f"{warm['later_s'] * 1000:.1f} ms): {warm['extra_s']:.2f} s more with the engine "
        f"cached on disk, {cold['extra_s']:.2f} s more with a cold compile"
    )
    tables = load_or_build(GridConfig(), 2)
    rollouts_per_second(tables, ONE_OPPONENT[:1], 100)  # load the compiled engine
    for name, states in (("1 opponent", ONE_OPPONENT), ("2 opponents", TWO_OPPONENTS)):
        # side by side: both engines on each state, interleaved; then the in-tree belief
        # gate off (compiled engine)
        rates: dict[str, list[float]] = {
            "python": [],
            "compiled": [],
            "gate off": [],
            "contact": [],
            "keep": [],
        }
        for s in states:
            for engine in ("python", "compiled"):
                rates[engine] += rollouts_per_second(tables, (s,), args.rollouts, engine=engine)
            rates["gate off"] += rollouts_per_second(
                tables, (s,), args.rollouts, gate_in_tree=False
            )
            rates["contact"] += rollouts_per_second(tables, (s,), args.rollouts, mcts=CONTACT)
            rates["keep"] += rollouts_per_second(tables, (s,), args.rollouts, mcts=KEEP_SPEED)
        print(f"rollouts/s, H=4, {name}:")
        print("  " + _rates("python engine  ", rates["python"]))
        print("  " + _rates("compiled engine", rates["compiled"]))
        ratio = [c / p for c, p in zip(rates["compiled"], rates["python"], strict=True)]
        print(
            f"  compiled/python: min {min(ratio):.1f}x "
            f"(per state: {', '.join(f'{r:.1f}x' for r in ratio)})"
        )
        print("  " + _rates("compiled, in-tree gate off", rates["gate off"]))
        print("  " + _rates("compiled, constant-speed forecast only", rates["keep"]))
        keep = [k / d for k, d in zip(rates["keep"], rates["compiled"], strict=True)]
        print(
            f"  constant-speed only / default: min {min(keep):.2f}x "
            f"(per state: {', '.join(f'{r:.2f}x' for r in keep)})"
        )
        print(
            "  " + _rates("compiled, contact grid (no layer, no forecast leaf)", rates["contact"])
        )
        cost = [c / d for c, d in zip(rates["contact"], rates["compiled"], strict=True)]
        print(
            f"  contact grid / default: min {min(cost):.2f}x "
            f"(per state: {', '.join(f'{r:.2f}x' for r in cost)})"
        )
    print("every committed road's grid (compiled engine):")
    for line in road_grids(args.rollouts):
        print("  " + line)
    for engine in ("python", "compiled"):
        lat = decision_latency(tables, engine=engine)
        print(
            f"decision latency at T={lat['budget_s']} s, {engine} engine: "
            f"mean {lat['mean_s'] * 1000:.1f} ms, max {lat['max_s'] * 1000:.1f} ms "
            f"(max overshoot {lat['max_overshoot_s'] * 1000:.1f} ms)"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
