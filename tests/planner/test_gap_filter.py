"""PlannerConfig.gap_filter: no lane change at the root where the safety layer would abort it."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from planner.agent import PlannerConfig, QlkPlanner, gap_filtered
from planner.budget import Budget
from planner.grid import EgoAction, GridConfig, GridState, Human
from planner.levelk import QTables
from planner.mcts import SearchResult

NAN = math.nan


def _result(values, risks=(NAN,) * 5, action=EgoAction.LANE_CHANGE) -> SearchResult:
    visits = tuple(0 if math.isnan(v) else 10 for v in values)
    return SearchResult(action, tuple(values), visits, 50, 0.01, False, 50, tuple(risks))


def test_a_flagged_lane_change_becomes_a_signal_or_the_best_other_action() -> None:
    grid = GridConfig()
    state = GridState(3, 0, 60, (), gap_unsafe=True)
    result = _result((1.0, 0.5, 2.0, 1.5, 3.0))
    assert gap_filtered(result, state, grid, None).action == EgoAction.INDICATE
    assert gap_filtered(result, state, grid, None, "best").action == EgoAction.KEEP
    assert gap_filtered(result, state, grid, None, "off") is result


def test_the_filter_keeps_the_chance_constraint() -> None:
    grid = GridConfig()
    state = GridState(3, 0, 60, (), gap_unsafe=True)
    values = (1.0, 0.5, 2.0, 1.5, 3.0)
    risks = (0.0, 0.0, 0.5, 0.0, 0.0)
    out = gap_filtered(_result(values, risks), state, grid, 0.01, "best")
    assert out.action == EgoAction.INDICATE  # KEEP is better valued but too risky
    risky_signal = (0.0, 0.0, 0.0, 0.5, 0.0)
    out = gap_filtered(_result(values, risky_signal), state, grid, 0.01, "signal")
    assert out.action == EgoAction.KEEP  # the signal is too risky: the best feasible one
    all_risky = (0.4, 0.3, 0.5, 0.2, 0.0)
    for mode in ("signal", "best"):
        out = gap_filtered(_result(values, all_risky), state, grid, 0.01, mode)
        assert out.action == EgoAction.INDICATE  # none meets it: the least risky


def test_an_unknown_filter_is_refused() -> None:
    with pytest.raises(ValueError, match="gap_filter"):
        PlannerConfig(gap_filter="maybe")


def test_without_the_flag_or_past_the_nudge_the_choice_stands() -> None:
    grid = GridConfig()
    result = _result((1.0, 0.5, 2.0, 1.5, 3.0))
    assert gap_filtered(result, GridState(3, 0, 60, ()), grid, None) is result
    past = GridState(3, grid.nudge_units + 1, 60, (), gap_unsafe=True)
    assert gap_filtered(result, past, grid, None) is result
    keep = replace(result, action=EgoAction.KEEP)
    assert gap_filtered(keep, GridState(3, 0, 60, (), gap_unsafe=True), grid, None) is keep


def test_with_nothing_else_tried_the_ego_signals() -> None:
    grid = GridConfig()
    state = GridState(3, 0, 60, (), gap_unsafe=True)
    out = gap_filtered(_result((NAN, NAN, NAN, NAN, 3.0)), state, grid, None)
    assert out.action == EgoAction.INDICATE


def test_the_planner_does_not_start_a_lane_change_into_a_flagged_gap(tables: QTables) -> None:
    # An open target lane (a faster human 15 m ahead): the search's choice is the lane change.
    nudge = tables.cfg.nudge_units
    human = Human("a", 15, 5)
    cfg = PlannerConfig(budget=Budget(rollouts=3000))
    free = QlkPlanner(cfg, seed=1, tables=tables).act(GridState(3, nudge, 60, (human,)))
    assert free.action == EgoAction.LANE_CHANGE
    flagged = GridState(3, nudge, 60, (human,), gap_unsafe=True)
    held = QlkPlanner(cfg, seed=1, tables=tables).act(flagged)
    assert held.action != EgoAction.LANE_CHANGE
    off = replace(cfg, gap_filter="off")
    assert QlkPlanner(off, seed=1, tables=tables).act(flagged).action == EgoAction.LANE_CHANGE


def test_with_layer_rounding_the_search_expects_the_abort_the_layer_measured(
    tables: QTables,
) -> None:
    # Ego and human at 5 m/s, the human 8 cells behind: a 3 m gap against its RSS gap of
    # 2.4 m on the rounded state, but the layer (real positions) found it inside (unsafe).
    nudge = tables.cfg.nudge_units
    state = GridState(5, nudge, 60, (Human("r", -8, 5),), gap_unsafe=True, unsafe=("r",))
    cfg = PlannerConfig(budget=Budget(rollouts=3000), gap_filter="off", layer_rounding=False)
    plain = QlkPlanner(cfg, seed=1, tables=tables).act(state)
    assert plain.action == EgoAction.LANE_CHANGE  # the rounded state: the gap is free
    rounded = QlkPlanner(replace(cfg, layer_rounding=True), seed=1, tables=tables).act(state)
    assert rounded.action != EgoAction.LANE_CHANGE
    # the search there valued the lane change as aborted: about what signalling is worth,
    # well below the free lane change (-1.3 against -4.1 and -4.1 at this seed)
    lc, ind = rounded.info.values[EgoAction.LANE_CHANGE], rounded.info.values[EgoAction.INDICATE]
    assert abs(lc - ind) < 0.5
    assert lc < plain.info.values[EgoAction.LANE_CHANGE] - 1.0


@pytest.mark.parametrize("bad", [0, -1, 1.5, True])
def test_layer_rounding_cells_must_be_a_count_of_cells(bad) -> None:
    with pytest.raises(ValueError, match="layer_rounding_cells"):
        PlannerConfig(layer_rounding_cells=bad)
