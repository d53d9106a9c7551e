"""Belief accuracy on the grid model: the ego against one ql-k human of known (k, lambda).

Used by the tests and the benchmark notes; the SUMO study of Table I lives in qlk_cosim.
Each trial places the human behind or beside the ego, runs the closed loop (the
episode ends at the merge, as in the paper) and reads the belief over k after each
decision and once more after the last step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.agent import QlkPlanner
from qlk_cosim.experiments.grid_loop import TrueHuman, run_closed_loop


@dataclass(frozen=True)
class StudyStart:
    """Ranges (inclusive-exclusive, m and m/s) of the trial's start state."""

    human_x: tuple[int, int] = (-10, -3)
    human_v: tuple[int, int] = (3, 4)
    ego_v: tuple[int, int] = (0, 1)
    obstacle_d: int = 50
    max_steps: int = 12


@dataclass(frozen=True)
class StudyResult:
    accuracy: float  # fraction of trials whose final belief gives > 0.5 to the true k
    curve: tuple[float, ...]  # mean belief on the true k after decision 1, 2, ...
    mean_steps: float
    trials: int


def belief_study(
    planner: QlkPlanner,
    trials_per_k: int,
    seed: int = 0,
    start: StudyStart | None = None,
    lambdas: tuple[float, ...] = (1.0, 3.0, 5.0),
    curve_len: int = 6,
) -> StudyResult:
    """Run ``trials_per_k`` grid episodes for every k; lambda drawn from ``lambdas``."""
    start = start or StudyStart()
    rng = np.random.default_rng(seed)
    finals, curves, steps = [], [], []
    for _ in range(trials_per_k):
        for k in range(1, planner.config.k_max + 1):
            lam = float(rng.choice(lambdas))
            human = TrueHuman(
                "h",
                int(rng.integers(*start.human_x)),
                int(rng.integers(*start.human_v)),
                k,
                lam,
            )
            planner.seed = int(rng.integers(2**31))
            r = run_closed_loop(
                planner,
                (human,),
                np.random.default_rng(planner.seed),
                ego_v=int(rng.integers(*start.ego_v)),
                obstacle_d=start.obstacle_d,
                max_steps=start.max_steps,
            )
            seq = [rec.beliefs["h"][k] for rec in r.records[1:]] + [r.final_beliefs["h"][k]]
            seq += [seq[-1]] * max(0, curve_len - len(seq))
            curves.append(seq[:curve_len])
            finals.append(r.final_beliefs["h"][k])
            steps.append(r.steps)
    return StudyResult(
        float(np.mean(np.asarray(finals) > 0.5)),
        tuple(float(x) for x in np.mean(curves, axis=0)),
        float(np.mean(steps)),
        len(finals),
    )
