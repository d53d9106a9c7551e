"""Table I: belief accuracy per number of opponents, budget and planner, with its
per-k-combination, per-type, per-human and calibration tables."""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from qlk_cosim.experiments import belief_accuracy as bs
from qlk_cosim.experiments.records import write_rows
from qlk_cosim.experiments.report.files import TABLE1
from qlk_cosim.experiments.report.fmt import fmt_rate, md_table, num, provenance, section
from qlk_cosim.experiments.report.lane_change import planner_speed
from qlk_cosim.experiments.report.rows import (
    PLANNER_TITLES,
    Row,
    budget_key,
    budget_label,
    distinct,
    planner_rank,
    python_engine_note,
    scenario_key,
    scenario_labels,
)
from qlk_cosim.experiments.stats import Estimate, wilson

READ_POINT = (
    "Accuracy is read once per run, at the end of the episode (merge, collision or "
    "timeout), from the ego's belief after its last decision: a human's belief is "
    "accurate if it gives P(k = true k) > 0.5 (the uniform prior, 0.5, is not). "
    "'opponents' counts the humans the planner took as opponents (the paper's rule: the "
    "nearest human ahead and the nearest behind, in the 40 m window) at "
    f"{bs.OPPONENT_DECISIONS} or more decisions, the paper's definition of the case; "
    "'every human' counts every human of the scenario, opponent or not ('-': the runs "
    "CSV predates the opponent count). The "
    "average over k combinations equals the pooled share because every combination has "
    "the same number of runs. 'observed' is the mean number of the human's actions the "
    "ego observed (the human was in the planner's window at two consecutive decisions); "
    "'opponent' the share of beliefs whose human was an opponent, 'runs all opponents' "
    "the share of runs in which every human was one; 'moved' the mean "
    "|P(true k) − 0.5|. The Wilson interval treats beliefs as independent."
)


@dataclass(frozen=True)
class BeliefCell:
    accuracy: Estimate
    mean_p_true: float
    mean_observed: float
    share_observed: float
    mean_moved: float
    #: Over the opponents only (None where the runs CSV has no opponent count).
    opponents: Estimate | None = None
    share_opponent: float = math.nan
    #: Share of the runs in which every human was an opponent (nan as ``opponents``).
    runs_all_opponents: float = math.nan


def belief_cell(rows: Sequence[Row]) -> BeliefCell:
    items = bs.beliefs(rows)
    n = len(items)
    if n == 0:
        return BeliefCell(wilson(0, 0), math.nan, math.nan, math.nan, math.nan)
    counted = bs.counts_opponents(items)
    opps = bs.opponents(items)
    ok = [r for r in rows if r.get("status") == "ok" and r.get("kind") == "belief"]
    all_opp = sum(all(b.is_opponent for b in bs.beliefs([r])) for r in ok)
    return BeliefCell(
        accuracy=bs.accuracy(items),
        mean_p_true=sum(b.p_true for b in items) / n,
        mean_observed=sum(b.observed for b in items) / n,
        share_observed=sum(b.observed > 0 for b in items) / n,
        mean_moved=sum(abs(b.p_true - 0.5) for b in items) / n,
        opponents=bs.accuracy(opps) if counted else None,
        share_opponent=len(opps) / n if counted else math.nan,
        runs_all_opponents=all_opp / len(ok) if counted else math.nan,
    )


def _budget_cell(r: Row) -> str:
    """A row's budget per decision for Table I's budget column: the rollout count, or
    the seconds of wall clock of a ``--seconds`` run."""
    if r.get("budget_rollouts"):
        return r["budget_rollouts"]
    return budget_label(r)


def _opponents_title(n: tuple[int, str], names: dict[int, str]) -> str:
    """'One', 'Two', ... plus the scenario name when two scenarios share the count."""
    return names.get(n[0], str(n[0])) + (f" ({n[1]})" if n[1] else "")


def _fmt_opponents(c: BeliefCell) -> str:
    return "-" if c.opponents is None else fmt_rate(c.opponents)


