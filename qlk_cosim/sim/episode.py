"""The episode loop: every decision (the grid's dt, 1 s) observe -> map -> planner ->
targets; every SUMO step (0.1 s) controller + drivers + metrics (:class:`Episode`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from planner.decision import DecisionInfo
from planner.grid import EgoAction, GridConfig, GridState, stream_speed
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
from qlk_cosim.sim.insertion import (
    INSERT_WAIT,
    InsertionError,
    hold_ego,
    insert_all,
    not_inserted_message,
    place_humans,
)
from qlk_cosim.sim.mapping import observe, obstacle_distance, to_grid
from qlk_cosim.sim.metrics import (
    MERGE_TOL,
    Contact,
    MergeWatch,
    MetricsConfig,
    Phase,
    ego_contacts,
    merged,
    min_gap,
    phase,
    stopped_time,
    timed_out_near_obstacle,
)
from qlk_cosim.sim.planners import (
    Planner,
    controls_ego,
    pid_gains_of,
    planner_grid,
    safety_config_of,
    safety_on,
    sumo_driven,
)
from qlk_cosim.sim.randomize import Draw, draw
from qlk_cosim.sim.scenario import Scenario, load_scenario
from qlk_cosim.sim.session import STEP_LENGTH, TimedConnection, open_session
from qlk_cosim.sim.subscriptions import subscribed
from qlk_cosim.sim.trace import TraceRow, trace_context

#: Re-exported: the episode's start (``qlk_cosim.sim.insertion``).
__all__ = [
    "INSERT_WAIT",
    "Episode",
    "EpisodeConfig",
    "EpisodeResult",
    "InsertionError",
    "RunResult",
    "default_drivers",
    "hold_ego",
    "insert_all",
    "not_inserted_message",
    "place_humans",
    "run",
    "run_episode",
    "step_outcome",
]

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
    #: (``qlk_cosim.nnmpc.data``) and for what a merge leads to (``make roads``): the
    #: planner keeps acting and the trace keeps growing; the time to merge is the merge's,
    #: the gaps and the human's braking are measured on, and a contact ends the episode
    #: as a collision.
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
    aborts: int = 0
    #: The ego's speed (m/s) in the step its centre first crossed into the target lane
    #: (None if it never did), and the hardest braking (m/s^2, >= 0) over the episode of
    #: the target-lane human that follows the ego while it signals or crosses
    #: (``_track_merge``): what tells a merge that fits into the stream from one that
    #: forces it open (issue 33).
    merge_speed: float | None = None
    human_brake_max: float = 0.0
    #: That braking while the ego's body was wholly in its own lane (signalling) and once
    #: it overlapped the target lane (crossing, merged): ``MergeWatch``.
    human_brake_signal: float = 0.0
    human_brake_cross: float = 0.0
    #: The target lane's mean speed (m/s) near the ego as it crossed (``MergeWatch``).
    stream_speed: float | None = None
    #: Time (s) in each phase until the outcome (``metrics.Phase``), in Phase order.
    phase_times: tuple[tuple[str, float], ...] = ()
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


def step_outcome(contact: bool, is_merged: bool, timed_out: bool) -> Outcome | None:
    """The episode's outcome after a step (None = go on): a contact of the ego is a
    collision even if it merged in the same step (the merge is still recorded as
    ``merged_at``); else a merge; else a timeout."""
    if contact:
        return Outcome.COLLISION
    if is_merged:
        return Outcome.MERGE
    return Outcome.TIMEOUT if timed_out else None


@dataclass
class _Tally:
    """What the episode measures as it goes (s, m): per decision and per step."""

    decisions: int = 0
    rollouts: list[float] = field(default_factory=list)
    planner_times: list[float] = field(default_factory=list)
    min_gap: float = math.inf
    stopped: float = 0.0  # s the ego has stood still (metrics.stopped_time)
    contact: Contact | None = None
    merged_at: float | None = None
    time_to_merge: float | None = None
    outcome: Outcome | None = None
    end_at: float = 0.0  # episode time (s) at which a run-on after the merge ends
    interventions: int = 0
    aborts: int = 0  # lane changes the safety layer aborted
    watch: MergeWatch = field(default_factory=MergeWatch)  # merge speed, forced braking
    #: s spent in each phase until the outcome (metrics.Phase; issue 25's split).
    phase_time: dict[Phase, float] = field(default_factory=lambda: dict.fromkeys(Phase, 0.0))
    trace: list[TraceRow] = field(default_factory=list)


@dataclass
class _Guard:
    """The safety layer's state between steps (``qlk_cosim.sim.safety``)."""

    aborted: bool = False  # a lane change was aborted in this decision period
    retreat: bool = False  # since an abort the ego has not been back at the nudge
    braking: bool = False  # the following guard held the ego back in the last step
    events: tuple[str, ...] = ()  # what the layer did in the current step


