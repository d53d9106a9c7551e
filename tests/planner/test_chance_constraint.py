"""The search's chance constraint (issue 9): per-root-action collision risk and the choice."""

from __future__ import annotations

import math

import numpy as np

from planner import belief as bl
from planner.agent import PlannerConfig, QlkPlanner
from planner.budget import Budget
from planner.grid import EgoAction, GridState, Human, step_named
from planner.levelk import QTables
from planner.mcts import MCTS, MctsConfig, constrained_choice

#: Ego nudged at 4 m/s, 14 m before the obstacle (at 2 m/s of braking per step it cannot
#: wait there), a human 8 m behind at 4 m/s and one 7 m ahead at 3 m/s: the lane change is
#: worth far more than anything else but collides with a few percent under the uniform
#: belief.
CONTESTED = GridState(4, 1, 14, (Human("a", -8, 4), Human("b", 7, 3)))


def _act(
    tables: QTables,
    state: GridState,
    delta: float | None,
    rollouts: int = 8600,
    seed: int = 0,
    **mcts: object,
):
    m = MctsConfig(delta=delta, **mcts)  # type: ignore[arg-type]
    cfg = PlannerConfig(mcts=m, budget=Budget(rollouts=rollouts))
    return QlkPlanner(cfg, seed=seed, tables=tables).act(state)


def _states() -> list[GridState]:
    """Contested states: a slow ego, nudged or not, near humans of the target lane."""
    rng = np.random.default_rng(1000)
    out = [CONTESTED]
    for _ in range(24):
        n = int(rng.integers(1, 3))
        humans = tuple(
            Human(f"h{i}", int(rng.integers(-12, 10)), int(rng.integers(2, 6))) for i in range(n)
        )
        out.append(
            GridState(
                int(rng.integers(1, 5)),
                int(rng.integers(0, 2)),
                14 + int(rng.integers(0, 30)),
                humans,
            )
        )
    return out


def test_an_action_whose_sampled_collision_probability_exceeds_delta_is_never_chosen(
    tables: QTables,
) -> None:
    delta = 0.01
    bit = 0
    for state in _states():
        d = _act(tables, state, delta, rollouts=4000)
        risks = d.info.risks
        tried = [a for a in EgoAction if d.info.visits[a]]
        if any(risks[a] <= delta for a in tried):
            assert risks[d.action] <= delta, (state, risks, d.action)
        else:  # nothing meets the limit: the least risky action
            assert risks[d.action] == min(risks[a] for a in tried)
        values = d.info.values
        best = max(tried, key=lambda a: values[a])
        bit += risks[best] > delta  # the unconstrained choice would have broken the limit
    assert bit >= 1  # the test bites: some state's best-valued action is too risky


def test_the_constraint_turns_a_risky_merge_into_a_wait(tables: QTables) -> None:
    free = _act(tables, CONTESTED, None)
    held = _act(tables, CONTESTED, 0.01)
    assert free.action == EgoAction.LANE_CHANGE
    assert all(math.isnan(r) for r in free.info.risks)  # off: not computed
    assert held.info.risks[EgoAction.LANE_CHANGE] > 0.01
    assert held.action != EgoAction.LANE_CHANGE and held.info.constrained
    assert held.info.risks[held.action] <= 0.01
    # The values are the same search's (same seed, same rollouts): only the choice moved.
    assert free.info.values == held.info.values


def test_a_lane_change_into_a_human_alongside_is_certain_to_collide(tables: QTables) -> None:
    # The grid's contact test alone (no prediction of the safety layer's abort).
    beside = GridState(3, 1, 60, (Human("a", 0, 3),))
    d = _act(tables, beside, 0.01, rollouts=3000, rss_abort=False, gap_forecast=0)
    assert d.info.risks[EgoAction.LANE_CHANGE] == 1.0
    assert d.action != EgoAction.LANE_CHANGE


def test_with_the_layer_predicted_a_lane_change_into_a_human_alongside_is_aborted(
    tables: QTables,
) -> None:
    # The default grid aborts a crossing the safety layer would abort (a human alongside):
    # the ego goes back to the nudge instead of colliding, so the risk is 0, not 1.
    d = _act(tables, GridState(3, 1, 60, (Human("a", 0, 3),)), 0.01, rollouts=3000)
    assert d.info.risks[EgoAction.LANE_CHANGE] == 0.0


