"""sumo-gui view of an episode: real-time playback, a viewport on the merge, a screenshot.

Only used with ``--gui`` (traci backend); nothing here changes what the episode does.
"""

from __future__ import annotations

import argparse
import math
import os
import socket
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from qlk_cosim.sim.scenario import Scenario

VIEW = "View #0"


@dataclass(frozen=True)
class GuiOptions:
    """delay_ms: sumo-gui's delay per 0.1 s step (100 = real time); zoom in percent;
    screenshot: image path written at the end of the episode (png, svg, ...)."""

    delay_ms: float = 100.0
    zoom: float = 600.0
    screenshot: Path | None = None


def add_gui_arguments(p: argparse.ArgumentParser, gui_help: str) -> None:
    """``--gui`` (help ``gui_help``), ``--gui-delay`` and ``--screenshot`` on ``p``."""
    p.add_argument("--gui", action="store_true", help=gui_help)
    p.add_argument(
        "--gui-delay",
        type=float,
        default=100.0,
        help="with --gui: ms per 0.1 s step (100 = real time, 0 = as fast as possible)",
    )
    p.add_argument(
        "--screenshot", default=None, help="with --gui: save the final view to this image"
    )


def check_gui_arguments(args: argparse.Namespace) -> None:
    """ValueError naming ``--gui-delay`` out of range or a ``--gui`` with no display."""
    if not 0 <= args.gui_delay < math.inf:
        raise ValueError(f"--gui-delay must be a finite number of ms >= 0, got {args.gui_delay}")
    if args.gui and gui_display_error():
        raise ValueError(f"--gui: {gui_display_error()}")


def gui_display_error(env: Mapping[str, str] | None = None) -> str:
    """Why sumo-gui cannot open a window here ('' if a display is set)."""
    env = os.environ if env is None else env
    if env.get("WAYLAND_DISPLAY"):
        return ""
    display = env.get("DISPLAY")
    if not display:
        return "no display (DISPLAY is not set); run the command under `xvfb-run -a`"
    if not x_display_reachable(display):
        return (
            f"cannot reach the X display DISPLAY={display} (no X server answers there); "
            "start one, set DISPLAY to a running one, or run the command under `xvfb-run -a`"
        )
    return ""


def x_display_reachable(display: str, timeout: float = 2.0) -> bool:
    """Whether an X server accepts a connection at ``display`` ([host]:N[.screen]): the
    local socket /tmp/.X11-unix/XN (or its abstract twin), else TCP port 6000 + N."""
    host, _, rest = display.rpartition(":")
    try:
        number = int(rest.split(".")[0])
    except ValueError:
        return False
    if host in ("", "unix") or host.startswith("/"):
        path = host if host.startswith("/") else f"/tmp/.X11-unix/X{number}"
        for address in (path, "\0" + path):
            with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as sock:
                sock.settimeout(timeout)
                try:
                    sock.connect(address)
                    return True
                except OSError:
                    continue
        if host:
            return False
        host = "localhost"
    try:
        with socket.create_connection((host, 6000 + number), timeout=timeout):
            return True
    except OSError:
        return False


def sumo_gui_args(opts: GuiOptions) -> list[str]:
    """Extra sumo-gui command-line options."""
    return ["--delay", str(opts.delay_ms)]


def frame_merge_area(conn: Any, scenario: Scenario, opts: GuiOptions) -> None:
    """Centre the view between the ego's start and the obstacles, zoomed in."""
    lane = scenario.lane_id(scenario.ego_lane)
    length = conn.lane.getLength(lane)
    x, y = conn.simulation.convert2D(scenario.edge_id, min(150.0, length / 2), 0)
    conn.gui.setOffset(VIEW, x, y)
    conn.gui.setZoom(VIEW, opts.zoom)


def take_screenshot(conn: Any, scenario: Scenario, opts: GuiOptions) -> None:
    """Centre on the ego (if still there) and save the view; sumo-gui writes it at the
    next rendered step, so one more step is simulated after the episode has ended."""
    if opts.screenshot is None:
        return
    path = Path(opts.screenshot).resolve()
    path.parent.mkdir(parents=True, exist_ok=True)
    if scenario.ego_id in conn.vehicle.getIDList():
        x, y = conn.vehicle.getPosition(scenario.ego_id)
        conn.gui.setOffset(VIEW, x, y)
    conn.gui.screenshot(VIEW, str(path))
    conn.simulationStep()