def write_table1(rows: Sequence[Row], out: str | Path, stem: str = TABLE1.stem) -> list[Path]:
    """Table I (belief accuracy): ``stem``.csv (per k combination), ``stem``.md,
    ``stem``_types.csv (per planner and true (k, lambda), ``belief_type_rows``) and
    ``stem``_humans.csv (per planner, scenario and human, ``belief_human_rows``) and, where
    every human is of level 1 or 2, ``stem``_calibration.csv (``belief_calibration_rows``)."""
    rows = [r for r in rows if r.get("kind") == "belief"]
    if not rows:
        raise ValueError("no belief runs in the CSV")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    groups: dict[tuple[tuple[int, str], str, str], list[Row]] = defaultdict(list)
    budget_of: dict[str, tuple[float, float]] = {}
    labels = scenario_labels(rows)
    for r in rows:
        groups[(labels[scenario_key(r)], _budget_cell(r), r["planner"])].append(r)
        budget_of[_budget_cell(r)] = budget_key(r)
    opps = sorted({g[0] for g in groups})
    ts = sorted({g[1] for g in groups}, key=lambda t: budget_of[t])
    planners = sorted({g[2] for g in groups}, key=planner_rank)
    detail: list[dict[str, Any]] = []
    for (n, t, p), rs in sorted(
        groups.items(), key=lambda kv: (kv[0][0], budget_of[kv[0][1]], planner_rank(kv[0][2]))
    ):
        combos = sorted({r["human_k"] for r in rs})
        for combo in [*combos, "all"]:
            sub = rs if combo == "all" else [r for r in rs if r["human_k"] == combo]
            c = belief_cell(sub)
            o = c.opponents
            detail.append(
                {
                    "opponents": n[0] if not n[1] else f"{n[0]} ({n[1]})",
                    "budget": t,
                    "planner": p,
                    "true_k": combo,
                    "runs": sum(r["status"] == "ok" for r in sub),
                    "errors": sum(r["status"] != "ok" for r in sub),
                    "opponent_beliefs": "" if o is None else o.n,
                    "accuracy_opponents": "" if o is None else num(o.value),
                    "accuracy_opponents_lo": "" if o is None else num(o.lo),
                    "accuracy_opponents_hi": "" if o is None else num(o.hi),
                    "beliefs": c.accuracy.n,
                    "accuracy": num(c.accuracy.value),
                    "accuracy_lo": num(c.accuracy.lo),
                    "accuracy_hi": num(c.accuracy.hi),
                    "mean_p_true_k": num(c.mean_p_true),
                    "mean_observed": num(c.mean_observed, 2),
                    "share_observed": num(c.share_observed),
                    "share_opponent": num(c.share_opponent),
                    "share_runs_all_opponents": num(c.runs_all_opponents),
                    "mean_moved": num(c.mean_moved),
                }
            )
    paths = [TABLE1.path(out, "csv", stem), TABLE1.path(out, "md", stem)]
    write_rows(paths[0], detail)
    names = {1: "One", 2: "Two"}
    main_rows = []
    for n in opps:
        for i, t in enumerate(ts):
            cells = [belief_cell(groups.get((n, t, p), [])) for p in planners]
            main_rows.append(
                [_opponents_title(n, names) if i == 0 else "", t]
                + [x for c in cells for x in (_fmt_opponents(c), fmt_rate(c.accuracy))]
            )
    header = ["# Opponents", "rollouts per decision"]
    header += [
        f"{PLANNER_TITLES.get(p, p)}, {part}"
        for p in planners
        for part in ("opponents", "every human")
    ]
    lines = ["# Table I: belief accuracy", ""] + md_table(header, main_rows)
    lines += ["", READ_POINT, "", "## Per k combination", ""]
    drows = [
        [
            str(d["opponents"]),
            d["budget"],
            d["planner"],
            d["true_k"].replace(";", ","),
            d["accuracy_opponents"] or "-",
            str(d["opponent_beliefs"]) or "-",
            d["accuracy"],
            d["mean_p_true_k"],
            d["mean_observed"],
            d["share_observed"],
            d["share_opponent"] or "-",
            d["share_runs_all_opponents"] or "-",
            d["mean_moved"],
            str(d["beliefs"]),
        ]
        for d in detail
    ]
    dheader = ["opp.", "rollouts", "planner", "true k", "accuracy (opponents)", "opponents"]
    dheader += ["accuracy (every human)", "mean P(true k)", "observed", "share observed"]
    dheader += ["share opponent", "runs all opponents", "moved", "beliefs"]
    lines += md_table(dheader, drows)
    type_rows = belief_type_rows(rows)
    human_rows = belief_human_rows(rows)
    paths += [TABLE1.path(out, "types", stem), TABLE1.path(out, "humans", stem)]
    write_rows(paths[2], type_rows)
    write_rows(paths[3], human_rows)
    lines += ["", *belief_type_markdown(type_rows), "", *belief_human_markdown(human_rows)]
    calibration_rows = belief_calibration_rows(rows)
    if calibration_rows:
        paths.append(TABLE1.path(out, "calibration", stem))
        write_rows(paths[4], calibration_rows)
        lines += ["", *belief_calibration_markdown(calibration_rows)]
    lines += ["", budgets_line(rows)]
    lines += ["", *provenance(distinct(rows, "commit"), distinct(rows, "host")), ""]
    paths[1].write_text("\n".join(lines))
    return paths


