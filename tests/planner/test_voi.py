"""The value of information at the root (planner.voi) and the planner's voi option."""

from __future__ import annotations

import pytest

from planner import belief as bl
from planner.agent import PlannerConfig, QlkPlanner
from planner.budget import Budget
from planner.grid import GridState, Human
from planner.levelk import QTables
from planner.mcts import MctsConfig
from planner.voi import info_weight, opponent_vpi

THETAS = tuple((k, lam) for k in (1, 2) for lam in (1.0, 3.0, 5.0))
GROUPS = bl.k_groups(THETAS)
UNIFORM = bl.uniform(6)
#: An ego at 2 m/s 20 m before the obstacle, a human 5 m behind at 3 m/s: the best
#: response to a level-1 human differs from the best response to a level-2 one (the
#: paper road's grid: VPI 1.2 at a uniform belief).
SPLIT = GridState(2, 0, 20, (Human("a", -5, 3),))
#: A human 15 m ahead: whatever its level, the ego's best action is the same.
AGREE = GridState(3, 0, 40, (Human("a", 15, 3),))


def test_vpi_is_positive_where_the_levels_call_for_different_ego_actions(
    tables: QTables,
) -> None:
    vpi, differs = opponent_vpi(tables, SPLIT, "a", UNIFORM, GROUPS)
    assert differs and vpi > 0


def test_vpi_is_zero_once_the_level_is_known(tables: QTables) -> None:
    certain = (0.5, 0.25, 0.25, 0.0, 0.0, 0.0)
    vpi, differs = opponent_vpi(tables, SPLIT, "a", certain, GROUPS)
    assert differs and vpi == pytest.approx(0.0, abs=1e-9)


def test_vpi_is_zero_where_every_level_calls_for_the_same_ego_action(
    tables: QTables,
) -> None:
    vpi, differs = opponent_vpi(tables, AGREE, "a", UNIFORM, GROUPS)
    assert not differs and vpi == 0.0


def test_info_weight_of_each_mode(tables: QTables) -> None:
    beliefs = {"a": UNIFORM}
    vpi, _ = opponent_vpi(tables, SPLIT, "a", UNIFORM, GROUPS)
    step = abs(tables.cfg.ego_step_reward)
    assert info_weight("off", tables, AGREE, ("a",), beliefs, GROUPS) == 1.0
    assert info_weight("choice", tables, AGREE, ("a",), beliefs, GROUPS) == 0.0
    assert info_weight("choice", tables, SPLIT, ("a",), beliefs, GROUPS) == 1.0
    assert info_weight("vpi", tables, AGREE, ("a",), beliefs, GROUPS) == 0.0
    assert info_weight("vpi", tables, SPLIT, ("a",), beliefs, GROUPS) == min(1.0, vpi / step)
    assert info_weight("vpi", tables, SPLIT, (), beliefs, GROUPS) == 1.0
    # vpi-node weighs the gain at every node of the search, not at the root
    assert info_weight("vpi-node", tables, AGREE, ("a",), beliefs, GROUPS) == 1.0


def test_unknown_voi_mode_is_rejected() -> None:
    with pytest.raises(ValueError, match="voi"):
        PlannerConfig(voi="sometimes")


def test_a_root_where_no_answer_changes_the_choice_searches_as_without_the_bonus(
    tables: QTables,
) -> None:
    budget = Budget(rollouts=800)
    gated = PlannerConfig(budget=budget, voi="choice")
    plain = PlannerConfig(budget=budget, mcts=MctsConfig(phi=0.0))
    got = [QlkPlanner(c, seed=4, tables=tables).act(AGREE).info.values for c in (gated, plain)]
    assert got[0] == got[1]
    here = QlkPlanner(gated, seed=4, tables=tables).act(SPLIT).info.values
    there = QlkPlanner(plain, seed=4, tables=tables).act(SPLIT).info.values
    assert here != there


#: The ego slow (1 m/s), two humans ahead in the target lane (where every level calls for
#: the same ego action) and a lane change flagged unsafe: the stream has no gap for it.
BLOCKED = GridState(1, 0, 40, (Human("a", 15, 3), Human("b", 25, 3)), gap_unsafe=True)


def _weights(cfg: PlannerConfig, tables: QTables, states) -> list[float]:
    """The information weight each decision's search was given."""
    planner = QlkPlanner(cfg, seed=4, tables=tables)
    seen: list[float] = []
    search = planner.tree.search

    def spy(state, opponents, beliefs, budget, info_weight=1.0):
        seen.append(info_weight)
        return search(state, opponents, beliefs, budget, info_weight)

    planner.tree.search = spy  # type: ignore[method-assign]
    for s in states:
        planner.act(s)
    return seen


