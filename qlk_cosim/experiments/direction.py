"""Direction check of the beliefs on real SUMO: do they tell yielding from aggressive humans?

A human *interacts* with the ego when, at some 0.1 s step, its front bumper is 0..15 m
behind the ego's while the ego signals or crosses (offset from the nudge tolerance,
0.4 m, up to merged). Against yielding IDM humans an interacting human's final
P(k = 1) should exceed 0.5, against aggressive ones P(k = 2) should.
The ego is the ql-k planner itself (``--ego qlk``) or the scripted gap-merge planner
(``--ego scripted``: it signals as soon as it moves, then changes lane into a free gap)
with a ql-k planner that only observes (:class:`Shadow`): that checks the level model
and the observation model alone, whatever the search decides.
Run: ``python -m qlk_cosim.experiments.direction`` (tuning seeds >= 1000 only).
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import yaml

from planner.agent import QlkPlanner
from planner.budget import Budget
from planner.decision import Decision
from planner.grid import GridConfig, GridState
from qlk_cosim.sim.episode import EpisodeConfig, run
from qlk_cosim.sim.geometry import grid_config_for
from qlk_cosim.sim.metrics import MERGE_TOL
from qlk_cosim.sim.planners import GapMergePlanner, make_planner
from qlk_cosim.sim.scenario import load_scenario

#: Range (m) behind the ego within which a human interacts with it.
INTERACT_RANGE = 15.0
#: Ego offset (m) from which it counts as signalling (the yielding drivers' nudge_tol).
SIGNAL_LAT = 0.4


@dataclass(frozen=True)
class Interaction:
    """One interacting human of one run and the ego's final belief P(k = 1) on it."""

    scenario: str
    seed: int
    yielding: bool
    vid: str
    p_k1: float

    @property
    def right(self) -> bool:
        """The belief points the right way: k = 1 for a yielder, k = 2 for an aggressor."""
        return self.p_k1 > 0.5 if self.yielding else self.p_k1 < 0.5


def interacting_humans(trace: Sequence[dict[str, Any]], merged_lat: float) -> list[str]:
    """Humans of a trace that were 0..INTERACT_RANGE m behind the ego (front bumpers)
    while its offset was in [SIGNAL_LAT, merged_lat) m, in order of first interaction."""
    out: list[str] = []
    for row in trace:
        if not SIGNAL_LAT <= row["ego_lat"] < merged_lat:
            continue
        for key, x in row.items():
            if key.endswith("_x") and key not in ("ego_x", "obstacle_rear_x"):
                vid = key[:-2]
                if 0.0 <= row["ego_x"] - x <= INTERACT_RANGE and vid not in out:
                    out.append(vid)
    return out


class Shadow:
    """The scripted gap-merge ego, with a ql-k planner that observes every decision (its
    beliefs, ``belief_k``) but never searches."""

    def __init__(self, qlk: QlkPlanner) -> None:
        self.qlk = qlk
        self.ego = GapMergePlanner()
        self.config = qlk.config  # the grid the episode checks
        self._prev: GridState | None = None

    def reset(self) -> None:
        self.qlk.reset()
        self._prev = None

    def belief_k(self, vid: str) -> dict[int, float]:
        return self.qlk.belief_k(vid)

    def act(self, state: GridState) -> Decision:
        if self._prev is not None:
            self.qlk.observe(self._prev, state)
        self._prev = state
        return self.ego.act(state)


def new_follower(trace: Sequence[dict[str, Any]], merged_lat: float) -> str | None:
    """The human the ego merged in front of: at the first step with the ego's offset
    >= ``merged_lat`` m, the nearest human whose front is 0..INTERACT_RANGE m behind the
    ego's (None if the ego never merged or nobody was there)."""
    for row in trace:
        if row["ego_lat"] < merged_lat:
            continue
        behind = {
            key[:-2]: row["ego_x"] - x
            for key, x in row.items()
            if key.endswith("_x") and key not in ("ego_x", "obstacle_rear_x")
        }
        near = {v: d for v, d in behind.items() if 0.0 <= d <= INTERACT_RANGE}
        return min(near, key=near.__getitem__) if near else None
    return None


