"""Direction check on real SUMO: beliefs tell yielding from aggressive IDM humans.

The ego is the scripted gap-merge planner (it signals as soon as it moves) with a ql-k
planner observing it (``qlk_cosim.experiments.direction.Shadow``), so the level and observation
models are checked whatever the search decides. Tuning seeds 1000 and 1001 on
dense_stream; the human checked is the one the ego merged in front of (h7).

Measured on MODEL_VERSION 7 (issue 8's levels with issue 9's 1 m collision margin;
100-rollout shadow planner; the ego's search plays no part): P(k = 1) of that yielder
ends at 0.51 (seed 1000, passes, barely) and 0.46 (1001), of the aggressive one at 0.50
(1000) and < 0.01 (1001, passes). Over all interacting humans of the three scenarios and
20 seeds the MODEL_VERSION 6 levels reached the 80% target (80% of yielders, 82% of
aggressors, results/README.md), but not for h7 here: while the slow ego signals, h7 is
just behind its rear or alongside it (its front 1-8 m behind the ego's), where both
levels predict nearly the same, so the yielder's hard brake there and the aggressor's
steady speed teach little (0.51, 0.50); at seed 1001 the first period, as the ego starts
to signal with h7 3 m behind its rear at 4 m/s, level 1 predicts a pass and the yielder
keeps its speed, which reads as level 2. Those cases are strict xfails: they fail the
suite once they pass. (MODEL_VERSION 6: 0.49, 0.12, 0.52, < 0.01; MODEL_VERSION 5: 0.10,
0.003, 0.67 and < 0.5.)
"""

from __future__ import annotations

import pytest
from cosim_helpers import SCENARIOS

from qlk_cosim.experiments.direction import check_run, interacting_humans, new_follower

DENSE = str(SCENARIOS / "dense_stream.sumocfg")


ALONGSIDE = "issue 8: h7 is beside the ego's rear, where both levels agree (P(k=1) {})"
PASS_PREDICTED = "issue 8: level 1 predicts a pass where the yielder keeps its speed (0.46)"


@pytest.mark.sumo
@pytest.mark.parametrize(
    ("seed", "yielding"),
    [
        (1000, True),
        pytest.param(1001, True, marks=pytest.mark.xfail(strict=True, reason=PASS_PREDICTED)),
        pytest.param(
            1000, False, marks=pytest.mark.xfail(strict=True, reason=ALONGSIDE.format(0.50))
        ),
        (1001, False),
    ],
)
def test_belief_on_the_human_the_ego_merges_ahead_of_points_to_its_kind(seed, yielding) -> None:
    got = check_run(DENSE, seed, yielding, rollouts=100, ego="scripted")
    assert got, "nobody interacted with the ego"
    follower = got[0]
    if yielding:
        assert follower.p_k1 > 0.5, follower
    else:
        assert follower.p_k1 < 0.5, follower


def test_interaction_and_new_follower_are_read_from_the_trace() -> None:
    rows = [
        {"ego_x": 100.0, "ego_lat": 0.0, "h0_x": 95.0, "h1_x": 80.0, "obstacle_rear_x": 150.0},
        {"ego_x": 101.0, "ego_lat": 1.0, "h0_x": 96.0, "h1_x": 84.0, "obstacle_rear_x": 150.0},
        {"ego_x": 102.0, "ego_lat": 3.1, "h0_x": 103.0, "h1_x": 90.0, "obstacle_rear_x": 150.0},
    ]
    assert interacting_humans(rows, merged_lat=3.0) == ["h0"]  # h1 was 17 m behind
    assert new_follower(rows, merged_lat=3.0) == "h1"  # h0 is ahead at the merge


PLATOON = str(SCENARIOS / "platoon_beside.sumocfg")


@pytest.mark.sumo
@pytest.mark.parametrize("yielding", [True, False])
def test_probing_qlk_ego_learns_the_kind_of_the_human_it_merges_ahead_of(yielding) -> None:
    # The ql-k ego itself at its defaults (in-tree gate, phi = 10), 8,600 rollouts, tuning
    # seed 1000 beside the platoon: it signals and waits at the nudge, so the human it
    # merges ahead of shows its kind (measured P(k = 1): 0.90 yielding, 0.02 aggressive).
    # At phi = 1 without the gate (the planner before) nobody interacted in this run: the
    # ego stood until the platoon had passed, and learned nothing.
    follower = check_run(PLATOON, 1000, yielding, rollouts=8600, ego="qlk")[0]
    if yielding:
        assert follower.p_k1 > 0.8, follower
    else:
        assert follower.p_k1 < 0.2, follower
