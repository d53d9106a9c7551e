"""``qlk-cosim nnmpc-data | nnmpc-train | nnmpc-eval``: the NNMPC predictor's data,
training (needs the ``nnmpc`` extra: torch) and held-out evaluation table."""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path
from typing import Any

import numpy as np

from qlk_cosim.experiments.provenance import code_commit

EXIT_USAGE = 2
#: Episodes with episode % HOLDOUT_MOD == HOLDOUT_MOD - 1 are held out of training.
HOLDOUT_MOD = 5


def add_parsers(sub: Any) -> None:
    d = sub.add_parser("nnmpc-data", help="generate NNMPC training data (tuning seeds)")
    d.add_argument("--out", required=True, help="CSV to write")
    d.add_argument("--seeds", required=True, help="e.g. 1000-1599 or 1000,1001 (>= 1000)")
    d.add_argument("--scenarios", nargs="*", default=None, help="default: all of sumo_scenarios/")
    d.add_argument("--run-on", type=float, default=8.0, help="s simulated after a merge")
    d.set_defaults(handler=_data)
    t = sub.add_parser("nnmpc-train", help="train the NNMPC predictor (needs torch)")
    t.add_argument("--data", required=True, help="CSV written by nnmpc-data")
    t.add_argument("--out", required=True, help="weights .npz to write")
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--epochs", type=int, default=80)
    t.add_argument("--hidden", type=int, default=32)
    t.set_defaults(handler=_train)
    e = sub.add_parser("nnmpc-eval", help="ADE/FDE of the predictor vs constant velocity")
    e.add_argument("--data", required=True, help="CSV written by nnmpc-data")
    e.add_argument("--weights", default=None, help="weights .npz (default: the committed)")
    e.add_argument("--out", required=True, help="table stem: writes <out>.md and <out>.csv")
    e.set_defaults(handler=_eval)


def _fail(cmd: str, msg: str) -> int:
    print(f"qlk-cosim: error: {cmd}: {msg}", file=sys.stderr)
    return EXIT_USAGE


def _data(args: argparse.Namespace) -> int:
    from qlk_cosim.nnmpc.data import DataConfig, generate, parse_seeds
    from qlk_cosim.sim.scenario import ScenarioError

    try:
        seeds = parse_seeds(args.seeds)
    except ValueError:
        return _fail("nnmpc-data", f"--seeds: not a seed list: {args.seeds!r}")
    if not seeds or args.run_on < 0:
        return _fail("nnmpc-data", "--seeds must name a seed and --run-on must be >= 0")
    try:
        n = generate(args.out, seeds, args.scenarios, DataConfig(run_on=args.run_on))
    except (ValueError, ScenarioError, OSError) as exc:
        return _fail("nnmpc-data", str(exc))
    print(f"{args.out}: {n} rows, {len(seeds)} episodes")
    return 0


def _split(path: str) -> tuple[Any, Any]:
    from qlk_cosim.nnmpc.data import samples

    s = samples(path)
    held = s.episode % HOLDOUT_MOD == HOLDOUT_MOD - 1
    return s.subset(~held), s.subset(held)


def _commit() -> str:
    return code_commit() or "unknown"


def _train(args: argparse.Namespace) -> int:
    from planner.grid import GridConfig
    from planner.nnmpc.train import TrainConfig, train

    try:
        cfg = TrainConfig(hidden=args.hidden, epochs=args.epochs, seed=args.seed)
        tr, _held = _split(args.data)
    except (ValueError, OSError) as exc:
        return _fail("nnmpc-train", str(exc))
    try:
        weights, losses = train(tr.history, tr.plan, tr.future, tr.mask, GridConfig(), cfg)
    except ImportError:
        return _fail("nnmpc-train", "needs torch: pip install -e '.[nnmpc]'")
    weights.save(
        args.out,
        command=f"qlk-cosim nnmpc-train --data {args.data} --out {args.out} --seed {args.seed} "
        f"--epochs {args.epochs} --hidden {args.hidden}",
        data=f"{Path(args.data).name}: {len(tr)} training windows (held out: episode % "
        f"{HOLDOUT_MOD} == {HOLDOUT_MOD - 1})",
        config=repr(cfg),
        commit=_commit(),
        final_loss=f"{losses[-1]:.4f}",
    )
    print(f"{args.out}: {len(tr)} windows, {cfg.epochs} epochs, final loss {losses[-1]:.3f} m^2")
    return 0


def prediction_table(held: Any, predicted: np.ndarray) -> list[dict[str, Any]]:
    """ADE/FDE (m) of the RNN and of constant velocity on full-horizon windows, by
    human type and ego manoeuvre (and all)."""
    from planner.grid import GridConfig
    from planner.nnmpc.features import constant_velocity

    full = held.mask.all(axis=1)
    cv = constant_velocity(held.history, GridConfig())
    rows = []
    groups = [("yielding", True), ("aggressive", False)]
    for name, y in [*groups, ("all", None)]:
        for m in ("crosses", "signals", "neither", "all"):
            k = full & ((held.yielding == y) if y is not None else True)
            k = k & ((held.manoeuvre == m) if m != "all" else True)
            if not k.any():
                continue
            e1 = np.abs(predicted[k] - held.future[k])
            e0 = np.abs(cv[k] - held.future[k])
            rows.append(
                {
                    "humans": name,
                    "ego": m,
                    "windows": int(k.sum()),
                    "rnn_ade": round(float(e1.mean()), 3),
                    "rnn_fde": round(float(e1[:, -1].mean()), 3),
                    "cv_ade": round(float(e0.mean()), 3),
                    "cv_fde": round(float(e0[:, -1].mean()), 3),
                }
            )
    return rows


def _eval(args: argparse.Namespace) -> int:
    from planner.grid import GridConfig
    from planner.nnmpc.gru import DEFAULT_WEIGHTS, GruPredictor, load_weights, weights_meta

    try:
        w = load_weights(args.weights or DEFAULT_WEIGHTS)
        _tr, held = _split(args.data)
    except (ValueError, OSError) as exc:
        return _fail("nnmpc-eval", str(exc))
    pred = GruPredictor(w, GridConfig()).displacements(held.history, held.plan)
    rows = prediction_table(held, pred)
    out = Path(args.out)
    with open(out.with_suffix(".csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    path = Path(args.weights or DEFAULT_WEIGHTS)
    meta = weights_meta(path)
    lines = [
        "# NNMPC predictor vs constant velocity (held-out episodes)",
        "",
        f"Data: `{args.data}`, episodes with episode % {HOLDOUT_MOD} == {HOLDOUT_MOD - 1} "
        "(not trained on), windows with the full 8 s future observed. Weights: "
        f"`{path.name}` ({meta.get('config', '?')}, commit {meta.get('commit', '?')}). "
        "ADE: mean |error| (m) of a driver's position over the 8 decision instants "
        "(1..8 s); FDE: at 8 s. Ego *crosses*: its body enters the target lane within the "
        "window (6 s history + 8 s future); *signals*: it nudges (0.5 m) but does not cross.",
        "",
        "| humans | ego | windows | RNN ADE | RNN FDE | CV ADE | CV FDE |",
        "|---|---|---|---|---|---|---|",
    ]
    lines += [
        f"| {r['humans']} | {r['ego']} | {r['windows']} | {r['rnn_ade']:.2f} | "
        f"{r['rnn_fde']:.2f} | {r['cv_ade']:.2f} | {r['cv_fde']:.2f} |"
        for r in rows
    ]
    out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0
