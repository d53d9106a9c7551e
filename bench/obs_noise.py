"""Measure the observation noise of the humans' speed changes (``belief.OBS_SIGMA``).

Run: ``.venv/bin/python -m bench.obs_noise``. Drives the scripted gap-merge planner
(it signals, then changes lane into a free gap) through SUMO episodes on tuning seeds
(default 1000..1019, yielding humans on even seeds) and records every target-lane human's
measured speed change over each decision period (1 s), as the ql-k planner's ``observe``
sees it. Fits a mixture of three Gaussians with means fixed at the actions' speed
changes (+1, -1, 0 m/s) and one shared sigma by EM, over all periods and over the
periods in which the ego could have influenced the human (``agent.could_influence``).
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass, field

import numpy as np

from planner.agent import could_influence
from planner.belief import ACTION_DV
from planner.decision import Decision
from planner.grid import GridState, target_lane_pairs
from qlk_cosim.sim.episode import EpisodeConfig, run
from qlk_cosim.sim.geometry import grid_config_for
from qlk_cosim.sim.planners import GapMergePlanner
from qlk_cosim.sim.scenario import load_scenario

SCENARIOS = (
    "sumo_scenarios/two_vehicles.sumocfg",
    "sumo_scenarios/six_vehicles.sumocfg",
    "sumo_scenarios/platoon_beside.sumocfg",
)


@dataclass
class Recorder(GapMergePlanner):
    """The scripted planner, keeping every state it is given."""

    states: list[GridState] = field(default_factory=list)

    def act(self, state: GridState) -> Decision:
        self.states.append(state)
        return super().act(state)


def fit_sigma(dv: np.ndarray, iters: int = 200) -> tuple[float, tuple[float, ...]]:
    """EM for a mixture of N(m, sigma^2), m in ACTION_DV, shared sigma: (sigma, weights)."""
    means = np.asarray(ACTION_DV)
    w = np.full(3, 1 / 3)
    sigma = 0.5
    for _ in range(iters):
        logp = -0.5 * ((dv[:, None] - means) / sigma) ** 2 + np.log(w)
        logp -= logp.max(axis=1, keepdims=True)
        r = np.exp(logp)
        r /= r.sum(axis=1, keepdims=True)
        w = np.maximum(r.mean(axis=0), 1e-12)
        sigma = math.sqrt(float((r * (dv[:, None] - means) ** 2).sum() / len(dv)))
    return sigma, tuple(float(x) for x in w)


def collect(scenarios, seeds) -> list[tuple[float, bool, bool]]:
    """(speed change m/s, could the ego influence it, yielding) per human and period."""
    out = []
    for path in scenarios:
        sc = load_scenario(path)
        grid = grid_config_for(sc)
        for seed in seeds:
            rec = Recorder()
            res = run(sc, rec, "scripted", seed, EpisodeConfig(yielding=seed % 2 == 0))
            yielding = res.episode.yielding
            for prev, now in zip(rec.states, rec.states[1:], strict=False):
                for p, h in target_lane_pairs(prev, now):
                    dv = h.measured_speed - p.measured_speed
                    out.append((dv, could_influence(grid, prev, now, p), yielding))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.obs_noise", description=__doc__)
    ap.add_argument("--first-seed", type=int, default=1000)
    ap.add_argument("--seeds", type=int, default=20)
    args = ap.parse_args(argv)
    if args.first_seed < 1000:
        ap.error("--first-seed: tuning seeds start at 1000 (0..999 are for protocols)")
    rows = collect(SCENARIOS, range(args.first_seed, args.first_seed + args.seeds))
    dv = np.array([r[0] for r in rows])
    infl = np.array([r[1] for r in rows])
    yld = np.array([r[2] for r in rows])
    print(f"{len(dv)} speed changes over 1 s ({infl.sum()} the ego could have influenced)")
    for name, mask in (
        ("all", np.ones_like(infl)),
        ("influenced", infl),
        ("influenced, yielding", infl & yld),
        ("influenced, aggressive", infl & ~yld),
    ):
        if mask.sum() < 5:
            print(f"{name}: too few ({mask.sum()})")
            continue
        sigma, w = fit_sigma(dv[mask])
        q = np.percentile(dv[mask], [5, 50, 95])
        print(
            f"{name} (n={mask.sum()}): sigma {sigma:.3f} m/s, weights ACCEL/DECEL/KEEP "
            f"{w[0]:.2f}/{w[1]:.2f}/{w[2]:.2f}; dv 5/50/95% {q[0]:.2f}/{q[1]:.2f}/{q[2]:.2f}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
