"""The ego's speed steps and the information-gain weight on tuning seeds (issue 25).

Each variant sets the grid's ``ego_accel_step`` / ``ego_brake_step`` (m/s per decision;
the scenario's grid lowers them to what its ego vType reaches, as in every run), the
ql-k planner's ``phi``, its ``probe_patience`` (decisions at the nudge with the
information bonus; None: always), its ``gap_filter`` and its searches' backups;
``sumo-lc`` is SUMO's own model beside them. Every run is a normal episode (qlk at
the protocols' 86,000 rollouts, yielding on even seeds) whose row is appended to
``<out>/runs.csv`` as it finishes (a rerun skips the rows it has), and
``<out>/summary.md`` gives per scenario and variant the mean time to merge (s, merged
runs), collisions, timeouts, the time split (s) and aborts per decision.
Seeds must be tuning seeds (>= 1000): the protocols' seeds are never tuned on.
Run: ``python -m qlk_cosim.experiments.ego_tuning --out results/tuning/ego``.
"""

from __future__ import annotations

import argparse
import csv
import sys
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import replace
from pathlib import Path
from typing import Any, NamedTuple

from planner.budget import Budget, budget_range_error
from planner.grid import GridConfig
from qlk_cosim.experiments.outputs import OutputError, check_dir

SCENARIOS = (
    "one_vehicle",
    "two_vehicles",
    "six_vehicles",
    "narrow_bend",
    "platoon_beside",
    "dense_stream",
)
SCENARIO_DIR = Path(__file__).resolve().parents[2] / "sumo_scenarios"
FIRST_TUNING_SEED = 1000


class Variant(NamedTuple):
    """Ego steps (m/s per decision), the information-gain weight, the probing patience
    (decisions; ``PlannerConfig.probe_patience``), the planner."""

    accel: int
    brake: int
    phi: float = 10.0
    patience: int | None = None
    planner: str = "qlk"
    gap_filter: str = "off"  # PlannerConfig.gap_filter (the rows before it: without)
    backup: str = "mean"  # MctsConfig.backup
    nudge_backup: str | None = None  # PlannerConfig.nudge_backup


#: The variants tried for issue 25 (the defaults: a3b2-p0-gs-max1-nm: phi = 10, patience
#: 0, the "signal" gap filter, the max1 backup and the mean one from the nudge on).
VARIANTS: dict[str, Variant] = {
    "a1b1": Variant(1, 1),
    "a2b1": Variant(2, 1),
    "a3b1": Variant(3, 1),
    "a3b2": Variant(3, 2),
    "a3b3": Variant(3, 3),
    "a3b1-phi3": Variant(3, 1, 3.0),
    "a3b2-phi3": Variant(3, 2, 3.0),
    "a3b2-phi5": Variant(3, 2, 5.0),
    "a3b2-phi7": Variant(3, 2, 7.0),
    "a3b2-p0": Variant(3, 2, patience=0),
    "a3b2-p1": Variant(3, 2, patience=1),
    "a3b2-p2": Variant(3, 2, patience=2),
    "a3b2-p3": Variant(3, 2, patience=3),
    "a3b2-p4": Variant(3, 2, patience=4),
    "a3b2-phi0": Variant(3, 2, 0.0),
    "a3b2-p3-gf": Variant(3, 2, patience=3, gap_filter="best"),
    "a3b2-p0-gf": Variant(3, 2, patience=0, gap_filter="best"),
    "a3b2-p3-gs": Variant(3, 2, patience=3, gap_filter="signal"),
    "a3b2-p0-gs": Variant(3, 2, patience=0, gap_filter="signal"),
    "a3b2-p3-gs-max": Variant(3, 2, patience=3, gap_filter="signal", backup="max"),
    "a3b2-p0-gs-max": Variant(3, 2, patience=0, gap_filter="signal", backup="max"),
    "a3b2-p0-gs-max1": Variant(3, 2, patience=0, gap_filter="signal", backup="max1"),
    "a3b2-p0-gs-max1-nm": Variant(3, 2, 10.0, 0, "qlk", "signal", "max1", "mean"),
    "a3b2-p0-gs-max-nm": Variant(3, 2, 10.0, 0, "qlk", "signal", "max", "mean"),
    "a3b2-phi0-p0-gs": Variant(3, 2, 0.0, 0, "qlk", "signal"),
    "a3b2-phi0-p0-gs-max1-nm": Variant(3, 2, 0.0, 0, "qlk", "signal", "max1", "mean"),
    "sumo-lc": Variant(3, 2, planner="sumo-lc"),
}
PHASES = ("t_standing", "t_in_lane", "t_at_nudge", "t_crossing", "t_after_abort")


