"""MCTS behaviour: prompt merges, safe gaps, budgets, determinism, root reuse."""

from __future__ import annotations

import math

import numpy as np
import pytest

import planner.mcts as mcts_mod
from planner import belief as bl
from planner.agent import PlannerConfig, QlkPlanner
from planner.budget import Budget
from planner.gates import Gate, ego_can_influence, human_can_be_influenced
from planner.grid import EgoAction, GridConfig, GridState, Human, step_raw
from planner.levelk import QTables
from planner.mcts import MCTS, PHI_MAX, MctsConfig
from planner.opponents import select_opponents
from planner.outcome import Outcome
from planner.policy import PolicyTable
from qlk_cosim.experiments.grid_loop import TrueHuman, run_closed_loop

#: The grid's contact test alone: no prediction of the safety layer's abort and the plain
#: steps-to-merge leaf, for the tests that re-derive the tree's steps with grid.step_raw.
CONTACT: dict = {"rss_abort": False, "gap_forecast": 0}


def _planner(tables: QTables, rollouts=2000, seconds=None, phi=10.0, seed=0, engine="compiled"):
    mcts = MctsConfig(phi=phi, engine=engine)
    cfg = PlannerConfig(mcts=mcts, budget=Budget(seconds, rollouts))
    return QlkPlanner(cfg, seed=seed, tables=tables)


def test_changes_lane_promptly_when_the_target_lane_is_empty(tables: QTables) -> None:
    p = _planner(tables)
    d = p.act(GridState(ego_v=3, ego_lat=0, obstacle_d=60, humans=()))
    assert d.action == EgoAction.LANE_CHANGE
    r = run_closed_loop(p, (), np.random.default_rng(0), ego_v=0, obstacle_d=60)
    # From rest it must speed up first (no sideways motion at 0 m/s): 5 steps at best.
    assert r.outcome is Outcome.MERGE and r.steps <= 6
    assert r.records[0].action == EgoAction.ACCEL


def test_does_not_change_lane_into_an_occupied_gap(tables: QTables) -> None:
    p = _planner(tables)
    # A human right beside the ego: a lane change now would hit it; waiting is safe.
    d = p.act(GridState(ego_v=3, ego_lat=0, obstacle_d=60, humans=(Human("h", -1, 3),)))
    assert d.action != EgoAction.LANE_CHANGE
    values = d.info.values
    assert values[EgoAction.LANE_CHANGE] < max(v for v in values if not np.isnan(v))


@pytest.mark.slow
def test_closed_loop_against_ql_k_humans_rarely_collides(tables: QTables) -> None:
    outcomes = []
    for seed in range(12):
        rng = np.random.default_rng(seed)
        humans = (
            TrueHuman("a", int(rng.integers(-9, -3)), 3, 1 + seed % 2, 3.0),
            TrueHuman("b", int(rng.integers(6, 12)), 3, 2 - seed % 2, 3.0),
        )
        r = run_closed_loop(_planner(tables, 1000, seed=seed), humans, rng, obstacle_d=50)
        outcomes.append(r.outcome)
    assert outcomes.count(Outcome.COLLISION) <= 1
    assert outcomes.count(Outcome.MERGE) >= 10


def test_search_stops_when_the_clock_passes_its_time_budget(
    tables: QTables, monkeypatch: pytest.MonkeyPatch
) -> None:
    # A fake clock that advances 1 ms per reading: the budget logic, not the machine's speed.
    now = [0.0]

    def tick() -> float:
        now[0] += 0.001
        return now[0]

    monkeypatch.setattr(mcts_mod.time, "perf_counter", tick)
    p = _planner(tables, rollouts=None, seconds=0.1, engine="python")
    state = GridState(2, 0, 40, (Human("a", -6, 3), Human("b", 7, 3)))
    d = p.act(state)
    # t0, then one reading before each rollout: the 100th reading is at t0 + 0.1 s.
    assert d.info.rollouts == 99
    assert d.info.planner_time == pytest.approx(0.1, abs=0.0015)


def test_rollout_budget_is_exact_and_wins_over_a_long_time_budget(tables: QTables) -> None:
    p = _planner(tables, rollouts=321, seconds=60.0)
    d = p.act(GridState(2, 0, 40, (Human("a", -6, 3),)))
    assert d.info.rollouts == 321 and sum(d.info.visits) == 321


def test_search_is_deterministic_for_a_seed_and_rollout_budget(tables: QTables) -> None:
    state = GridState(2, 0, 40, (Human("a", -6, 3), Human("b", 7, 3)))
    a = _planner(tables, 1500, seed=7).act(state)
    b = _planner(tables, 1500, seed=7).act(state)
    c = _planner(tables, 1500, seed=8).act(state)
    assert (a.action, a.info.values, a.info.visits) == (
        b.action,
        b.info.values,
        b.info.visits,
    )
    assert a.info.visits != c.info.visits


