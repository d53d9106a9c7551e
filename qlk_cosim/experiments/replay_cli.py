"""``qlk-cosim replay``: run rows of a runs CSV again and check them against the file.

One row (by its run id or a unique prefix of it) can be replayed with its trace, its
picture or a sumo-gui window; several rows, or a seeded ``--sample`` of a file's rows,
are replayed one after another as a reproducibility check. Exit 0 when every replayed
row's outcome columns equal the file's, 1 when one differs, 2 on bad input.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

from qlk_cosim.experiments.inputs import changed_files, inputs_digest
from qlk_cosim.experiments.outputs import bad_image_path, check_distinct, check_file, check_kind
from qlk_cosim.experiments.provenance import code_commit
from qlk_cosim.experiments.records import write_rows
from qlk_cosim.experiments.replay import (
    ReplayError,
    describe,
    differences,
    find_rows,
    load_rows,
    spec_from_row,
)
from qlk_cosim.experiments.runs import RunSpec, SumoView, execute
from qlk_cosim.sim.episode import RunResult
from qlk_cosim.sim.gui_view import (
    GuiOptions,
    add_gui_arguments,
    check_gui_arguments,
)
from qlk_cosim.sim.trace import decision_lines

EXIT_DIFFERS = 1
EXIT_USAGE = 2


def add_replay_parser(sub: Any) -> None:
    """Register ``replay`` on the ``qlk-cosim`` subparsers object."""
    p = sub.add_parser(
        "replay",
        help="run rows of a runs CSV again and check them against it",
        description="Rebuild the run of each given row of RUNS (a sweep's, anytime's or "
        "belief's runs CSV) from its columns, run it again as the sweep did and compare "
        "its outcome columns with the file's (timing columns are not compared). Exit 0 "
        "if every row is reproduced, 1 if one differs, 2 on bad input. Run it from the "
        "folder the sweep ran in (the rows name their scenario files relative to it).",
    )
    p.add_argument("runs", help="a runs CSV (e.g. results/table2/runs.csv)")
    p.add_argument(
        "run_ids",
        nargs="*",
        metavar="RUN_ID",
        help="run ids to replay (a unique prefix of 4+ characters will do)",
    )
    p.add_argument(
        "--sample",
        type=int,
        default=None,
        metavar="N",
        help="replay N rows drawn at random from RUNS (with --planner: from its rows)",
    )
    p.add_argument(
        "--sample-seed", type=int, default=0, help="seed of the --sample draw (default 0)"
    )
    p.add_argument(
        "--planner",
        default=None,
        help="with --sample: draw only rows of these planner labels (comma-separated)",
    )
    p.add_argument("--trace", default=None, help="one row: write its per-step trace CSV here")
    p.add_argument("--plot", default=None, help="one row: save its picture here (e.g. out.png)")
    add_gui_arguments(p, "one row: watch it in sumo-gui (traci)")
    p.add_argument("-v", "--verbose", action="store_true", help="one row: print every decision")
    p.set_defaults(handler=replay_command)


def _err(msg: str) -> int:
    print(f"qlk-cosim: error: replay: {msg}", file=sys.stderr)
    return EXIT_USAGE


def _one_row_flags(args: argparse.Namespace) -> list[str]:
    flags = {
        "--trace": args.trace,
        "--plot": args.plot,
        "--gui": args.gui,
        "--screenshot": args.screenshot,
        "--verbose": args.verbose,
    }
    return [k for k, v in flags.items() if v]


def _check_outputs(args: argparse.Namespace) -> None:
    """ValueError naming a bad flag or an output that cannot be written (before any run)."""
    check_gui_arguments(args)
    if args.screenshot and not args.gui:
        raise ValueError("--screenshot needs --gui")
    check_distinct(
        {
            "RUNS": args.runs,
            "--trace": args.trace,
            "--plot": args.plot,
            "--screenshot": args.screenshot,
        }
    )
    for flag, path, kind in (
        ("--trace", args.trace, "trace"),
        ("--plot", args.plot, "image"),
        ("--screenshot", args.screenshot, "image"),
    ):
        if path:
            check_file(path, flag)
            check_kind(path, flag, (kind,))
    for flag, path in (("--plot", args.plot), ("--screenshot", args.screenshot)):
        if path and (bad := bad_image_path(path, flag)):
            raise ValueError(bad)


def _sample(args: argparse.Namespace, path: Path) -> list[str]:
    rows = load_rows(path)
    if args.planner:
        labels = {x.strip() for x in args.planner.split(",") if x.strip()}
        known = {r.get("planner", "") for r in rows}
        if unknown := sorted(labels - known):
            raise ReplayError(f"{path}: --planner: no rows of {unknown} (it has {sorted(known)})")
        rows = [r for r in rows if r.get("planner") in labels]
    ids = list(dict.fromkeys(r["run_id"] for r in rows))
    n = min(args.sample, len(ids))
    pick = np.random.default_rng(args.sample_seed).choice(len(ids), size=n, replace=False)
    return [ids[i] for i in sorted(pick)]


def replay_command(args: argparse.Namespace) -> int:
    path = Path(args.runs)
    if args.sample is not None and args.sample < 1:
        return _err(f"--sample must be >= 1, got {args.sample}")
    if args.planner and args.sample is None:
        return _err("--planner picks the rows of --sample; give --sample N")
    if not args.run_ids and args.sample is None:
        return _err("give the RUN_ID of a row (or several), or --sample N")
    try:
        wanted = list(args.run_ids) + (_sample(args, path) if args.sample is not None else [])
        rows = find_rows(path, wanted)
    except ReplayError as exc:
        return _err(str(exc))
    if len(rows) != 1 and (flags := _one_row_flags(args)):
        return _err(f"{', '.join(flags)}: for one row only; {len(rows)} rows given")
    try:
        _check_outputs(args)
        specs = [spec_from_row(row, path) for row in rows]
        for spec in specs:
            if not Path(spec.scenario_file).is_file():
                raise ReplayError(
                    f"{path}: run {spec.run_id}: scenario_file: {spec.scenario_file} not "
                    f"found from {Path.cwd()} (run replay from the folder the sweep ran in)"
                )
    except (ReplayError, ValueError) as exc:
        return _err(str(exc))
    differing = 0
    now = code_commit()
    for i, (row, spec) in enumerate(zip(rows, specs, strict=True), 1):
        lead = f"[{i}/{len(rows)}] " if len(rows) > 1 else ""
        print(f"{lead}replaying {describe(row)}")
        if not _replay_one(args, row, spec, now):
            differing += 1
    if len(rows) > 1:
        print(f"{len(rows) - differing} of {len(rows)} rows reproduced, {differing} differ")
    return EXIT_DIFFERS if differing else 0


def _notes(row: dict[str, str], spec: RunSpec, now: str) -> list[str]:
    notes = []
    if row.get("commit") and row["commit"] != now:
        notes.append(f"the code is at {now}, the row was made at {row['commit']}")
    if changed := changed_files(row.get("inputs", ""), inputs_digest(spec.scenario_file)):
        notes.append(f"scenario files changed since the row was made: {', '.join(changed)}")
    if spec.budget is not None and spec.budget.rollouts is None:
        notes.append("a wall-clock budget: the search depends on the machine's speed")
    return notes


def _replay_one(args: argparse.Namespace, row: dict[str, str], spec: RunSpec, now: str) -> bool:
    """Run ``spec`` again, print what it did and how it compares; True if reproduced."""
    for note in _notes(row, spec, now):
        print(f"  note: {note}")
    results: list[RunResult] = []
    traced = bool(args.trace or args.plot or args.verbose)
    view = SumoView(
        backend="traci" if args.gui else "libsumo",
        gui=args.gui,
        gui_options=GuiOptions(delay_ms=args.gui_delay, screenshot=args.screenshot),
    )
    new = execute(spec, (lambda s, r: results.append(r)) if traced else None, view)
    diff, unrecorded = differences(row, new)
    ttm = f"merge {new['time_to_merge']} s" if new.get("time_to_merge") != "" else "no merge"
    print(
        f"  now: {new.get('status')} {new.get('outcome') or ''} ({ttm}, min gap "
        f"{new.get('min_gap', '-')} m, {new.get('decisions', '-')} decisions, wall "
        f"{new.get('wall_time', '-')} s)" + (f": {new['error']}" if new.get("error") else "")
    )
    if results:
        _write_outputs(args, spec, results[0])
    if unrecorded:
        print(f"  not in the row (newer columns): {', '.join(unrecorded)}")
    if not diff:
        print("  same: every outcome column equals the row's")
        return True
    print(f"  DIFFERS in {len(diff)} column(s):")
    width = max(len(d.column) for d in diff)
    for d in diff:
        print(f"    {d.column:<{width}}  row {d.recorded!r}  replay {d.replayed!r}")
    return False


def _write_outputs(args: argparse.Namespace, spec: RunSpec, result: RunResult) -> None:
    label = "" if spec.budget is None else spec.budget.label()
    trace = result.trace_rows(budget=label)
    if args.verbose:
        for line in decision_lines(result.episode.trace):
            print(f"  {line}")
    if args.trace:
        write_rows(args.trace, list(trace))
        print(f"  trace: {args.trace}")
    if args.plot:
        from qlk_cosim.plots.episode import save_episode_plot, trace_from_rows

        print(f"  picture: {save_episode_plot(trace_from_rows(trace), args.plot)}")
