"""What sets the compiled search's rollouts/s on a grid: the nodes it creates per rollout.

Run: ``.venv/bin/python -m bench.tree_growth [--rollouts N]``. For every distinct grid of
the committed scenarios and the planner benchmark's two 2-opponent states on it
(``bench_planner.road_grids``'s), one decision of a fresh planner at N rollouts (default
20,000), with the default search and with the contact-only one (no RSS abort, no
forecast leaf): rollouts/s and the tree's nodes per rollout. A rollout through known
nodes costs about a microsecond; a new node (its step, the opponents' policy rows, the
beliefs) several, so a state whose outcomes keep splitting (humans whose every action
moves the RSS check) runs fewer rollouts per second at the same per-node cost.
"""

from __future__ import annotations

import argparse
import sys
import time

from bench.bench_planner import committed_grids, two_opponent_states
from planner.agent import PlannerConfig, QlkPlanner
from planner.budget import Budget
from planner.grid import GridState
from planner.levelk import load_or_build
from planner.mcts import MctsConfig
from planner.mcts_compiled import S_COUNT, CompiledMCTS

CONFIGS = {"default": MctsConfig(), "contact only": MctsConfig(rss_abort=False, gap_forecast=0)}


def growth(tables, state: GridState, mcts: MctsConfig, rollouts: int) -> tuple[float, float]:
    """(rollouts/s, nodes per rollout) of one decision of a fresh planner (after one
    warm-up decision of another, so compilation is not timed)."""
    cfg = PlannerConfig(grid=tables.cfg, mcts=mcts, budget=Budget(rollouts=rollouts))
    QlkPlanner(cfg, seed=0, tables=tables).act(state)
    p = QlkPlanner(cfg, seed=1, tables=tables)
    t0 = time.perf_counter()
    d = p.act(state)
    seconds = time.perf_counter() - t0
    tree = p.tree
    assert isinstance(tree, CompiledMCTS)
    done = d.info.rollouts or 1
    return done / seconds, int(tree.tree.state[S_COUNT]) / done


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.tree_growth", description=__doc__)
    ap.add_argument("--rollouts", type=int, default=20000, help="per decision (default 20000)")
    args = ap.parse_args(argv)
    for g, names in committed_grids().items():
        tables = load_or_build(g, 2)
        states = two_opponent_states(g)
        print(f"{', '.join(names)} ({g.speed_unit:g} m/s steps, {g.cell:g} m cells):")
        for sname, s in states.items():
            cells = []
            for cname, mcts in CONFIGS.items():
                rate, nodes = growth(tables, s, mcts, args.rollouts)
                cells.append(f"{cname} {rate:>9,.0f} rollouts/s, {nodes:.2f} nodes/rollout")
            print(f"  {sname:13s} " + "; ".join(cells), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
