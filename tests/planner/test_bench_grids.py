"""The planner benchmark measures a grid other than the default from that grid's tables
(``make bench``'s line per committed road crashed on every road grid)."""

from __future__ import annotations

from bench.bench_planner import rollouts_per_second
from planner.grid import GridConfig, GridState, Human
from planner.levelk import build_tables

SMALL = GridConfig(half_window=8.0, v_max=4, d_max=12, d_fail=4.0, v_des=3)


def test_rollout_rate_is_measured_on_the_tables_own_grid():
    tables = build_tables(SMALL, 2)
    state = GridState(2, 0, 10, (Human("a", -4, 2), Human("b", 5, 3)))
    rates = rollouts_per_second(tables, (state,), 200, repeats=1)
    assert len(rates) == 1 and rates[0] > 0


def test_tree_growth_counts_the_nodes_a_decision_created():
    from bench.tree_growth import growth
    from planner.mcts import MctsConfig

    tables = build_tables(SMALL, 2)
    state = GridState(2, 0, 10, (Human("a", -4, 2), Human("b", 5, 3)))
    rate, per_rollout = growth(tables, state, MctsConfig(), 300)
    # at least the root; at most one new node per step of each rollout (horizon 4)
    assert rate > 0 and 1 / 300 <= per_rollout <= 4 + 1 / 300


def test_engine_ab_loads_a_revisions_engine_beside_the_working_trees():
    import planner.mcts_compiled as working
    from bench.engine_ab import base_engine

    base = base_engine("HEAD")
    assert base is not working and base.__name__.startswith("planner._mcts_compiled_")
    assert hasattr(base, "CompiledMCTS") and base.CompiledMCTS is not working.CompiledMCTS