def check_run(
    scenario: str,
    seed: int,
    yielding: bool,
    rollouts: int,
    ego: str = "qlk",
    grid: GridConfig | None = None,
    **planner_kw: Any,
) -> list[Interaction]:
    """Run one episode (``ego`` "qlk" or "scripted", see the module docstring) and return
    its interacting humans with the final beliefs on them, the ego's new follower
    (:func:`new_follower`) first. ``grid`` is the base grid of the planner and the
    episode alike (default ``GridConfig()``; the scenario's geometry replaces its own)."""
    sc = load_scenario(scenario)
    base = grid or GridConfig()
    qlk = make_planner(
        "qlk",
        seed,
        grid=grid_config_for(sc, base),
        budget=Budget(rollouts=rollouts),
        **planner_kw,
    )
    assert isinstance(qlk, QlkPlanner)
    planner: QlkPlanner | Shadow = qlk if ego == "qlk" else Shadow(qlk)
    res = run(sc, planner, ego, seed, EpisodeConfig(grid=base, yielding=yielding, trace=True))
    merged_lat = sc.lane_width - MERGE_TOL
    vids = interacting_humans(res.episode.trace, merged_lat)
    follower = new_follower(res.episode.trace, merged_lat)
    if follower is not None:
        vids = [follower] + [v for v in vids if v != follower]
    return [Interaction(sc.name, seed, yielding, v, qlk.belief_k(v).get(1, 0.5)) for v in vids]


def _assignment(text: str) -> tuple[str, Any]:
    """``NAME=VALUE`` with VALUE read as YAML (a number, a word, true/false)."""
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"{text!r}: want NAME=VALUE")
    return name, yaml.safe_load(value)


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m qlk_cosim.experiments.direction", description=__doc__
    )
    ap.add_argument(
        "--scenarios",
        nargs="+",
        default=["sumo_scenarios/two_vehicles.sumocfg", "sumo_scenarios/platoon_beside.sumocfg"],
    )
    ap.add_argument("--first-seed", type=int, default=1000)
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--rollouts", type=int, default=8600)
    ap.add_argument("--phi", type=float, default=None, help="information-gain weight")
    ap.add_argument("--ego", choices=("qlk", "scripted"), default="qlk")
    ap.add_argument(
        "--grid",
        type=_assignment,
        action="append",
        default=[],
        metavar="FIELD=VALUE",
        help="a GridConfig field of the planner's and the episode's grid (repeatable)",
    )
    ap.add_argument(
        "--option",
        type=_assignment,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a ql-k planner option, e.g. observe_until=overlap (repeatable)",
    )
    args = ap.parse_args(argv)
    if args.first_seed < 1000:
        ap.error("--first-seed: tuning seeds start at 1000 (0..999 are for protocols)")
    kw: dict[str, Any] = dict(args.option)
    if args.phi is not None:
        kw["phi"] = args.phi
    try:
        grid = replace(GridConfig(), **dict(args.grid))
    except (TypeError, ValueError) as exc:
        ap.error(f"--grid: {exc}")
    total: dict[bool, list[int]] = {True: [0, 0], False: [0, 0]}
    for path in args.scenarios:
        for yielding in (True, False):
            got: list[Interaction] = []
            first: list[Interaction] = []
            for seed in range(args.first_seed, args.first_seed + args.seeds):
                run_got = check_run(path, seed, yielding, args.rollouts, args.ego, grid, **kw)
                got += run_got
                first += run_got[:1]
            kind = "yielding" if yielding else "aggressive"
            ps = " ".join(f"{i.p_k1:.2f}" for i in got)
            print(
                f"{path} {kind}: {sum(i.right for i in got)}/{len(got)} interacting humans "
                f"right; first of each run (the new follower if any) "
                f"{sum(i.right for i in first)}/{len(first)} (P(k=1): {ps})",
                flush=True,
            )
            total[yielding][0] += sum(i.right for i in got)
            total[yielding][1] += len(got)
    (yr, yn), (ar, an) = total[True], total[False]
    print(
        f"all: yielding {yr}/{yn} ({100 * yr / max(yn, 1):.0f}%), "
        f"aggressive {ar}/{an} ({100 * ar / max(an, 1):.0f}%) interacting humans right"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