class Episode:
    """One episode on an open SUMO connection whose simulation has not been stepped.

    :meth:`run` is :meth:`start`, then per 0.1 s step :meth:`decide` (every ``grid.dt``:
    observe -> map -> planner -> targets), :meth:`actuate` (controller with the safety
    layer, or SUMO's models; the human drivers), :meth:`advance` (the simulation step and
    the new observation) and :meth:`score` (metrics and the outcome), until an outcome;
    then :meth:`result`.

    ``place=False`` leaves the humans where SUMO put them (attached to a simulation
    whose humans belong to another client, ``qlk_cosim.sim.attach``). A planner with
    ``controls_ego = False`` (SUMO's own models drive the ego) is set up with
    ``planner.setup(conn, ego, road)`` instead of the take-over; the loop still calls ``act``
    every decision but sends no controller commands and traces no action; it calls
    ``planner.before_step(conn, ego, speed)`` before every simulation step.
    """

    def __init__(
        self,
        conn: Any,
        scenario: Scenario,
        planner: Planner,
        seed: int,
        cfg: EpisodeConfig | None = None,
        make_drivers: DriverFactory = default_drivers,
        place: bool = True,
    ) -> None:
        self.conn = conn
        self.scenario = scenario
        self.planner = planner
        self.seed = seed
        self.cfg = cfg or EpisodeConfig()
        self.make_drivers = make_drivers
        self.place = place
        self.grid = grid_config_for(scenario, self.cfg.grid)
        if (planned_on := _check_planner_grid(planner, self.grid, scenario)) is not None:
            # the controller's lane change is the planner's
            self.grid = replace(self.grid, lane_change_speed=planned_on.lane_change_speed)
        self.draw = draw(scenario, seed, self.cfg.yielding)
        self.rng = np.random.default_rng([seed, 1])  # human policies' sampling
        self.step = STEP_LENGTH
        self.per_decision = max(1, int(round(self.grid.dt / self.step)))
        #: The planner that leaves the ego to SUMO's own models (None: the episode drives it).
        self.handover = sumo_driven(planner)
        if self.handover is None and not controls_ego(planner):
            raise TypeError(f"{type(planner).__name__}: controls_ego is False but it has no setup")
        self.drives_ego = self.handover is None
        #: The layer's parameters: the planner's own (its option rss_human_brake), else
        #: the episode's; None where the layer is off.
        self.guard_cfg = (
            safety_config_of(planner) or self.cfg.safety
            if self.drives_ego and safety_on(planner) and self.cfg.safety is not None
            else None
        )
        #: The speed controller's gains: the planner's own (its option controller_kp),
        #: else the episode's.
        self.pid_gains = pid_gains_of(planner) or self.cfg.pid
        self.tally = _Tally()
        self.guard = _Guard()
        self.targets = control.Targets()
        self.pid = control.PidState()
        self.action: EgoAction | None = None
        self.k = 0  # SUMO steps since the start
        self.k0 = 0  # the step decisions count from (the end of a lead-in)
        #: The ego is on its lead-in (``Corridor.lead_in``): SUMO's own car-following
        #: drives it, in its lane, until it reaches the corridor's first edge.
        self.leading = False
        #: The ego left its corridor during the run-on (:meth:`advance`).
        self.left = False

    # ------------------------------------------------------------------ the steps
    def start(self) -> None:
        """Insert every vehicle, take over the ego (or hand it to SUMO), place the humans,
        set up the drivers and observe the first state."""
        conn, sc, ego = self.conn, self.scenario, self.scenario.ego_id
        self.wall0 = time.perf_counter()
        self.t0 = insert_all(conn, sc)
        lead_in = sc.road.lead_in
        if self.handover is not None:
            self.handover.setup(conn, ego, sc.road)
        elif lead_in is not None and observe(conn, sc).ego.s < lead_in:
            self.leading = True  # SUMO's own speed model (insert_all held it), no lane changes
            conn.vehicle.setSpeedMode(ego, 31)
            conn.vehicle.setLaneChangeMode(ego, 0)
        else:
            control.take_over(conn, ego)
        conn.vehicle.setAcceleration(ego, 0.0, self.step)  # hold the ego while humans are placed
        if self.place:
            place_humans(conn, sc, self.draw)
        self.limits = control.read_limits(conn, ego, self.grid.heading_max)
        self.drivers = list(self.make_drivers(sc, self.draw))
        for drv in self.drivers:
            drv.setup(conn)
        self.planner.reset()
        self.obs = observe(conn, sc)
        # An ego that departs moving (on an acceleration lane, say) keeps its speed until
        # the planner changes it: the first speed target is its own speed on the grid.
        v0 = min(max(round(self.grid.steps(self.obs.ego.speed)), 0), self.grid.v_max)
        self.targets = replace(self.targets, speed=float(self.grid.mps(v0)))
        self.tally.min_gap = min_gap(self.obs)
        # The placement step (the ego held) is on the episode clock: in the first phase.
        first = phase(self.obs, self.grid.nudge, False, self.cfg.metrics)
        self.tally.phase_time[first] += self.obs.time - self.t0

    def decide(self) -> DecisionInfo | None:
        """At a decision step: the planner's action on the grid state, the controller's
        new targets, the drivers' decisions; the decision's info (None between)."""
        if (self.k - self.k0) % self.per_decision:
            return None
        grid, guard, tally = self.grid, self.guard, self.tally
        state: GridState = to_grid(self.obs, grid)
        if self.leading:  # no decision yet: the humans' drivers go on deciding
            for drv in self.drivers:
                drv.on_decision(state, self.rng)
            return None
        if guard.retreat and state.ego_lat <= grid.nudge_units:
            guard.retreat = False
        if guard.retreat:  # tell the planner: the aborted lane change is not committed
            state = safety.clamp_state(state, grid)
        if self.guard_cfg is not None:  # a lane change the layer would abort at once
            unsafe = safety.unsafe_vehicles(self.obs, self.guard_cfg)
            state = replace(state, gap_unsafe=bool(unsafe), unsafe=unsafe)
        guard.aborted = False
        p0 = time.perf_counter()
        decision = self.planner.act(state)
        measured = time.perf_counter() - p0
        own = decision.info.planner_time  # a planner may report its own search time
        planner_time = measured if own is None else own
        info = replace(decision.info, planner_time=planner_time)
        self.action = EgoAction(decision.action) if self.drives_ego else None
        if self.action is not None:
            self.targets = control.next_targets(
                self.targets, self.action, state.ego_lat, grid, stream_speed(state)
            )
        for drv in self.drivers:
            drv.on_decision(state, self.rng)
        tally.decisions += 1
        tally.rollouts.append(float(info.rollouts or 0))
        tally.planner_times.append(planner_time)
        return info

    def _filter(self, accel: float, lateral: float) -> tuple[float, float]:
        """The safety layer on the controller's command for this step."""
        assert self.guard_cfg is not None
        out = safety.filter_step(
            self.obs, accel, lateral, self.step, self.grid, self.guard_cfg, self.guard.aborted
        )
        self.guard.events = out.events
        return out.accel, out.lateral

    def actuate(self) -> None:
        """The ego's commands for this step (controller and safety layer, or SUMO's own
        models), then the human drivers'."""
        conn, ego, guard = self.conn, self.scenario.ego_id, self.guard
        guard.events = ()
        if self.handover is not None:
            self.handover.before_step(conn, ego, self.obs.ego.speed)
        elif self.leading:
            pass  # SUMO drives the ego along its lead-in
        else:
            g = self._filter if self.guard_cfg is not None else None
            road = self.scenario.road
            self.pid = control.apply(
                conn, ego, self.targets, self.pid, self.pid_gains, self.limits, road, self.step, g
            )
            if "abort" in guard.events and not guard.aborted:
                guard.aborted = guard.retreat = True
                self.tally.interventions += 1
                self.tally.aborts += 1
            if "brake" in guard.events and not guard.braking:
                self.tally.interventions += 1
            guard.braking = "brake" in guard.events
        for drv in self.drivers:
            drv.on_step(conn, self.obs)

    def advance(self, info: DecisionInfo | None) -> None:
        """One SUMO step; the new observation (and its trace row). In the run-on after
        the merge an ego that left its corridor (at its route's end SUMO removes it) ends
        the episode (``self.left``) with the observation before."""
        self.conn.simulationStep()
        self.k += 1
        if self.tally.outcome is not None and not self._ego_on_corridor():
            self.left = True
            return
        self.obs = observe(self.conn, self.scenario)
        lead_in = self.scenario.road.lead_in
        if self.leading and lead_in is not None and self.obs.ego.s >= lead_in:
            self._end_lead_in()
        if self.cfg.trace:
            row = TraceRow(self.obs, self.action, info, "+".join(self.guard.events))
            self.tally.trace.append(row)

    def _ego_on_corridor(self) -> bool:
        """Whether the ego is still in the network, on a lane of its corridor."""
        conn, ego = self.conn, self.scenario.ego_id
        if ego not in conn.vehicle.getIDList():
            return False
        return self.scenario.road.span(conn.vehicle.getLaneID(ego)) is not None

    def _end_lead_in(self) -> None:
        """The ego reached the corridor's first edge: the controller takes it over at its
        own speed, and the planner decides at once."""
        self.leading = False
        control.take_over(self.conn, self.scenario.ego_id)
        v0 = min(max(round(self.grid.steps(self.obs.ego.speed)), 0), self.grid.v_max)
        self.targets = replace(self.targets, speed=float(self.grid.mps(v0)), lateral=0.0)
        self.pid = control.PidState()
        self.k0 = self.k

    def score(self) -> bool:
        """Metrics after the step; True when the episode is over."""
        obs, cfg, tally = self.obs, self.cfg, self.tally
        mcfg, width = cfg.metrics, self.scenario.lane_width
        contacts = ego_contacts(
            obs.time, self.conn.simulation.getCollisions(), self.scenario.ego_id
        )
        elapsed = obs.time - self.t0
        tally.watch.update(obs, width, self.step)
        if tally.outcome and self.left:  # the ego left its corridor in the run-on
            return True
        if tally.outcome:  # running on after the merge (cfg.run_on)
            # what the merge leads to is still measured: the gaps, and a contact, which
            # makes the run a collision (a cut-in rear-ended a second later is no merge)
            tally.min_gap = min(tally.min_gap, min_gap(obs))
            if contacts:
                tally.contact = contacts[0]
                tally.outcome, tally.time_to_merge = Outcome.COLLISION, None
            return bool(
                contacts or elapsed >= tally.end_at - 1e-9 or elapsed >= cfg.max_time - 1e-9
            )
        tally.min_gap = min(tally.min_gap, min_gap(obs))
        now = phase(obs, self.grid.nudge, self.guard.retreat, mcfg)
        tally.phase_time[now] += self.step
        tally.stopped = stopped_time(tally.stopped, obs, self.step, width, mcfg)
        now_merged = merged(obs, width, mcfg)
        if tally.merged_at is None and now_merged:
            tally.merged_at = elapsed
        if contacts:
            tally.contact = contacts[0]
        timed_out = (
            timed_out_near_obstacle(obs, obstacle_distance(obs), width, mcfg)
            or tally.stopped > mcfg.timeout_stopped
            or elapsed >= cfg.max_time - 1e-9
        )
        tally.outcome = step_outcome(bool(contacts), now_merged, timed_out)
        if tally.outcome is Outcome.MERGE:
            tally.time_to_merge = tally.merged_at
            tally.end_at = elapsed + cfg.run_on
            if cfg.run_on > 0 and elapsed < cfg.max_time - 1e-9:
                return False
        return tally.outcome is not None

    # ------------------------------------------------------------------ the whole
    def run(self) -> EpisodeResult:
        """Start, step until an outcome, and return the result."""
        self.start()
        while True:
            info = self.decide()
            self.actuate()
            self.advance(info)
            if self.score():
                return self.result()

    def result(self) -> EpisodeResult:
        """The episode's outcome and measurements (after :meth:`run`)."""
        t, t0 = self.tally, self.t0
        assert t.outcome is not None  # the loop ends only on an outcome
        contact = t.contact
        return EpisodeResult(
            scenario=self.scenario.name,
            seed=self.seed,
            yielding=self.draw.yielding,
            outcome=t.outcome,
            time_to_merge=t.time_to_merge,
            merged_at=t.merged_at,
            collision=contact is not None,
            collision_at=None if contact is None else round(contact.time - t0, 3),
            collision_type="" if contact is None else contact.kind,
            collision_with="" if contact is None else contact.other,
            timeout=t.outcome is Outcome.TIMEOUT,
            min_gap=t.min_gap,
            decisions=t.decisions,
            mean_rollouts=float(np.mean(t.rollouts)) if t.rollouts else 0.0,
            mean_planner_time=float(np.mean(t.planner_times)) if t.planner_times else 0.0,
            sim_time=round(self.obs.time - t0, 3),
            steps=self.k,
            wall_time=time.perf_counter() - self.wall0,
            interventions=t.interventions,
            aborts=t.aborts,
            merge_speed=t.watch.merge_speed,
            human_brake_max=t.watch.human_brake,
            human_brake_signal=t.watch.brake_signal,
            human_brake_cross=t.watch.brake_cross,
            stream_speed=t.watch.stream_speed,
            phase_times=tuple((str(p), round(s, 3)) for p, s in t.phase_time.items()),
            trace=tuple(r.as_dict() for r in t.trace),
            context=trace_context(self.scenario, self.cfg.metrics, t0),
        )