def budgets_line(rows: Sequence[Row]) -> str:
    """Each budget per decision with the planner's measured seconds per decision in its
    runs, and what a rollout count's T stood for (``python_engine_note``)."""
    by_label: dict[str, list[Row]] = defaultdict(list)
    for r in rows:
        by_label[budget_label(r)].append(r)
    parts = []
    for label in sorted(by_label, key=lambda b: budget_key(by_label[b][0])):
        _, per_decision = planner_speed(by_label[label])
        took = "" if math.isnan(per_decision) else f" ({per_decision:.3g} s per decision)"
        parts.append(label + took)
    line = f"Budgets per decision, with the planner's measured time: {'; '.join(parts)}."
    note = python_engine_note(rows)
    return line + (f" {note}" if note else "")


def belief_type_rows(rows: Sequence[Row]) -> list[dict[str, str]]:
    """Per planner, pooled over opponents and budgets: every belief ('all'), then each
    true (k, lambda); the accuracy, the share that stayed put (``belief_stats``) and the
    accuracy of the beliefs that stayed put and of those that moved."""
    out = []
    groups = bs.group_by(bs.beliefs(rows), lambda b: b.planner)
    for planner in sorted(groups, key=planner_rank):
        items = groups[planner]
        kinds = sorted(
            {(b.k, b.lam) for b in items}, key=lambda t: (t[0], math.inf if t[1] is None else t[1])
        )
        for key in [None, *kinds]:
            sub = items if key is None else [b for b in items if (b.k, b.lam) == key]
            acc = bs.accuracy(sub)
            sp = bs.stay_put(sub)
            out.append(
                {
                    "planner": planner,
                    "true_k": "all" if key is None else str(key[0]),
                    "lambda": "all" if key is None else "" if key[1] is None else f"{key[1]:g}",
                    "beliefs": str(len(sub)),
                    "accuracy": num(acc.value),
                    "share_stayed": num(sp.share_stayed),
                    "accuracy_stayed": num(sp.accuracy_stayed.value),
                    "accuracy_moved": num(sp.accuracy_moved.value),
                }
            )
    return out


def belief_human_rows(rows: Sequence[Row]) -> list[dict[str, str]]:
    """Per planner, scenario and human id (pooled over k, lambda and budgets): accuracy
    and the share of beliefs that stayed put. Where a human starts decides whether the
    ego can influence it at all, which no search changes."""
    groups = bs.group_by(bs.beliefs(rows), lambda b: (b.planner, b.scenario, b.vid))
    out = []
    for key in sorted(groups, key=lambda t: (planner_rank(t[0]), t[1], t[2])):
        sub = groups[key]
        acc = bs.accuracy(sub)
        counted = bs.counts_opponents(sub)
        out.append(
            {
                "planner": key[0],
                "scenario": key[1],
                "human": key[2],
                "beliefs": str(len(sub)),
                "accuracy": num(acc.value),
                "accuracy_lo": num(acc.lo),
                "accuracy_hi": num(acc.hi),
                "share_stayed": num(bs.stay_put(sub).share_stayed),
                "share_opponent": num(len(bs.opponents(sub)) / len(sub)) if counted else "",
            }
        )
    return out


