"""Where Table I's beliefs could move: how far apart the levels' predictions were at
every human action the ego observed.

Run: ``.venv/bin/python -m bench.level_gap``. Runs the Table I protocol's specs
(``configs/belief_full.yaml``: its scenarios, planners, k combinations and lambda draw) on
tuning seeds (from 1000, ``--runs`` per k combination, one budget), recording every state
the planner is given. At each observed action of a target-lane human, the *level gap* is
the total variation between the level-1 and level-2 predicted action distributions
(lambda averaged uniformly) at the pair state the human acted in. A human whose largest
gap stays below ``--gap`` was seen only where the levels (nearly) agree: no observation
model can read its level from those actions, and only an ego motion that brought it into
states where they disagree (active learning) could have. Writes ``humans.csv`` (one row per
human and run) and ``level_gap.md`` (per planner and scenario) to ``--out``.
"""

from __future__ import annotations

import argparse
import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planner.decision import Decision
from planner.grid import GridState, target_lane_pairs
from qlk_cosim.experiments.belief_accuracy import Belief, accuracy
from qlk_cosim.experiments.records import write_rows
from qlk_cosim.experiments.runs import RunSpec, belief_setup
from qlk_cosim.experiments.stats import Estimate
from qlk_cosim.experiments.sweep_config import load_belief
from qlk_cosim.sim.episode import run
from qlk_cosim.sim.qlk_humans import BeliefRecorder

#: Level gap (total variation) at or above which an observed action tells the levels apart.
GAP = 0.1


class _Recorder(BeliefRecorder):
    """The belief probe, keeping every state the planner is given."""

    def __init__(self, planner: Any) -> None:
        super().__init__(planner)
        self.states: list[GridState] = []

    def reset(self) -> None:
        super().reset()
        self.states = []

    def act(self, state: GridState) -> Decision:
        self.states.append(state)
        return super().act(state)


@dataclass(frozen=True)
class HumanGap:
    """One human of one run: its final belief (``belief_stats.Belief``) and the level
    gaps of the actions the ego observed."""

    belief: Belief
    seed: int
    gaps: tuple[float, ...] = field(default=())

    def n_informative(self, gap: float) -> int:
        return sum(g >= gap for g in self.gaps)

    def row(self, gap: float) -> dict[str, Any]:
        b = self.belief
        return {
            "planner": b.planner,
            "scenario": b.scenario,
            "seed": self.seed,
            "vid": b.vid,
            "k": b.k,
            "lambda": f"{b.lam:g}",
            "p_true_k": f"{b.p_true:.6f}",
            "moved": int(b.moved),
            "accurate": int(b.accurate),
            "n_observed": len(self.gaps),
            "n_informative": self.n_informative(gap),
            "max_gap": f"{max(self.gaps, default=0.0):.4f}",
            "sum_gap": f"{sum(self.gaps):.4f}",
        }


def level_gap(rows: tuple[tuple[float, ...], ...], ks: tuple[int, ...]) -> float:
    """Total variation between the lambda-averaged predictions of level 1 and level 2
    (``rows[theta]``: pi_theta(.|s); ``ks[theta]``: its level)."""
    mean = {}
    for k in (1, 2):
        sel = [r for r, kk in zip(rows, ks, strict=True) if kk == k]
        mean[k] = [sum(col) / len(sel) for col in zip(*sel, strict=True)]
    return 0.5 * sum(abs(a - b) for a, b in zip(mean[1], mean[2], strict=True))


def run_one(spec: RunSpec) -> list[HumanGap]:
    """One belief run with its states recorded: a HumanGap per human of the scenario."""
    b = belief_setup(spec, spec.resolve_scenario())
    scenario, planner = b.scenario, b.planner
    rec = _Recorder(planner)
    run(scenario, rec, spec.label, spec.seed, b.cfg, make_drivers=b.drivers)
    space = planner.tables.space
    ks = tuple(k for k, _ in planner.policies.thetas)
    gaps: dict[str, list[float]] = {}
    for prev, now in zip(rec.states, rec.states[1:], strict=False):
        for p, h in target_lane_pairs(prev, now):
            i = space.index(prev.ego_lat, prev.ego_v, p.x, p.v, prev.obstacle_d)
            gaps.setdefault(h.vid, []).append(level_gap(planner.policies.rows(i), ks))
    return [
        HumanGap(
            Belief(
                spec.label,
                k,
                lam,
                rec.final_belief(vid).get(k, 0.0),
                Path(spec.scenario_file).stem,
                vid,
                len(gaps.get(vid, ())),
            ),
            spec.seed,
            tuple(gaps.get(vid, ())),
        )
        for vid, k, lam in zip(scenario.human_ids, spec.human_k, spec.human_lambda, strict=True)
    ]


