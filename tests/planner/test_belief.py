"""Quantal policies and beliefs: stability, Bayes updates, floors, entropy."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner import belief as bl
from planner.grid import HumanAction
from planner.levelk import QTables
from planner.policy import PolicyTable, quantal, quantal_row


def test_quantal_policy_is_stable_for_huge_values_and_any_lambda() -> None:
    q = np.array([1e6, -1e6, 0.0])
    for lam in (1e-6, 0.3, 1.0, 50.0, 1e4):
        p = quantal(q, lam)
        assert np.isfinite(p).all() and p.sum() == pytest.approx(1.0)
    assert quantal(q, 1e4)[0] == pytest.approx(1.0)
    assert np.allclose(quantal(np.array([1.0, 2.0, 3.0]), 1e-9), 1 / 3, atol=1e-6)
    assert quantal_row([1.0, 2.0, 3.0], 2.0) == pytest.approx(
        tuple(quantal(np.array([1, 2, 3]), 2.0))
    )


def test_quantal_rejects_non_positive_lambda() -> None:
    with pytest.raises(ValueError, match="lambda"):
        quantal(np.zeros(3), 0.0)


def test_bayes_update_moves_mass_to_the_hypothesis_that_predicted_the_action() -> None:
    rows = ((0.1, 0.8, 0.1), (0.8, 0.1, 0.1))
    b = bl.update(bl.uniform(2), rows, HumanAction.DECEL, floor=0.0)
    assert b[0] == pytest.approx(0.8 / 0.9)
    assert sum(b) == pytest.approx(1.0)


def test_belief_never_collapses_to_zero_or_nan() -> None:
    rows = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    b = bl.uniform(2)
    for _ in range(500):
        b = bl.update(b, rows, HumanAction.ACCEL)
    assert all(p > 0 and math.isfinite(p) for p in b)
    assert b[0] > 0.99
    # A zero-likelihood observation with no floor still gives a valid belief.
    b2 = bl.update(bl.uniform(2), ((0.0, 1.0, 0.0), (0.0, 1.0, 0.0)), 0, floor=0.0)
    assert all(p > 0 and math.isfinite(p) for p in b2)


def test_entropy_is_log_n_for_uniform_and_drops_after_informative_update() -> None:
    assert bl.entropy(bl.uniform(6)) == pytest.approx(math.log(6))
    rows = ((0.9, 0.05, 0.05),) * 3 + ((0.05, 0.9, 0.05),) * 3
    assert bl.entropy(bl.update(bl.uniform(6), rows, 0)) < math.log(6)


def test_marginal_over_k_sums_lambdas() -> None:
    thetas = ((1, 1.0), (1, 3.0), (2, 1.0), (2, 3.0))
    assert bl.marginal_k((0.1, 0.2, 0.3, 0.4), thetas) == pytest.approx({1: 0.3, 2: 0.7})


def test_observed_action_from_speed_change() -> None:
    assert bl.observed_action(3.0, 4.0) == HumanAction.ACCEL
    assert bl.observed_action(3.0, 2.2) == HumanAction.DECEL
    assert bl.observed_action(3.0, 3.3) == HumanAction.KEEP


def test_fine_lambda_grid_works(tables: QTables) -> None:
    lambdas = tuple(np.linspace(0.2, 8.0, 40))
    pt = PolicyTable(tables, lambdas)
    assert len(pt.thetas) == 2 * 40
    # A human 7 m behind a nudging ego (the yield band, beyond the 1 m collision margin).
    idx = tables.space.index(1, 2, -7, 3, 30)
    rows = pt.rows(idx)
    b = bl.uniform(len(rows))
    for _ in range(5):
        b = bl.update(b, rows, HumanAction.DECEL)
    k = bl.marginal_k(b, pt.thetas)
    assert k[1] > 0.9 and sum(k.values()) == pytest.approx(1.0)


def test_policy_table_rejects_bad_lambdas(tables: QTables) -> None:
    with pytest.raises(ValueError, match="lambdas"):
        PolicyTable(tables, (1.0, -2.0))


def test_measured_update_builds_on_the_prior_over_several_observations() -> None:
    # Two hypotheses: theta 0 predicts DECEL (index 1), theta 1 predicts KEEP (index 2).
    rows = ((0.1, 0.8, 0.1), (0.1, 0.1, 0.8))
    braking = (0.05, 0.9, 0.05)  # a measurement that looks like DECEL
    once = bl.update_measured(bl.uniform(2), rows, braking)
    twice = bl.update_measured(once, rows, braking)
    thrice = bl.update_measured(twice, rows, braking)
    assert 0.5 < once[0] < twice[0] < thrice[0] < 1.0  # evidence accumulates
    # The posterior is the prior times the likelihood: a confident prior the other way
    # survives one measurement.
    doubtful = bl.update_measured((0.01, 0.99), rows, braking)
    assert doubtful[0] < 0.5 < once[0]
    assert doubtful[0] / doubtful[1] == pytest.approx((0.01 / 0.99) * once[0] / once[1])
