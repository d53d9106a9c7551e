"""MctsConfig.backup = "max" / "max1": a node (every one, or the root's children alone) passes
its best action's value up, not the rollout's."""

from __future__ import annotations

import pytest

from planner.agent import PlannerConfig, QlkPlanner
from planner.budget import Budget
from planner.grid import EgoAction, GridState, Human
from planner.levelk import QTables
from planner.mcts import MctsConfig

#: A standing ego, 100 m behind the obstacle, beside a stream at 5 m/s with 10-11 m gaps.
STREAM = GridState(0, 0, 100, (Human("a", 13, 5), Human("b", 2, 5), Human("c", -9, 5)))


def _act(tables: QTables, backup: str, state: GridState = STREAM, **mcts: object):
    m = MctsConfig(backup=backup, **mcts)  # type: ignore[arg-type]
    cfg = PlannerConfig(mcts=m, budget=Budget(rollouts=20_000), voi="off")
    return QlkPlanner(cfg, seed=1, tables=tables).act(state)


def test_with_the_max_backup_a_standing_ego_beside_a_stream_starts(tables: QTables) -> None:
    best = _act(tables, "max")
    mean = _act(tables, "mean")
    accel = EgoAction.ACCEL
    assert best.action == accel
    # Speeding up is worth more once the exploratory lane changes into the stream that
    # follow it no longer count against it.
    assert best.info.values[accel] > mean.info.values[accel]
    assert best.info.values[accel] > max(v for a, v in enumerate(mean.info.values) if a != accel)


def test_the_max_backup_at_the_roots_children_alone_starts_it_too(tables: QTables) -> None:
    assert _act(tables, "max1").action == EgoAction.ACCEL


def test_the_max_backup_still_refuses_a_collision(tables: QTables) -> None:
    # Nudged beside a human: the lane change collides whatever follows it (the grid's
    # contact test alone; with the layer's abort predicted it is aborted instead).
    beside = GridState(3, 1, 60, (Human("a", 0, 3),))
    d = _act(tables, "max", beside, rss_abort=False, gap_forecast=0)
    assert d.action != EgoAction.LANE_CHANGE
    assert d.info.values[EgoAction.LANE_CHANGE] < -10


def test_an_unknown_backup_is_refused() -> None:
    with pytest.raises(ValueError, match="backup"):
        MctsConfig(backup="median")


def test_from_the_nudge_on_the_search_keeps_the_mean_backup(tables: QTables) -> None:
    nudge = tables.cfg.nudge_units
    for phi in (10.0, 0.0):  # with and without the bonus: two trees, by the backup
        cfg = PlannerConfig(mcts=MctsConfig(phi=phi), budget=Budget(rollouts=500))
        planner = QlkPlanner(cfg, seed=1, tables=tables)
        assert planner._probing_tree.cfg.backup == "max1"
        planner.act(GridState(3, nudge, 60, (Human("a", -7, 3),)))
        assert planner.tree is planner._plain_tree
        assert planner.tree.cfg.backup == "mean" and planner.tree.cfg.phi == 0.0
    same = PlannerConfig(mcts=MctsConfig(phi=0.0), nudge_backup=None)
    planner = QlkPlanner(same, seed=1, tables=tables)
    assert planner._plain_tree is planner._probing_tree  # nothing to switch to


def test_an_unknown_nudge_backup_is_refused() -> None:
    with pytest.raises(ValueError, match="nudge_backup"):
        PlannerConfig(nudge_backup="median")
