"""The chance constraint's risk estimate against the tree-policy average, and its cost.

Run: ``.venv/bin/python -m bench.risk_estimate``. On the planner benchmark's states plus
one contested state (8,600 rollouts, seed 0), per root action: the search's estimate
(``SearchResult.risks``: the ego takes its least risky action after the first) and the
collision probability averaged over the tree policy (later ego actions weighted by UCT's
visits); then the time of the risk pass against the search's own.
"""

from __future__ import annotations

import math
import time

from bench.bench_planner import ONE_OPPONENT, TWO_OPPONENTS
from planner.agent import PlannerConfig, QlkPlanner
from planner.budget import Budget
from planner.grid import GridConfig, GridState, Human
from planner.levelk import load_or_build
from planner.mcts import MCTS, MctsConfig, outcome_probability

STATES = (*ONE_OPPONENT, *TWO_OPPONENTS, GridState(3, 1, 14, (Human("a", -8, 4), Human("b", 6, 3))))


def tree_policy_risk(tree: MCTS, node, a: int, depth: int = 0) -> float:
    """Collision probability of ``a`` at ``node`` with later ego actions in proportion to
    their visits (the tree policy), opponents by their model probabilities."""
    num = den = 0.0
    for (ca, oa), child in node.children.items():
        if ca != a:
            continue
        p = outcome_probability(node.cum_probs, oa)
        if child.collided:
            r = 1.0
        elif child.terminal or depth + 1 >= tree.cfg.horizon or not sum(child.action_visits):
            r = 0.0
        else:
            tot = sum(child.action_visits)
            r = sum(
                child.action_visits[b] / tot * tree_policy_risk(tree, child, b, depth + 1)
                for b in range(5)
                if child.action_visits[b]
            )
        num += p * r
        den += p
    return num / den if den else 0.0


def main() -> int:
    tables = load_or_build(GridConfig(), 2)
    over = {"search": 0, "tree policy": 0}
    total = 0
    for s in STATES:
        cfg = PlannerConfig(
            budget=Budget(rollouts=8600), mcts=MctsConfig(delta=None, engine="python")
        )
        p = QlkPlanner(cfg, seed=0, tables=tables)
        t0 = time.perf_counter()
        p.act(s)
        search = time.perf_counter() - t0
        tree = p.tree
        assert isinstance(tree, MCTS)  # the reference engine: its tree is readable
        root = tree._root
        assert root is not None
        t0 = time.perf_counter()
        ours = [
            tree._action_risk(root, a, 0) if root.action_visits[a] else math.nan for a in range(5)
        ]
        cost = time.perf_counter() - t0
        tp = [tree_policy_risk(tree, root, a) for a in range(5)]
        over["search"] += sum(r > 0.01 for r in ours)
        over["tree policy"] += sum(r > 0.01 for r in tp)
        total += 5
        humans = [(h.x, h.v) for h in s.humans]
        print(
            f"v={s.ego_v} lat={s.ego_lat} d={s.obstacle_d} humans={humans}: "
            f"search {[round(r, 3) for r in ours]}, tree policy {[round(r, 3) for r in tp]}; "
            f"risk pass {1000 * cost:.2f} ms = {100 * cost / search:.1f}% of the search"
        )
    print(
        f"root actions above 1%: search estimate {over['search']}/{total}, "
        f"tree-policy average {over['tree policy']}/{total}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
