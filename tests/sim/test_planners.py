"""The planner registry: the ablation really is an ablation, kwargs reach the config."""

from __future__ import annotations

from typing import Any

import pytest

from planner.agent import QlkPlanner
from planner.budget import Budget
from planner.mcts import MctsConfig
from qlk_cosim.sim.planners import make_planner


def _qlk(name: str, seed: int, **kw: Any) -> QlkPlanner:
    """``make_planner(name, seed, **kw)``, typed as the QLK planner it makes."""
    p = make_planner(name, seed, **kw)
    assert isinstance(p, QlkPlanner)
    return p


def test_qlk_uses_the_default_information_gain_weight() -> None:
    assert _qlk("qlk", 0).config.mcts.phi == MctsConfig().phi > 0


def test_qlk_noig_has_no_information_gain_even_when_phi_is_passed() -> None:
    assert _qlk("qlk-noig", 0).config.mcts.phi == 0.0
    assert _qlk("qlk-noig", 0, phi=20.0).config.mcts.phi == 0.0


def test_qlk_kwargs_reach_the_mcts_and_budget_config() -> None:
    p = _qlk("qlk", 3, phi=5.0, horizon=3, budget=Budget(rollouts=77))
    assert (p.config.mcts.phi, p.config.mcts.horizon) == (5.0, 3)
    assert (p.config.budget.rollouts, p.config.budget.seconds) == (77, None)
    assert p.seed == 3


def test_unknown_planner_name_lists_the_known_ones() -> None:
    with pytest.raises(KeyError, match="known: .*qlk-noig"):
        make_planner("qlk-nope", 0)