def test_root_reuse_keeps_the_statistics_of_the_matching_child(tables: QTables) -> None:
    pt = PolicyTable(tables, (1.0, 3.0, 5.0))
    tree = MCTS(tables.cfg, pt, MctsConfig(), np.random.default_rng(0))
    state = GridState(2, 0, 40, (Human("a", -6, 3),))
    opp = select_opponents(state)
    beliefs = {"a": bl.uniform(len(pt.thetas))}
    first = tree.search(state, opp, beliefs, Budget(rollouts=3000))
    # The most visited child under the chosen action is what "really happened".
    root = tree._root
    assert root is not None
    (key, child) = max(
        ((k, c) for k, c in root.children.items() if k[0] == first.action),
        key=lambda kc: kc[1].node_visits,
    )
    visits_before, values_before, na_before = (
        child.node_visits,
        list(child.action_values),
        list(child.action_visits),
    )
    new_state = GridState(
        child.ego_v,
        child.ego_lat,
        child.obstacle_d,
        (Human("a", child.human_x[0] - child.ego_x, child.human_v[0]),),
    )
    tree.advance(key[0], key[1])
    new_beliefs = {"a": child.beliefs[0]}
    again = tree.search(new_state, opp, new_beliefs, Budget(rollouts=1))
    assert again.reused
    assert again.root_visits == visits_before + 1
    assert tree._root is child
    # One more rollout changed one action's statistics; the others are the child's own.
    changed = [a for a in range(5) if again.visits[a] != na_before[a]]
    assert len(changed) == 1 and again.visits[changed[0]] == na_before[changed[0]] + 1
    kept = [a for a in range(5) if a not in changed and na_before[a] > 0]
    assert kept and all(again.values[a] == values_before[a] for a in kept)
    assert any(values_before[a] != 0.0 for a in kept)


def test_root_is_fresh_when_the_observation_differs_from_every_child(tables: QTables) -> None:
    pt = PolicyTable(tables, (1.0, 3.0, 5.0))
    tree = MCTS(tables.cfg, pt, MctsConfig(), np.random.default_rng(0))
    state = GridState(2, 0, 40, (Human("a", -6, 3),))
    beliefs = {"a": bl.uniform(len(pt.thetas))}
    r = tree.search(state, ("a",), beliefs, Budget(rollouts=500))
    tree.advance(r.action, (0,))
    odd = GridState(2, 0, 40, (Human("a", 13, 8),))
    assert not tree.search(odd, ("a",), beliefs, Budget(rollouts=10)).reused


def test_budget_needs_seconds_or_rollouts() -> None:
    with pytest.raises(ValueError, match="Budget"):
        Budget()
    with pytest.raises(ValueError, match="rollouts"):
        Budget(rollouts=0)


def _k_entropy_bits(belief, thetas) -> float:
    """Entropy of the k-marginal in bits (ln 2 = ln k_max for k_max = 2), by hand."""
    pk = bl.marginal_k(belief, thetas)
    return -sum(p * math.log2(p) for p in pk.values() if p > 0)


def test_information_gain_reward_is_the_mean_drop_of_the_k_marginal_entropy(
    tables: QTables,
) -> None:
    pt = PolicyTable(tables, (1.0, 3.0, 5.0))
    phi = 5.0
    tree = MCTS(tables.cfg, pt, MctsConfig(phi=phi, **CONTACT), np.random.default_rng(0))
    state = GridState(2, 1, 40, (Human("a", -6, 3), Human("b", -12, 4)))
    opp = ("a", "b")
    beliefs = {v: bl.uniform(len(pt.thetas)) for v in opp}
    tree.search(state, opp, beliefs, Budget(rollouts=400))
    root = tree._root
    assert root is not None
    second_moved = False
    for (a, oa), child in root.children.items():
        *_, reward, collision, merged, failed = step_raw(
            tables.cfg,
            0,
            root.ego_v,
            root.ego_lat,
            root.obstacle_d,
            root.human_x,
            root.human_v,
            (1, 1),
            a,
            oa,
        )
        drops = [
            _k_entropy_bits(b0, pt.thetas) - _k_entropy_bits(b1, pt.thetas)
            for b0, b1 in zip(root.beliefs, child.beliefs, strict=True)
        ]
        assert child.reward == pytest.approx(reward + phi * sum(drops) / 2, abs=1e-9)
        assert abs(child.reward - reward) <= phi  # at most phi per step
        second_moved |= abs(drops[1]) > 1e-3
    assert second_moved  # the second opponent's belief changes the reward too


