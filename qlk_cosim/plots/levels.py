"""The picture of where levels 1 and 2 disagree (``qlk-cosim levels``).

One panel per typical (ego speed, human speed): total variation between the level-1 and
level-2 quantal policies (``planner.level_map``) over the human's relative position (m)
x the ego's lateral offset (m), obstacle far ahead; the merge band is outlined.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from planner.level_map import BAND_REL, BandSummary, tv_map
from planner.levelk import QTables

#: (ego speed, human speed) in m/s of the panels.
PANEL_SPEEDS = ((1, 3), (2, 4), (3, 5), (1, 5), (2, 2), (4, 4))


def save_levels_plot(
    tables: QTables, out: str | Path, summary: BandSummary, lam: float = 3.0
) -> Path:
    """Draw the TV maps of ``tables`` to ``out``; returns the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    cfg = tables.cfg
    sp = tables.space
    d = cfg.d_max
    lat_m = np.asarray(sp.lats) * cfg.lat_unit
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5), sharex=True, sharey=True)
    im = None
    for ax, (ve, hv) in zip(axes.flat, PANEL_SPEEDS, strict=True):
        m = tv_map(tables, ve, hv, d, lam)
        im = ax.pcolormesh(
            np.arange(-sp.window, sp.window + 1),
            lat_m,
            m,
            vmin=0.0,
            vmax=1.0,
            cmap="magma",
            shading="nearest",
        )
        y0 = cfg.nudge_units * cfg.lat_unit - cfg.lat_unit / 2
        y1 = cfg.merge_units * cfg.lat_unit - cfg.lat_unit / 2
        ax.add_patch(
            Rectangle(
                (BAND_REL[0] - 0.5, y0),
                BAND_REL[1] - BAND_REL[0] + 1,
                y1 - y0,
                fill=False,
                edgecolor="cyan",
                linewidth=1.2,
            )
        )
        ax.set_title(f"ego {ve} m/s, human {hv} m/s", fontsize=10)
    for ax in axes[-1]:
        ax.set_xlabel("human front relative to ego front (m)")
    for ax in axes[:, 0]:
        ax.set_ylabel("ego offset (m)")
    assert im is not None  # PANEL_SPEEDS is not empty
    fig.colorbar(im, ax=axes, label="TV(level 1, level 2)")
    fig.suptitle(
        f"Where level-1 and level-2 humans differ (quantal, lambda = {lam:g}; obstacle {d} m "
        f"ahead). Merge band (cyan, all its speeds and distances): mean TV "
        f"{summary.mean_tv:.3f}, signal-only {summary.signal_mean_tv:.3f}",
        fontsize=10,
    )
    out = Path(out)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
