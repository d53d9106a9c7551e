"""Active learning on the grid: beliefs over k against ql-k humans of known (k, lambda).

Measured with 500 rollouts per decision, 20 trials per k (lambda drawn from {1, 3, 5}),
a human 8-14 m behind an ego that is already moving (the start of StudyStart below),
beliefs updated every period (``observe_all``: these humans are ql-k agents, as in
Table I). MODEL_VERSION 7 (issue 8's levels, issue 9's 1 m collision margin): information
gain on the k-marginal at phi = PHI_MAX = 10: 87.5% of the final beliefs give > 0.5 to
the true k, mean belief on it 0.82 after 4 decisions, 4.9 steps to merge; phi = 0: 72.5%,
0.65, 3.5 steps (it learns less, because it merges sooner). MODEL_VERSION 6 without the
margin: 85% against 75%; MODEL_VERSION 5 (gated updates): 82.5% at phi = 10. Before
issue 8 (phi = 20 on the entropy of all (k, lambda), levels that agreed in most merge
states): 95% against 25%.
"""

from __future__ import annotations

import pytest

from planner.agent import PlannerConfig, QlkPlanner
from planner.budget import Budget
from planner.levelk import QTables
from planner.mcts import PHI_MAX, MctsConfig
from qlk_cosim.experiments.grid_belief_trials import StudyStart, belief_study

START = StudyStart(human_x=(-14, -8), human_v=(3, 5), ego_v=(2, 4), obstacle_d=60)


def _study(tables: QTables, phi: float, trials: int = 20):
    # The grid world has no safety layer for the planner to predict (rss_abort off).
    mcts = MctsConfig(phi=phi, rss_abort=False, gap_forecast=0)
    cfg = PlannerConfig(mcts=mcts, budget=Budget(rollouts=500), observe_all=True, voi="off")
    return belief_study(QlkPlanner(cfg, tables=tables), trials, seed=1, start=START)


@pytest.fixture(scope="module")
def with_gain(tables: QTables):
    return _study(tables, PHI_MAX)


@pytest.fixture(scope="module")
def without_gain(tables: QTables):
    return _study(tables, 0.0)


@pytest.mark.slow
def test_belief_on_the_true_level_exceeds_half_in_most_episodes(with_gain) -> None:
    assert with_gain.accuracy > 0.8


@pytest.mark.slow
def test_belief_rises_faster_with_information_gain(with_gain, without_gain) -> None:
    assert with_gain.curve[3] > without_gain.curve[3] + 0.04  # 0.05 before the margin
    assert with_gain.accuracy > without_gain.accuracy
    # It pays for the information with time: probing delays the merge.
    assert with_gain.mean_steps > without_gain.mean_steps