def _check_planner_grid(
    planner: Planner, grid: GridConfig, scenario: Scenario
) -> GridConfig | None:
    """The grid ``planner`` plans on (None if it has none); ValueError unless that is the
    scenario's grid (its collision margin is its own choice: safety false -> 0; so are its
    model of the humans' ``ego_margin_weight`` and its ``lane_change_speed``)."""
    planned_on = planner_grid(planner)
    if planned_on is None:
        return None
    own = replace(
        planned_on,
        collision_margin=grid.collision_margin,
        ego_margin_weight=grid.ego_margin_weight,
        lane_change_speed=grid.lane_change_speed,
    )
    if own != grid:
        raise ValueError(
            f"{scenario.sumocfg.name}: the planner's grid config differs from the scenario's "
            "(build it with make_planner(..., grid=grid_config_for(scenario)))"
        )
    return planned_on


def run_episode(
    conn: Any,
    scenario: Scenario,
    planner: Planner,
    seed: int,
    cfg: EpisodeConfig | None = None,
    make_drivers: DriverFactory = default_drivers,
    place: bool = True,
) -> EpisodeResult:
    """Run one :class:`Episode` on an open SUMO connection (see there)."""
    return Episode(conn, scenario, planner, seed, cfg, make_drivers, place).run()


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
            "aborts": e.aborts,
            "merge_speed": "" if e.merge_speed is None else round(e.merge_speed, 3),
            "human_brake_max": round(e.human_brake_max, 3),
            "human_brake_signal": round(e.human_brake_signal, 3),
            "human_brake_cross": round(e.human_brake_cross, 3),
            "stream_speed": "" if e.stream_speed is None else round(e.stream_speed, 3),
            **{f"t_{name}": s for name, s in e.phase_times},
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
        conn = TimedConnection(subscribed(session.conn) if subscribe else session.conn)
        if gui:
            frame_merge_area(session.conn, sc, view)
        result = run_episode(conn, sc, planner, seed, cfg, make_drivers)
        if gui:
            take_screenshot(session.conn, sc, view)
        return RunResult(
            planner=planner_name, backend=session.backend, episode=result, sumo_time=conn.seconds
        )
