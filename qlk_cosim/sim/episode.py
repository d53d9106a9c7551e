"""The episode loop: every decision (dt = 1 s) observe -> map -> planner -> targets;
every SUMO step (0.1 s) controller + drivers + metrics.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from planner.decision import DecisionInfo
from planner.grid import EgoAction, GridConfig, GridState
from planner.outcome import Outcome
from qlk_cosim.sim import control, safety
from qlk_cosim.sim.drivers import (
    Driver,
    FaultDriver,
    FaultParams,
    HumanParams,
    IdmDriver,
    YieldingDriver,
)
from qlk_cosim.sim.geometry import grid_config_for
from qlk_cosim.sim.gui_view import GuiOptions, frame_merge_area, sumo_gui_args, take_screenshot
from qlk_cosim.sim.mapping import Frame, Observation, observe, obstacle_distance, to_grid
from qlk_cosim.sim.metrics import (
    MERGE_TOL,
    Contact,
    MetricsConfig,
    ego_contacts,
    merged,
    min_gap,
    stopped_time,
    timed_out_near_obstacle,
)
from qlk_cosim.sim.planners import (
    Planner,
    controls_ego,
    planner_grid,
    safety_on,
    sumo_driven,
)
from qlk_cosim.sim.randomize import Draw, depart_speeds, draw, platoon_positions
from qlk_cosim.sim.scenario import DEPART_MAX, Scenario, ScenarioError, load_scenario
from qlk_cosim.sim.session import STEP_LENGTH, TimedConnection, open_session
from qlk_cosim.sim.subscriptions import subscribed

OUTCOMES = tuple(Outcome)

#: Builds the human drivers of an episode from the scenario and the seeded draw.
DriverFactory = Callable[[Scenario, Draw], Sequence[Driver]]


@dataclass(frozen=True)
class EpisodeConfig:
    """Episode settings (s, m/s); ``yielding`` None = drawn from the seed.

    ``grid`` is the base of the episode's grid config: its geometry (lane width, car
    size, v_max) is replaced by the scenario's (:func:`qlk_cosim.sim.geometry.grid_config_for`).
    The planner decides every ``grid.dt`` s (the grid's decision period, its one source).
    """

    max_time: float = 60.0
    grid: GridConfig = field(default_factory=GridConfig)
    metrics: MetricsConfig = field(default_factory=MetricsConfig)
    pid: control.PidGains = field(default_factory=control.PidGains)
    #: The controller's safety layer (issue 9; ``qlk_cosim.sim.safety``), for planners the
    #: episode drives whose ``safety`` is on (``planners.safety_on``); None: off for all.
    safety: safety.SafetyConfig | None = field(default_factory=safety.SafetyConfig)
    yielding: bool | None = None
    trace: bool = False
    #: Simulated time (s) the episode goes on after a merge, for data collection
    #: (``qlk_cosim.nnmpc.data``): the planner keeps acting and the trace keeps growing;
    #: the result (outcome, times, min_gap) is the merge's. A contact ends it at once.
    run_on: float = 0.0


@dataclass(frozen=True)
class EpisodeResult:
    """Outcome and measurements of one episode (s, m).

    Times are counted from the episode's start (SUMO's time after the step that
    inserted its last vehicle; the ego's first step when all depart together):
    ``time_to_merge`` for outcome "merge"; ``merged_at`` whenever the ego merged, also
    in the step of a collision (outcome "collision"); ``collision_at`` the step of the
    ego's first contact. ``interventions``: how many times the safety
    layer stepped in (a lane change aborted, or a braking spell begun).
    """

    scenario: str
    seed: int
    yielding: bool
    outcome: Outcome
    time_to_merge: float | None
    merged_at: float | None
    collision: bool
    collision_at: float | None
    collision_type: str
    collision_with: str
    timeout: bool
    min_gap: float
    decisions: int
    mean_rollouts: float
    mean_planner_time: float
    sim_time: float
    steps: int
    wall_time: float
    interventions: int = 0
    trace: tuple[dict[str, Any], ...] = ()
    #: What a picture of the episode needs besides the per-step trace (see trace_context).
    context: tuple[tuple[str, Any], ...] = ()


def default_drivers(scenario: Scenario, d: Draw) -> list[Driver]:
    """Aggressive or yielding IDM humans with the drawn target speeds and gaps.

    Yielding humans stop yielding once the ego is merged (MERGE_TOL of the target-lane
    centre of the scenario's lanes). A human with ``qlk.fault`` is wrapped in a
    :class:`~qlk_cosim.sim.drivers.FaultDriver`.
    """

    def params(vid: str) -> HumanParams:
        return HumanParams(target_speed=d.target_speeds[vid], gap=d.gaps[vid] or 7.5)

    merged_lat = scenario.lane_width - MERGE_TOL
    out: list[Driver] = []
    for h in scenario.humans:
        base = (
            YieldingDriver(
                h.vid, params(h.vid), merged_lat=merged_lat, ego_length=scenario.ego_length
            )
            if d.yielding
            else IdmDriver(h.vid, params(h.vid))
        )
        out.append(FaultDriver(base, FaultParams(h.fault), merged_lat) if h.fault else base)
    return out


#: How long (s of SUMO time) an episode waits for the scenario's vehicles to be inserted;
#: ``load_scenario`` refuses a later ``depart``.
INSERT_WAIT = DEPART_MAX


class InsertionError(ScenarioError):
    """SUMO did not insert every vehicle of the scenario in time; names file and vehicle."""


def hold_ego(conn: Any, ego: str, step: float = STEP_LENGTH) -> None:
    """Keep the ego under our control while the episode waits: SUMO's lane changing and
    safety checks off (``control.take_over``), its speed held for the next step."""
    control.take_over(conn, ego)
    conn.vehicle.setAcceleration(ego, 0.0, step)


def insert_all(conn: Any, scenario: Scenario, max_steps: int | None = None) -> float:
    """Step until every vehicle of the scenario is in the network.

    From the step that inserts it the ego is held (:func:`hold_ego`: in its lane, at
    its speed), so SUMO's own models never move it before the planner's first decision.
    Returns the episode's start time: SUMO's time (s) after the step in which the last
    vehicle was inserted (when all depart together, the ego's first step), so that times
    measured from it equal SUMO's output times (fcd writes the state after a step under
    the time the step began) minus the ego's first record. ``max_steps`` defaults to
    INSERT_WAIT; a vehicle still missing then is an :class:`InsertionError`.
    """
    if max_steps is None:
        max_steps = int(round(INSERT_WAIT / STEP_LENGTH)) + 1
    wanted = {scenario.ego_id, *scenario.human_ids, *scenario.obstacle_ids}
    for _ in range(max_steps):
        conn.simulationStep()
        present = set(conn.vehicle.getIDList())
        if scenario.ego_id in present:
            hold_ego(conn, scenario.ego_id)
        if wanted <= present:
            return float(conn.simulation.getTime())
    missing = sorted(wanted - set(conn.vehicle.getIDList()))
    raise InsertionError(not_inserted_message(scenario, missing, max_steps * STEP_LENGTH))


def not_inserted_message(scenario: Scenario, missing: Sequence[str], waited: float) -> str:
    """Why the episode cannot start: which vehicles SUMO did not insert, and where."""
    rou = ", ".join(p.name for p in scenario.route_files)
    return (
        f"{scenario.sumocfg.name}: SUMO did not insert {', '.join(missing)} within "
        f"{waited:g} s (the episode starts only when every vehicle is on the road): its "
        f"depart place is taken by another vehicle, or it cannot depart there; move it "
        f"(departPos / departLane / depart in {rou})"
    )


def place_humans(conn: Any, scenario: Scenario, d: Draw) -> None:
    """Move the platoon to its seeded positions (lead at departPos + shift, followers at
    the drawn gaps); humans with ``qlk.departSpeed=target`` get their drawn target speed.

    moveTo and setPreviousSpeed take effect in the next simulationStep, which this
    function performs.
    """
    for vid, pos in platoon_positions(scenario, d).items():
        lane = conn.vehicle.getLaneID(vid)
        if abs(conn.vehicle.getLanePosition(vid) - pos) > 1e-6:
            conn.vehicle.moveTo(vid, lane, max(pos, 0.0))
    for vid, speed in depart_speeds(scenario, d).items():
        conn.vehicle.setPreviousSpeed(vid, speed)
    conn.simulationStep()


def next_targets(
    targets: control.Targets, action: EgoAction, ego_lat: int, cfg: GridConfig
) -> control.Targets:
    """Controller targets after an ego action, as the grid moves the ego from its observed
    offset ``ego_lat`` (grid units): speed ±1 m/s; a nudge; a lane change, committed once
    the ego is past the nudge. Otherwise the ego holds the offset the grid sees (a lane
    change that a standing ego could not start is dropped, as in the grid)."""
    speed = targets.speed
    if action == EgoAction.ACCEL:
        speed = min(speed + 1.0, float(cfg.v_max))
    elif action == EgoAction.DECEL:
        speed = max(speed - 1.0, 0.0)
    if action == EgoAction.LANE_CHANGE or ego_lat > cfg.nudge_units:
        lateral = cfg.lane_width
    elif action == EgoAction.INDICATE:
        lateral = cfg.nudge
    else:
        lateral = ego_lat * cfg.lat_unit
    return control.Targets(speed=speed, lateral=lateral)


def trace_context(
    scenario: Scenario, cfg: EpisodeConfig, start_time: float
) -> tuple[tuple[str, Any], ...]:
    """The run's constants a trace carries besides its per-step columns (s, m).

    ``start_time``: SUMO time (s) at which the episode clock (time to merge) starts;
    ``target_lat`` and ``merge_tol``: the merge test the run used (the ego's offset
    from the ego-lane centre within ``merge_tol`` of ``target_lat``);
    ``timeout_distance``: the timeout line before the obstacle; ``lane_width``: the
    scenario's lane width.
    """
    m = cfg.metrics
    return (
        ("start_time", round(start_time, 3)),
        ("target_lat", scenario.lane_width),
        ("merge_tol", m.merge_tol),
        ("timeout_distance", m.timeout_distance),
        ("lane_width", scenario.lane_width),
    )


def step_outcome(contact: bool, is_merged: bool, timed_out: bool) -> Outcome | None:
    """The episode's outcome after a step (None = go on): a contact of the ego is a
    collision even if it merged in the same step (the merge is still recorded as
    ``merged_at``); else a merge; else a timeout."""
    if contact:
        return Outcome.COLLISION
    if is_merged:
        return Outcome.MERGE
    return Outcome.TIMEOUT if timed_out else None


def _trace_row(
    obs: Observation, action: EgoAction | None, info: DecisionInfo | None, events: str = ""
) -> dict[str, Any]:
    d = obstacle_distance(obs)
    row: dict[str, Any] = {
        "time": round(obs.time, 3),
        "ego_x": round(obs.ego.s, 3),
        "ego_speed": round(obs.ego.speed, 3),
        "ego_lat": round(obs.ego.lat, 3),
        "action": "" if action is None else action.name,
        "rollouts": "",
        "planner_time": "",
        "obstacle_rear_x": "" if d is None else round(obs.ego.s + d, 3),
        "intervention": events,
    }
    if info is not None:
        row["rollouts"] = "" if info.rollouts is None else info.rollouts
        row["planner_time"] = "" if info.planner_time is None else info.planner_time
        for vid, belief in info.beliefs.items():
            for k, p in belief.items():
                row[f"belief_{vid}_k{k}"] = p
    for h in obs.humans:
        row[f"{h.vid}_x"] = round(h.s, 3)
        row[f"{h.vid}_speed"] = round(h.speed, 3)
    return row


def run_episode(
    conn: Any,
    scenario: Scenario,
    planner: Planner,
    seed: int,
    cfg: EpisodeConfig | None = None,
    make_drivers: DriverFactory = default_drivers,
    place: bool = True,
) -> EpisodeResult:
    """Run one episode on an open SUMO connection whose simulation has not been stepped.

    ``place=False`` leaves the humans where SUMO put them (attached to a simulation
    whose humans belong to another client, ``qlk_cosim.sim.attach``).

    A planner with ``controls_ego = False`` (SUMO's own models drive the ego) is set up
    with ``planner.setup(conn, ego)`` instead of the take-over; the loop still calls
    ``act`` every decision but sends no controller commands and traces no action; it
    calls ``planner.before_step(conn, ego, speed)`` before every simulation step.
    """
    cfg = cfg or EpisodeConfig()
    wall0 = time.perf_counter()
    d = draw(scenario, seed, cfg.yielding)
    rng = np.random.default_rng([seed, 1])  # human policies' sampling
    mcfg = cfg.metrics
    grid = grid_config_for(scenario, cfg.grid)
    planned_on = planner_grid(planner)
    if planned_on is not None:  # the margin is the planner's choice (safety: false -> 0)
        planned_on = replace(planned_on, collision_margin=grid.collision_margin)
    if planned_on is not None and planned_on != grid:
        raise ValueError(
            f"{scenario.sumocfg.name}: the planner's grid config differs from the scenario's "
            "(build it with make_planner(..., grid=grid_config_for(scenario)))"
        )
    width = scenario.lane_width
    step = STEP_LENGTH
    per_decision = max(1, int(round(grid.dt / step)))

    t0 = insert_all(conn, scenario)
    ego = scenario.ego_id
    handover = sumo_driven(planner)
    drives_ego = controls_ego(planner)
    if not drives_ego and handover is None:
        raise TypeError(f"{type(planner).__name__}: controls_ego is False but it has no setup")
    guard_cfg = cfg.safety if drives_ego and safety_on(planner) else None
    if drives_ego:
        control.take_over(conn, ego)
    else:
        assert handover is not None
        handover.setup(conn, ego)
    conn.vehicle.setAcceleration(ego, 0.0, step)  # hold the ego while humans are placed
    if place:
        place_humans(conn, scenario, d)
    limits = control.read_limits(conn, ego, grid.heading_max)
    drivers = list(make_drivers(scenario, d))
    for drv in drivers:
        drv.setup(conn)
    frame = Frame.from_conn(conn, scenario)
    planner.reset()

    obs = observe(conn, scenario, frame)
    targets = control.Targets()
    pid = control.PidState()
    action: EgoAction | None = None
    info: DecisionInfo | None = None
    rollouts: list[float] = []
    ptimes: list[float] = []
    decisions = 0
    stopped = 0.0
    gap = min_gap(obs)
    contact: Contact | None = None
    outcome: Outcome | None = None
    time_to_merge: float | None = None
    merged_at: float | None = None
    trace: list[dict[str, Any]] = []
    end_at = 0.0  # episode time (s) at which a run-on after the merge ends
    aborted = False  # a lane change was aborted in this decision period
    retreat = False  # since an abort the ego has not been back at the nudge
    braking = False  # the following guard held the ego back in the last step
    interventions = 0
    events: tuple[str, ...] = ()

    def guard(accel: float, lateral: float) -> tuple[float, float]:
        nonlocal events
        assert guard_cfg is not None
        out = safety.filter_step(obs, accel, lateral, step, grid, guard_cfg, aborted)
        events = out.events
        return out.accel, out.lateral

    k = 0
    while True:
        info = None
        if k % per_decision == 0:
            state: GridState = to_grid(obs, grid)
            if retreat and state.ego_lat <= grid.nudge_units:
                retreat = False
            if retreat:  # tell the planner: the aborted lane change is not committed
                state = safety.clamp_state(state, grid)
            aborted = False
            p0 = time.perf_counter()
            decision = planner.act(state)
            measured = time.perf_counter() - p0
            info = decision.info
            if info.planner_time is None:
                info = replace(info, planner_time=measured)
            action = EgoAction(decision.action) if drives_ego else None
            if action is not None:
                targets = next_targets(targets, action, state.ego_lat, grid)
            for drv in drivers:
                drv.on_decision(state, rng)
            decisions += 1
            rollouts.append(float(info.rollouts or 0))
            ptimes.append(float(measured if info.planner_time is None else info.planner_time))
        events = ()
        if drives_ego:
            g = guard if guard_cfg is not None else None
            pid = control.apply(conn, ego, targets, pid, cfg.pid, limits, width, step, g)
            if "abort" in events and not aborted:
                aborted = retreat = True
                interventions += 1
            if "brake" in events and not braking:
                interventions += 1
            braking = "brake" in events
        else:
            assert handover is not None
            handover.before_step(conn, ego, obs.ego.speed)
        for drv in drivers:
            drv.on_step(conn, obs)
        conn.simulationStep()
        k += 1
        obs = observe(conn, scenario, frame)
        if cfg.trace:
            trace.append(_trace_row(obs, action, info, "+".join(events)))
        contacts = ego_contacts(obs.time, conn.simulation.getCollisions(), ego)
        elapsed = obs.time - t0
        if outcome:  # running on after the merge (cfg.run_on)
            if contacts or elapsed >= end_at - 1e-9 or elapsed >= cfg.max_time - 1e-9:
                break
            continue
        gap = min(gap, min_gap(obs))
        stopped = stopped_time(stopped, obs, step, width, mcfg)
        now_merged = merged(obs, width, mcfg)
        if merged_at is None and now_merged:
            merged_at = elapsed
        if contacts:
            contact = contacts[0]
        timed_out = (
            timed_out_near_obstacle(obs, obstacle_distance(obs), width, mcfg)
            or stopped > mcfg.timeout_stopped
            or elapsed >= cfg.max_time - 1e-9
        )
        outcome = step_outcome(bool(contacts), now_merged, timed_out)
        if outcome is Outcome.MERGE:
            time_to_merge = merged_at
            end_at = elapsed + cfg.run_on
            if cfg.run_on > 0 and elapsed < cfg.max_time - 1e-9:
                continue
        if outcome:
            break
    assert outcome is not None  # the loop ends only on an outcome
    return EpisodeResult(
        scenario=scenario.name,
        seed=seed,
        yielding=d.yielding,
        outcome=outcome,
        time_to_merge=time_to_merge,
        merged_at=merged_at,
        collision=contact is not None,
        collision_at=None if contact is None else round(contact.time - t0, 3),
        collision_type="" if contact is None else contact.kind,
        collision_with="" if contact is None else contact.other,
        timeout=outcome is Outcome.TIMEOUT,
        min_gap=gap,
        decisions=decisions,
        mean_rollouts=float(np.mean(rollouts)) if rollouts else 0.0,
        mean_planner_time=float(np.mean(ptimes)) if ptimes else 0.0,
        sim_time=round(obs.time - t0, 3),
        steps=k,
        wall_time=time.perf_counter() - wall0,
        interventions=interventions,
        trace=tuple(trace),
        context=trace_context(scenario, cfg, t0),
    )


@dataclass(frozen=True)
class RunResult:
    """An episode with the run's context: planner name, backend, SUMO's share of time (s)."""

    planner: str
    backend: str
    episode: EpisodeResult
    sumo_time: float

    def row(self) -> dict[str, Any]:
        """One tidy CSV row (no trace)."""
        e = self.episode
        return {
            "scenario": e.scenario,
            "planner": self.planner,
            "seed": e.seed,
            "backend": self.backend,
            "yielding": e.yielding,
            "outcome": e.outcome,
            "time_to_merge": "" if e.time_to_merge is None else round(e.time_to_merge, 3),
            "merged_at": "" if e.merged_at is None else round(e.merged_at, 3),
            "collision": e.collision,
            "collision_at": "" if e.collision_at is None else e.collision_at,
            "collision_type": e.collision_type,
            "collision_with": e.collision_with,
            "timeout": e.timeout,
            "min_gap": round(e.min_gap, 3),
            "interventions": e.interventions,
            "decisions": e.decisions,
            "mean_rollouts": round(e.mean_rollouts, 3),
            "mean_planner_time": round(e.mean_planner_time, 6),
            "sim_time": e.sim_time,
            "wall_time": round(e.wall_time, 4),
            "sumo_time": round(self.sumo_time, 4),
        }

    def trace_rows(self, **extra: Any) -> list[dict[str, Any]]:
        """The per-step trace, each row followed by the episode's constant columns.

        Constants: scenario, planner, seed, yielding, outcome, time_to_merge (s, "" if
        none), collision_type, collision_with, then ``trace_context`` and ``extra``
        (e.g. ``budget``). One tidy table that pandas reads and
        ``qlk_cosim.plots.episode`` draws without any other file.
        """
        e = self.episode
        const = {
            "scenario": e.scenario,
            "planner": self.planner,
            "seed": e.seed,
            "yielding": e.yielding,
            "outcome": e.outcome,
            "time_to_merge": "" if e.time_to_merge is None else round(e.time_to_merge, 3),
            "collision_type": e.collision_type,
            "collision_with": e.collision_with,
            **dict(e.context),
            **extra,
        }
        return [{**row, **const} for row in e.trace]


def run(
    scenario: str | Path | Scenario,
    planner: Planner,
    planner_name: str,
    seed: int,
    cfg: EpisodeConfig | None = None,
    backend: str = "libsumo",
    gui: bool = False,
    make_drivers: DriverFactory = default_drivers,
    gui_options: GuiOptions | None = None,
    subscribe: bool = True,
) -> RunResult:
    """Load the scenario, open SUMO, run one episode, close SUMO.

    ``gui`` opens sumo-gui (traci) with ``gui_options`` (real-time delay, a view of the
    merge area, an optional screenshot at the end); the results are the same as without.
    ``subscribe``: per-step vehicle state from TraCI subscriptions
    (``qlk_cosim.sim.subscriptions``; the same values, fewer round trips).
    """
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    view = gui_options or GuiOptions()
    extra = sumo_gui_args(view) if gui else ()
    with open_session(sc.sumocfg, seed, backend=backend, gui=gui, extra_args=extra) as session:
        conn = TimedConnection(subscribed(session.conn, sc) if subscribe else session.conn)
        if gui:
            frame_merge_area(session.conn, sc, view)
        result = run_episode(conn, sc, planner, seed, cfg, make_drivers)
        if gui:
            take_screenshot(session.conn, sc, view)
        return RunResult(
            planner=planner_name, backend=session.backend, episode=result, sumo_time=conn.seconds
        )
