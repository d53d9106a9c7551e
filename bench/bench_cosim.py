"""Co-simulation benchmark: wall time, real-time factor and SUMO's share per scenario.

Run: ``.venv/bin/python -m bench.bench_cosim [--planner NAME] [--backend libsumo|traci]
[--rollouts N]``.
SUMO's share is the time spent inside simulationStep and TraCI calls over the episode's
wall time (measured by wrapping the connection).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from planner.budget import Budget
from qlk_cosim.sim.episode import EpisodeConfig, run
from qlk_cosim.sim.geometry import grid_config_for
from qlk_cosim.sim.planners import make_planner
from qlk_cosim.sim.scenario import load_scenario
from qlk_cosim.sim.session import open_session

SCENARIOS = Path(__file__).resolve().parent.parent / "sumo_scenarios"
CONFIGS = ("one_vehicle", "two_vehicles", "six_vehicles")


def bench_cosim(
    planner: str = "scripted",
    seeds: Sequence[int] = (0, 1, 2),
    backend: str = "libsumo",
    cfg: EpisodeConfig | None = None,
    configs: Sequence[str] = CONFIGS,
    planner_kw: dict[str, Any] | None = None,
) -> list[dict[str, Any]]:
    """One row per scenario: episodes, steps, wall time (s), real-time factor, SUMO share."""
    rows = []
    for name in configs:
        wall = sim = sumo = 0.0
        steps = 0
        scenario = load_scenario(SCENARIOS / f"{name}.sumocfg")
        grid = grid_config_for(scenario)
        for seed in seeds:
            r = run(
                scenario,
                make_planner(planner, seed, grid=grid, **(planner_kw or {})),
                planner,
                seed,
                cfg,
                backend,
            )
            wall += r.episode.wall_time
            sim += r.episode.sim_time
            sumo += r.sumo_time
            steps += r.episode.steps
        rows.append(
            {
                "scenario": name,
                "planner": planner,
                "backend": backend,
                "episodes": len(seeds),
                "steps": steps,
                "wall_time": round(wall, 4),
                "steps_per_s": round(steps / wall, 1),
                "real_time_factor": round(sim / wall, 1),
                "sumo_share": round(sumo / wall, 3),
            }
        )
    return rows


def raw_steps_per_second(backend: str = "libsumo", steps: int = 600) -> float:
    """SUMO steps/s of six_vehicles with nothing but simulationStep (no TraCI getters)."""
    with open_session(SCENARIOS / "six_vehicles.sumocfg", 0, backend=backend) as s:
        s.conn.simulationStep()
        t0 = time.perf_counter()
        for _ in range(steps):
            s.conn.simulationStep()
        return steps / (time.perf_counter() - t0)


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--planner", default="scripted")
    ap.add_argument("--backend", default="libsumo", choices=("libsumo", "traci"))
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument(
        "--rollouts", type=int, default=None, help="fixed rollout budget (qlk planners)"
    )
    args = ap.parse_args(argv)
    kw = {"budget": Budget(rollouts=args.rollouts)} if args.rollouts else {}
    print(f"raw simulationStep: {raw_steps_per_second(args.backend):.0f} steps/s")
    for row in bench_cosim(args.planner, range(args.seeds), args.backend, planner_kw=kw):
        print(row)


if __name__ == "__main__":
    main()
