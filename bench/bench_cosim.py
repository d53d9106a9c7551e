"""Co-simulation benchmark: wall time, real-time factor and SUMO's share per scenario.

Run: ``.venv/bin/python -m bench.bench_cosim [--planner NAME] [--backend libsumo|traci]
[--rollouts N] [--no-subscribe] [--backends]``; ``--backends`` compares the step rate of
libsumo and traci, with getters and with subscriptions (scripted planner, six_vehicles).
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
    subscribe: bool = True,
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
                subscribe=subscribe,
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
                "subscribe": subscribe,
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


def backend_rates(seeds: Sequence[int] = range(5), scenario: str = "six_vehicles") -> list[str]:
    """Episode steps/s of the scripted planner on libsumo and traci, with getters and with
    subscriptions (one line each; the planner takes no time, so this is SUMO + TraCI)."""
    lines = []
    for backend in ("libsumo", "traci"):
        for subscribe in (False, True):
            bench_cosim("scripted", seeds, backend, configs=(scenario,), subscribe=subscribe)
            (row,) = bench_cosim(
                "scripted", seeds, backend, configs=(scenario,), subscribe=subscribe
            )
            what = "subscriptions" if subscribe else "getters"
            lines.append(
                f"{backend:8s} {what:13s}: {row['steps_per_s']:7.0f} steps/s "
                f"({row['steps']} steps, SUMO share {row['sumo_share']:.2f})"
            )
    return lines


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--planner", default="scripted")
    ap.add_argument("--backend", default="libsumo", choices=("libsumo", "traci"))
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument(
        "--rollouts", type=int, default=None, help="fixed rollout budget (qlk planners)"
    )
    ap.add_argument("--no-subscribe", action="store_true", help="TraCI getters every step")
    ap.add_argument(
        "--backends", action="store_true", help="compare libsumo / traci, getters / subscriptions"
    )
    args = ap.parse_args(argv)
    if args.backends:
        for line in backend_rates():
            print(line)
        return
    kw = {"budget": Budget(rollouts=args.rollouts)} if args.rollouts else {}
    print(f"raw simulationStep: {raw_steps_per_second(args.backend):.0f} steps/s")
    for row in bench_cosim(
        args.planner,
        range(args.seeds),
        args.backend,
        planner_kw=kw,
        subscribe=not args.no_subscribe,
    ):
        print(row)


if __name__ == "__main__":
    main()
