"""One picture of an episode, drawn from its trace CSV alone (matplotlib, Agg).

The trace is what ``qlk-cosim run --trace`` writes (``RunResult.trace_rows``): one row
per SUMO step (0.1 s) with the ego's and every human's position (m, ego-lane frame)
and speed (m/s), the ego's lateral offset (m), the obstacle's rear, the action in
force, and on decision rows (``planner_time`` set) the planner's beliefs; plus the
episode's constant columns (scenario, planner, seed, yielding, outcome, time to
merge, start time, merge window, timeout distance, lane width).

Panels, sharing one time axis (s since the episode start): space-time diagram,
lateral offset with the merge window, speeds, belief P(k = 1) per human, the ego
action at each decision. The ego is always red; human ``i`` (in id order) always gets
the ``i``-th colour of ``HUMAN_COLOURS``.

A trace cut at a line boundary (its rows stop before the episode's end: a merge trace
whose last row comes before its time to merge) is drawn as far as it goes and titled as
cut ("trace ends at 2.1 s, cut before the merge at 5.5 s"), with no merge marker. A
collision or timeout trace carries no time of its end, so a cut there is not seen.
"""

from __future__ import annotations

import csv
import io
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from planner.grid import EgoAction

EGO_COLOUR = "tab:red"
HUMAN_COLOURS = (
    "tab:blue",
    "tab:green",
    "tab:purple",
    "tab:orange",
    "tab:brown",
    "tab:cyan",
    "tab:olive",
    "tab:pink",
    "tab:gray",
)
OBSTACLE_COLOUR = "black"
#: gid of the artist that marks the end of the episode, by outcome.
END_MARKER_GID = {"merge": "merge", "collision": "collision", "timeout": "timeout"}
#: gid of the marker at the last row of a cut trace.
CUT_MARKER_GID = "cut"
#: How far (s) the last row of a whole merge trace may come before its time to merge
#: (half a SUMO step: the times are rounded).
CUT_TOLERANCE = 0.05

STEP_COLUMNS = ("time", "ego_x", "ego_speed", "ego_lat", "action", "planner_time")
CONSTANT_COLUMNS = (
    "scenario",
    "planner",
    "seed",
    "yielding",
    "outcome",
    "time_to_merge",
    "start_time",
    "target_lat",
    "merge_tol",
)
_HUMAN_X = re.compile(r"^(?P<vid>.+)_x$")
_BELIEF_K1 = re.compile(r"^belief_(?P<vid>.+)_k1$")


class TraceError(ValueError):
    """A trace file cannot be drawn; the message names the file and the column."""


@dataclass(frozen=True)
class EpisodeTrace:
    """A trace read back: the per-step table and the episode's constants."""

    path: Path
    steps: pd.DataFrame
    meta: dict[str, Any]

    @property
    def humans(self) -> tuple[str, ...]:
        """Human ids, in natural order (h2 before h10)."""
        ids = []
        for col in self.steps.columns:
            m = _HUMAN_X.match(col)
            if m and col not in ("ego_x", "obstacle_rear_x") and f"{m['vid']}_speed" in self.steps:
                ids.append(m["vid"])
        return tuple(sorted(ids, key=_natural))

    @property
    def t(self) -> np.ndarray:
        """Time since the episode start (s) of every row."""
        return self.steps["time"].to_numpy(float) - float(self.meta["start_time"])

    @property
    def time_to_merge(self) -> float | None:
        v = self.meta["time_to_merge"]
        return None if _missing(v) else float(v)

    @property
    def end_time(self) -> float:
        """Time since the start (s) of the last row: the merge, collision or timeout
        (earlier when the trace is :attr:`cut`)."""
        return float(self.t[-1])

    @property
    def cut(self) -> bool:
        """The rows stop before the episode's end: the outcome is a merge and the last
        row comes before the time to merge (see the module doc)."""
        ttm = self.time_to_merge
        return (
            str(self.meta["outcome"]) == "merge"
            and ttm is not None
            and self.end_time < ttm - CUT_TOLERANCE
        )

    def cut_note(self) -> str:
        """ "trace ends at T s, cut before the merge at M s" ("" when not :attr:`cut`)."""
        if not self.cut:
            return ""
        merge = self.time_to_merge
        return f"trace ends at {self.end_time:.1f} s, cut before the merge at {merge:.1f} s"

    def decisions(self) -> pd.DataFrame:
        """The rows on which the planner decided (planner_time set)."""
        return self.steps[self.steps["planner_time"].notna()]


def _natural(s: str) -> tuple:
    return tuple(int(p) if p.isdigit() else p for p in re.split(r"(\d+)", s))


