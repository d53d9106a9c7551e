"""PlannerConfig.probe_patience: the information bonus for a few decisions at the nudge."""

from __future__ import annotations

import pytest

from planner.agent import PlannerConfig, QlkPlanner
from planner.budget import Budget
from planner.grid import GridState, Human
from planner.levelk import QTables
from planner.mcts import MctsConfig

#: A human 7 m behind at the ego's speed (3 m/s): the case in which the ego waited 30 s.
HUMAN = Human("a", -7, 3)


def _planner(tables: QTables, patience: int | None, phi: float = 10.0) -> QlkPlanner:
    # The bonus everywhere (voi off): patience is about the probing ego itself.
    cfg = PlannerConfig(
        mcts=MctsConfig(phi=phi),
        budget=Budget(rollouts=3000),
        probe_patience=patience,
        voi="off",
    )
    return QlkPlanner(cfg, seed=4, tables=tables)


def _values(planner: QlkPlanner, lats: list[int]) -> list[tuple[float, ...]]:
    return [planner.act(GridState(3, lat, 60, (HUMAN,))).info.values for lat in lats]


def test_after_patience_decisions_at_the_nudge_the_search_drops_the_information_bonus(
    tables: QTables,
) -> None:
    nudge = tables.cfg.nudge_units
    lats = [0, nudge, nudge, nudge, nudge]
    patient = _values(_planner(tables, 2), lats)
    probing = _values(_planner(tables, None), lats)
    # In lane and for the first two decisions at the nudge: the probing planner's search.
    assert patient[:3] == probing[:3]
    # From the third on: a search without the bonus (a fresh root, so not the plain
    # planner's numbers, whose tree was reused), and lower values than with it.
    assert patient[3] != probing[3]
    plain = _planner(tables, None, phi=0.0)
    fresh = plain.act(GridState(3, nudge, 60, (HUMAN,))).info.values
    assert max(patient[3]) < max(probing[3])
    assert max(fresh) < max(probing[3])


def test_back_in_lane_the_count_starts_again(tables: QTables) -> None:
    nudge = tables.cfg.nudge_units
    planner = _planner(tables, 1)
    planner.act(GridState(3, nudge, 60, (HUMAN,)))
    planner.act(GridState(3, nudge, 60, (HUMAN,)))
    assert planner.tree is not planner._probing_tree
    planner.act(GridState(3, 0, 60, (HUMAN,)))
    assert planner.tree is planner._probing_tree


@pytest.mark.parametrize("bad", [-1, 1.5, True])
def test_a_patience_that_is_not_a_whole_number_of_decisions_is_refused(bad) -> None:
    with pytest.raises(ValueError, match="probe_patience"):
        PlannerConfig(probe_patience=bad)
