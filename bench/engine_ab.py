"""The compiled search engine of a git revision against the working tree's, side by side.

Run: ``.venv/bin/python -m bench.engine_ab [--base REV] [--pairs N] [--rollouts N]
[--scenarios all|NAME,...]``. ``planner/mcts_compiled.py`` of REV (default ``HEAD``) is
loaded as a second module beside the working tree's; both search the same states (the
planner benchmark's two 2-opponent states on each distinct grid of the committed
scenarios) from a fresh tree with the same seed, alternating which goes first, in one
process, and must build the same tree (same action, visits and values: the engine's
contract is to change speed, not decisions). Prints each side's fastest search and the
median of the paired ratios base time / new time (> 1: the working tree is faster).
The base copy is kept under ``.cache/engine_ab/REV/`` so numba compiles it once.
"""

from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import time
from pathlib import Path
from types import ModuleType

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def base_engine(rev: str) -> ModuleType:
    """``planner/mcts_compiled.py`` as it is at ``rev``, imported as its own module."""
    sha = subprocess.run(
        ["git", "-C", str(ROOT), "rev-parse", "--short", rev],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    src = subprocess.run(
        ["git", "-C", str(ROOT), "show", f"{sha}:planner/mcts_compiled.py"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    folder = ROOT / ".cache" / "engine_ab" / sha
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "mcts_compiled_base.py"
    if not path.exists() or path.read_text() != src:
        path.write_text(src)
    name = f"planner._mcts_compiled_{sha}"
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.engine_ab", description=__doc__)
    ap.add_argument("--base", default="HEAD", help="git revision of the base engine")
    ap.add_argument("--pairs", type=int, default=5, help="timed pairs per state (default 5)")
    ap.add_argument("--rollouts", type=int, default=86000, help="per search (default 86000)")
    ap.add_argument(
        "--scenarios", default="all", help="all (one per distinct grid) or NAME,NAME,..."
    )
    args = ap.parse_args(argv)
    import planner.mcts_compiled as new
    from bench.bench_planner import committed_grids, two_opponent_states
    from planner import belief as bl
    from planner.agent import PlannerConfig
    from planner.budget import Budget
    from planner.levelk import load_or_build
    from planner.policy import PolicyTable
    from qlk_cosim.sim.geometry import grid_config_for
    from qlk_cosim.sim.scenario import load_scenario

    base = base_engine(args.base)
    folder = ROOT / "sumo_scenarios"
    if args.scenarios == "all":
        names = [on[0] for on in committed_grids().values()]
    else:
        names = args.scenarios.split(",")
    print(f"base {args.base} against the working tree, {args.rollouts:,} rollouts per search")
    for name in names:
        g = grid_config_for(load_scenario(folder / f"{name}.sumocfg"))
        tables = load_or_build(g, 2)
        cfg = PlannerConfig(grid=tables.cfg)
        policies = PolicyTable(tables, cfg.lambdas)
        for label, state in two_opponent_states(g).items():
            times: dict[ModuleType, list[float]] = {base: [], new: []}
            for i in range(args.pairs + 1):  # pair 0 warms up (loads or compiles)
                seen = {}
                for engine in (base, new) if i % 2 else (new, base):
                    tree = engine.CompiledMCTS(
                        tables.cfg, policies, cfg.mcts, np.random.default_rng(i)
                    )
                    beliefs = {h.vid: bl.uniform(len(policies.thetas)) for h in state.humans}
                    t0 = time.perf_counter()
                    r = tree.search(state, ("a", "b"), beliefs, Budget(rollouts=args.rollouts))
                    if i:
                        times[engine].append(time.perf_counter() - t0)
                    seen[engine] = (r.action, r.visits, np.asarray(r.values))
                (a0, v0, q0), (a1, v1, q1) = seen[base], seen[new]
                if a0 != a1 or v0 != v1 or not np.array_equal(q0, q1, equal_nan=True):
                    print(f"{name} {label}: the two engines built different trees (seed {i})")
                    return 1
            tb, tn = times[base], times[new]
            ratios = sorted(b / n for b, n in zip(tb, tn, strict=True))
            print(
                f"{name}, {label}: base {min(tb) * 1e3:.0f} ms ({args.rollouts / min(tb):,.0f}"
                f"/s), new {min(tn) * 1e3:.0f} ms ({args.rollouts / min(tn):,.0f}/s); base/new "
                f"median {ratios[len(ratios) // 2]:.2f} x (min {ratios[0]:.2f}, max "
                f"{ratios[-1]:.2f}), {args.pairs} pairs, the same trees",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
