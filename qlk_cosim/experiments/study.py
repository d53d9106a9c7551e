"""The ``sweep``, ``anytime``, ``belief`` and ``report`` subcommands of ``qlk-cosim``.

Each protocol command validates its YAML (exit 2 naming file and field on a bad
value), runs the missing runs in worker processes (appending to the runs CSV at once),
then writes its tables from the rows of this config. Exit codes: 0 done (even with
error rows: they are recorded), 1 the worker processes cannot start or the Dask cluster
cannot be reached, 2 bad input, 130 interrupted.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from qlk_cosim.experiments.executors import (
    FDS_PER_WORKER,
    NO_TLS_FILES,
    WORKERS_PER_CORE,
    ClusterError,
    DaskExecutor,
    TlsFiles,
    WithCache,
    max_local_workers,
    parse_scheduler,
)
from qlk_cosim.experiments.inputs import stale_inputs
from qlk_cosim.experiments.outputs import (
    OutputError,
    check_dir,
    check_file,
    check_kind,
)
from qlk_cosim.experiments.report import read_runs, write_report
from qlk_cosim.experiments.report.files import check_not_report_name, check_report_outputs
from qlk_cosim.experiments.report.rows import check_runs_rows
from qlk_cosim.experiments.runs import RunSpec, execute
from qlk_cosim.experiments.runsfile import read_rows
from qlk_cosim.experiments.supersede import CommitError, Stale, resolve, stale_since
from qlk_cosim.experiments.sweep import (
    RUN_TIMEOUT,
    Executor,
    Runner,
    SweepOutcome,
    WorkerStartError,
    run_specs,
)
from qlk_cosim.experiments.sweep_config import ConfigError, load_belief, load_sweep

EXIT_USAGE = 2
EXIT_INTERRUPTED = 130
EXIT_CLUSTER = 1
KEPT = "every run finished before is kept; fix it and run the same command again to resume"


def _err(msg: str) -> None:
    print(f"qlk-cosim: error: {msg}", file=sys.stderr)


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("config", help="YAML file (see configs/README.md)")
    p.add_argument(
        "--workers", type=int, default=None, help="worker processes (default: config, else cores)"
    )
    p.add_argument(
        "--out", default=None, help="output folder for runs CSV and tables (default: config out)"
    )
    p.add_argument(
        "--retry-errors",
        action="store_true",
        help="run again the runs recorded as errors (their error rows are kept in "
        "<runs file>.retried-<n>, so the runs file has one row per run)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--run-timeout",
        type=float,
        default=RUN_TIMEOUT,
        help=f"wall-clock limit per run (s, default {RUN_TIMEOUT:g}; 0 = none): "
        "a longer run is stopped and recorded as an error",
    )
    p.add_argument(
        "--planners",
        metavar="LABEL[,LABEL...]",
        default=None,
        help="run only these planner columns of the config (the same run ids; the tables "
        "still cover every column)",
    )
    p.add_argument(
        "--rerun-before",
        metavar="COMMIT",
        default=None,
        help="run again the rows of this config made by code older than COMMIT (their "
        "commit is not COMMIT or a descendant of it, or is unknown or +dirty); they are "
        "kept in <runs file>.superseded-<n>",
    )
    p.add_argument(
        "--rerun-changed",
        action="store_true",
        help="run again the rows of this config made from scenario files (.sumocfg, net, "
        "routes) that have changed since (without it such rows stop the sweep, exit 2); "
        "they are kept in <runs file>.superseded-<n>",
    )
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--scheduler",
        metavar="tcp://HOST:PORT",
        default=None,
        help="run on the Dask cluster of this scheduler (pip install .[cluster]; "
        "tls://HOST:PORT with --tls-ca-file, --tls-cert and --tls-key); this process alone "
        "writes the runs CSV; not with --workers (the cluster has its own)",
    )
    where.add_argument(
        "--cluster",
        choices=("local",),
        default=None,
        help="local: run on a Dask LocalCluster of --workers processes, one thread each, "
        "on 127.0.0.1 with TLS certificates of its own (no other client can connect); at "
        f"most {WORKERS_PER_CORE} workers per core and as many as the open-file limit "
        f"(ulimit -n) allows at {FDS_PER_WORKER} files each",
    )
    for flag, what in TLS_FLAGS.items():
        p.add_argument(
            flag,
            metavar="PEM",
            default=None,
            help=f"with --scheduler tls://...: {what} (as given to dask scheduler/worker)",
        )
    p.add_argument(
        "--qtable-cache",
        metavar="DIR",
        default=None,
        help="Q-table cache folder of this process and every worker (default: "
        "$QLK_QTABLE_CACHE, else .cache/qtables); on a cluster, one folder all workers share",
    )


def _plots_flag(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--plots",
        type=int,
        default=None,
        metavar="N",
        help="save the picture of the first N runs of each cell and of every run that "
        "collided or timed out in <out>/plots/ (default: the config's plots, else 0 = none)",
    )


def add_study_parsers(sub: Any) -> None:
    """Register the subcommands on the ``qlk-cosim`` subparsers object."""
    s = sub.add_parser(
        "sweep",
        help="run a lane-change sweep (Table II) from a YAML config and write table2.*",
        description="Run scenarios x planners x budgets x seeds (configs/table2.yaml is the "
        "paper's Table II protocol). Resumable: runs already in the runs CSV are skipped. "
        "Writes <out>/<runs_file> and <out>/table2.{csv,md,png}.",
    )
    _common(s)
    _plots_flag(s)
    s.set_defaults(handler=_sweep, report_kind="table2", loader=load_sweep)
    a = sub.add_parser(
        "anytime",
        help="run the anytime sweep (metrics against the budget) and write anytime.*",
        description="Like sweep, with a list of budgets; writes <out>/anytime.{csv,md,png}.",
    )
    _common(a)
    _plots_flag(a)
    a.set_defaults(handler=_sweep, report_kind="anytime", loader=load_sweep)
    b = sub.add_parser(
        "belief",
        help="run the belief-accuracy study (Table I) and write table1.*",
        description="ql-k driven humans of every k combination, lambda drawn per run; "
        "writes <out>/<runs_file> and <out>/table1.{csv,md}.",
    )
    _common(b)
    b.set_defaults(handler=_sweep, report_kind="table1", loader=load_belief)
    r = sub.add_parser(
        "report",
        help="rebuild the tables from a runs CSV",
        description="Rebuild Table II (lane-change runs), the anytime curve or Table I "
        "(belief runs) from every row of RUNS.csv.",
    )
    r.add_argument("runs", help="a runs CSV written by sweep, anytime or belief")
    r.add_argument("--out", default=None, help="output folder (default: the CSV's folder)")
    r.add_argument(
        "--kind",
        choices=("auto", "table2", "anytime", "table1"),
        default="auto",
        help="which table (auto: table1 for belief runs, else table2)",
    )
    r.add_argument(
        "--paired",
        metavar="COLUMN",
        default=None,
        help="Table II: compare every column's time to merge with COLUMN's on the seeds "
        "both merged, and again with timeouts counted as the episode limit (default: each "
        "X with its X-nosafety ablation, where there is one)",
    )
    r.set_defaults(handler=_report)


def warm_cache(specs: list[RunSpec]) -> None:
    """Build or load the Q tables of every scenario's grid once, before the workers start
    (no two workers build the same tables)."""
    from dataclasses import replace

    from planner.grid import GridConfig
    from planner.levelk import load_or_build
    from qlk_cosim.sim.geometry import grid_config_for

    grids: dict[GridConfig, None] = {}
    for s in specs:
        if s.registry_name.startswith("qlk"):
            grid = grid_config_for(s.resolve_scenario())
            if (w := dict(s.planner_kwargs).get("ego_margin_weight")) is not None:
                grid = replace(grid, ego_margin_weight=float(w))
            if (lc := dict(s.planner_kwargs).get("lane_change_speed")) is not None:
                grid = replace(grid, lane_change_speed=str(lc))
            grids[grid] = None
    for grid in grids:
        load_or_build(grid)


def _summary(o: SweepOutcome, runs: Path) -> str:
    old = f", {o.superseded} rows of older code kept in {o.superseded_to}" if o.superseded else ""
    if o.retried:
        old += f", {o.retried} error rows run again (kept in {o.retried_to})"
    return (
        f"{o.total} runs: {o.skipped} already done, {o.done} run now ({o.errors} errors, "
        f"{o.crashed} of them crashed workers){old}"
        f"; rows in {runs}"
    )


def only_planners(specs: list[RunSpec], labels: str, path: Path) -> list[RunSpec]:
    """The specs of the planner columns ``labels`` (comma-separated); ConfigError naming
    ``path`` for a label the config does not have."""
    want = [x.strip() for x in labels.split(",") if x.strip()]
    have = list(dict.fromkeys(s.label for s in specs))
    unknown = [x for x in want if x not in have]
    if unknown or not want:
        raise ConfigError(
            f"--planners: {', '.join(map(repr, unknown)) or 'no label'} not a planner of "
            f"{path} ({', '.join(have)})"
        )
    return [s for s in specs if s.label in want]


def _runner(specs: list[RunSpec], runs: Path, plots: int) -> Runner:
    """``execute``, or with ``plots`` > 0 a runner that also saves pictures."""
    if plots <= 0:
        return execute
    from qlk_cosim.experiments.sweep_pictures import EpisodePlots, first_per_cell, plots_folder

    folder = plots_folder(runs)
    print(
        f"pictures of the first {plots} runs per cell and of failed runs -> {folder}",
        file=sys.stderr,
    )
    return EpisodePlots(str(folder), first_per_cell(specs, plots))


def check_sweep_outputs(
    config: Path, runs: Path, out: Path, kind: str, plots: int, run_ids: Sequence[str] = ()
) -> None:
    """The runs file is writable and is a runs file (or new) not named like a report's
    file, the tables overwrite neither it nor a file of another kind, and with ``plots``
    > 0 the pictures' folder can be made and holds no file the pictures of ``run_ids``
    would overwrite that this sweep did not write; OutputError naming the field."""
    from qlk_cosim.experiments.sweep_pictures import foreign_picture, plots_folder

    what = f"{config}: runs_file"
    check_file(runs, what)
    check_kind(runs, what, ("runs file",))
    check_report_outputs(out, kind, {what: runs})
    check_not_report_name(runs, what)
    if plots > 0:
        folder = plots_folder(runs)
        check_dir(folder, "--plots: the pictures' folder")
        clash = foreign_picture(folder, run_ids, runs)
        if clash is not None:
            raise OutputError(
                f"--plots: {folder} already holds {clash[0].name}, which this sweep did not "
                f"write ({runs} has no run {clash[1]}); it would be overwritten: move it "
                "away or use another --out"
            )


#: The TLS flags of a ``tls://`` scheduler: what each file is.
TLS_FLAGS = {
    "--tls-ca-file": "the certificate authority's certificate",
    "--tls-cert": "this client's certificate",
    "--tls-key": "this client's private key",
}


def _tls_files(args: argparse.Namespace) -> TlsFiles | None:
    """The ``--tls-*`` files (None: none given, Dask's config then); ConfigError naming
    the flag when they do not fit ``--scheduler`` or cannot be read."""
    given = {f: getattr(args, f[2:].replace("-", "_")) for f in TLS_FLAGS}
    named = [f for f, v in given.items() if v is not None]
    if not named:
        return None
    if args.scheduler is None or not args.scheduler.startswith("tls://"):
        raise ConfigError(f"{named[0]}: only with --scheduler tls://HOST:PORT")
    missing = [f for f, v in given.items() if v is None]
    if missing:
        raise ConfigError(f"{', '.join(missing)}: needed with {', '.join(named)}")
    for flag, path in given.items():
        if not os.access(path, os.R_OK) or not Path(path).is_file():
            raise ConfigError(f"{flag}: {path}: not a readable file")
    return TlsFiles(given["--tls-ca-file"], given["--tls-cert"], given["--tls-key"])


def executor_for(args: argparse.Namespace, workers: int) -> Executor | None:
    """The Dask executor of ``--scheduler`` / ``--cluster local`` (None: the process pool).

    Raises ConfigError, naming the flag, when Dask is not installed, the scheduler's
    address or TLS files are wrong, ``--workers`` is given with ``--scheduler``, or a
    LocalCluster would have more workers than :func:`max_local_workers`."""
    tls = _tls_files(args)
    if args.scheduler is None and args.cluster is None:
        return None
    flag = "--scheduler" if args.scheduler else "--cluster"
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise ConfigError(
            f"{flag}: Dask distributed is not installed (pip install '.[cluster]')"
        ) from None
    if args.scheduler is None:
        most = max_local_workers()
        if workers > most:
            raise ConfigError(
                f"--workers {workers}: at most {most} with --cluster local here "
                f"({os.cpu_count()} cores x {WORKERS_PER_CORE}, and the open-file limit)"
            )
        return DaskExecutor(workers=workers)
    try:
        parse_scheduler(args.scheduler)
    except ValueError as exc:
        raise ConfigError(f"--scheduler: {exc}") from None
    if args.workers is not None:
        raise ConfigError(
            "--workers: not with --scheduler (the cluster's workers are its own: "
            "dask worker --nworkers N)"
        )
    executor = DaskExecutor(scheduler=args.scheduler, tls=tls)
    if args.scheduler.startswith("tls://") and tls is None and not executor.has_tls():
        raise ConfigError(f"--scheduler {args.scheduler}: {NO_TLS_FILES}")
    return executor


def _sweep(args: argparse.Namespace) -> int:
    try:
        cfg = args.loader(args.config)
        every = cfg.specs()
        specs = only_planners(every, args.planners, cfg.path) if args.planners else every
        stale: Stale | None = None
        if args.rerun_before:
            stale = stale_since(resolve(args.rerun_before), {s.run_id for s in specs})
    except (ConfigError, CommitError) as exc:
        _err(str(exc))
        return EXIT_USAGE
    if args.workers is not None and args.workers < 1:
        _err("--workers must be >= 1")
        return EXIT_USAGE
    plots = getattr(args, "plots", None)
    if plots is not None and plots < 0:
        _err(f"--plots must be >= 0, got {plots}")
        return EXIT_USAGE
    plots = int(getattr(cfg, "plots", 0) if plots is None else plots)
    if not math.isfinite(args.run_timeout) or args.run_timeout < 0:
        _err(f"--run-timeout must be a number of seconds >= 0, got {args.run_timeout}")
        return EXIT_USAGE
    out = Path(args.out) if args.out else cfg.out
    runs = out / cfg.runs_file
    workers = args.workers or cfg.workers
    try:
        check_dir(out, "--out" if args.out else f"{cfg.path}: out")
        check_sweep_outputs(cfg.path, runs, out, args.report_kind, plots, [s.run_id for s in specs])
        if args.qtable_cache:
            check_dir(args.qtable_cache, "--qtable-cache")
    except OutputError as exc:
        _err(str(exc))
        return EXIT_USAGE
    stale = stale_inputs(
        {s.run_id: s.scenario_file for s in specs},
        args.rerun_changed,
        runs,
        stale,
        loaded={s.scenario_file: s.scenario for s in specs if s.scenario is not None},
    )
    runner = _runner(specs, runs, plots)
    try:
        executor = executor_for(args, workers)
    except ConfigError as exc:
        _err(str(exc))
        return EXIT_USAGE
    if args.qtable_cache:
        from planner.levelk import CACHE_ENV

        cache = str(Path(args.qtable_cache).resolve())
        os.environ[CACHE_ENV] = cache  # this process and the workers it starts
        runner = WithCache(runner, cache)  # workers of a remote cluster
    where = f"Dask at {args.scheduler}" if args.scheduler else f"{workers} workers"
    where += " (Dask LocalCluster)" if args.cluster else ""
    print(f"{cfg.path}: {len(specs)} runs, {where} -> {runs}", file=sys.stderr)
    if isinstance(executor, DaskExecutor):
        try:
            executor.check()  # a scheduler that is not there or not Dask: before any work
        except ClusterError as exc:
            _err(str(exc))
            return EXIT_CLUSTER
    if args.scheduler is None:  # on a cluster each machine's workers build (one per cache)
        warm_cache(specs)
    try:
        outcome = run_specs(
            specs,
            runs,
            workers,
            retry_errors=args.retry_errors,
            progress=not args.no_progress,
            desc=cfg.name,
            runner=runner,
            run_timeout=args.run_timeout or None,
            stale=stale,
            executor=executor,
        )
    except ValueError as exc:
        _err(str(exc))
        return EXIT_USAGE
    except OSError as exc:
        _err(f"cannot write {exc.filename or runs}: {exc.strerror or exc}; {KEPT}")
        return EXIT_USAGE
    except (ClusterError, WorkerStartError) as exc:
        _err(f"{exc}; {KEPT}")
        return EXIT_CLUSTER
    print(_summary(outcome, runs), file=sys.stderr)
    if outcome.interrupted:
        _err("interrupted; finished runs are kept, run the same command again to resume")
        return EXIT_INTERRUPTED
    ids = {s.run_id for s in every}
    rows = [r for r in read_runs(runs) if r["run_id"] in ids]
    try:
        paths = write_report(rows, out, args.report_kind)
    except OSError as exc:
        _err(f"cannot write the tables to {out}: {exc.strerror or exc}; the runs are in {runs}")
        return EXIT_USAGE
    for path in paths:
        print(f"wrote {path}", file=sys.stderr)
    return 0


def _report(args: argparse.Namespace) -> int:
    path = Path(args.runs)
    if not path.is_file():
        _err(f"{path}: file not found")
        return EXIT_USAGE
    out = Path(args.out) if args.out else path.parent
    try:
        check_dir(out, "--out")
        check_report_outputs(out, args.kind, {"runs CSV": path})
        check_runs_rows(path, read_rows(path))
        rows = read_runs(path)
        paths = write_report(rows, out, args.kind, args.paired)
    except OutputError as exc:
        _err(str(exc))
        return EXIT_USAGE
    except (ValueError, KeyError) as exc:
        msg = str(exc)
        _err(msg if msg.startswith(f"{path}:") else f"{path}: {msg}")
        return EXIT_USAGE
    except OSError as exc:
        _err(f"cannot write the tables to {out}: {exc.strerror or exc}")
        return EXIT_USAGE
    for p in paths:
        print(f"wrote {p}", file=sys.stderr)
    return 0
