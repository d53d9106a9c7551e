"""The reports' pictures: Table II's bars, its time split and the anytime curve (PNG,
without a timestamp, so the same rows give the same bytes)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

from qlk_cosim.experiments.report.lane_change import METRICS, PHASE_COLUMNS, PHASE_TITLES, Table
from qlk_cosim.experiments.report.rows import Row, planner_columns


def plot_bars(t: Table, path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(METRICS), figsize=(4.2 * len(METRICS), 3.6))
    width = 0.8 / max(1, len(t.columns))
    for ax, (key, name) in zip(axes, METRICS, strict=True):
        for j, c in enumerate(t.columns):
            es = [t.cells[(s, c)].metric(key) for s in t.scenarios]
            scale = 1.0 if key == "time_to_merge_s" else 100.0
            vals = [0.0 if math.isnan(e.value) else scale * e.value for e in es]
            err = [  # >= 0: a rounding error must not make matplotlib refuse the bars
                [0.0 if math.isnan(e.lo) else max(0.0, scale * (e.value - e.lo)) for e in es],
                [0.0 if math.isnan(e.hi) else max(0.0, scale * (e.hi - e.value)) for e in es],
            ]
            xs = [i + (j - (len(t.columns) - 1) / 2) * width for i in range(len(t.scenarios))]
            ax.bar(xs, vals, width, yerr=err, capsize=3, label=c)
        ax.set_xticks(range(len(t.scenarios)), t.scenarios, fontsize=8)
        ax.set_ylabel(name if key == "time_to_merge_s" else f"{name} (%)")
        ax.set_title(name)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"{title} (95% CI)")
    fig.tight_layout()
    fig.savefig(path, dpi=120, metadata={"Software": None})
    plt.close(fig)


def plot_time_split(t: Table, path: Path) -> None:
    """'Where the time goes' as a picture: per scenario, one stacked bar per planner
    column (mean s of the merged runs in each phase; columns without a split are left
    out)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(t.scenarios)
    fig, axes = plt.subplots(1, n, figsize=(4.6 * n, 0.45 * len(t.columns) + 2.0), squeeze=False)
    for ax, s in zip(axes[0], t.scenarios, strict=True):
        cols = [c for c in t.columns if t.cells[(s, c)].phases is not None]
        left = [0.0] * len(cols)
        for k, name in zip(PHASE_COLUMNS, PHASE_TITLES, strict=True):
            widths = [t.cells[(s, c)].phases[k] for c in cols]  # type: ignore[index]
            ax.barh(range(len(cols)), widths, left=left, label=name)
            left = [a + b for a, b in zip(left, widths, strict=True)]
        ax.set_yticks(range(len(cols)), cols, fontsize=8)
        ax.invert_yaxis()
        ax.set_xlabel("mean time until the merge (s)")
        ax.set_title(s, fontsize=10)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8)
    fig.suptitle("Where the time goes (merged runs)")
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    fig.savefig(path, dpi=120, metadata={"Software": None})
    plt.close(fig)


def plot_curve(t: Table, rows: Sequence[Row], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = planner_columns(rows)
    xs = []
    for c in t.columns:
        r = cols[c][0]
        x = r.get("budget_t") or r.get("budget_seconds") or r.get("budget_rollouts") or "nan"
        xs.append(float(x))
    unit = (
        "the Python engine's T (s) of the rollout count"
        if any(r.get("budget_t") for r in rows)
        else ""
    )
    fig, axes = plt.subplots(1, len(METRICS), figsize=(4.2 * len(METRICS), 3.6))
    for ax, (key, name) in zip(axes, METRICS, strict=True):
        scale = 1.0 if key == "time_to_merge_s" else 100.0
        for s in t.scenarios:
            es = [t.cells[(s, c)].metric(key) for c in t.columns]
            ys = [scale * e.value for e in es]
            err = [  # >= 0: a rounding error must not make matplotlib refuse the bars
                [0.0 if math.isnan(e.lo) else max(0.0, scale * (e.value - e.lo)) for e in es],
                [0.0 if math.isnan(e.hi) else max(0.0, scale * (e.hi - e.value)) for e in es],
            ]
            ax.errorbar(xs, ys, yerr=err, marker="o", capsize=3, label=s)
        ax.set_xscale("log")
        ax.set_xlabel(unit or "budget")
        ax.set_ylabel(name if key == "time_to_merge_s" else f"{name} (%)")
        ax.set_title(name)
    axes[0].legend(fontsize=7)
    fig.suptitle("Anytime curve (95% CI)")
    fig.tight_layout()
    fig.savefig(path, dpi=120, metadata={"Software": None})
    plt.close(fig)