def run_one(name: str, scenario: str, seed: int, rollouts: int) -> dict[str, Any]:
    """One episode of variant ``name``: its runs-CSV row plus a ``variant`` column."""
    from qlk_cosim.sim.episode import EpisodeConfig, run
    from qlk_cosim.sim.geometry import grid_config_for
    from qlk_cosim.sim.planners import make_planner
    from qlk_cosim.sim.scenario import load_scenario

    v = VARIANTS[name]
    base = replace(GridConfig(), ego_accel_step=v.accel, ego_brake_step=v.brake)
    sc = load_scenario(SCENARIO_DIR / f"{scenario}.sumocfg")
    grid = grid_config_for(sc, base)
    kw: dict[str, Any] = {}
    if v.planner != "sumo-lc":
        kw = {"budget": Budget(rollouts=rollouts, equivalent_seconds=1.0), "phi": v.phi}
        kw["probe_patience"] = v.patience
        kw["gap_filter"] = v.gap_filter
        kw["backup"] = v.backup
        kw["nudge_backup"] = v.nudge_backup
    planner = make_planner(v.planner, seed, grid=grid, **kw)
    result = run(sc, planner, v.planner, seed, EpisodeConfig(grid=base, yielding=seed % 2 == 0))
    return {"variant": name, **result.row()}


def summary(rows: list[dict[str, str]]) -> str:
    """The markdown summary of ``rows`` (see the module docstring)."""
    cells: dict[tuple[str, str], list[dict[str, str]]] = {}
    for r in rows:
        cells.setdefault((r["scenario"], r["variant"]), []).append(r)
    head = "| scenario | variant | runs | to merge | coll. | timeouts | "
    head += " | ".join(p[2:] for p in PHASES) + " | aborts/decision |"
    lines = [head, "|" + "---|" * (7 + len(PHASES))]
    order = {s: i for i, s in enumerate(SCENARIOS)}
    for (sc, var), rs in sorted(cells.items(), key=lambda c: (order.get(c[0][0], 99), c[0][1])):
        merged = [r for r in rs if r["outcome"] == "merge"]
        ttm = _mean([float(r["time_to_merge"]) for r in merged])
        phases = [_mean([float(r[p]) for r in merged]) for p in PHASES]
        decisions = sum(int(r["decisions"]) for r in rs)
        aborts = sum(int(r["aborts"]) for r in rs) / max(decisions, 1)
        coll = sum(r["collision"] == "True" for r in rs)
        tout = sum(r["timeout"] == "True" for r in rs)
        cols = [sc, var, str(len(rs)), ttm, str(coll), str(tout), *phases, f"{aborts:.3f}"]
        lines.append("| " + " | ".join(cols) + " |")
    return "\n".join(lines) + "\n"


def _mean(xs: list[float]) -> str:
    return f"{sum(xs) / len(xs):.2f}" if xs else "-"


def _read(path: Path) -> list[dict[str, str]]:
    if not path.exists():
        return []
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def _bad_flag(args: argparse.Namespace) -> str:
    """The message of the first bad flag ('' if none); checked before any run."""
    if args.first_seed < FIRST_TUNING_SEED:
        return f"--first-seed must be >= {FIRST_TUNING_SEED} (tuning seeds only)"
    for flag, value in (("--seeds", args.seeds), ("--workers", args.workers)):
        if value < 1:
            return f"{flag} must be >= 1, got {value}"
    if why := budget_range_error(None, args.rollouts):
        return f"--{why}"
    try:
        check_dir(args.out, "--out")
    except OutputError as exc:
        return str(exc)
    return ""


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m qlk_cosim.experiments.ego_tuning",
        description="Ego speed steps and phi on tuning seeds (issue 25); rows resume.",
    )
    ap.add_argument("--out", type=Path, required=True, help="folder for runs.csv, summary.md")
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    ap.add_argument("--scenarios", nargs="+", default=list(SCENARIOS), choices=SCENARIOS)
    ap.add_argument("--first-seed", type=int, default=FIRST_TUNING_SEED)
    ap.add_argument("--seeds", type=int, default=20, help="how many seeds (default 20)")
    ap.add_argument("--rollouts", type=int, default=86_000, help="qlk budget per decision")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    if bad := _bad_flag(args):
        print(f"qlk-cosim: error: ego_tuning: {bad}", file=sys.stderr)
        return 2
    runs = args.out / "runs.csv"
    done = {(r["variant"], r["scenario"], r["seed"]) for r in _read(runs)}
    jobs = [
        (v, sc, seed)
        for v in args.variants
        for sc in args.scenarios
        for seed in range(args.first_seed, args.first_seed + args.seeds)
        if (v, sc, str(seed)) not in done
    ]
    args.out.mkdir(parents=True, exist_ok=True)
    with ProcessPoolExecutor(args.workers) as pool:
        futures = [pool.submit(run_one, v, sc, seed, args.rollouts) for v, sc, seed in jobs]
        for i, fut in enumerate(as_completed(futures), 1):
            row = fut.result()
            new = not runs.exists()
            with runs.open("a", newline="") as f:
                w = csv.DictWriter(f, fieldnames=list(row))
                if new:
                    w.writeheader()
                w.writerow(row)
            print(
                f"[{i}/{len(jobs)}] {row['variant']} {row['scenario']} {row['seed']}: "
                f"{row['outcome']}",
                flush=True,
            )
    (args.out / "summary.md").write_text(summary(_read(runs)))
    print(f"{runs}: {len(_read(runs))} rows; {args.out / 'summary.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
