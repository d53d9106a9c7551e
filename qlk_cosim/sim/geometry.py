"""The planner's grid built from a scenario: one source of truth for the road geometry.

Lane width, vehicle sizes, the speeds and the ego's speed steps come from the scenario's
network and route files; the rewards, the lateral unit and speed and the decision period
from ``base``. The grid scales with the road's speeds: its speed unit (and with it the
cell, ``speed_unit * dt``) is the smallest whole multiple of ``base.speed_unit`` for
which the pair space fits in :data:`MAX_PAIR_STATES` states with a top speed between
the stream's and the road's (at most :data:`MAX_SPEED_STEPS` steps; the highest that
fits); its window holds :data:`WINDOW_HEADWAY` s of headway at the stream's top speed,
and its obstacle distance reaches far enough to stop from the top speed before the fail
line. On the paper's road (limit 13.89 m/s, humans at 3-6 m/s) that is the paper's
1 m / 1 m/s / 1 s grid with its 40 m window and a top speed of 11 m/s; another road (or
ego) gets its own tables.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator
from dataclasses import replace

from planner.grid import GridConfig
from planner.pairspace import PairSpace
from qlk_cosim.sim.scenario import Scenario, ScenarioError

#: Most speed steps (v_max) the grid holds before it coarsens its speed unit.
MAX_SPEED_STEPS = 13
#: Most pair states per two-player table: bounds the Q tables' memory and the value
#: iteration's time (the paper's road at 13 m/s has 2.04 M).
MAX_PAIR_STATES = 2_100_000
#: Most bytes one Q table may take (the ego's: 5 float32 per pair state).
MAX_TABLE_BYTES = 256 * 2**20
#: Headway (s) the window covers ahead and behind at the stream's top speed: the paper's
#: 40 m window is 2.5 s at the fastest of its streams (8 m/s).
WINDOW_HEADWAY = 2.5
#: Fewest speed steps a coarser speed unit may leave the top speed (the paper's speed unit
#: is always tried).
MIN_SPEED_STEPS = 4


def _speed_step(base_mps: float, rate: float, dt: float, unit: float, v_max: int) -> int:
    """Speed steps per decision: ``base_mps`` m/s, lowered to what ``rate`` m/s^2 reaches in
    ``dt`` s, in steps of ``unit`` m/s (rounded down), at most ``v_max``; at least 1."""
    return max(1, min(math.floor(min(base_mps, rate * dt) / unit + 1e-9), v_max))


def stream_speed(scenario: Scenario) -> float:
    """The stream's top speed (m/s): the humans' highest drawn target speed (0 if none)."""
    return max((h.target_speed_max for h in scenario.humans), default=0.0)


def desired_speed(scenario: Scenario) -> float | None:
    """The level-k humans' desired speed (m/s): the mean middle of the humans' target
    speed ranges (None if there are no humans)."""
    if not scenario.humans:
        return None
    mids = [(h.target_speed_min + h.target_speed_max) / 2 for h in scenario.humans]
    return sum(mids) / len(mids)


#: Bytes per pair state of the largest Q table (the ego's: 5 float32).
_TABLE_BYTES_PER_STATE = 5 * 4


def table_bytes(cfg: GridConfig) -> int:
    """Bytes of the largest Q table on ``cfg`` (the ego's: 5 float32 per pair state)."""
    return PairSpace.build(cfg).size * _TABLE_BYTES_PER_STATE


def stop_cells(v: int, brake: int) -> int:
    """Cells the grid's ego covers braking ``brake`` steps per period from ``v`` steps to
    rest (semi-implicit Euler: (v - b) + (v - 2b) + ... > 0)."""
    return sum(range(v - brake, 0, -brake))


def _sized(base: GridConfig, scenario: Scenario, unit: float, v_max: int) -> GridConfig:
    """``base`` with the scenario's speeds on a grid of speed unit ``unit`` (m/s) and top
    speed ``v_max`` steps; d_max long enough to stop from it before the fail line."""
    cell = unit * base.dt
    window = max(base.half_window, WINDOW_HEADWAY * stream_speed(scenario))
    want = desired_speed(scenario)
    v_des = base.v_des if want is None else math.floor(want / unit + 0.5)
    base_unit = base.speed_unit
    accel = _speed_step(base.ego_accel_step * base_unit, scenario.ego_accel, base.dt, unit, v_max)
    brake = _speed_step(base.ego_brake_step * base_unit, scenario.ego_decel, base.dt, unit, v_max)
    fail = math.ceil(base.d_fail / cell - 1e-9)
    return replace(
        base,
        speed_unit=unit,
        cell=cell,
        half_window=math.ceil(window / cell - 1e-9) * cell,
        v_max=v_max,
        v_des=min(v_des, v_max),
        d_max=max(base.d_max, stop_cells(v_max, brake) + fail),
        ego_accel_step=accel,
        ego_brake_step=brake,
    )


def _candidates(base: GridConfig, scenario: Scenario, unit: float) -> Iterator[GridConfig]:
    """Grids of speed unit ``unit`` from the road's top speed down to the stream's (whole
    steps, at most :data:`MAX_SPEED_STEPS`)."""
    v_top = max(min(scenario.speed_limit, scenario.ego_max_speed), stream_speed(scenario))
    top = max(1, min(math.floor(v_top / unit + 1e-9), MAX_SPEED_STEPS))
    low = max(1, min(top, math.floor(stream_speed(scenario) / unit + 1e-9)))
    for v_max in range(top, low - 1, -1):
        yield _sized(base, scenario, unit, v_max)


def grid_config_for(scenario: Scenario, base: GridConfig | None = None) -> GridConfig:
    """``base`` with the scenario's geometry and speeds.

    - ``lane_width``: the network's lane width (m); ``car_width``: the ego's width (m), so
      the body enters the target lane at ``lane_width/2 - car_width/2`` of offset;
      ``car_length``: the longest of the ego and the humans (m; the grid has one car
      length, the longest keeps its overlap test conservative);
    - ``speed_unit`` and ``cell``: see the module docstring;
    - ``v_max``: the higher of the ego's top speed (the lower of the speed limit and its
      maxSpeed) and the stream's (:func:`stream_speed`), in whole speed steps (rounded
      down); ``v_des``: the humans' :func:`desired_speed` in steps (base's if none);
    - ``half_window``: base's, or :data:`WINDOW_HEADWAY` s at the stream's top speed if
      longer, in whole cells;
    - ``ego_accel_step`` / ``ego_brake_step``: base's (m/s), lowered to what the ego
      vType's accel / decel reach in one decision period, in steps (rounded down, at
      least 1, at most v_max), so the grid's ego is no more capable than the car.

    Raises ScenarioError naming the network or route file if the grid cannot hold it: no
    speed step, no room for the nudge, or no speed unit (leaving at least
    :data:`MIN_SPEED_STEPS` steps) that keeps the pair space within
    :data:`MAX_PAIR_STATES` states and a Q table within :data:`MAX_TABLE_BYTES`.
    """
    base = base or GridConfig()
    length = max([scenario.ego_length, *(h.length for h in scenario.humans)])
    v_cap = min(scenario.speed_limit, scenario.ego_max_speed)
    if v_cap < base.speed_unit:
        raise ScenarioError(
            f"{scenario.net_file.name}: speed: the limit {scenario.speed_limit:g} m/s "
            f"(ego maxSpeed {scenario.ego_max_speed:g} m/s) leaves the grid no speed "
            f">= {base.speed_unit:g} m/s"
        )
    if not base.nudge < scenario.lane_width / 2 - scenario.ego_width / 2:
        raise ScenarioError(
            f"{scenario.net_file.name}: lane width: {scenario.lane_width:g} m lanes leave no "
            f"room for the {base.nudge:g} m nudge of a {scenario.ego_width:g} m wide ego"
        )
    shaped = replace(
        base, lane_width=scenario.lane_width, car_width=scenario.ego_width, car_length=length
    )
    sizes = []
    for n in itertools.count(1):
        unit = base.speed_unit * n
        tried = list(_candidates(shaped, scenario, unit))
        if n > 1 and tried[0].v_max < MIN_SPEED_STEPS:
            break
        for cfg in tried:
            states = PairSpace.build(cfg).size
            if states <= MAX_PAIR_STATES and states * _TABLE_BYTES_PER_STATE <= MAX_TABLE_BYTES:
                return cfg
        sizes.append(f"{unit:g} m/s: {states:,} states at {cfg.mps(cfg.v_max):g} m/s")
    routes = ", ".join(p.name for p in scenario.route_files)
    raise ScenarioError(
        f"{routes}: grid: no speed unit keeps the planner's grid within {MAX_PAIR_STATES:,} "
        f"pair states and {MAX_TABLE_BYTES // 2**20} MB per Q table at a top speed of "
        f"{max(v_cap, stream_speed(scenario)):g} m/s and a window of "
        f"{max(base.half_window, WINDOW_HEADWAY * stream_speed(scenario)):g} m "
        f"({'; '.join(sizes)}); lower the speeds or the window"
    )
