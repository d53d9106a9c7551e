"""The planner's grid built from a scenario: one source of truth for the road geometry.

Lane width, vehicle sizes, the speed cap and the ego's speed steps come from the
scenario's network and route files; everything else (cell, window, dt, rewards, lateral
unit and speed) from ``base``. On the 3.5 m paper road the result equals ``GridConfig()``,
so its cached Q tables and results stay comparable; another road (or ego) gets its own
tables.
"""

from __future__ import annotations

import math
from dataclasses import replace

from planner.grid import GridConfig
from qlk_cosim.sim.scenario import Scenario, ScenarioError


def _speed_step(base: int, rate: float, dt: float, v_max: int) -> int:
    """``base`` m/s per decision, lowered to what ``rate`` m/s^2 reaches in ``dt`` s
    (rounded down) and to ``v_max``; at least 1."""
    return max(1, min(base, math.floor(rate * dt + 1e-9), v_max))


def grid_config_for(scenario: Scenario, base: GridConfig | None = None) -> GridConfig:
    """``base`` with the scenario's geometry.

    - ``lane_width``: the network's lane width (m);
    - ``car_width``: the ego's width (m), so the body enters the target lane at
      ``lane_width/2 - car_width/2`` of offset;
    - ``car_length``: the longest of the ego and the humans (m; the grid has one car
      length, the longest keeps its overlap test conservative);
    - ``v_max``: base.v_max, lowered to the speed limit and the ego's maxSpeed (whole
      m/s, rounded down); ``v_des`` is capped at it;
    - ``ego_accel_step`` / ``ego_brake_step``: base's, lowered to what the ego vType's
      accel / decel reach in one decision period (whole m/s, rounded down, at least 1,
      at most v_max), so the grid's ego is no more capable than the car.

    Raises ScenarioError naming the network or route file if the grid cannot hold it.
    """
    base = base or GridConfig()
    length = max([scenario.ego_length, *(h.length for h in scenario.humans)])
    v_cap = math.floor(min(scenario.speed_limit, scenario.ego_max_speed) + 1e-9)
    v_max = min(base.v_max, v_cap)
    if v_max < 1:
        raise ScenarioError(
            f"{scenario.net_file.name}: speed: the limit {scenario.speed_limit:g} m/s "
            f"(ego maxSpeed {scenario.ego_max_speed:g} m/s) leaves the grid no speed >= 1 m/s"
        )
    if not base.nudge < scenario.lane_width / 2 - scenario.ego_width / 2:
        raise ScenarioError(
            f"{scenario.net_file.name}: lane width: {scenario.lane_width:g} m lanes leave no "
            f"room for the {base.nudge:g} m nudge of a {scenario.ego_width:g} m wide ego"
        )
    return replace(
        base,
        lane_width=scenario.lane_width,
        car_width=scenario.ego_width,
        car_length=length,
        v_max=v_max,
        v_des=min(base.v_des, v_max),
        ego_accel_step=_speed_step(base.ego_accel_step, scenario.ego_accel, base.dt, v_max),
        ego_brake_step=_speed_step(base.ego_brake_step, scenario.ego_decel, base.dt, v_max),
    )