def _missing(v: Any) -> bool:
    return v is None or v == "" or (isinstance(v, float) and math.isnan(v))


def read_trace(path: str | Path) -> EpisodeTrace:
    """Read a trace CSV (raises TraceError naming the file and the missing column)."""
    p = Path(path)
    if not p.is_file():
        raise TraceError(f"{p}: file not found")
    try:
        _check_not_torn(p)
        df = pd.read_csv(p)
    except (
        pd.errors.ParserError,
        pd.errors.EmptyDataError,
        UnicodeDecodeError,
        csv.Error,
    ) as exc:
        raise TraceError(f"{p}: cannot read as CSV ({exc})") from exc
    except OSError as exc:
        raise TraceError(f"{p}: cannot read ({exc.strerror or exc})") from exc
    return _checked(df, p)


def _check_not_torn(p: Path) -> None:
    """TraceError if a row has another number of fields than the header (a trace cut
    mid-line by an interrupted write, or edited)."""
    with p.open(newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        header = next(reader, [])
        for row in reader:
            if row and len(row) != len(header):
                raise TraceError(
                    f"{p}: line {reader.line_num} has {len(row)} fields, the header "
                    f"{len(header)}: the trace is torn (cut mid-line by an interrupted "
                    "write?) or edited; write it again with `run --trace`"
                )


#: Columns a picture needs finite in every row (the ego and the episode's constants).
FINITE_COLUMNS = ("time", "ego_x", "ego_speed", "ego_lat", "start_time", "target_lat", "merge_tol")


def _check_finite(df: pd.DataFrame, p: Path) -> None:
    """TraceError naming column and line of a nan in FINITE_COLUMNS or an inf anywhere."""
    for col in df.columns:
        if not pd.api.types.is_numeric_dtype(df[col]) or pd.api.types.is_bool_dtype(df[col]):
            continue
        values = df[col].to_numpy(float)
        bad = np.isinf(values) | (np.isnan(values) if col in FINITE_COLUMNS else False)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise TraceError(
                f"{p}: column {col!r}, line {i + 2}: {values[i]} is not a finite number "
                "(a trace of `run --trace` holds none; was it edited?)"
            )


def trace_from_rows(rows: Sequence[Mapping[str, Any]], name: str = "<trace>") -> EpisodeTrace:
    """The trace of in-memory rows (``RunResult.trace_rows``), read as from its CSV."""
    buf = io.StringIO()
    fields: dict[str, None] = {}
    for r in rows:
        fields.update(dict.fromkeys(r))
    w = csv.DictWriter(buf, fieldnames=list(fields), restval="")
    w.writeheader()
    w.writerows(rows)
    buf.seek(0)
    try:
        df = pd.read_csv(buf)
    except pd.errors.EmptyDataError as exc:
        raise TraceError(f"{name}: no rows") from exc
    return _checked(df, Path(name))


def _checked(df: pd.DataFrame, p: Path) -> EpisodeTrace:
    if df.empty:
        raise TraceError(f"{p}: no rows")
    for col in (*STEP_COLUMNS, *CONSTANT_COLUMNS):
        if col not in df.columns:
            raise TraceError(
                f"{p}: column {col!r} missing (not a trace of `qlk-cosim run --trace`, "
                "or one written before traces carried the episode's constants)"
            )
    for col in ("time", "ego_x", "ego_speed", "ego_lat", "start_time", "target_lat", "merge_tol"):
        if not pd.api.types.is_numeric_dtype(df[col]):
            raise TraceError(f"{p}: column {col!r} must be numeric")
    _check_finite(df, p)
    meta = {col: df[col].iloc[0] for col in df.columns if df[col].nunique(dropna=False) == 1}
    for col in CONSTANT_COLUMNS:
        if col not in meta:
            raise TraceError(f"{p}: column {col!r} must hold one value in every row")
    df["action"] = df["action"].fillna("")
    return EpisodeTrace(path=p, steps=df, meta=meta)


def image_formats() -> tuple[str, ...]:
    """File suffixes (without the dot) the figure can be saved as."""
    return tuple(sorted(FigureCanvasAgg(Figure()).get_supported_filetypes()))


def human_colours(humans: tuple[str, ...]) -> dict[str, str]:
    """Colour of each human: by its index in natural id order."""
    return {h: HUMAN_COLOURS[i % len(HUMAN_COLOURS)] for i, h in enumerate(humans)}


def title(tr: EpisodeTrace) -> str:
    """Scenario, planner, seed, yielding, outcome and time to merge."""
    m = tr.meta
    yielding = "yes" if str(m["yielding"]).lower() == "true" else "no"
    ttm = tr.time_to_merge
    outcome = str(m["outcome"])
    if outcome == "collision":
        who = "" if _missing(m.get("collision_with")) else f" with {m['collision_with']}"
        kind = "" if _missing(m.get("collision_type")) else f" ({m['collision_type']})"
        end = f"collision{who}{kind} at {tr.end_time:.1f} s"
    elif outcome == "timeout":
        end = f"timeout at {tr.end_time:.1f} s"
    elif tr.cut:
        end = f"{outcome} ({tr.cut_note()})"
    else:
        end = f"{outcome}"
    merge = "-" if ttm is None else f"{ttm:.1f} s"
    budget = "" if _missing(m.get("budget")) else f", budget {m['budget']}"
    return (
        f"{m['scenario']} · planner {m['planner']}{budget} · seed {m['seed']} · "
        f"yielding {yielding}\noutcome: {end} · time to merge {merge}"
    )


def _end_marker(ax: Axes, tr: EpisodeTrace, y: float) -> None:
    """The merge (circle), collision (cross) or timeout (square) on the ego's line."""
    outcome = str(tr.meta["outcome"])
    x = tr.time_to_merge if outcome == "merge" else tr.end_time
    if x is None:
        return
    style = {"merge": ("o", "merge"), "collision": ("X", "collision"), "timeout": ("s", "timeout")}
    marker, label = style.get(outcome, ("D", outcome))
    ax.plot(
        [x],
        [y],
        marker=marker,
        markersize=11,
        linestyle="none",
        markerfacecolor="white" if outcome == "merge" else EGO_COLOUR,
        markeredgecolor=EGO_COLOUR,
        markeredgewidth=2,
        label=f"{label} at {x:.1f} s",
        gid=END_MARKER_GID.get(outcome, outcome),
        zorder=5,
    )


def _end_x(tr: EpisodeTrace) -> float | None:
    """Where the episode ends on the time axis (s): the merge, else the last row."""
    if str(tr.meta["outcome"]) == "merge" and not tr.cut:
        return tr.time_to_merge
    return tr.end_time


def _cut_marker(ax: Axes, tr: EpisodeTrace) -> None:
    """The last row of a cut trace (not the episode's end) on the ego's line."""
    ax.plot(
        [tr.end_time],
        [_ego_y_at(tr, "ego_x", tr.end_time)],
        marker="|",
        markersize=14,
        markeredgewidth=2,
        linestyle="none",
        color="gray",
        label=tr.cut_note(),
        gid=CUT_MARKER_GID,
        zorder=5,
    )


def _end_lines(axes: list[Axes], tr: EpisodeTrace) -> None:
    x = _end_x(tr)
    if x is None:
        return
    colour = "gray" if tr.cut else EGO_COLOUR
    for ax in axes:
        ax.axvline(x, color=colour, linestyle=":", linewidth=1, zorder=0)


def _ego_y_at(tr: EpisodeTrace, column: str, x: float) -> float:
    return float(np.interp(x, tr.t, tr.steps[column].to_numpy(float)))


def _space_time(ax: Axes, tr: EpisodeTrace, colours: dict[str, str]) -> None:
    t, s = tr.t, tr.steps
    for h in tr.humans:
        ax.plot(t, s[f"{h}_x"], color=colours[h], linewidth=1.5, label=h)
    ax.plot(t, s["ego_x"], color=EGO_COLOUR, linewidth=2.5, label="ego", gid="ego")
    if "obstacle_rear_x" in s and s["obstacle_rear_x"].notna().any():
        obs = s["obstacle_rear_x"].to_numpy(float)
        ax.plot(t, obs, color=OBSTACLE_COLOUR, linewidth=2, label="obstacle (rear)")
        td = tr.meta.get("timeout_distance")
        if td is not None and not _missing(td):
            ax.plot(
                t,
                obs - float(td),
                color=OBSTACLE_COLOUR,
                linewidth=1,
                linestyle="--",
                label=f"timeout line ({float(td):g} m before)",
            )
    x = _end_x(tr)
    if tr.cut:
        _cut_marker(ax, tr)
    elif x is not None:
        _end_marker(ax, tr, _ego_y_at(tr, "ego_x", x))
    ax.set_ylabel("position along the road (m)\n(front bumper, ego-lane frame)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    ax.grid(alpha=0.3)


def _lateral(ax: Axes, tr: EpisodeTrace) -> None:
    m = tr.meta
    centre, tol = float(m["target_lat"]), float(m["merge_tol"])
    ax.axhspan(
        centre - tol,
        centre + tol,
        color="tab:green",
        alpha=0.15,
        label=f"merge window ±{tol:g} m",
        gid="merge_window",
    )
    ax.axhline(
        centre,
        color="tab:green",
        linestyle="--",
        linewidth=1,
        label="target-lane centre",
        gid="target_centre",
    )
    ax.axhline(0.0, color="gray", linestyle="--", linewidth=1, label="ego-lane centre")
    width = m.get("lane_width")
    if width is not None and not _missing(width):
        ax.axhline(
            float(width) / 2, color="gray", linestyle="-", linewidth=0.8, label="lane boundary"
        )
    ax.plot(tr.t, tr.steps["ego_lat"], color=EGO_COLOUR, linewidth=2, label="ego")
    side = m.get("target_side")  # traces of roads with a target lane to the right say so
    toward = f"\n(toward the {side})" if isinstance(side, str) and side in ("left", "right") else ""
    ax.set_ylabel(f"ego lateral\noffset (m){toward}")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    ax.grid(alpha=0.3)


def _speeds(ax: Axes, tr: EpisodeTrace, colours: dict[str, str]) -> None:
    for h in tr.humans:
        ax.plot(tr.t, tr.steps[f"{h}_speed"], color=colours[h], linewidth=1.2, label=h)
    ax.plot(tr.t, tr.steps["ego_speed"], color=EGO_COLOUR, linewidth=2, label="ego")
    ax.set_ylabel("speed (m/s)")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)


def _beliefs(ax: Axes, tr: EpisodeTrace, colours: dict[str, str]) -> None:
    dec = tr.decisions()
    t = dec["time"].to_numpy(float) - float(tr.meta["start_time"])
    drawn = False
    for col in dec.columns:
        m = _BELIEF_K1.match(col)
        if not m:
            continue
        vid = m["vid"]
        p = dec[col].to_numpy(float)
        ax.plot(
            t,
            p,
            color=colours.get(vid, "gray"),
            marker="o",
            markersize=3,
            linewidth=1.2,
            label=vid,
        )
        drawn = True
    ax.axhline(0.5, color="gray", linestyle=":", linewidth=1)
    ax.set_ylim(-0.05, 1.05)
    ax.set_ylabel("belief\nP(k = 1)")
    if drawn:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    else:
        ax.text(
            0.5,
            0.5,
            f"planner {tr.meta['planner']} holds no beliefs",
            transform=ax.transAxes,
            ha="center",
            va="center",
            color="gray",
        )
    ax.grid(alpha=0.3)


def _actions(ax: Axes, tr: EpisodeTrace) -> None:
    names = [a.name for a in EgoAction]
    dec = tr.decisions()
    acts = dec["action"].astype(str).to_numpy()
    t = dec["time"].to_numpy(float) - float(tr.meta["start_time"])
    known = np.isin(acts, names)
    y = [names.index(a) for a in acts[known]]
    ax.scatter(t[known], y, color=EGO_COLOUR, marker="s", s=18, zorder=3)
    ax.set_yticks(range(len(names)), [n.lower().replace("_", " ") for n in names], fontsize=8)
    ax.set_ylim(-0.6, len(names) - 0.4)
    ax.set_ylabel("ego action")
    if not known.any():
        ax.text(
            0.5,
            0.5,
            f"no ego actions: planner {tr.meta['planner']} leaves the ego to SUMO",
            transform=ax.transAxes,
            ha="center",
            va="center",
            color="gray",
        )
    ax.grid(alpha=0.3, axis="x")


def plot_episode(trace: EpisodeTrace | str | Path) -> Figure:
    """The figure of one episode (see the module doc); not saved."""
    tr = trace if isinstance(trace, EpisodeTrace) else read_trace(trace)
    colours = human_colours(tr.humans)
    fig = Figure(figsize=(11, 12), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(5, 1, sharex=True, gridspec_kw={"height_ratios": [3.2, 1.5, 1.5, 1.3, 1.2]})
    space, lat, speed, belief, action = axes
    _space_time(space, tr, colours)
    _lateral(lat, tr)
    _speeds(speed, tr, colours)
    _beliefs(belief, tr, colours)
    _actions(action, tr)
    _end_lines([lat, speed, belief, action], tr)
    action.set_xlabel("time since the episode start (s)")
    action.set_xlim(0, max(tr.end_time, 1.0) + 0.5)
    fig.suptitle(title(tr), fontsize=11)
    return fig


def save_episode_plot(trace: EpisodeTrace | str | Path, out: str | Path) -> Path:
    """Draw the episode of ``trace`` and save it as an image (format from the suffix)."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    plot_episode(trace).savefig(out)
    return out