def belief_calibration_rows(rows: Sequence[Row]) -> list[dict[str, str]]:
    """Per planner and bin of the final P(k = 1) (``belief_stats.calibration``, pooled over
    opponents and budgets): the mean P(k = 1) and the share of level-1 humans with its
    Wilson interval. Empty unless every human is of level 1 or 2."""
    items = bs.beliefs(rows)
    if not items or any(b.k not in bs.TWO_LEVELS for b in items):
        return []
    groups = bs.group_by(items, lambda b: b.planner)
    return [
        {
            "planner": planner,
            "p_k1_lo": f"{c.lo:g}",
            "p_k1_hi": f"{c.hi:g}",
            "beliefs": str(c.beliefs),
            "mean_p_k1": num(c.mean_p1),
            "share_k1": num(c.share_k1.value),
            "share_k1_lo": num(c.share_k1.lo),
            "share_k1_hi": num(c.share_k1.hi),
        }
        for planner in sorted(groups, key=planner_rank)
        for c in bs.calibration(groups[planner])
    ]


def belief_calibration_markdown(calibration_rows: Sequence[dict[str, str]]) -> list[str]:
    """The '## Calibration' section of Table I from ``belief_calibration_rows``."""
    lines = section(
        "Calibration of the beliefs",
        "Pooled over opponents and budgets: the beliefs binned by their final P(k = 1), "
        "against the share of them whose human truly was level 1 (95% Wilson interval). "
        "Where the two agree the beliefs are calibrated: a belief that ends near 0.5 "
        "had too little evidence, not evidence read the wrong way.",
    )
    header = ["planner", "P(k = 1)", "beliefs", "mean P(k = 1)", "share level 1"]
    top = f"{bs.CALIBRATION_EDGES[-1]:g}"
    body = [
        [d["planner"], f"[{d['p_k1_lo']}, {d['p_k1_hi']}" + ("]" if d["p_k1_hi"] == top else ")")]
        + [d["beliefs"], d["mean_p_k1"] or "-"]
        + [f"{d['share_k1']} [{d['share_k1_lo']}, {d['share_k1_hi']}]" if d["share_k1"] else "-"]
        for d in calibration_rows
    ]
    return lines + md_table(header, body)


def belief_type_markdown(type_rows: Sequence[dict[str, str]]) -> list[str]:
    """The '## Beliefs that stayed put' section of Table I from ``belief_type_rows``."""
    lines = section(
        "Beliefs that stayed put, and the true (k, λ) behind the misses",
        f"Pooled over opponents and budgets. A belief stayed put if it ended within "
        f"{bs.STAY_PUT:g} of the prior (|P(true k) − 0.5| < {bs.STAY_PUT:g}): the human "
        "acted only where the levels' policies agree, so its 'accuracy' says only which "
        "way a small drift went. Accuracy as above; '-' where a part is empty or the runs "
        "CSV gives no λ.",
    )
    header = ["planner", "true k", "λ", "beliefs", "accuracy", "stayed put"]
    header += ["accuracy (stayed)", "accuracy (moved)"]
    body = [
        [d["planner"], d["true_k"], d["lambda"], d["beliefs"], d["accuracy"]]
        + [d["share_stayed"], d["accuracy_stayed"], d["accuracy_moved"]]
        for d in type_rows
    ]
    return lines + md_table(header, [[c or "-" for c in r] for r in body])


def belief_human_markdown(human_rows: Sequence[dict[str, str]]) -> list[str]:
    """The '## Per human' section of Table I from ``belief_human_rows``."""
    lines = section(
        "Per human of each scenario",
        "Pooled over k, λ and budgets: each human's accuracy (95% Wilson interval) and the "
        "share of its beliefs that stayed put, and of those whose human was an opponent "
        "('-': not in the runs CSV). A human that starts beside or just behind the standing "
        "ego can pass it before the ego signals; its belief then cannot move, whoever drives.",
    )
    header = ["planner", "scenario", "human", "beliefs", "accuracy", "stayed put", "opponent"]
    body = [
        [d["planner"], d["scenario"] or "-", d["human"] or "-", d["beliefs"]]
        + [f"{d['accuracy']} [{d['accuracy_lo']}, {d['accuracy_hi']}]", d["share_stayed"]]
        + [d.get("share_opponent") or "-"]
        for d in human_rows
    ]
    return lines + md_table(header, body)
