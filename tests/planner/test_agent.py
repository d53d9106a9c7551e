"""QlkPlanner.observe: which action is read, from which state, for which humans."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from planner import belief as bl
from planner.agent import PlannerConfig, QlkPlanner
from planner.budget import Budget
from planner.grid import GridState, Human, HumanAction
from planner.levelk import QTables


@pytest.fixture
def planner(tables: QTables) -> QlkPlanner:
    cfg = PlannerConfig(budget=Budget(rollouts=50))
    return QlkPlanner(cfg, seed=0, tables=tables)


def _expected(planner: QlkPlanner, prev: GridState, h: Human, dv: float, prior=None):
    rows = planner.policies.rows(
        planner.tables.space.index(prev.ego_lat, prev.ego_v, h.x, h.v, prev.obstacle_d)
    )
    prior = prior or bl.uniform(len(planner.policies.thetas))
    lik = bl.action_likelihoods(dv, planner.config.obs_sigma)
    return bl.update_measured(prior, rows, lik, planner.config.mcts.likelihood_floor)


@pytest.mark.parametrize(
    ("v_now", "action"),
    [(2, HumanAction.DECEL), (4, HumanAction.ACCEL), (3, HumanAction.KEEP)],
)
def test_observe_reads_the_speed_change_against_the_previous_state(planner, v_now, action):
    prev = GridState(ego_v=2, ego_lat=1, obstacle_d=40, humans=(Human("h", -6, 3),))
    now = GridState(ego_v=2, ego_lat=1, obstacle_d=38, humans=(Human("h", -4, v_now),))
    assert planner.observe(prev, now) == {"h": int(action)}
    np.testing.assert_allclose(
        planner.beliefs["h"], _expected(planner, prev, prev.humans[0], v_now - 3)
    )


def test_observe_uses_the_policy_rows_of_the_previous_state_not_the_current(planner) -> None:
    prev = GridState(ego_v=2, ego_lat=1, obstacle_d=40, humans=(Human("h", -6, 3),))
    now = GridState(ego_v=0, ego_lat=0, obstacle_d=20, humans=(Human("h", 9, 2),))
    planner.observe(prev, now)
    at_now = _expected(planner, now, Human("h", -6, 3), -1.0)
    at_prev = _expected(planner, prev, prev.humans[0], -1.0)
    assert not np.allclose(at_now, at_prev)  # the two states tell different stories
    np.testing.assert_allclose(planner.beliefs["h"], at_prev)


def test_observe_skips_new_humans_and_humans_in_the_ego_lane(planner) -> None:
    prev = GridState(2, 1, 40, (Human("a", -6, 3), Human("c", 10, 3, lane=0)))
    now = GridState(2, 1, 38, (Human("a", -4, 2), Human("b", -15, 3), Human("c", 11, 2, lane=0)))
    assert set(planner.observe(prev, now)) == {"a"}
    assert set(planner.beliefs) == {"a"}


def test_observe_accumulates_evidence_over_decisions(planner) -> None:
    s0 = GridState(2, 1, 40, (Human("h", -6, 3),))
    s1 = GridState(2, 1, 38, (Human("h", -5, 2),))
    s2 = GridState(2, 1, 36, (Human("h", -5, 1),))
    planner.observe(s0, s1)
    after_one = planner.beliefs["h"]
    planner.observe(s1, s2)
    np.testing.assert_allclose(
        planner.beliefs["h"], _expected(planner, s1, s1.humans[0], -1.0, prior=after_one)
    )


def test_observe_uses_the_measured_speeds_not_the_grid_speeds(planner) -> None:
    # Grid speeds 3 -> 3 (KEEP by the old threshold), measured 3.4 -> 2.6 m/s: a brake.
    prev = GridState(2, 1, 40, (Human("h", -8, 3, speed=3.4),))
    now = GridState(2, 1, 38, (Human("h", -7, 3, speed=2.6),))
    assert planner.observe(prev, now) == {"h": int(HumanAction.KEEP)}  # the tree's key
    np.testing.assert_allclose(planner.beliefs["h"], _expected(planner, prev, prev.humans[0], -0.8))
    keep = _expected(planner, prev, prev.humans[0], 0.0)
    assert not np.allclose(planner.beliefs["h"], keep)


def test_observe_updates_only_humans_the_ego_could_have_influenced(planner) -> None:
    # The ego stays in its lane centre: nobody's belief moves.
    prev = GridState(2, 0, 40, (Human("a", -8, 3), Human("b", 12, 3)))
    now = GridState(2, 0, 38, (Human("a", -7, 2), Human("b", 13, 2)))
    assert set(planner.observe(prev, now)) == {"a", "b"}
    assert planner.beliefs == {}
    # It nudges: the human behind it is read, the one 12 m ahead of it is not.
    nudged = GridState(2, 1, 38, now.humans)
    planner.observe(prev, nudged)
    assert set(planner.beliefs) == {"a"}


def test_a_measured_brake_favours_decel_and_a_large_one_more_so() -> None:
    small = bl.action_likelihoods(-0.7)
    large = bl.action_likelihoods(-2.0)
    assert max(range(3), key=small.__getitem__) == HumanAction.DECEL
    assert large[HumanAction.DECEL] / large[HumanAction.KEEP] > (
        small[HumanAction.DECEL] / small[HumanAction.KEEP]
    )
    assert bl.action_likelihoods(0.1)[HumanAction.KEEP] == 1.0


def test_observe_skips_a_human_slower_than_the_ego_which_pulls_away_from_it(planner) -> None:
    # The ego nudges at 4 m/s; "slow" (3 m/s) falls back whatever it does, "fast" (5 m/s)
    # must choose whether to make room.
    prev = GridState(4, 1, 40, (Human("slow", -8, 3), Human("fast", -14, 5)))
    now = GridState(4, 1, 36, (Human("slow", -9, 3), Human("fast", -13, 5)))
    planner.observe(prev, now)
    assert set(planner.beliefs) == {"fast"}
    every = QlkPlanner(replace(planner.config, observe_slower=True), tables=planner.tables)
    every.observe(prev, now)
    assert set(every.beliefs) == {"slow", "fast"}


@pytest.mark.parametrize(
    ("lat_now", "until", "read"),
    [(1, "overlap", True), (6, "overlap", False), (6, "merged", True)],
)
def test_observe_until_overlap_skips_the_period_in_which_the_ego_enters_the_lane(
    tables: QTables, lat_now, until, read
) -> None:
    cfg = PlannerConfig(budget=Budget(rollouts=50), observe_until=until)
    planner = QlkPlanner(cfg, tables=tables)
    prev = GridState(4, 1, 40, (Human("h", -12, 5),))
    now = GridState(4, lat_now, 36, (Human("h", -11, 4),))
    planner.observe(prev, now)
    assert ("h" in planner.beliefs) is read


def test_observe_alongside_false_reads_only_humans_behind_the_ego(tables: QTables) -> None:
    cfg = PlannerConfig(budget=Budget(rollouts=50), observe_alongside=False)
    planner = QlkPlanner(cfg, tables=tables)
    prev = GridState(4, 1, 40, (Human("beside", -2, 5), Human("behind", -9, 5)))
    now = GridState(4, 1, 36, (Human("beside", -1, 5), Human("behind", -8, 5)))
    planner.observe(prev, now)
    assert set(planner.beliefs) == {"behind"}


def test_planner_config_rejects_an_unknown_observe_until() -> None:
    with pytest.raises(ValueError, match="observe_until"):
        PlannerConfig(observe_until="never")