def test_information_gain_ignores_lambda_and_is_bounded_by_phi_per_rollout(tables: QTables) -> None:
    groups = bl.k_groups(((1, 1.0), (1, 3.0), (2, 1.0), (2, 3.0)))
    assert groups == ((0, 1), (2, 3))
    # Mass moved between the lambdas of one level: the k-marginal, and so the gain, is 0.
    assert bl.k_entropy((0.4, 0.1, 0.1, 0.4), groups) == pytest.approx(1.0)
    assert bl.k_entropy((0.97, 0.01, 0.01, 0.01), groups) < 0.2
    # Along every root-to-leaf path the discounted information bonus is at most phi.
    pt = PolicyTable(tables, (1.0, 3.0, 5.0))
    phi = 10.0
    tree = MCTS(tables.cfg, pt, MctsConfig(phi=phi, **CONTACT), np.random.default_rng(1))
    state = GridState(2, 1, 40, (Human("a", -8, 3),))
    tree.search(state, ("a",), {"a": bl.uniform(6)}, Budget(rollouts=2000))
    cfg = tables.cfg

    def walk(node, bonus, depth):
        assert bonus <= phi + 1e-9
        for (a, oa), child in node.children.items():
            *_, reward, _, _, _ = step_raw(
                cfg,
                node.ego_x,
                node.ego_v,
                node.ego_lat,
                node.obstacle_d,
                node.human_x,
                node.human_v,
                (1,),
                a,
                oa,
            )
            walk(child, bonus + 0.9**depth * (child.reward - reward), depth + 1)

    walk(tree._root, 0.0, 0)


def test_phi_above_the_bound_is_rejected() -> None:
    with pytest.raises(ValueError, match="phi"):
        MctsConfig(phi=PHI_MAX + 1)
    assert -GridConfig().ego_collision_reward / 2 >= PHI_MAX


def test_steps_to_merge_counts_speeding_up_before_moving_sideways() -> None:
    from planner.grid import GridConfig

    table = GridConfig().steps_to_merge
    assert table[0][0] == 3  # from rest: 3 m/s first, then across in two steps
    assert table[0][4] == 2 and table[1][7] == 1  # 1.5 m/step at 4 m/s; 2.5 m at 7 m/s
    assert all(table[lat][v] == 0 for lat in (6, 7) for v in range(9))  # merged
    assert all(a >= b for row in table for a, b in zip(row, row[1:], strict=False))


@pytest.mark.parametrize("leaf_value", [True, False])
def test_standing_nudged_ego_starts_moving_only_with_the_leaf_value(
    tables: QTables, leaf_value
) -> None:
    # The ego stands nudged; a human waits 12 m behind it. Within H = 4 steps no action
    # merges, so without a leaf value every action scores alike (to sampling noise) and
    # a standing ego may wait forever (a 15 s timeout in SUMO); the leaf value makes
    # speeding up clearly best.
    cfg = PlannerConfig(
        mcts=MctsConfig(phi=0.0, leaf_value=leaf_value, **CONTACT), budget=Budget(rollouts=4000)
    )
    state = GridState(0, 1, 96, (Human("h", -12, 0),))
    d = QlkPlanner(cfg, seed=0, tables=tables).act(state)
    values = d.info.values
    gap = values[EgoAction.ACCEL] - max(v for a, v in enumerate(values) if a != EgoAction.ACCEL)
    if leaf_value:
        assert d.action == EgoAction.ACCEL and gap > 0.5
    else:
        assert abs(gap) < 0.5


def _belief_moves(tree: MCTS) -> list[tuple[bool, bool, bool]]:
    """(ego part of the gate, human part, belief changed) for every edge of the tree."""
    grid = tree.grid
    gate = Gate("overlap", True, False)
    out = []

    def walk(node):
        for child in node.children.values():
            ego = ego_can_influence(grid, gate, node.ego_lat, child.ego_lat)
            human = human_can_be_influenced(
                grid, gate, node.human_x[0] - node.ego_x, node.human_v[0], node.ego_v
            )
            out.append((ego, human, child.beliefs[0] != node.beliefs[0]))
            walk(child)

    walk(tree._root)
    return out


@pytest.mark.parametrize("gated", [True, False])
def test_in_tree_beliefs_move_only_where_the_real_observer_would_update(
    tables: QTables, gated
) -> None:
    pt = PolicyTable(tables, (1.0, 3.0, 5.0))
    gate = Gate("overlap", True, False) if gated else None
    tree = MCTS(tables.cfg, pt, MctsConfig(phi=1.0), np.random.default_rng(0), gate)
    state = GridState(3, 0, 40, (Human("a", -7, 3),))
    tree.search(state, ("a",), {"a": bl.uniform(6)}, Budget(rollouts=3000))
    moves = _belief_moves(tree)
    assert len(moves) > 100
    outside = [changed for ego, human, changed in moves if not (ego and human)]
    inside = [changed for ego, human, changed in moves if ego and human]
    assert outside and inside and any(inside)
    # gated: never outside the gate; ungated: mostly outside it (KEEP at lat 0 too)
    assert not any(outside) if gated else sum(outside) > len(outside) / 2
