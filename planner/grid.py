"""The 40 m two-lane grid model: configuration, state, actions and the step function.

Frame: longitudinal positions are the *front bumper* in integer cells of ``cell`` m
relative to the ego's front bumper at the current root, so the ego is at 0; speeds are
integer steps of ``speed_unit`` m/s, and a cell is the distance one speed step covers in
one decision period (``cell = speed_unit * dt``), so positions stay whole cells. The
paper's grid is 1 m, 1 m/s, 1 s; a faster road gets coarser steps
(:func:`qlk_cosim.sim.geometry.grid_config_for`). Lengths in the config are in metres;
the ``*_cells`` properties give them in cells.
Lane 0 is the ego lane, lane 1 the target lane. The ego's lateral offset from the
ego-lane centre is counted in units of ``lat_unit`` (0.5 m): 0 = centred, 1 = nudged,
``merge_units`` (6) and more = merged (within ``merge_tol`` of the target-lane centre).
Between the nudge and merged the ego crosses; it can abort back to the nudge while its
body is still in its own lane (:func:`lateral_target`).

Dynamics per decision period ``dt`` (semi-implicit Euler, so positions stay integer):
``v' = clip(v + a, 0, v_max)``, ``x' = x + v'`` (cells). A car moves sideways only while it
moves forward: the ego's lateral speed is ``min(lat_speed, v' tan(heading_max))``, so a
standing ego does not move sideways and a lane change from a crawl takes longer; the
lateral offset after a step is that motion rounded to whole ``lat_unit`` s. Within the
step, positions are interpolated linearly in time and the lateral offset moves at that
speed; collisions are checked analytically over the whole step, so no vehicle can
tunnel through another between two grid instants.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field, replace
from enum import IntEnum
from functools import cached_property
from typing import Any, NamedTuple

from planner.fields import check_fields
from planner.rss import SafetyConfig, rear_need, rss_gap


class EgoAction(IntEnum):
    """Ego actions: speed up / down (``GridConfig.ego_dv``, m/s per step), keep, nudge 0.5 m
    toward the target lane, lane change."""

    ACCEL = 0
    DECEL = 1
    KEEP = 2
    INDICATE = 3
    LANE_CHANGE = 4


class HumanAction(IntEnum):
    """Human actions: speed ±1 m/s or keep."""

    ACCEL = 0
    DECEL = 1
    KEEP = 2


EGO_ACTIONS: tuple[EgoAction, ...] = tuple(EgoAction)
HUMAN_ACTIONS: tuple[HumanAction, ...] = tuple(HumanAction)
#: GridConfig.cells_to_merge where the ego cannot merge.
UNREACHABLE = 1 << 30

#: GridConfig.lane_change_speed values: keep the speed over a LANE_CHANGE step; speed a
#: slower ego up toward the stream's, in its search, its controller and the humans' model
#: of it; or in its search and controller only (the humans' model, the Q tables, as keep).
LANE_CHANGE_SPEEDS: tuple[str, ...] = ("keep", "match", "match-search")
#: Speed change (m/s per step) of each human action index (the ego's: GridConfig.ego_dv).
HUMAN_DV: tuple[int, ...] = (1, -1, 0)


@dataclass(frozen=True)
class GridConfig:
    """Geometry, dynamics and rewards of the grid game (units: m, m/s, s)."""

    half_window: float = 20.0
    # Cell length (m) = speed_unit * dt; speed_unit (m/s) is one speed step. v_max, v_des
    # and the ego's and humans' speed changes are in speed steps, positions and d_max in
    # cells; every other length is in metres.
    cell: float = 1.0
    v_max: int = 11
    dt: float = 1.0
    speed_unit: float = 1.0
    car_length: float = 5.0
    lane_width: float = 3.5
    car_width: float = 1.8
    lat_unit: float = 0.5
    nudge: float = 0.5
    lat_speed: float = 2.5
    # The ego's speed change (m/s per decision) of ACCEL and DECEL (issue 25); the humans'
    # is 1 m/s (the paper's model). The paper scenarios' ego vType reaches 3 m/s up and
    # 5 m/s down in a 1 s period; the scenario's grid (qlk_cosim.sim.geometry.
    # grid_config_for) lowers both to what its ego vType reaches. 2 m/s down, not 3 or 1:
    # tuned on seeds 1000-1019 (results/tuning/ego/): with 1 the ego timed out in 2-4 of
    # 120 runs (long waits at the nudge), with 3 it hesitated at the nudge.
    ego_accel_step: int = 3
    ego_brake_step: int = 2
    # Heading limit (rad): lateral speed <= v * tan(heading_max); 0.35 rad ~ 20 deg, a
    # brisk low-speed lane change (a car cannot slide sideways at standstill).
    heading_max: float = 0.35
    merge_tol: float = 0.5
    # Safety margin (m): two bodies in one lane closer than this, bumper to bumper, count
    # as a collision (issue 9). Positions are rounded to 1 m cells and speeds to 1 m/s,
    # so a grid gap of 0 m (exact bumper contact, allowed by the open overlap test) was a
    # contact in SUMO; 0 restores the old test.
    collision_margin: float = 1.0
    d_fail: float = 10.0
    d_max: int = 35
    # Human desired speed (speed steps; a scenario's grid takes it from its humans'
    # target speeds, grid_config_for) and headway (safe gap = v * headway_time +
    # standstill_gap): 1.5 s, so a level-1 human makes room for a cut-in up to ~15 m
    # behind (issue 8; chosen with the direction check on tuning seeds,
    # results/history/README.md). v_max 11 and d_max 35: the paper road's grid (its top
    # speed lowered from the 13.89 m/s limit until the pair space fits, the obstacle
    # distance long enough to stop from it; qlk_cosim.sim.geometry).
    v_des: int = 5
    headway_time: float = 1.5
    standstill_gap: float = 2.0
    # Rewards.
    ego_step_reward: float = -1.0
    ego_collision_reward: float = -20.0
    ego_fail_reward: float = -10.0
    # Level-k models only (value iteration, not the MCTS reward): the ego's cost (per
    # step, times the human's headway shortfall 0..1) of being in the target lane ahead
    # of a human closer than the human's safe gap, so a level-1 ego does not cut in
    # just ahead of a human that will not brake (the human's view of a careful ego).
    ego_margin_weight: float = 10.0
    # The ego's speed over a LANE_CHANGE step: "keep" (the speed it signalled at) or
    # "match" (an ego slower than the target lane's stream speeds up toward it by up to
    # ego_accel_step, as a driver does who moves into a faster lane; the stream is the
    # root's in a search, the human's in the level-k pair game, v_des where unknown), or
    # "match-search" (so in the ego's search and controller; the level-k models as keep).
    # The other actions past the nudge go on with the crossing at their own speed change.
    lane_change_speed: str = "keep"
    # Human reward per step: -human_speed_weight * |v - v_des| / v_des, minus the headway
    # penalty, minus human_comfort_weight per speed step of change. The ego does not know
    # a human's own desired speed (SUMO's humans drive at 3-8 m/s), so speed tracking is
    # weak: a free human's gain from 1 m/s more (0.25 / 5 per step, 0.5 discounted) just
    # pays the comfort cost of 0.5, and it keeps its speed or speeds up alike. What
    # moves a model human is the headway behind a cut-in; level 2 "drives on" at the
    # speed it has instead of speeding up toward 5 m/s (issue 8, results/history/README.md).
    human_speed_weight: float = 0.25
    human_headway_weight: float = 2.0
    human_collision_reward: float = -10.0
    human_comfort_weight: float = 0.5
    gamma: float = 0.9

    def __post_init__(self) -> None:
        checks = {
            "half_window": self.half_window > 0,
            "cell": self.cell > 0 and math.isclose(self.cell, self.speed_unit * self.dt),
            "speed_unit": self.speed_unit > 0,
            "v_max": self.v_max >= 1,
            "dt": self.dt > 0,
            "car_length": self.car_length > 0,
            "lane_width": self.lane_width > self.car_width > 0,
            "lat_unit": self.lat_unit > 0,
            "nudge": 0 < self.nudge < self.lane_width,
            "lat_speed": self.lat_speed > 0,
            "ego_accel_step": 1 <= self.ego_accel_step <= self.v_max,
            "ego_brake_step": 1 <= self.ego_brake_step <= self.v_max,
            "heading_max": 0 < self.heading_max < math.pi / 2,
            "merge_tol": 0 <= self.merge_tol < self.lane_width,
            "collision_margin": 0 <= self.collision_margin < self.half_window,
            "d_max": self.d_max >= 1,
            "v_des": 0 <= self.v_des <= self.v_max,
            "gamma": 0 < self.gamma < 1,
            "lane_change_speed": self.lane_change_speed in LANE_CHANGE_SPEEDS,
        }
        check_fields("GridConfig", checks)

    @cached_property
    def ego_dv(self) -> tuple[int, int, int, int, int]:
        """Speed change (speed steps per decision) of each ego action index (EgoAction order)."""
        return (self.ego_accel_step, -self.ego_brake_step, 0, 0, 0)

    @cached_property
    def ego_matches(self) -> bool:
        """Whether the ego's own lane change speeds up toward the stream (its search and
        controller: ``lane_change_speed`` "match" or "match-search")."""
        return self.lane_change_speed != "keep"

    def lateral_speed(self, action: int, v: int, v1: int) -> int:
        """The forward speed (speed steps) that sets the ego's lateral reach over a step
        from ``v`` to ``v1``: ``v1``, but a matching LANE_CHANGE's speed-up counts from
        the step's start (a car cannot move sideways on speed it has not yet gained; a
        standing ego cannot start a lane change)."""
        if action == EgoAction.LANE_CHANGE and self.ego_matches:
            return min(v, v1)
        return v1

    def ego_speed_change(self, action: int, v: int, stream_v: int = -1) -> int:
        """Speed change (speed steps) of ego ``action`` from speed ``v`` (speed steps) by an
        ego that has not merged: :attr:`ego_dv`; under ``lane_change_speed`` "match", a
        LANE_CHANGE from below the target lane's stream speed ``stream_v`` (speed steps;
        -1: unknown, then ``v_des``) speeds up toward it by up to ``ego_accel_step``
        (it never slows the ego)."""
        if action == EgoAction.LANE_CHANGE and self.ego_matches:
            target = stream_v if stream_v >= 0 else self.v_des
            return min(max(target - v, 0), self.ego_accel_step)
        return self.ego_dv[action]

    @property
    def window_cells(self) -> int:
        """Half window in cells: humans with |x| <= this are in the game."""
        return int(round(self.half_window / self.cell))

    @property
    def lat_target_units(self) -> int:
        """Lateral offset (units) of the target-lane centre."""
        return int(round(self.lane_width / self.lat_unit))

    @property
    def nudge_units(self) -> int:
        return int(round(self.nudge / self.lat_unit))

    @property
    def merge_units(self) -> int:
        """Smallest lateral offset (units) that counts as merged."""
        return int(math.ceil((self.lane_width - self.merge_tol) / self.lat_unit - 1e-9))

    def lat_rate(self, v: float) -> float:
        """Largest lateral speed (m/s) at forward speed ``v`` (m/s)."""
        return min(self.lat_speed, max(v, 0.0) * math.tan(self.heading_max))

    def mps(self, v: Any) -> Any:
        """Speed (m/s) of ``v`` speed steps (a number or a numpy array)."""
        return v * self.speed_unit

    def steps(self, speed: float) -> float:
        """``speed`` (m/s) in speed steps (not rounded)."""
        return speed / self.speed_unit

    @property
    def car_cells(self) -> float:
        """The car length in cells."""
        return self.car_length / self.cell

    @property
    def contact_cells(self) -> float:
        """:attr:`contact_length` in cells."""
        return self.contact_length / self.cell

    @property
    def d_fail_cells(self) -> float:
        """``d_fail`` in cells."""
        return self.d_fail / self.cell

    def safe_gap_cells(self, v: Any) -> Any:
        """:meth:`safe_gap` in cells at ``v`` speed steps (a number or a numpy array)."""
        return self.safe_gap(self.mps(v)) / self.cell

    @cached_property
    def lat_reach(self) -> tuple[float, ...]:
        """Largest lateral distance (m) in one decision period, per speed step 0..v_max."""
        return tuple(self.lat_rate(self.mps(v)) * self.dt for v in range(self.v_max + 1))

    @cached_property
    def lat_steps(self) -> tuple[int, ...]:
        """Lateral distance (units) covered in one decision period, per speed step 0..v_max:
        ``lat_reach`` rounded to the nearest unit."""
        return tuple(int(math.floor(r / self.lat_unit + 0.5)) for r in self.lat_reach)

    @cached_property
    def steps_to_merge(self) -> tuple[tuple[int, ...], ...]:
        """Fewest decision steps from (lateral offset units, speed steps) to merged, in an
        empty target lane with no obstacle (``[lat][v]``): the ego's own dynamics only,
        so a lower bound (a standing ego must speed up before it can move sideways)."""
        target = self.lat_target_units
        n_v = self.v_max + 1
        best = [[-1] * n_v for _ in range(target + 1)]
        frontier = [(lat, v) for lat in range(self.merge_units, target + 1) for v in range(n_v)]
        for lat, v in frontier:
            best[lat][v] = 0
        steps = 0
        while frontier:  # backward search: predecessors of the states reached so far
            steps += 1
            reached = {(lat, v) for lat, v in frontier}
            frontier = []
            for lat in range(target + 1):
                for v in range(n_v):
                    if best[lat][v] >= 0:
                        continue
                    for a in EgoAction:
                        v1 = min(max(v + self.ego_speed_change(a, v), 0), self.v_max)
                        lat1 = lateral_target(self, lat, a, self.lateral_speed(a, v, v1))
                        if (lat1, v1) in reached:
                            best[lat][v] = steps
                            frontier.append((lat, v))
                            break
            frontier = [
                (lat, v) for lat in range(target + 1) for v in range(n_v) if best[lat][v] >= 0
            ]
            if len(frontier) == len(reached):
                break
        return tuple(tuple(b if b >= 0 else 99 for b in row) for row in best)

    @cached_property
    def cells_to_merge(self) -> tuple[tuple[int, ...], ...]:
        """Fewest cells the ego must drive on in its lane before the step that merges it,
        from (lateral offset units, speed steps) (``[lat][v]``; ``UNREACHABLE`` if it
        cannot): the road an unmerged ego needs between it and the fail line ``d_fail``
        before the obstacle (a standing ego must speed up, and so move on, before it can
        move sideways). The ego's own dynamics only; the cost of a step is its speed after
        it, in cells (:func:`step_raw`'s move), 0 for the merging step."""
        target = self.lat_target_units
        n_v = self.v_max + 1
        best = [[UNREACHABLE] * n_v for _ in range(target + 1)]
        for lat in range(target + 1):
            for v in range(n_v):
                if lat >= self.merge_units:
                    best[lat][v] = 0
        # Dijkstra backward is awkward (the step's cost is its end speed); forward from
        # each state instead: the state space is tiny (lat units x speed steps).
        for lat0 in range(self.merge_units):
            for v0 in range(n_v):
                dist = {(lat0, v0): 0}
                heap: list[tuple[int, int, int]] = [(0, lat0, v0)]
                found = UNREACHABLE
                while heap:
                    c, lat, v = heapq.heappop(heap)
                    if c > dist.get((lat, v), UNREACHABLE) or c >= found:
                        continue
                    for a in EgoAction:
                        v1 = min(max(v + self.ego_speed_change(a, v), 0), self.v_max)
                        lat1 = lateral_target(self, lat, a, self.lateral_speed(a, v, v1))
                        if lat1 >= self.merge_units:
                            found = min(found, c)
                            continue
                        c1 = c + v1
                        if c1 < dist.get((lat1, v1), UNREACHABLE):
                            dist[(lat1, v1)] = c1
                            heapq.heappush(heap, (c1, lat1, v1))
                best[lat0][v0] = found
        return tuple(tuple(row) for row in best)

    @property
    def lat_step_units(self) -> int:
        """Lateral distance (units) covered in one decision period at full lateral speed."""
        return max(self.lat_steps)

    @property
    def y_enter_target(self) -> float:
        """Offset (m) beyond which the ego's body overlaps the target lane."""
        return self.lane_width / 2 - self.car_width / 2

    @property
    def y_leave_ego(self) -> float:
        """Offset (m) beyond which the ego's body has left the ego lane."""
        return self.lane_width / 2 + self.car_width / 2

    @property
    def contact_length(self) -> float:
        """Front-bumper distance (m) below which two cars in one lane collide: a car
        length plus ``collision_margin``."""
        return self.car_length + self.collision_margin

    def safe_gap(self, v: Any) -> Any:
        """Desired gap (m) to the vehicle ahead at speed v (m/s; a float or a numpy array)."""
        return v * self.headway_time + self.standstill_gap


@dataclass(frozen=True, slots=True)
class Human:
    """A human vehicle: front-bumper position x (cells, relative to the ego), speed v
    (speed steps; both 1 m and 1 m/s on the paper's grid).

    ``speed`` is the measured, continuous speed (in speed steps) when the state comes from
    a simulator (``qlk_cosim.sim.mapping.to_grid``); the tables and the search use only
    the integer ``v``, the observation model (``planner.belief``) uses ``speed`` if known.
    """

    vid: str
    x: int
    v: int
    lane: int = 1
    speed: float | None = None

    @property
    def measured_speed(self) -> float:
        """The measured speed (speed steps), else the grid speed."""
        return float(self.v) if self.speed is None else self.speed


@dataclass(frozen=True, slots=True)
class GridState:
    """The physical state of the grid game, ego-centred (ego front bumper at x = 0).

    ego_v: speed steps. ego_lat: lateral offset from the ego-lane centre in lat_unit units
    (0..lane units). obstacle_d: distance (cells) from the ego front bumper to the nearest
    ego-lane obstacle.
    gap_unsafe: a lane change started now would be aborted at once: a target-lane vehicle
    is inside the co-simulation safety layer's gap (set by the episode; the grid's own
    feasibility is ``collision_margin``'s, see ``QlkPlanner``'s root filter).
    sensed: the target-lane vehicles beyond the window within the sensor's range, as
    (x cells, v speed steps) pairs (set by ``qlk_cosim.sim.mapping.to_grid``), for the
    forecast leaf only (``MctsConfig.gap_forecast``): not players of the game. None: not
    sensed, so the forecast takes the stream to go on past the window (:func:`stream_tails`).
    sensed_range: the sensor's range (cells each way; :func:`sensed_tails`).
    unsafe: the ids of the target-lane vehicles inside the safety layer's gap, measured
    on the real positions and speeds (set with ``gap_unsafe``; :func:`layer_rounded`).
    """

    ego_v: int
    ego_lat: int
    obstacle_d: int
    humans: tuple[Human, ...] = field(default_factory=tuple)
    gap_unsafe: bool = False
    sensed: tuple[tuple[int, int], ...] | None = None
    sensed_range: int = 0
    unsafe: tuple[str, ...] = ()

    def human(self, vid: str) -> Human | None:
        for h in self.humans:
            if h.vid == vid:
                return h
        return None


def speed_action(v: int, target: int, dv: Sequence[int]) -> EgoAction:
    """The speed action (ACCEL, DECEL or KEEP) whose speed after the step is nearest
    ``target`` (m/s) from ``v`` (m/s), with the ego's speed changes ``dv`` (m/s per step,
    :attr:`GridConfig.ego_dv`); KEEP on a tie. With 1 m/s steps: ACCEL below the target,
    DECEL above it, KEEP at it."""
    best = EgoAction.KEEP
    for a in (EgoAction.ACCEL, EgoAction.DECEL):
        if abs(v + dv[a] - target) < abs(v + dv[best] - target):
            best = a
    return best


def target_lane_pairs(prev: GridState, now: GridState) -> Iterator[tuple[Human, Human]]:
    """(before, now) of every human in the target lane (lane 1) in both states, in the
    order of ``now.humans``: the humans whose action over the period can be observed."""
    before = {h.vid: h for h in prev.humans if h.lane == 1}
    for h in now.humans:
        p = before.get(h.vid)
        if p is not None and h.lane == 1:
            yield p, h


@dataclass(frozen=True, slots=True)
class StepOutcome:
    """Result of one grid step: next ego speed/offset/position, humans, reward, flags."""

    ego_x: int
    ego_v: int
    ego_lat: int
    obstacle_d: int
    humans: tuple[Human, ...]
    ego_reward: float
    collision: bool
    merged: bool
    failed: bool


def abortable(cfg: GridConfig, lat: int) -> bool:
    """Whether a lane change at offset ``lat`` (units) past the nudge can still be
    aborted: the ego's body has not yet left its own lane (offset below
    ``y_leave_ego``), the co-simulation safety layer's rule (``qlk_cosim.sim.safety``)."""
    return cfg.nudge_units < lat and lat * cfg.lat_unit < cfg.y_leave_ego


def lateral_target(cfg: GridConfig, lat: int, action: int, v: int) -> int:
    """Lateral offset (units) after one step from offset ``lat`` under ego ``action``, at
    forward speed ``v`` (m/s, the speed during the step).

    LANE_CHANGE moves toward the target-lane centre, INDICATE toward the nudge (from
    below: the signal; from past it: the abort of a lane change under way), both as fast
    as the speed allows. Past the nudge the speed actions go on with the lane change. A
    lane change can be aborted (INDICATE) while the ego's body is still in its own lane
    (:func:`abortable`, as the safety layer aborts one in SUMO); once the body has left
    it, it is committed and every action goes on toward the target lane.
    """
    target = cfg.lat_target_units
    step = cfg.lat_steps[v]
    nudge = cfg.nudge_units
    if action == EgoAction.INDICATE:
        if lat <= nudge:
            return min(lat + step, nudge)
        if abortable(cfg, lat):
            return max(lat - step, nudge)
    if lat > nudge or action == EgoAction.LANE_CHANGE:
        return min(lat + step, target)
    return lat


def lateral_rate(cfg: GridConfig, lat0: int, lat1: int, v: int) -> float:
    """Lateral distance (m) per whole step at which the offset moves from lat0 to lat1:
    the speed limit at ``v``, or more where rounding to units made the step longer."""
    return max(cfg.lat_reach[v], abs(lat1 - lat0) * cfg.lat_unit)


def lane_intervals(cfg: GridConfig, lat0: int, lat1: int, rate: float) -> tuple[float, float]:
    """Fractions of the step (0..1) when the ego enters the target lane / leaves its own.

    Returns (tau_in, tau_out): the ego overlaps the target lane for tau > tau_in and
    its own lane for tau < tau_out; 2.0 means "not within this step", -1.0 "from the start".
    The lateral offset is monotone and moves ``rate`` m per step (:func:`lateral_rate`).
    An abort (the offset falling) never leaves the ego lane (tau_out = 2.0) and counts in
    the target lane for the whole step if it starts there (tau_in = -1.0): on the safe
    side, as if it left the target lane only at the step's end.
    """
    y0 = lat0 * cfg.lat_unit
    y1 = lat1 * cfg.lat_unit
    y_in = cfg.y_enter_target
    y_out = cfg.y_leave_ego
    if y0 > y_in:
        tau_in = -1.0
    elif y1 > y_in:
        tau_in = (y_in - y0) / rate
    else:
        tau_in = 2.0
    if y0 >= y_out:
        tau_out = -1.0
    elif y1 >= y_out:
        tau_out = (y_out - y0) / rate
    else:
        tau_out = 2.0
    return tau_in, tau_out


def overlap_in(r0: float, r1: float, t0: float, t1: float, lo: float, hi: float) -> bool:
    """Whether r(tau) = r0 + (r1 - r0) tau lies in the open interval (lo, hi) for some
    tau in [t0, t1] (clipped to [0, 1]); an empty time interval never overlaps."""
    t0 = max(t0, 0.0)
    t1 = min(t1, 1.0)
    if t0 > t1:
        return False
    a = r0 + (r1 - r0) * t0
    b = r0 + (r1 - r0) * t1
    if a > b:
        a, b = b, a
    return a < hi and b > lo


def crossing_conflict(
    cfg: GridConfig,
    rss: SafetyConfig,
    ego_x: int,
    ego_v: int,
    hx: Sequence[int],
    hv: Sequence[int],
    hlane: Sequence[int],
    min_closing: float = -math.inf,
) -> bool:
    """The grid's ``qlk_cosim.sim.safety.lane_change_conflict``: some target-lane human
    (lane 1) of the state (positions in cells in the frame of ``ego_x``, speeds in speed
    steps) is closer than its RSS gap plus ``rss.margin``, or alongside. With
    ``min_closing`` (m/s) only humans that close in on the ego at least that fast count
    (a human behind faster than the ego by ``min_closing``, or one ahead slower by it);
    alongside counts always. The arithmetic order is the compiled engine's
    (``mcts_compiled._rss_conflict``)."""
    ve = ego_v * cfg.speed_unit
    for x, v, lane in zip(hx, hv, hlane, strict=True):
        if lane == 1 and human_conflict(cfg, rss, x - ego_x, ve, v, min_closing):
            return True
    return False


def human_conflict(
    cfg: GridConfig, rss: SafetyConfig, rel: int, ve: float, v: int, min_closing: float
) -> bool:
    """:func:`crossing_conflict` for one target-lane human ``rel`` cells ahead of the ego
    (front bumpers) at ``v`` speed steps, the ego at ``ve`` m/s."""
    c = cfg.cell
    car = cfg.car_cells
    vh = v * cfg.speed_unit
    dv = rss.rounding * 0.5 * cfg.speed_unit
    ahead = (rel - car) * c
    behind = (-car - rel) * c
    if ahead >= 0:
        if ve - vh < min_closing:
            return False
        need = rss_gap(
            ve + dv, max(vh - dv, 0.0), rss.ego_reaction, 0.0, rss.ego_brake, rss.lead_brake_max
        )
        gap = ahead
    elif behind >= 0:
        if vh - ve < min_closing:
            return False
        need = rear_need(rss, vh + dv, max(ve - dv, 0.0))
        gap = behind
    else:
        return True  # alongside
    return gap < need + (rss.margin + rss.rounding * 0.5 * c)


def layer_rounded(
    cfg: GridConfig,
    rss: SafetyConfig,
    state: GridState,
    min_closing: float = -math.inf,
    cells: int = 2,
) -> GridState:
    """``state`` with each window human the safety layer finds inside its RSS gap
    (``state.unsafe``, real positions and speeds) but :func:`human_conflict` does not (the
    rounded state) moved toward the ego a cell at a time, up to ``cells``, until the grid
    agrees: the rounded state then never calls safe a gap the layer refuses."""
    if not state.unsafe:
        return state
    ve = state.ego_v * cfg.speed_unit
    humans = []
    for h in state.humans:
        if h.lane == 1 and h.vid in state.unsafe:
            x = h.x
            for _ in range(cells):
                if human_conflict(cfg, rss, x, ve, h.v, min_closing):
                    break
                x += 1 if x < 0 else -1
            h = replace(h, x=x)
        humans.append(h)
    return replace(state, humans=tuple(humans))


def stream_tails(cfg: GridConfig, hx: Sequence[int], hlane: Sequence[int]) -> tuple[int, int, int]:
    """Where the target-lane stream of a root state (the ego at x = 0) goes on past the
    window, for :func:`forecast_leaf`: (index of its rearmost human if the stream continues
    behind the window, else -1; of its frontmost if it continues ahead, else -1; the mean
    spacing of its humans, cells, 0 if fewer than two). A stream continues past an edge
    when its last human there is within one spacing of the edge: the traffic beyond the
    mapped window is taken to be like the traffic in it."""
    idx = [i for i, lane in enumerate(hlane) if lane == 1]
    if len(idx) < 2:
        return -1, -1, 0
    rear = min(idx, key=lambda i: (hx[i], i))
    front = max(idx, key=lambda i: (hx[i], -i))
    h = (hx[front] - hx[rear] + (len(idx) - 1) // 2) // (len(idx) - 1)
    if h < 1:
        return -1, -1, 0
    w = cfg.window_cells
    return (rear if hx[rear] - h < -w else -1), (front if hx[front] + h > w else -1), h


def root_tails(cfg: GridConfig, state: GridState) -> tuple[int, int, int]:
    """:func:`stream_tails` of a root state's humans, or none (-1, -1, 0) where the
    vehicles sensed past the window (``state.sensed``) replace the stream's continuation."""
    if state.sensed is not None:
        return -1, -1, 0
    return stream_tails(cfg, tuple(h.x for h in state.humans), tuple(h.lane for h in state.humans))


def sensed_far(state: GridState, root_x: int) -> tuple[tuple[int, int], ...]:
    """The state's sensed vehicles (``GridState.sensed``) in the frame of a search tree
    whose root ego is at ``root_x`` cells (0 for a new tree; a reused subtree keeps its
    old root's frame), for :func:`forecast_leaf`'s ``far``; () when not sensed."""
    if state.sensed is None:
        return ()
    return tuple((x + root_x, v) for x, v in state.sensed)


def sensed_tails(cfg: GridConfig, state: GridState) -> tuple[int, int, int]:
    """:func:`stream_tails` at the sensor's range: where the target-lane stream, the
    window's humans and the sensed vehicles together, goes on past ``state.sensed_range``:
    (index in ``state.sensed`` of its rearmost vehicle if the stream continues behind the
    range, else -1; of its frontmost if it continues ahead, else -1; the mean spacing,
    cells). Only a sensed vehicle can carry the stream past the range: a stream whose
    end is in the window ends there (the sensor saw the lane empty beyond it)."""
    sensed = state.sensed or ()
    xs = sorted([h.x for h in state.humans if h.lane == 1] + [x for x, _ in sensed])
    if len(xs) < 2 or not sensed:
        return -1, -1, 0
    h = (xs[-1] - xs[0] + (len(xs) - 1) // 2) // (len(xs) - 1)
    if h < 1:
        return -1, -1, 0
    r = state.sensed_range
    rear = min(range(len(sensed)), key=lambda j: (sensed[j][0], j))
    front = max(range(len(sensed)), key=lambda j: (sensed[j][0], -j))
    rx, fx = sensed[rear][0], sensed[front][0]
    return (
        rear if rx == xs[0] and rx - h < -r else -1,
        front if fx == xs[-1] and fx + h > r else -1,
        h,
    )


def _tail_conflict(
    cfg: GridConfig,
    rss: SafetyConfig,
    rel0: int,
    ve: float,
    v: int,
    h: int,
    direction: int,
    min_closing: float,
) -> bool:
    """Whether a human of the stream's continuation (``rel0 + direction * h * j`` cells
    ahead of the ego for j >= 1, at ``v`` speed steps) is in the way; only the ones nearest
    the ego can be (the same speed: the conflict grows with nearness)."""
    j0 = max(1, rel0 // h if direction < 0 else (-rel0) // h)
    for j in (j0 - 1, j0, j0 + 1):
        if j >= 1 and human_conflict(cfg, rss, rel0 + direction * h * j, ve, v, min_closing):
            return True
    return False


def stream_speed(state: GridState) -> int:
    """The target-lane stream's speed at a root state (speed steps): the mean of its
    vehicles' speeds, the mapped humans in the target lane and the sensed ones past the
    window (``GridState.sensed``), rounded half up; -1 if the lane is empty."""
    vs = [h.v for h in state.humans if h.lane == 1] + [v for _, v in state.sensed or ()]
    if not vs:
        return -1
    return (2 * sum(vs) + len(vs)) // (2 * len(vs))


def _forecast_blocked(
    cfg: GridConfig,
    rss: SafetyConfig,
    ex: int,
    ego_v: int,
    hx: Sequence[int],
    hv: Sequence[int],
    hlane: Sequence[int],
    min_closing: float,
    t: int,
    tails: tuple[int, int, int],
    far: Sequence[tuple[int, int]],
    far_shift: int,
    far_tails: tuple[int, int, int],
) -> bool:
    """Whether, ``t`` periods into :func:`forecast_leaf`'s forecast (the ego then at ``ex``
    cells, ``ego_v`` speed steps; the others at their constant speeds), some target-lane
    vehicle (mapped, of the stream's continuation, sensed or of the sensed stream's
    continuation) is in the way of a crossing started then."""
    rear, front, h = tails
    ve = ego_v * cfg.speed_unit
    xs = tuple(x + v * t for x, v in zip(hx, hv, strict=True))
    blocked = crossing_conflict(cfg, rss, ex, ego_v, xs, hv, hlane, min_closing)
    for i, direction in ((rear, -1), (front, 1)):
        if not blocked and i >= 0:
            blocked = _tail_conflict(cfg, rss, xs[i] - ex, ve, hv[i], h, direction, min_closing)
    for fx, fv in far:
        if blocked:
            break
        rel = (fx + fv * (far_shift + t)) - ex
        blocked = human_conflict(cfg, rss, rel, ve, fv, min_closing)
    for j, direction in ((far_tails[0], -1), (far_tails[1], 1)):
        if not blocked and j >= 0:
            fx, fv = far[j]
            rel0 = (fx + fv * (far_shift + t)) - ex
            blocked = _tail_conflict(cfg, rss, rel0, ve, fv, far_tails[2], direction, min_closing)
    return blocked


def gap_wait(
    cfg: GridConfig, rss: SafetyConfig, state: GridState, min_closing: float, steps: int
) -> int | None:
    """Periods until the first gap of :func:`forecast_leaf`'s constant-speed forecast from
    ``state`` (the ego keeping its speed; the stream going on past the window as the
    search's root sees it: the sensed vehicles, else :func:`stream_tails`); None if no
    target-lane vehicle leaves the ego a gap within ``steps`` periods (a stream)."""
    hx = tuple(hu.x for hu in state.humans)
    hv = tuple(hu.v for hu in state.humans)
    hlane = tuple(hu.lane for hu in state.humans)
    tails = root_tails(cfg, state)
    far = sensed_far(state, 0)
    far_tails = sensed_tails(cfg, state)
    for t in range(steps + 1):
        ex = state.ego_v * t
        if not _forecast_blocked(
            cfg, rss, ex, state.ego_v, hx, hv, hlane, min_closing, t, tails, far, 0, far_tails
        ):
            return t
    return None


def forecast_leaf(
    cfg: GridConfig,
    rss: SafetyConfig,
    ego_x: int,
    ego_v: int,
    ego_lat: int,
    obstacle_d: int,
    hx: Sequence[int],
    hv: Sequence[int],
    hlane: Sequence[int],
    min_closing: float,
    steps: int,
    bound: float,
    gamma: float,
    tails: tuple[int, int, int] = (-1, -1, 0),
    far: Sequence[tuple[int, int]] = (),
    far_shift: int = 0,
    far_tails: tuple[int, int, int] = (-1, -1, 0),
    match_v: int = -1,
    match_slow: bool = False,
) -> float:
    """The value of an unmerged leaf whose crossing waits for the first RSS gap of a
    constant-speed forecast (``MctsConfig.gap_forecast``): every vehicle keeps its speed
    (the ego, with ``match_v`` >= 0, speeds up by its ACCEL step each period toward that
    many speed steps, the stream's speed, :func:`stream_speed`, never past ``v_max`` and
    never slowing unless ``match_slow``, which slows a faster ego by its DECEL step each
    period toward it: ``MctsConfig.forecast_match``, ``forecast_slow``), and the stream goes
    on past the window as :func:`stream_tails` (of the search's root) says; at the first
    step t <= ``steps`` at which no target-lane human, mapped or of the stream's
    continuation or sensed beyond the window (``far``: (x, v) pairs in the frame of
    ``ego_x`` at ``far_shift`` periods before the leaf, each at its speed), is in the way
    (and the stream going on past the sensor's range from them, ``far_tails``:
    :func:`sensed_tails`), t periods' cost and then ``bound`` (the leaf's steps-to-merge
    value), discounted by ``gamma``; if the ego's lane ends first (the road left before the
    fail line ``d_fail`` shorter than the ego needs to merge, ``GridConfig.cells_to_merge``:
    a standing ego 2 m before the line never merges), the periods' cost up to then and the
    failure reward; no gap within ``steps``: ``steps`` periods' cost, then ``bound``.
    A body already out of its lane (no abort there) gets ``bound``. The arithmetic order
    is the compiled engine's (``mcts_compiled._forecast_leaf``)."""
    if ego_lat * cfg.lat_unit >= cfg.y_leave_ego:
        return bound
    rooms = cfg.cells_to_merge[ego_lat]
    top = min(match_v, cfg.v_max)
    up = cfg.ego_dv[EgoAction.ACCEL]
    down = -cfg.ego_dv[EgoAction.DECEL] if match_slow and match_v >= 0 else 0
    acc = 0.0
    g = 1.0
    t = 0
    v = ego_v
    gone = 0  # cells the ego has driven since the leaf
    while True:
        if obstacle_d - gone - cfg.d_fail_cells < rooms[v]:
            return acc + g * cfg.ego_fail_reward  # no road left to merge on before the line
        blocked = _forecast_blocked(
            cfg,
            rss,
            ego_x + gone,
            v,
            hx,
            hv,
            hlane,
            min_closing,
            t,
            tails,
            far,
            far_shift,
            far_tails,
        )
        if t == steps or not blocked:
            return acc + g * bound
        if v < top:
            v = min(v + up, top)
        elif down and v > top:
            v = max(v - down, top)
        gone += v
        if obstacle_d - gone < cfg.d_fail_cells:  # the next period fails
            return acc + g * cfg.ego_fail_reward
        acc += g * cfg.ego_step_reward
        g *= gamma
        t += 1


#: Largest braking (m/s^2) :func:`forced_braking` reports: a follower closer than its
#: standstill gap, or one that would need more than a car's emergency braking.
FORCED_BRAKING_CAP = 9.0


def forced_braking(
    cfg: GridConfig,
    ego_x: int,
    ego_v: int,
    hx: Sequence[int],
    hv: Sequence[int],
    hlane: Sequence[int],
    headway: float = 0.0,
    accel: float = 0.0,
) -> float:
    """The braking (m/s^2, 0..:data:`FORCED_BRAKING_CAP`) that an ego at ``ego_x`` (front
    bumper, cells) and ``ego_v`` (speed steps) asks of the target-lane human following it
    (the nearest whose front bumper is a car length or more behind the ego's): the constant
    deceleration that brings the human down to the ego's speed before the gap between them
    shrinks to the humans' standstill gap s0 (``cfg.standstill_gap``), (dv)^2 / (2 (gap -
    s0)), 0 where it is not faster; with ``headway`` (s) the larger of that and the IDM's
    gap term, ``accel`` ((s*/gap)^2 - 1) with s* = s0 + ``headway`` * its speed (an IDM
    human brakes for a short gap even behind a faster ego). 0 without a follower. What
    ``MctsConfig.courtesy`` charges."""
    car = cfg.car_cells
    best = -1
    for i, (x, lane) in enumerate(zip(hx, hlane, strict=True)):
        if lane == 1 and ego_x - x >= car and (best < 0 or x > hx[best]):
            best = i
    if best < 0:
        return 0.0
    gap = (ego_x - hx[best] - car) * cfg.cell
    dv = (hv[best] - ego_v) * cfg.speed_unit
    b = 0.0
    if dv > 0.0:
        room = gap - cfg.standstill_gap
        if room <= 0.0:
            return FORCED_BRAKING_CAP
        b = dv * dv / (2.0 * room)
    if headway > 0.0:
        if gap <= 0.0:
            return FORCED_BRAKING_CAP
        want = cfg.standstill_gap + headway * hv[best] * cfg.speed_unit
        if gap < want:
            b = max(b, accel * ((want / gap) ** 2 - 1.0))
    return min(b, FORCED_BRAKING_CAP)


def step_raw(
    cfg: GridConfig,
    ego_x: int,
    ego_v: int,
    ego_lat: int,
    obstacle_d: int,
    hx: tuple[int, ...],
    hv: tuple[int, ...],
    hlane: tuple[int, ...],
    ego_action: int,
    human_actions: Sequence[int],
    rss: SafetyConfig | None = None,
    rss_min_closing: float = -math.inf,
    stream_v: int = -1,
    rss_resume: SafetyConfig | None = None,
) -> tuple[int, int, int, int, tuple[int, ...], tuple[int, ...], float, bool, bool, bool]:
    """Advance the grid one decision period (tuple form, for the search hot path).

    Human i at front-bumper position ``hx[i]`` (same frame as ``ego_x``), speed
    ``hv[i]``, lane ``hlane[i]`` takes ``human_actions[i]``. Collisions with humans count
    in the lane(s) the ego occupies during the step, closer than ``contact_length`` (a car
    length plus the safety margin) front bumper to front bumper; the obstacle is a static
    body in the ego lane ``obstacle_d`` m ahead of the ego. Returns (ego_x, ego_v, ego_lat,
    obstacle_d, hx, hv, ego_reward, collision, merged, failed) after the step.
    With ``rss`` (the safety layer's parameters), a lane change that would start or go
    on past the nudge while the ego's body is still in its own lane is aborted toward the
    nudge (as INDICATE) where a target-lane human is closer than its RSS gap at the
    step's start (:func:`crossing_conflict`, with ``rss_min_closing`` m/s), as the layer
    aborts it in SUMO. ``stream_v``: the target lane's stream speed (speed steps, -1
    unknown) a matching lane change speeds up toward (:meth:`GridConfig.ego_speed_change`).
    With ``rss_resume`` (``rss`` with the layer's hysteresis on its margin;
    ``MctsConfig.rss_resume``) such a lane change whose gap is open at the step's end
    (every human moved on) is held only for part of the step, as the layer resumes a held
    one in SUMO when its gap opens: it ends halfway (in lateral units, rounded down) from
    the nudge to where the step would have taken it.
    """
    L = cfg.contact_cells
    vmax = cfg.v_max
    matching = False  # a matching lane change (GridConfig.ego_speed_change, lateral_speed)
    if ego_lat >= cfg.merge_units:  # a merged ego drives on toward v_des
        dv = (cfg.v_des > ego_v) - (cfg.v_des < ego_v)
    elif ego_action == EgoAction.LANE_CHANGE and cfg.ego_matches:
        matching = True
        dv = cfg.ego_speed_change(ego_action, ego_v, stream_v)
    else:
        dv = cfg.ego_dv[ego_action]
    v1 = min(max(ego_v + dv, 0), vmax)
    x1 = ego_x + v1
    v_lat = min(ego_v, v1) if matching else v1
    lat1 = lateral_target(cfg, ego_lat, ego_action, v_lat)
    if (
        rss is not None
        and lat1 > cfg.nudge_units
        and lat1 > ego_lat
        and ego_lat * cfg.lat_unit < cfg.y_leave_ego
        and crossing_conflict(cfg, rss, ego_x, ego_v, hx, hv, hlane, rss_min_closing)
    ):
        held = lateral_target(cfg, ego_lat, EgoAction.INDICATE, v_lat)
        if rss_resume is not None and not _end_conflict(
            cfg, rss_resume, x1, v1, hx, hv, hlane, human_actions, rss_min_closing
        ):
            lat1 = held + (lat1 - held) // 2
        else:
            lat1 = held
    rate = lateral_rate(cfg, ego_lat, lat1, v_lat)
    tau_in, tau_out = lane_intervals(cfg, ego_lat, lat1, rate)
    d1 = obstacle_d - (x1 - ego_x)
    # Obstacle: static in lane 0; collision if the ego's front passes its rear there.
    collision = (
        ego_lat < cfg.merge_units
        and tau_out > 0.0
        and overlap_in(obstacle_d, d1, 0.0, tau_out, -math.inf, 0.0)
    )
    nx = []
    nv = []
    for x, v, lane, a in zip(hx, hv, hlane, human_actions, strict=True):
        v2 = min(max(v + HUMAN_DV[a], 0), vmax)
        x2 = x + v2
        if not collision:
            if lane == 1:
                collision = overlap_in(x - ego_x, x2 - x1, tau_in, 1.0, -L, L)
            else:
                collision = overlap_in(x - ego_x, x2 - x1, 0.0, tau_out, -L, L)
        nx.append(x2)
        nv.append(v2)
    merged = lat1 >= cfg.merge_units
    failed = (not merged) and (not collision) and d1 < cfg.d_fail_cells
    if ego_lat >= cfg.merge_units:
        reward = 0.0
    elif collision:
        reward = cfg.ego_collision_reward
    elif merged:
        reward = 0.0
    elif failed:
        reward = cfg.ego_fail_reward
    else:
        reward = cfg.ego_step_reward
    return x1, v1, lat1, d1, tuple(nx), tuple(nv), reward, collision, merged, failed


def _end_conflict(
    cfg: GridConfig,
    rss: SafetyConfig,
    x1: int,
    v1: int,
    hx: tuple[int, ...],
    hv: tuple[int, ...],
    hlane: tuple[int, ...],
    human_actions: Sequence[int],
    min_closing: float,
) -> bool:
    """:func:`crossing_conflict` at the end of a step: the ego at ``x1``, ``v1``, every
    human moved on under its action."""
    vmax = cfg.v_max
    nv = tuple(min(max(v + HUMAN_DV[a], 0), vmax) for v, a in zip(hv, human_actions, strict=True))
    nx = tuple(x + v for x, v in zip(hx, nv, strict=True))
    return crossing_conflict(cfg, rss, x1, v1, nx, nv, hlane, min_closing)


def step(
    cfg: GridConfig,
    ego_x: int,
    ego_v: int,
    ego_lat: int,
    obstacle_d: int,
    humans: tuple[Human, ...],
    ego_action: int,
    human_actions: tuple[int, ...],
    stream_v: int = -1,
) -> StepOutcome:
    """Advance the grid one decision period; see :func:`step_raw`."""
    x1, v1, lat1, d1, nx, nv, reward, collision, merged, failed = step_raw(
        cfg,
        ego_x,
        ego_v,
        ego_lat,
        obstacle_d,
        tuple(h.x for h in humans),
        tuple(h.v for h in humans),
        tuple(h.lane for h in humans),
        ego_action,
        tuple(human_actions),
        stream_v=stream_v,
    )
    new_humans = tuple(Human(h.vid, x, v, h.lane) for h, x, v in zip(humans, nx, nv, strict=True))
    return StepOutcome(x1, v1, lat1, d1, new_humans, reward, collision, merged, failed)


class RawStep(NamedTuple):
    """:func:`step_raw`'s result by name: the ego after the step, the humans' front-bumper
    positions ``hx`` (m) and speeds ``hv`` (m/s) in the order given, the ego's reward and
    the step's flags. For every caller outside the search's hot loop."""

    ego_x: int
    ego_v: int
    ego_lat: int
    obstacle_d: int
    hx: tuple[int, ...]
    hv: tuple[int, ...]
    ego_reward: float
    collision: bool
    merged: bool
    failed: bool


def step_named(
    cfg: GridConfig,
    ego_x: int,
    ego_v: int,
    ego_lat: int,
    obstacle_d: int,
    hx: tuple[int, ...],
    hv: tuple[int, ...],
    hlane: tuple[int, ...],
    ego_action: int,
    human_actions: tuple[int, ...],
    stream_v: int = -1,
) -> RawStep:
    """:func:`step_raw` with its result named (:class:`RawStep`)."""
    return RawStep(
        *step_raw(
            cfg,
            ego_x,
            ego_v,
            ego_lat,
            obstacle_d,
            hx,
            hv,
            hlane,
            ego_action,
            human_actions,
            stream_v=stream_v,
        )
    )