def test_an_approach_blocked_past_the_count_pays_the_bonus_in_full(tables: QTables) -> None:
    budget = Budget(rollouts=200)
    vpi_only = PlannerConfig(budget=budget, probe_blocked=None)
    blocked = PlannerConfig(budget=budget, probe_blocked=1, probe_blocked_below=2.0)
    assert _weights(vpi_only, tables, [BLOCKED] * 3) == [0.0, 0.0, 0.0]
    assert _weights(blocked, tables, [BLOCKED] * 3) == [0.0, 1.0, 1.0]


def test_a_fast_ego_or_a_safe_gap_does_not_count_as_blocked(tables: QTables) -> None:
    cfg = PlannerConfig(budget=Budget(rollouts=200), probe_blocked=0, probe_blocked_below=2.0)
    fast = GridState(3, 0, 40, BLOCKED.humans, gap_unsafe=True)
    assert _weights(cfg, tables, [fast, AGREE, fast]) == [0.0, 0.0, 0.0]


def test_one_human_in_the_way_is_not_a_blocked_stream(tables: QTables) -> None:
    cfg = PlannerConfig(budget=Budget(rollouts=200))
    one = GridState(1, 0, 40, BLOCKED.humans[:1], gap_unsafe=True)
    assert _weights(cfg, tables, [one, one]) == [0.0, 0.0]
    assert _weights(cfg, tables, [BLOCKED, BLOCKED]) == [1.0, 1.0]


@pytest.mark.parametrize("bad", [-1, 1.5, True])
def test_probe_blocked_must_be_a_count_of_decisions(bad) -> None:
    with pytest.raises(ValueError, match="probe_blocked"):
        PlannerConfig(probe_blocked=bad)


def test_an_ego_slowed_after_moving_counts_only_with_probe_blocked_slowed(
    tables: QTables,
) -> None:
    cfg = PlannerConfig(budget=Budget(rollouts=200), probe_blocked_slowed=True)
    fast = GridState(3, 0, 40, BLOCKED.humans)
    assert _weights(cfg, tables, [BLOCKED, BLOCKED]) == [0.0, 0.0]
    assert _weights(cfg, tables, [fast, BLOCKED]) == [0.0, 1.0]


def test_with_probe_blocked_wait_humans_that_will_pass_are_no_stream(tables: QTables) -> None:
    # Two humans behind a standing ego at its blocked start: a stream by the count of
    # humans, not by the forecast, where they pass and leave a gap within a few periods.
    humans = (Human("a", -3, 4), Human("b", -12, 4))
    passing = GridState(0, 0, 40, humans, gap_unsafe=True, sensed=(), sensed_range=60)
    budget = Budget(rollouts=200)
    assert _weights(PlannerConfig(budget=budget), tables, [passing]) == [1.0]
    by_forecast = PlannerConfig(budget=budget, probe_blocked_wait=8)
    assert _weights(by_forecast, tables, [passing]) == [0.0]
    impatient = PlannerConfig(budget=budget, probe_blocked_wait=0)
    assert _weights(impatient, tables, [passing]) == [1.0]


def test_with_probe_blocked_pause_the_bonus_waits_while_the_ego_drives_its_approach(
    tables: QTables,
) -> None:
    budget = Budget(rollouts=200)
    driving = GridState(3, 0, 40, BLOCKED.humans, gap_unsafe=True)
    states = [BLOCKED, driving, BLOCKED]
    assert _weights(PlannerConfig(budget=budget), tables, states) == [1.0, 1.0, 1.0]
    paused = PlannerConfig(budget=budget, probe_blocked_pause=True)
    assert _weights(paused, tables, states) == [1.0, 0.0, 1.0]
    # At the nudge the signal is given: the flag holds there at any speed.
    at_nudge = GridState(3, PlannerConfig().grid.nudge_units, 40, BLOCKED.humans, gap_unsafe=True)
    planner = QlkPlanner(paused, seed=4, tables=tables)
    assert [planner._blocked_now(s) for s in (BLOCKED, driving, at_nudge)] == [True, False, True]


@pytest.mark.parametrize("bad", [-1, 2.5, True])
def test_probe_blocked_wait_must_be_a_count_of_periods(bad) -> None:
    with pytest.raises(ValueError, match="probe_blocked_wait"):
        PlannerConfig(probe_blocked_wait=bad)
