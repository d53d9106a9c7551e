"""The ``qlk-cosim`` command line.

``run`` one episode; ``plot`` draws the picture of an episode from its trace;
``precompute`` and ``levels`` (planner side); ``sweep``, ``anytime`` and ``belief`` run a
YAML-described protocol in worker processes (resumable) and write its tables;
``report`` rebuilds the tables from a runs CSV; ``replay`` runs rows of one again and
checks them against it; ``nnmpc-data``, ``nnmpc-train`` and
``nnmpc-eval`` make the NNMPC predictor (``qlk_cosim.nnmpc.cli``).
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from planner.budget import Budget, budget_range_error
from planner.grid import GridConfig
from planner.levelk import CacheLockTimeout, lock_wait
from qlk_cosim.experiments.outputs import (
    bad_image_path,
    check_dir,
    check_distinct,
    check_file,
    check_kind,
    check_run_csv,
)
from qlk_cosim.experiments.records import append_row, write_rows
from qlk_cosim.experiments.replay_cli import add_replay_parser
from qlk_cosim.experiments.study import add_study_parsers
from qlk_cosim.experiments.sweep_config import DEFAULT_BUDGETED
from qlk_cosim.nnmpc.cli import add_parsers as add_nnmpc_parsers
from qlk_cosim.sim.episode import EpisodeConfig, run
from qlk_cosim.sim.geometry import grid_config_for
from qlk_cosim.sim.gui_view import (
    GuiOptions,
    add_gui_arguments,
    check_gui_arguments,
)
from qlk_cosim.sim.option_bounds import bound_error
from qlk_cosim.sim.planners import (
    PlannerOptionError,
    check_planner_kwargs,
    make_planner,
    planner_names,
)
from qlk_cosim.sim.scenario import ScenarioError, load_scenario
from qlk_cosim.sim.trace import decision_lines

EXIT_USAGE = 2
EXIT_LOCKED = 75  # another process held the Q-table cache lock too long (EX_TEMPFAIL)
EXIT_INTERRUPTED = 130  # Ctrl-C


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="qlk-cosim",
        description="Game-theoretic (ql-k) lane-change planner co-simulated with SUMO.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    r = sub.add_parser(
        "run",
        help="run one episode and append a row to a CSV",
        description="Run one episode: the ego must leave its lane before the stopped vehicle.",
    )
    r.add_argument("--scenario", required=True, help="path of a .sumocfg (sumo_scenarios/)")
    r.add_argument(
        "--planner", required=True, help=f"planner name ({', '.join(planner_names())}, ...)"
    )
    r.add_argument(
        "--seed", type=seed_arg, default=0, help="seed of SUMO and the scenario draw (0..2**31-1)"
    )
    r.add_argument(
        "--yielding",
        choices=("yes", "no"),
        default=None,
        help="force the humans to yield or not (default: drawn from the seed)",
    )
    r.add_argument("--trace", default=None, help="write a per-step trace CSV here")
    r.add_argument(
        "--plot", default=None, help="save the picture of the episode here (e.g. out.png)"
    )
    budget = r.add_mutually_exclusive_group()
    budget.add_argument(
        "--rollouts",
        type=int,
        default=None,
        help="search budget per decision as a rollout count (reproducible; qlk, qlk-noig)",
    )
    budget.add_argument(
        "--seconds",
        type=float,
        default=None,
        help="search budget per decision in wall-clock s (the default is 1 s; qlk, qlk-noig)",
    )
    r.add_argument(
        "--no-safety",
        action="store_true",
        help="the planner without issue 9's safety layer, grid margin and chance constraint",
    )
    r.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a planner option as a sweep config's kwargs give it, VALUE in YAML (e.g. "
        "--set collision_margin=0.5 --set phi=5); repeatable, so a sweep row can be replayed",
    )
    r.add_argument("--backend", choices=("libsumo", "traci"), default="libsumo")
    add_gui_arguments(r, "open sumo-gui (implies traci)")
    r.add_argument(
        "--attach",
        metavar="HOST:PORT",
        default=None,
        help="drive the ego of a SUMO another program started (sumo --remote-port PORT "
        "--num-clients K) as one of its TraCI clients; its humans stay the owner's",
    )
    r.add_argument("--ego", default=None, help="with --attach: the ego's vehicle id")
    r.add_argument(
        "--client-order",
        type=int,
        default=1,
        help="with --attach: this client's order among the clients (setOrder, default 1)",
    )
    r.add_argument(
        "--csv", default="results/episodes/runs_cli.csv", help="append the result row here"
    )
    r.add_argument("--max-time", type=float, default=60.0, help="episode limit (s)")
    r.add_argument(
        "--run-on",
        type=float,
        default=0.0,
        help="s the episode goes on after the merge (a sweep's run_on; default 0)",
    )
    r.add_argument(
        "-v",
        "--verbose",
        action="store_true",
        help="print every decision: time, ego speed and offset, action, rollouts, P(k=1)",
    )
    p = sub.add_parser(
        "precompute",
        help="build the planner's cached ql-k Q tables",
        description="Build the ql-k Q tables of the default grid by value iteration and "
        "store them in the cache; a second run only loads them.",
    )
    p.add_argument("--k-max", type=int, default=2, help="highest level k (default 2)")
    p.add_argument("--cache-dir", default=".cache/qtables", help="cache folder")
    pl = sub.add_parser(
        "plot",
        help="draw the picture of an episode from its trace CSV",
        description="Draw one figure of an episode (space-time diagram, lateral offset, "
        "speeds, beliefs, actions) from a trace written by `run --trace` or a sweep's "
        "plots option.",
    )
    pl.add_argument("trace", help="trace CSV")
    pl.add_argument(
        "-o", "--out", default=None, help="image to write (default: the trace with .png)"
    )
    lv = sub.add_parser(
        "levels",
        help="map where the level-1 and level-2 human policies differ",
        description="Total variation between the level-1 and level-2 quantal policies per "
        "pair state of the default grid: print the merge-band summary and draw the map.",
    )
    lv.add_argument("--out", default="results/levels/level_disagreement.png", help="image to write")
    lv.add_argument("--lam", type=float, default=3.0, help="rationality lambda (> 0)")
    lv.add_argument("--cache-dir", default=".cache/qtables", help="Q-table cache folder")
    lv.add_argument(
        "--ego-margin-weight",
        type=float,
        default=GridConfig().ego_margin_weight,
        help="the humans' model's cost of an ego cutting in short of their safe gap "
        "(per step; the planner option ego_margin_weight; default %(default)g)",
    )
    add_study_parsers(sub)
    add_replay_parser(sub)
    add_nnmpc_parsers(sub)
    return parser


def _budget_kwargs(args: argparse.Namespace) -> dict[str, Any] | str:
    """make_planner kwargs of --rollouts/--seconds, or the error message."""
    if args.rollouts is None and args.seconds is None:
        return {}
    flag = "--rollouts" if args.rollouts is not None else "--seconds"
    if args.planner not in DEFAULT_BUDGETED:
        return f"{flag}: planner {args.planner!r} takes no search budget"
    if args.rollouts is not None and args.rollouts < 1:
        return f"--rollouts must be >= 1, got {args.rollouts}"
    if args.seconds is not None and not args.seconds > 0:
        return f"--seconds must be > 0, got {args.seconds}"
    if why := budget_range_error(args.seconds, args.rollouts):
        return f"--{why}"
    return {"budget": Budget(seconds=args.seconds, rollouts=args.rollouts)}


def _budget_label(args: argparse.Namespace) -> str:
    if args.rollouts is None and args.seconds is None:
        return ""
    return Budget(seconds=args.seconds, rollouts=args.rollouts).label()


def _run(args: argparse.Namespace) -> int:
    try:
        scenario = load_scenario(args.scenario)
        grid = grid_config_for(scenario)
    except ScenarioError as exc:
        print(f"qlk-cosim: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    budget = _budget_kwargs(args)
    if isinstance(budget, str):
        print(f"qlk-cosim: error: {budget}", file=sys.stderr)
        return EXIT_USAGE
    try:
        _check_run_args(args)
    except ValueError as exc:
        print(f"qlk-cosim: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    try:
        extra = planner_sets(args.planner, args.set, args.no_safety)
    except ValueError as exc:
        print(f"qlk-cosim: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    try:
        planner = make_planner(args.planner, args.seed, grid=grid, **budget, **extra)
    except KeyError as exc:
        print(f"qlk-cosim: error: --planner: {exc.args[0]}", file=sys.stderr)
        return EXIT_USAGE
    except ValueError as exc:
        flag = "--no-safety" if args.no_safety else f"--planner {args.planner}"
        print(f"qlk-cosim: error: {flag}: {exc}", file=sys.stderr)
        return EXIT_USAGE
    cfg = EpisodeConfig(
        max_time=args.max_time,
        yielding=None if args.yielding is None else args.yielding == "yes",
        trace=args.trace is not None or args.plot is not None or args.verbose,
        run_on=args.run_on,
    )
    if args.screenshot and not args.gui:
        print("qlk-cosim: error: --screenshot needs --gui", file=sys.stderr)
        return EXIT_USAGE
    if args.plot and (bad := bad_image_path(args.plot, "--plot")):
        print(f"qlk-cosim: error: {bad}", file=sys.stderr)
        return EXIT_USAGE
    view = GuiOptions(delay_ms=args.gui_delay, screenshot=args.screenshot)
    if args.attach:
        from qlk_cosim.sim.attach import AttachError, AttachInputError, run_attached

        try:
            options = attach_options(args, scenario)
        except ValueError as exc:  # a bad --attach / --ego (ScenarioError is one)
            print(f"qlk-cosim: error: {exc}", file=sys.stderr)
            return EXIT_USAGE
        try:
            result = run_attached(scenario, planner, args.planner, args.seed, options, cfg)
        except AttachError as exc:
            print(f"qlk-cosim: error: {exc}", file=sys.stderr)
            return EXIT_USAGE if isinstance(exc, AttachInputError) else 1
    else:
        try:
            result = run(
                scenario,
                planner,
                args.planner,
                args.seed,
                cfg,
                args.backend,
                args.gui,
                gui_options=view,
            )
        except ScenarioError as exc:  # e.g. SUMO could not insert a vehicle: nothing planned
            print(f"qlk-cosim: error: {exc}", file=sys.stderr)
            return EXIT_USAGE
    row = result.row()
    trace = result.trace_rows(budget=_budget_label(args))
    failed = _write_run_outputs(args, row, trace)
    e = result.episode
    if args.verbose:
        for line in decision_lines(e.trace):
            print(line)
    ttm = "-" if e.time_to_merge is None else f"{e.time_to_merge:.1f}s"
    print(
        f"{e.scenario} planner={args.planner} seed={e.seed} yielding={e.yielding}: "
        f"{e.outcome} (merge {ttm}, collision {e.collision_type or 'none'}, "
        f"min gap {e.min_gap:.2f} m, {e.interventions} interventions, {e.decisions} "
        f"decisions, wall {e.wall_time:.2f} s)"
    )
    if failed:
        print(f"qlk-cosim: error: {failed}; the result is the line above", file=sys.stderr)
        return EXIT_USAGE
    if args.plot:
        from qlk_cosim.plots.episode import save_episode_plot, trace_from_rows

        print(f"picture: {save_episode_plot(trace_from_rows(trace), args.plot)}")
    return 0


def attach_options(args: argparse.Namespace, scenario: Any) -> Any:
    """The AttachOptions of ``run --attach``; ValueError naming a bad flag."""
    from qlk_cosim.sim.attach import AttachOptions, for_ego, parse_address

    if args.gui or args.screenshot:
        raise ValueError("--attach: the owner's SUMO has its own window (no --gui here)")
    if args.ego is None:
        raise ValueError("--attach needs --ego ID")
    if args.client_order < 1:
        raise ValueError(f"--client-order must be >= 1, got {args.client_order}")
    host, port = parse_address(args.attach)
    for_ego(scenario, args.ego)
    return AttachOptions(host, port, args.ego, args.client_order)


def _plot(args: argparse.Namespace) -> int:
    from qlk_cosim.plots.episode import TraceError, read_trace, save_episode_plot

    out = args.out or str(Path(args.trace).with_suffix(".png"))
    if bad := bad_image_path(out, "-o"):
        print(f"qlk-cosim: error: {bad}", file=sys.stderr)
        return EXIT_USAGE
    try:
        check_distinct({"trace": args.trace, "-o": out})
        check_file(out, "-o")
        check_kind(out, "-o", ("image",))
    except ValueError as exc:
        print(f"qlk-cosim: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    try:
        trace = read_trace(args.trace)
        path = save_episode_plot(trace, out)
    except TraceError as exc:
        print(f"qlk-cosim: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    if trace.cut:
        note = f"qlk-cosim: warning: {args.trace}: {trace.cut_note()}; drawn as cut"
        print(note, file=sys.stderr)
    print(f"picture: {path}")
    return 0


def planner_sets(planner: str, sets: Sequence[str], no_safety: bool) -> dict[str, Any]:
    """make_planner options from ``--set KEY=VALUE`` (VALUE parsed as YAML) and
    ``--no-safety``; ValueError naming the flag and the key on a bad one."""
    out: dict[str, Any] = {"safety": False} if no_safety else {}
    for item in sets:
        key, eq, text = item.partition("=")
        key = key.strip()
        if not eq or not key:
            raise ValueError(f"--set {item!r}: expected KEY=VALUE")
        if key in out:
            raise ValueError(f"--set {key}: given twice (or with --no-safety)")
        try:
            out[key] = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise ValueError(f"--set {key}: not a YAML value ({exc})") from exc
        if isinstance(out[key], str) and _is_number(out[key]):
            out[key] = float(out[key])  # YAML 1.1 reads 1e9 (no dot) as text
    if planner not in planner_names():
        return out  # make_planner names the unknown planner
    try:
        check_planner_kwargs(planner, out)
    except PlannerOptionError as exc:
        raise ValueError(f"--set {exc}") from exc
    return out


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _check_run_args(args: argparse.Namespace) -> None:
    """Raise ValueError on a bad value or an output that cannot be written (before any run)."""
    if not 0 < args.max_time < math.inf:
        raise ValueError(f"--max-time must be a finite number of seconds > 0, got {args.max_time}")
    if not 0 <= args.run_on < math.inf:
        raise ValueError(f"--run-on must be a finite number of seconds >= 0, got {args.run_on}")
    check_gui_arguments(args)
    check_distinct(
        {
            "--csv": args.csv,
            "--trace": args.trace,
            "--plot": args.plot,
            "--screenshot": args.screenshot,
        }
    )
    check_run_csv(args.csv)
    if args.trace:
        check_file(args.trace, "--trace")
        check_kind(args.trace, "--trace", ("trace",))
    if args.screenshot:
        check_file(args.screenshot, "--screenshot")
        check_kind(args.screenshot, "--screenshot", ("image",))
    if args.plot:
        check_file(args.plot, "--plot")
        check_kind(args.plot, "--plot", ("image",))


def _write_run_outputs(args: argparse.Namespace, row: dict, trace: Sequence[dict]) -> str:
    """Append the row and write the trace; a write error becomes a message ('' if none)."""
    path = args.csv
    try:
        append_row(path, row)
        if args.trace:
            path = args.trace
            check_kind(path, "--trace", ("trace",))  # made since the check before the run?
            write_rows(path, list(trace))
    except (OSError, ValueError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        return f"cannot write {path}: {reason}"
    return ""


def _precompute(args: argparse.Namespace) -> int:
    from planner.precompute import precompute

    if args.k_max < 1:
        print("qlk-cosim: error: precompute: --k-max must be >= 1", file=sys.stderr)
        return EXIT_USAGE
    try:
        check_dir(args.cache_dir, "--cache-dir")
    except ValueError as exc:
        print(f"qlk-cosim: error: precompute: {exc}", file=sys.stderr)
        return EXIT_USAGE
    print(precompute(args.k_max, args.cache_dir))
    return 0


def _levels(args: argparse.Namespace) -> int:
    from planner.level_map import merge_band_summary
    from planner.levelk import load_or_build
    from qlk_cosim.plots.levels import save_levels_plot

    if not 0 < args.lam < math.inf:
        print(f"qlk-cosim: error: levels: --lam must be > 0, got {args.lam}", file=sys.stderr)
        return EXIT_USAGE
    try:
        check_dir(args.cache_dir, "--cache-dir")
        check_file(args.out, "--out")
    except ValueError as exc:
        print(f"qlk-cosim: error: levels: {exc}", file=sys.stderr)
        return EXIT_USAGE
    if bad := bad_image_path(args.out, "--out"):
        print(f"qlk-cosim: error: levels: {bad}", file=sys.stderr)
        return EXIT_USAGE
    if why := bound_error("qlk", "ego_margin_weight", args.ego_margin_weight):
        print(f"qlk-cosim: error: levels: --ego-margin-weight: {why}", file=sys.stderr)
        return EXIT_USAGE
    grid = GridConfig(ego_margin_weight=args.ego_margin_weight)
    tables = load_or_build(grid, 2, args.cache_dir)
    summary = merge_band_summary(tables, args.lam)
    print(summary.line())
    print(f"picture: {save_levels_plot(tables, args.out, summary, args.lam)}")
    return 0


def seed_arg(text: str) -> int:
    """argparse type of --seed: an integer in 0..2**31-1 (SUMO's seed is a C int)."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if not 0 <= v < 2**31:
        raise argparse.ArgumentTypeError(f"must be in 0..{2**31 - 1}, got {v}")
    return v


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script; returns the exit code (2 for bad input)."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    try:
        lock_wait()
    except ValueError as exc:
        print(f"qlk-cosim: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    try:
        return _command(args)
    except KeyboardInterrupt:
        print("qlk-cosim: error: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except CacheLockTimeout as exc:
        print(f"qlk-cosim: error: {exc}", file=sys.stderr)
        return EXIT_LOCKED


def _command(args: argparse.Namespace) -> int:
    if args.command == "run":
        return _run(args)
    if args.command == "precompute":
        return _precompute(args)
    if args.command == "plot":
        return _plot(args)
    if args.command == "levels":
        return _levels(args)
    return int(args.handler(args))


if __name__ == "__main__":
    raise SystemExit(main())
