"""The braking an ego's merge forces on the human behind it, and the search's charge for
it (``MctsConfig.courtesy``, issue 33)."""

from __future__ import annotations

import numpy as np
import pytest

from planner import belief as bl
from planner.budget import Budget
from planner.grid import FORCED_BRAKING_CAP, EgoAction, GridConfig, GridState, Human, forced_braking
from planner.levelk import QTables
from planner.mcts import MctsConfig, courtesy_charged
from planner.mcts_compiled import CompiledMCTS
from planner.opponents import select_opponents
from planner.policy import PolicyTable

CFG = GridConfig()  # 1 m cells, 1 m/s steps, 5 m cars, 2 m standstill gap


def test_forced_braking_brings_a_faster_follower_to_the_egos_speed_before_its_standstill_gap() -> (
    None
):
    # 15 m front to front: 10 m bumper to bumper, 8 m to spend; 4 m/s to lose: 16 / 16.
    assert forced_braking(CFG, 0, 2, (-15,), (6,), (1,)) == pytest.approx(1.0)


def test_forced_braking_is_that_of_the_nearest_follower_only() -> None:
    near_slow = forced_braking(CFG, 0, 4, (-8, -30), (4, 9), (1, 1))
    assert near_slow == 0.0
    assert forced_braking(CFG, 0, 4, (-30, -8), (9, 6), (1, 1)) == pytest.approx(4 / (2 * 1))


@pytest.mark.parametrize(
    "hx, hv, lanes",
    [
        ((-15,), (3,), (1,)),  # slower than the ego
        ((-15,), (9,), (0,)),  # in the ego's lane
        ((-3,), (9,), (1,)),  # alongside: not behind the ego's rear
        ((6,), (0,), (1,)),  # ahead
        ((), (), ()),
    ],
)
def test_forced_braking_is_zero_without_a_faster_follower_behind(hx, hv, lanes) -> None:
    assert forced_braking(CFG, 0, 4, hx, hv, lanes) == 0.0


def test_forced_braking_is_capped_inside_the_standstill_gap() -> None:
    assert forced_braking(CFG, 0, 2, (-6,), (4,), (1,)) == FORCED_BRAKING_CAP
    assert forced_braking(CFG, 0, 0, (-12,), (11,), (1,)) == FORCED_BRAKING_CAP


def test_forced_braking_with_a_headway_counts_the_idm_gap_term_behind_a_faster_ego() -> None:
    # 7 m front to front: a 2 m gap behind an ego twice its speed; s* = 2 + 0.5 * 4 = 4 m.
    assert forced_braking(CFG, 0, 8, (-7,), (4,), (1,)) == 0.0
    assert forced_braking(CFG, 0, 8, (-7,), (4,), (1,), 0.5, 2.0) == pytest.approx(2.0 * 3.0)
    # Beyond s* the gap term is 0 and the kinematic braking is left.
    assert forced_braking(CFG, 0, 2, (-15,), (6,), (1,), 0.5, 2.0) == pytest.approx(1.0)


@pytest.mark.parametrize(
    "lat0, lat1, overlap, charged",
    [
        (0, 0, False, False),  # in its lane short of the nudge
        (0, 1, False, True),  # to the nudge (0.5 m): signalling
        (0, 1, True, False),  # signalling, its body still in its lane
        (1, 2, True, True),  # 1 m: the 1.8 m wide body over the line at 0.85 m
        (1, 7, True, True),  # the merging step
        (7, 7, False, False),  # merged before the step
    ],
)
def test_courtesy_charges_signalling_steps_or_only_those_over_the_line(
    lat0, lat1, overlap, charged
) -> None:
    cfg = MctsConfig(courtesy=1.0, courtesy_overlap=overlap)
    assert courtesy_charged(CFG, cfg, lat0, lat1) is charged


def _root(tables: QTables, state: GridState, courtesy: float):
    pt = PolicyTable(tables, (1.0, 3.0, 5.0))
    search = CompiledMCTS(tables.cfg, pt, MctsConfig(courtesy=courtesy), np.random.default_rng(0))
    opp = select_opponents(state)
    return search.search(state, opp, {v: bl.uniform(6) for v in opp}, Budget(rollouts=3000))


def test_courtesy_charges_signalling_in_front_of_a_fast_follower(tables: QTables) -> None:
    state = GridState(2, 0, 60, (Human("a", -10, 7),))  # 7 m/s, 10 m behind a 2 m/s ego
    free, kind = _root(tables, state, 0.0), _root(tables, state, 1.0)
    for a in (EgoAction.INDICATE, EgoAction.LANE_CHANGE):
        assert kind.values[a] < free.values[a] - 2.0
    assert kind.action not in (EgoAction.INDICATE, EgoAction.LANE_CHANGE)


def test_courtesy_costs_nothing_where_no_follower_is_faster(tables: QTables) -> None:
    # A target-lane human too far ahead for a standing ego to pass within the horizon, and
    # a fast one behind in the ego's own lane.
    state = GridState(0, 0, 60, (Human("b", 19, 6), Human("l", -12, 9, lane=0)))
    free, kind = _root(tables, state, 0.0), _root(tables, state, 1.0)
    assert (free.action, free.values, free.visits) == (kind.action, kind.values, kind.visits)