def _pct(e: Estimate) -> str:
    if e.n == 0:
        return "–"
    return f"{100 * e.value:.0f}% [{100 * e.lo:.0f}, {100 * e.hi:.0f}] (n={e.n})"


#: Bins of a human's informative observations (gap >= --gap) in the summary: (lo, hi).
BINS = ((0, 0), (1, 2), (3, 1_000_000))


def _bin_name(lo: int, hi: int) -> str:
    return str(lo) if lo == hi else (f"{lo}-{hi}" if hi < 1_000_000 else f">= {lo}")


def summary(humans: list[HumanGap], gap: float) -> str:
    """Markdown: per planner and scenario, the humans binned by how many of their observed
    actions were informative (gap >= ``gap``): each bin's share and accuracy."""
    lines = [
        f"| planner | scenario | informative actions (gap >= {gap:g}) | share of humans "
        "| accuracy | moved |",
        "|---|---|---|---|---|---|",
    ]
    for pl, sc in sorted({(h.belief.planner, h.belief.scenario) for h in humans}):
        hs = [h for h in humans if (h.belief.planner, h.belief.scenario) == (pl, sc)]
        for lo, hi in (*BINS, (0, 1_000_000)):
            xs = [h.belief for h in hs if lo <= h.n_informative(gap) <= hi]
            name = "all" if (lo, hi) == (0, 1_000_000) else _bin_name(lo, hi)
            lines.append(
                f"| {pl} | {sc} | {name} | {100 * len(xs) / len(hs):.0f}% ({len(xs)}) "
                f"| {_pct(accuracy(xs))} | {100 * sum(b.moved for b in xs) / len(xs):.0f}% |"
                if xs
                else f"| {pl} | {sc} | {name} | 0% (0) | – | – |"
            )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m bench.level_gap",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--config", default="configs/belief_full.yaml", help="a belief config")
    ap.add_argument(
        "--scenario", action="append", help="only this scenario of the config (repeatable)"
    )
    ap.add_argument("--first-seed", type=int, default=1000)
    ap.add_argument("--runs", type=int, default=10, help="runs per k combination")
    ap.add_argument("--budget", type=int, default=1, help="index into the config's budgets")
    ap.add_argument("--gap", type=float, default=GAP, help="informative level gap (TV)")
    ap.add_argument("--out", default="results/levels/level_gap", help="output directory")
    args = ap.parse_args(argv)
    if args.first_seed < 1000:
        ap.error("--first-seed: tuning seeds start at 1000 (0..999 are for protocols)")
    if args.runs < 1:
        ap.error("--runs must be at least 1")
    cfg = load_belief(args.config)
    if not 0 <= args.budget < len(cfg.budgets):
        ap.error(f"--budget: {args.config} has budgets 0..{len(cfg.budgets) - 1}")
    scenarios = cfg.scenarios
    if args.scenario:
        unknown = [s for s in args.scenario if s not in cfg.scenarios]
        if unknown:
            ap.error(f"--scenario {unknown[0]}: not in {args.config} ({', '.join(scenarios)})")
        scenarios = tuple(args.scenario)
    cfg = dataclasses.replace(
        cfg, scenarios=scenarios, first_seed=args.first_seed, runs_per_combination=args.runs
    )
    keep = cfg.budgets[args.budget]
    specs = [s for s in cfg.specs() if s.budget == keep]
    humans: list[HumanGap] = []
    for i, spec in enumerate(specs, 1):
        humans += run_one(spec)
        print(f"\r{i}/{len(specs)} runs", end="", flush=True)
    print()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_rows(out / "humans.csv", [h.row(args.gap) for h in humans])
    text = summary(humans, args.gap)
    header = (
        f"# Level gap of Table I's observed actions\n\n`python -m bench.level_gap "
        f"--config {args.config} "
        + "".join(f"--scenario {s} " for s in args.scenario or ())
        + f"--first-seed {args.first_seed} --runs {args.runs} "
        f"--budget {args.budget} --gap {args.gap:g}` (T = {keep.t:g} s).\n\n"
        "The level gap of an observed action is the total variation between the level-1 "
        "and level-2 predictions (lambda averaged) at the state the human acted in; an "
        "action is informative if its gap is at least the threshold. A human with no "
        "informative action was seen only where the levels (nearly) agree: its belief "
        "can hardly move, whatever the observation model.\n\n"
    )
    (out / "level_gap.md").write_text(header + text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
