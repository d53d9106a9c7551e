"""Sensible ranges of every planner option (``--set``, a sweep config's kwargs): a value
beyond them is refused (exit 2), not run for hours (the budgets' own: ``planner.budget``).

The bounds are wide (far past any value the experiments use) but finite: e.g. a cv-mpc
``horizon`` of 100 takes ~150 times as long per decision as the default 8, and 1e8
would never finish. Ranges are inclusive, in the option's unit.
"""

from __future__ import annotations

import math
from typing import Any

#: option -> (low, high, unit); options absent here are bools, strings or checked by
#: their planner's own config.
OPTION_BOUNDS: dict[str, tuple[float, float, str]] = {
    "horizon": (1, 20, "steps"),
    "gamma": (0.0, 1.0, ""),
    "c_uct": (0.0, 1000.0, ""),
    "likelihood_floor": (0.0, 1.0, ""),
    "delta": (0.0, 1.0, ""),
    "lagrangian": (0.0, 1000.0, ""),
    "k_max": (1, 4, "levels"),
    "lambdas": (1e-3, 100.0, ""),
    "obs_sigma": (1e-3, 10.0, "m/s"),
    "collision_margin": (0.0, 5.0, "m"),
    "ego_margin_weight": (0.0, 1000.0, "per step"),
    "rss_human_brake": (0.5, 10.0, "m/s^2"),
    "rss_follower_gap": (0.0, 20.0, "m"),
    "rss_follower_headway": (0.0, 5.0, "s"),
    "controller_kp": (0.1, 100.0, "m/s^2 per m/s"),
    "rss_min_closing": (0.0, 60.0, "m/s"),
    "gap_forecast": (0, 200, "periods"),
    "courtesy": (0.0, 100.0, "periods per m/s^2"),
    "courtesy_free": (0.0, 10.0, "m/s^2"),
    "courtesy_headway": (0.0, 10.0, "s"),
    "courtesy_accel": (0.0, 10.0, "m/s^2"),
    "time_gap": (0.0, 10.0, "s"),
    "standstill_gap": (0.0, 50.0, "m"),
    "after_steps": (0, 8, "steps"),
    "stop_distance": (0, 200, "m"),
    "v_ref": (0, 55.55, "m/s"),
    "wait_weight": (0.0, 1e6, ""),
    "speed_weight": (0.0, 1e6, ""),
    "effort_weight": (0.0, 1e6, ""),
    "deficit_weight": (0.0, 1e6, ""),
    "stop_weight": (0.0, 1e6, ""),
    "cruise": (0, 8, "m/s"),
    "rear_gap": (0, 200, "m"),
    "front_gap": (0, 200, "m"),
    "brake_distance": (0, 200, "m"),
    "max_speed": (0.1, 55.55, "m/s"),
    "heading_max": (0.01, math.pi / 2, "rad"),
}
#: Per-planner overrides of OPTION_BOUNDS: the MPCs enumerate plans over the horizon.
PLANNER_BOUNDS: dict[tuple[str, str], tuple[float, float, str]] = {
    ("cv-mpc", "horizon"): (4, 12, "steps"),
    ("nnmpc", "horizon"): (4, 8, "steps"),
}
#: Longest ``lambdas`` list (the belief grid grows with it).
MAX_LAMBDAS = 20


def bound_error(planner: str, key: str, value: Any) -> str:
    """Why ``value`` of option ``key`` is out of its range ('' if it is in, or has none);
    ``value`` has passed the type check."""
    bounds = PLANNER_BOUNDS.get((planner, key), OPTION_BOUNDS.get(key))
    if bounds is None or value is None or isinstance(value, bool | str):
        return ""
    lo, hi, unit = bounds
    values = list(value) if isinstance(value, list | tuple) else [value]
    if isinstance(value, list | tuple) and len(values) > MAX_LAMBDAS:
        return f"at most {MAX_LAMBDAS} values, got {len(values)}"
    for v in values:
        if not lo <= v <= hi:
            u = f" {unit}" if unit else ""
            return f"must be in {lo:g}..{hi:g}{u}, got {v!r}"
    return ""