def test_an_action_is_at_least_as_risky_as_its_next_step(tables: QTables) -> None:
    # A committed crossing ego (offset 2 m), a human 6-8 m behind at 3 m/s: slowing down
    # lets the human close in within one step in some of its actions (front bumpers closer
    # than the car length plus the 1 m margin). Whatever comes later, an action's risk is
    # at least the model probability that its own next step collides, once the search has
    # expanded every opponent action after it (the estimate is normalised over the
    # expanded children, so an action tried a few times may have missed one).
    bites = 0.0
    for ego_v, behind in [(3, -7), (3, -8), (4, -7), (2, -6)]:
        state = GridState(ego_v, 4, 60, (Human("a", behind, 3),))
        cfg = PlannerConfig(
            mcts=MctsConfig(delta=0.01, engine="python"), budget=Budget(rollouts=6000)
        )
        planner = QlkPlanner(cfg, seed=0, tables=tables)
        d = planner.act(state)
        assert isinstance(planner.tree, MCTS)
        root = planner.tree._root
        assert root is not None
        rows = planner.policies.rows(planner.tables.space.index(4, ego_v, behind, 3, 60))
        probs = bl.mixture(bl.uniform(len(rows)), rows)
        grid = planner.config.grid
        for a in EgoAction:
            if len({oa for (ca, oa) in root.children if ca == a}) < 3:
                continue
            step_p = sum(
                float(probs[h])
                for h in range(3)
                if step_named(grid, 0, ego_v, 4, 60, (behind,), (3,), (1,), a, (h,)).collision
            )
            assert d.info.risks[a] >= step_p - 1e-9, (state, a, d.info.risks, step_p)
            bites = max(bites, step_p)
        assert d.info.risks[d.action] <= 0.01
    assert bites > 0.0  # some checked action's next step collides with positive probability


def test_the_risk_pass_is_deterministic(tables: QTables) -> None:
    a = _act(tables, CONTESTED, 0.01, rollouts=3000, seed=3)
    b = _act(tables, CONTESTED, 0.01, rollouts=3000, seed=3)
    assert a.action == b.action and a.info.risks == b.info.risks


def test_risk_pass_takes_the_least_risky_continuation_at_a_node(tables: QTables) -> None:
    # The reference engine's risk of a node is that of its least risky tried action (the
    # ego re-plans under the constraint), not the riskiest: with the tried actions' risks
    # fixed at 0.9, 0.2 and 0.6 the node's risk is 0.2.
    cfg = PlannerConfig(mcts=MctsConfig(engine="python"), budget=Budget(rollouts=400))
    planner = QlkPlanner(cfg, seed=0, tables=tables)
    planner.act(CONTESTED)
    tree = planner.tree
    assert isinstance(tree, MCTS)
    root = tree._root
    assert root is not None
    tried = [a for a in EgoAction if root.action_visits[a]]
    assert len(tried) >= 3
    fixed: dict[int, float] = dict(zip(tried[:3], (0.9, 0.2, 0.6), strict=True))
    root.collided_actions = (1 << len(EgoAction)) - 1  # every action's rollouts collided
    root.unsampled = []
    tree._action_risk = lambda node, a, depth: fixed.get(a, 1.0)  # type: ignore[method-assign]
    assert tree._node_risk(root, 0) == 0.2


def test_with_no_action_within_delta_a_tie_in_risk_goes_to_the_better_valued_action() -> None:
    # constrained_choice, the rule both engines and the gap filter use: the least risky
    # action when none meets delta, ties to the better value, whichever is listed first.
    keep, decel, lc = EgoAction.KEEP, EgoAction.DECEL, EgoAction.LANE_CHANGE
    q = [0.0] * len(EgoAction)
    risks = [1.0] * len(EgoAction)
    q[keep], q[decel], q[lc] = -2.0, 5.0, 9.0
    risks[keep], risks[decel], risks[lc] = 0.3, 0.3, 0.5
    for tried in ([keep, decel, lc], [decel, keep, lc], [lc, keep, decel]):
        assert constrained_choice(tried, q, risks, 0.1) == decel
    assert constrained_choice([keep, decel, lc], q, risks, 0.4) == decel  # within delta: best q
    assert constrained_choice([keep, decel, lc], q, risks, None) == lc  # no constraint
