"""Direction check on real SUMO: beliefs tell yielding from aggressive IDM humans.

The ego is the scripted gap-merge planner (it signals as soon as it moves) with a ql-k
planner observing it (``qlk_cosim.experiments.direction.Shadow``), so the level and observation
models are checked whatever the search decides. Tuning seeds 1000 and 1001 on
dense_stream; the human checked is the one the ego merged in front of (h7).

Measured with issue 25's ego (3 m/s up, 2 m/s down per decision, for the scripted ego
too; 100-rollout shadow planner): P(k = 1) of the yielding h7 ends at 0.92 (seed 1000)
and 0.93 (1001), of the aggressive one at < 0.01 (1000) and 0.03 (1001). Before it
(MODEL_VERSION 7, 1 m/s steps) they were 0.51, 0.46, 0.50 and < 0.01, two of them strict
xfails: the slow ego signalled with h7 just behind its rear or alongside, where both
levels predict nearly the same; the ego that speeds up 3 m/s reaches the nudge ahead of
h7, where level 1 yields and level 2 drives on. (MODEL_VERSION 6: 0.49, 0.12, 0.52,
< 0.01; MODEL_VERSION 5: 0.10, 0.003, 0.67 and < 0.5.)
"""

from __future__ import annotations

import pytest
from cosim_helpers import SCENARIOS

from qlk_cosim.experiments.direction import check_run, interacting_humans, new_follower

DENSE = str(SCENARIOS / "dense_stream.sumocfg")


@pytest.mark.sumo
@pytest.mark.parametrize(
    ("seed", "yielding"),
    [
        (1000, True),
        (1001, True),
        (1000, False),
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
    # The ql-k ego itself at its defaults (in-tree gate, phi = 10, the grid predicting the
    # safety layer's abort), 8,600 rollouts, tuning seed 1001 beside the platoon: it
    # signals and waits at the nudge, so the human it merges ahead of shows its kind
    # (measured P(k = 1) at 186f634: 0.94 yielding, 0.05 aggressive; seeds 1001-1007:
    # 0.73-0.95 and 0.05-0.18 for the human it met, but on seeds 1002-1004 the ego let
    # that one pass and merged ahead of the next, which it never met: 0.5). (On seed 1000
    # it merges before the platoon arrives: nobody interacts.) The bonus everywhere (voi
    # off): the probing ego itself.
    follower = check_run(PLATOON, 1001, yielding, rollouts=8600, ego="qlk", voi="off")[0]
    if yielding:
        assert follower.p_k1 > 0.8, follower
    else:
        assert follower.p_k1 < 0.2, follower
