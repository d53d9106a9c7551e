"""The planner protocol the episode loop drives, scripted planners, and the name registry.

A planner (:class:`Planner`) has ``reset()`` and ``act(state: GridState) -> Decision``;
``Decision.info`` (:class:`planner.decision.DecisionInfo`) carries ``rollouts``,
``planner_time`` (s) and ``beliefs`` ({human id: {k: p}}). A planner whose
``controls_ego`` is False leaves the ego to SUMO's own models (:class:`SumoDriven`: it has
``setup(conn, ego)`` and ``before_step(conn, ego, speed)``; see
:class:`SumoLaneChangePlanner`).
Planners are created by name with ``make_planner(name, seed, grid=..., **kw)``; ``grid``
is the scenario's grid config (``qlk_cosim.sim.geometry.grid_config_for``), and the episode
refuses a planner whose grid (``planner_grid``) differs from the scenario's.

Every planner the episode drives takes the option ``safety`` (default true, issue 9):
false switches off the controller's safety layer for its episodes
(``qlk_cosim.sim.safety``), the grid's collision margin (``GridConfig.collision_margin``
= 0) and, for the ql-k planners, the search's chance constraint (``MctsConfig.delta``
= None) and the grid's prediction of the layer (``MctsConfig.rss_abort``, ``gap_forecast``
off unless given): the planner as it was before issue 9, for an ablation column. The same planners
take ``collision_margin`` (m, default the grid's 1 m): the grid's margin alone, with the
layer and the chance constraint left as they are, to measure what each part costs. And
``rss_human_brake`` (m/s^2, default the layer's 4): the braking the layer counts on from a
human behind the ego's lane change (``SafetyConfig.human_brake``), for the layer of the
planner's episodes and, for the ql-k planners, the grid's prediction of it
(``MctsConfig.rss``, with ``rss_abort``); likewise ``rss_follower_gap`` (m) and
``rss_follower_headway`` (s, default 0 and 0): the gap a human behind keeps at least,
``SafetyConfig.follower_gap + follower_headway * its speed``. And ``controller_kp``
(m/s^2 per m/s, default the controller's 2): the speed controller's proportional gain in
the planner's episodes (``qlk_cosim.sim.control.PidGains.kp``; at 2 the ego reaches about
2.5 m/s of a 3 m/s speed step within a 1 s period, at 10 the whole step where its accel
allows). The ql-k planners also take
``ego_margin_weight`` (``GridConfig.ego_margin_weight``, per step): the level-k models'
cost of an ego cutting in short of a human's safe gap, a parameter of the humans' model
(their Q tables; in belief runs also of the simulated ql-k humans), not of the scenario;
and ``lane_change_speed`` (``GridConfig.lane_change_speed``: "keep" the speed over the
lane-change step; "match": an ego slower than the stream speeds up toward it, in its
search, in the humans' model of it and in the episode's controller; "match-search": in its
search and controller only).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any, ClassVar, Protocol, runtime_checkable

from planner.decision import Decision, DecisionInfo
from planner.grid import LANE_CHANGE_SPEEDS, EgoAction, GridConfig, GridState, speed_action
from planner.rss import SafetyConfig
from qlk_cosim.sim.control import PidGains
from qlk_cosim.sim.road import Corridor

__all__ = [
    "Decision",
    "DecisionInfo",
    "Planner",
    "SumoDriven",
    "make_planner",
    "planner_grid",
    "planner_names",
    "sumo_driven",
]


class Planner(Protocol):
    """What the episode drives: a fresh start per episode, one decision per period."""

    def reset(self) -> None: ...

    def act(self, state: GridState) -> Decision: ...


@runtime_checkable
class SumoDriven(Protocol):
    """A planner that leaves the ego to SUMO's own models (``controls_ego`` False)."""

    controls_ego: bool

    def reset(self) -> None: ...

    def act(self, state: GridState) -> Decision: ...

    def setup(self, conn: Any, ego: str, road: Corridor | None = None) -> None: ...

    def before_step(self, conn: Any, ego: str, speed: float) -> None: ...


def sumo_driven(planner: Planner) -> SumoDriven | None:
    """``planner`` as a :class:`SumoDriven` planner if SUMO drives its ego, else None."""
    if isinstance(planner, SumoDriven) and not planner.controls_ego:
        return planner
    return None


#: The default grid's speed steps, for scripted planners made without a grid.
DEFAULT_EGO_DV: tuple[int, ...] = GridConfig().ego_dv


@dataclass
class KeepLanePlanner:
    """Drives straight at ``cruise`` m/s and never changes lane."""

    cruise: int = 5
    dv: tuple[int, ...] = DEFAULT_EGO_DV  # the grid's GridConfig.ego_dv (m/s per step)

    def reset(self) -> None:
        pass

    def act(self, state: GridState) -> Decision:
        return Decision(speed_action(state.ego_v, self.cruise, self.dv))


@dataclass
class AlwaysMergePlanner:
    """Requests the lane change as soon as the ego moves (a standing car cannot move
    sideways) and until it is committed, then holds ``cruise`` m/s."""

    cruise: int = 5
    dv: tuple[int, ...] = DEFAULT_EGO_DV  # the grid's GridConfig.ego_dv (m/s per step)

    def reset(self) -> None:
        pass

    def act(self, state: GridState) -> Decision:
        if state.ego_lat <= 1 and state.ego_v > 0:  # not past the nudge yet
            return Decision(EgoAction.LANE_CHANGE)
        return Decision(speed_action(state.ego_v, self.cruise, self.dv))


@dataclass
class GapMergePlanner:
    """Scripted placeholder: cruise, indicate, change lane when the target lane is free.

    Free means no target-lane human whose front bumper is within [-rear_gap, front_gap]
    m of the ego's front bumper. Slows down when the obstacle is near and no gap is free.
    Lateral actions only while moving (a standing car cannot move sideways).
    """

    cruise: int = 5
    dv: tuple[int, ...] = DEFAULT_EGO_DV  # the grid's GridConfig.ego_dv (m/s per step)
    rear_gap: int = 10
    front_gap: int = 8
    brake_distance: int = 25

    def reset(self) -> None:
        pass

    def act(self, state: GridState) -> Decision:
        blocked = any(h.lane == 1 and -self.rear_gap <= h.x <= self.front_gap for h in state.humans)
        moving = state.ego_v > 0
        if state.ego_lat == 0 and moving:
            return Decision(EgoAction.INDICATE)
        if not blocked and state.ego_lat <= 1 and moving:
            return Decision(EgoAction.LANE_CHANGE)
        if blocked and state.obstacle_d <= self.brake_distance and state.ego_v > 1:
            return Decision(EgoAction.DECEL)
        return Decision(speed_action(state.ego_v, self.cruise, self.dv))


#: SUMO's default speed mode (all safety checks on).
SUMO_DEFAULT_SPEED_MODE = 31
#: SUMO's default lane-change mode (strategic, cooperative, speed-gain, keep-right; safe).
SUMO_DEFAULT_LANE_CHANGE_MODE = 0b011001010101


def planner_grid(planner: object) -> GridConfig | None:
    """The grid config ``planner`` plans on (its ``grid`` or ``config.grid``); None if it
    has none (scripted planners, SUMO's own model)."""
    grid = getattr(planner, "grid", None)
    if grid is None:
        grid = getattr(getattr(planner, "config", None), "grid", None)
    return grid if isinstance(grid, GridConfig) else None


def safety_on(planner: object) -> bool:
    """Whether the episode runs the controller's safety layer for ``planner`` (its
    ``safety``, default True; see the module docstring)."""
    return bool(getattr(planner, "safety", True))


def safety_config_of(planner: object) -> SafetyConfig | None:
    """The safety layer's parameters ``planner`` carries (its options RSS_OPTIONS);
    None: the episode's own."""
    return getattr(planner, "safety_config", None)


def pid_gains_of(planner: object) -> PidGains | None:
    """The speed controller's gains ``planner`` carries (its option ``controller_kp``);
    None: the episode's own."""
    return getattr(planner, "pid_gains", None)


def controls_ego(planner: object) -> bool:
    """Whether the episode loop drives the ego for ``planner`` (``controls_ego``, default True)."""
    return bool(getattr(planner, "controls_ego", True))


@dataclass
class SumoLaneChangePlanner:
    """SUMO's own models drive the ego: what a SUMO user gets by default (``sumo-lc``).

    ``controls_ego`` is False: the episode loop does not take the ego over, sends no
    controller commands and only observes; ``act`` is called for the record and its
    action is ignored. ``setup`` restores SUMO's default speed mode (safety checks on) and
    lane-change mode (SL2015 strategic / speed-gain changes) and caps the ego's speed at
    ``max_speed`` m/s (``make_planner`` passes the grid's v_max, as fast as our planners may
    go; None keeps the vType's). SUMO leaves lane 0 for the stopped vehicle by itself
    (speed gain), so no changeLane request is needed where the ego's lane has one
    neighbour. Where it has lanes on both sides along its route (``Corridor.two_sided``:
    three lanes, the ego in the middle), SUMO would choose the side itself (SL2015 keeps
    right); there ``before_step`` asks for the target lane (``changeLane``, which SUMO
    carries out when its own safety checks allow), as a SUMO user directs a car to a lane.

    ``heading_max`` (rad; ``make_planner`` passes the grid's): the kinematic rule our
    controller obeys, |v_lat| <= v * tan(heading_max), held for SUMO's SL2015 too by
    ``before_step``, which sets the ego's maxSpeedLat to min(vType's, v * tan(heading_max))
    before every simulation step. Without it SL2015 moves the ego sideways at up to 0.84
    of its forward speed on the 50 m bend (checked from fcd). SUMO's
    ``lcMaxSpeedLatFactor`` set at run time had no measurable effect. None: SUMO's own
    lateral speeds.
    """

    max_speed: float | None = None
    heading_max: float | None = None
    controls_ego: ClassVar[bool] = False
    _max_speed_lat: float = field(default=0.0, init=False, repr=False)
    _tan_heading: float | None = field(default=None, init=False, repr=False)
    _targets: dict[str, int] = field(default_factory=dict, init=False, repr=False)

    def reset(self) -> None:
        pass

    def setup(self, conn: Any, ego: str, road: Corridor | None = None) -> None:
        """Hand the ego to SUMO's car-following and lane-change models (``road``: the
        corridor, to direct the ego to its target lane where it has two sides)."""
        self._targets = dict(road.target_index) if road is not None and road.two_sided else {}
        conn.vehicle.setSpeedMode(ego, SUMO_DEFAULT_SPEED_MODE)
        conn.vehicle.setLaneChangeMode(ego, SUMO_DEFAULT_LANE_CHANGE_MODE)
        if self.max_speed is not None:
            conn.vehicle.setMaxSpeed(ego, self.max_speed)
        self._max_speed_lat = conn.vehicle.getMaxSpeedLat(ego)
        self._tan_heading = None if self.heading_max is None else math.tan(self.heading_max)

    def before_step(self, conn: Any, ego: str, speed: float) -> None:
        """Bound the ego's lateral speed (m/s) by its forward ``speed`` m/s (class doc)."""
        if self._tan_heading is not None:
            lat = min(self._max_speed_lat, max(speed, 0.0) * self._tan_heading)
            conn.vehicle.setMaxSpeedLat(ego, max(lat, 1e-3))
        if self._targets:
            index = self._targets.get(conn.vehicle.getRoadID(ego))
            if index is not None and conn.vehicle.getLaneIndex(ego) != index:
                conn.vehicle.changeLane(ego, index, 1.0)

    def act(self, state: GridState) -> Decision:
        return Decision(EgoAction.KEEP, DecisionInfo(rollouts=0))


def _cv_mpc(seed: int, grid: GridConfig, **kw: Any) -> Planner:
    """Conservative constant-velocity MPC (NNMPC without its learned interaction model);
    ``kw``: MpcConfig fields.

    Deterministic, so ``seed`` is ignored.
    """
    from planner.baselines import ConservativeMpcPlanner, MpcConfig

    return ConservativeMpcPlanner(MpcConfig(grid=grid, **kw))


def _nnmpc(seed: int, grid: GridConfig, **kw: Any) -> Planner:
    """NNMPC: the MPC's plans scored on the GRU predictor; ``kw``: NnMpcConfig fields.

    Deterministic, so ``seed`` is ignored.
    """
    from planner.nnmpc.mpc import NnMpcConfig, NnMpcPlanner

    planner = NnMpcPlanner(NnMpcConfig(grid=grid, **kw))
    planner.predictor  # noqa: B018 -- load and check the weights now, not mid-episode
    return planner


def _scripted(cls: type) -> Callable[..., Planner]:
    def factory(seed: int, grid: GridConfig, **kw: Any) -> Planner:
        kw.setdefault("dv", grid.ego_dv)
        return cls(**kw)

    return factory


def _sumo_lc(seed: int, grid: GridConfig, **kw: Any) -> Planner:
    """SUMO's own models; the ego's speed capped at the grid's v_max unless ``max_speed``,
    its lateral speed by the grid's heading limit unless ``heading_max``."""
    kw.setdefault("max_speed", grid.mps(float(grid.v_max)))
    kw.setdefault("heading_max", float(grid.heading_max))
    return SumoLaneChangePlanner(**kw)


def _qlk(phi: float | None) -> Callable[..., Planner]:
    """ql-k planner factory; ``phi=None`` keeps the default information-gain weight.

    Keyword arguments: ``budget`` (a :class:`planner.budget.Budget`), and any
    ``MctsConfig`` field (``horizon``, ``gamma``, ``c_uct``, ``phi``...).
    """

    def factory(seed: int, grid: GridConfig, **kw: Any) -> Planner:
        from planner.agent import QlkPlanner

        return QlkPlanner(_qlk_config(phi, kw, grid), seed=seed)

    return factory


def _qlk_config(phi: float | None, kw: dict[str, Any], grid: GridConfig | None = None) -> Any:
    """The PlannerConfig of a ql-k planner on ``grid`` (default ``GridConfig()``) from
    ``kw`` (MctsConfig and PlannerConfig fields)."""
    from dataclasses import fields

    from planner.agent import PlannerConfig
    from planner.mcts import MctsConfig

    kw = dict(kw)
    base = PlannerConfig(grid=grid or GridConfig())
    mcts_names = {f.name for f in fields(MctsConfig)}
    mcts_kw = {k: kw.pop(k) for k in list(kw) if k in mcts_names}
    if phi is not None:
        mcts_kw["phi"] = phi
    return replace(base, mcts=replace(base.mcts, **mcts_kw), **kw)


def _factories() -> dict[str, Callable[..., Planner]]:
    """Registered planner names -> ``factory(seed, **kw)``."""
    return {
        "qlk": _qlk(None),
        "qlk-noig": _qlk(0.0),
        "keep-lane": _scripted(KeepLanePlanner),
        "always-merge": _scripted(AlwaysMergePlanner),
        "scripted": _scripted(GapMergePlanner),
        "cv-mpc": _cv_mpc,
        "nnmpc": _nnmpc,
        "sumo-lc": _sumo_lc,
    }


#: Planners that take the option ``safety`` (every one the episode drives).
SAFETY_PLANNERS = ("qlk", "qlk-noig", "keep-lane", "always-merge", "scripted", "cv-mpc", "nnmpc")

#: Planner options that set the safety layer's parameters (and, for the ql-k planners, the
#: grid's prediction of the layer): option -> ``SafetyConfig`` field.
RSS_OPTIONS = {
    "rss_human_brake": "human_brake",
    "rss_follower_gap": "follower_gap",
    "rss_follower_headway": "follower_headway",
}

#: Planners that take a search budget (``budget``, a :class:`planner.budget.Budget`) and hold
#: beliefs over the humans' levels.
QLK_PLANNERS = ("qlk", "qlk-noig")


def planner_names() -> tuple[str, ...]:
    return tuple(sorted(_factories()))


def make_planner(name: str, seed: int, grid: GridConfig | None = None, **kw: Any) -> Planner:
    """Create the planner registered as ``name`` for the grid ``grid`` (default
    ``GridConfig()``, the 3.5 m paper road); scripted planners ignore ``seed``.

    ``safety=False`` (not for ``sumo-lc``, whose safety is SUMO's): the pre-issue-9
    planner (module docstring). Raises KeyError naming the unknown planner and the known
    ones.
    """
    factories = _factories()
    if name not in factories:
        raise KeyError(f"planner: unknown name {name!r} (known: {', '.join(planner_names())})")
    safety = kw.pop("safety", True)
    grid = _safety_grid(name, grid or GridConfig(), safety, kw.pop("collision_margin", None))
    grid = _model_grid(name, grid, kw.pop("ego_margin_weight", None))
    grid = _crossing_grid(name, grid, kw.pop("lane_change_speed", None))
    rss = _safety_layer(name, safety, {k: kw.pop(k) for k in RSS_OPTIONS if k in kw})
    pid = _controller(name, kw.pop("controller_kp", None))
    if not safety and name in QLK_PLANNERS:
        kw["delta"] = None
        # no layer to predict: the grid's lane change goes as its contact test lets it
        kw.setdefault("rss_abort", False)
        kw.setdefault("gap_forecast", 0)
    if rss is not None and name in QLK_PLANNERS:
        kw["rss"] = rss
    planner = factories[name](seed=seed, grid=grid, **kw)
    if not safety:
        planner.safety = False  # type: ignore[attr-defined]
    if rss is not None:
        planner.safety_config = rss  # type: ignore[attr-defined]
    if pid is not None:
        planner.pid_gains = pid  # type: ignore[attr-defined]
    return planner


def _controller(name: str, kp: float | None) -> PidGains | None:
    """The speed controller's gains that ``controller_kp`` (m/s^2 per m/s of speed error)
    gives planner ``name``; None for the episode's. ValueError for a planner the episode
    does not drive."""
    if kp is None:
        return None
    if name not in SAFETY_PLANNERS:
        raise ValueError(f"planner {name}: option controller_kp is not available")
    return PidGains(kp=float(kp))


def _safety_layer(name: str, safety: bool, given: dict[str, Any]) -> SafetyConfig | None:
    """The safety layer's parameters that the options ``given`` (:data:`RSS_OPTIONS`) give
    planner ``name``; None for the default layer. ValueError for a planner without the
    layer or with ``safety`` false."""
    if not given:
        return None
    key = next(iter(given))
    if name not in SAFETY_PLANNERS:
        raise ValueError(f"planner {name}: option {key} is not available")
    if not safety:
        raise ValueError(f"planner {name}: {key} with safety false (no layer)")
    return SafetyConfig(**{RSS_OPTIONS[k]: float(v) for k, v in given.items()})


def _safety_grid(name: str, grid: GridConfig, safety: bool, margin: float | None) -> GridConfig:
    """``grid`` with the collision margin that ``safety`` and ``collision_margin`` (m)
    give planner ``name``; ValueError for an option the planner lacks, a margin together
    with ``safety`` false, or a margin the grid refuses."""
    if (not safety or margin is not None) and name not in SAFETY_PLANNERS:
        option = "safety" if not safety else "collision_margin"
        raise ValueError(f"planner {name}: option {option} is not available")
    if margin is not None and not safety:
        raise ValueError(f"planner {name}: collision_margin with safety false (which sets 0)")
    if not safety:
        return replace(grid, collision_margin=0.0)
    return grid if margin is None else replace(grid, collision_margin=float(margin))


def _model_grid(name: str, grid: GridConfig, margin_weight: float | None) -> GridConfig:
    """``grid`` with the humans' model's ``ego_margin_weight`` (ql-k planners only:
    ValueError for another)."""
    if margin_weight is None:
        return grid
    if name not in QLK_PLANNERS:
        raise ValueError(f"planner {name}: option ego_margin_weight is not available")
    return replace(grid, ego_margin_weight=float(margin_weight))


def _crossing_grid(name: str, grid: GridConfig, speed: str | None) -> GridConfig:
    """``grid`` with the ego's ``lane_change_speed`` (ql-k planners only: ValueError for
    another, or for a value not in LANE_CHANGE_SPEEDS)."""
    if speed is None:
        return grid
    if name not in QLK_PLANNERS:
        raise ValueError(f"planner {name}: option lane_change_speed is not available")
    if speed not in LANE_CHANGE_SPEEDS:
        raise ValueError(
            f"lane_change_speed: must be one of {', '.join(LANE_CHANGE_SPEEDS)}, got {speed!r}"
        )
    return replace(grid, lane_change_speed=speed)


def _option_classes(name: str) -> tuple[type, ...]:
    """The dataclasses whose fields are the options of planner ``name``."""
    if name in QLK_PLANNERS:
        from planner.agent import PlannerConfig
        from planner.mcts import MctsConfig

        return (MctsConfig, PlannerConfig)
    if name == "cv-mpc":
        from planner.baselines import MpcConfig

        return (MpcConfig,)
    if name == "nnmpc":
        from planner.nnmpc.mpc import NnMpcConfig

        return (NnMpcConfig,)
    classes = {
        "keep-lane": KeepLanePlanner,
        "always-merge": AlwaysMergePlanner,
        "scripted": GapMergePlanner,
        "sumo-lc": SumoLaneChangePlanner,
    }
    return (classes[name],)


def planner_options(name: str) -> dict[str, Any]:
    """Options of planner ``name`` settable from a config: field name -> type hint.

    Nested configs (``grid``, ``mcts``) and the budget (set by ``budget``) are not options;
    ``phi`` is fixed at 0 for ``qlk-noig``. The planners the episode drives also take
    ``safety`` and ``collision_margin`` (the grid's, m; ``make_planner``).
    """
    import typing
    from dataclasses import fields, is_dataclass

    out: dict[str, Any] = {}
    for cls in _option_classes(name):
        hints = typing.get_type_hints(cls)
        for f in fields(cls):
            hint = hints[f.name]
            if is_dataclass(hint) or f.name.startswith("_") or not f.init:
                continue  # nested configs, the budget, private state
            out[f.name] = hint
    if name == "qlk-noig":
        out.pop("phi", None)
    if name in QLK_PLANNERS:
        out["ego_margin_weight"] = float
        out["lane_change_speed"] = str
    if name in SAFETY_PLANNERS:
        out["safety"] = bool
        out["collision_margin"] = float
        out.update({k: float for k in RSS_OPTIONS})
        out["controller_kp"] = float
    return out


class PlannerOptionError(ValueError):
    """A bad planner option: ``key`` (None: the combination) and ``why``."""

    def __init__(self, key: str | None, why: str) -> None:
        super().__init__(f"{key}: {why}" if key else why)
        self.key = key
        self.why = why


def check_planner_kwargs(name: str, kw: dict[str, Any]) -> None:
    """Raise PlannerOptionError unless ``kw`` are valid options of planner ``name``.

    Checks names and types, then builds the planner's config (not the planner: no Q
    tables), so value ranges are checked as the planner itself checks them.
    """
    from qlk_cosim.sim.option_bounds import bound_error
    from qlk_cosim.sim.option_types import type_error

    options = planner_options(name)
    for key, value in kw.items():
        if key not in options:
            allowed = ", ".join(sorted(options)) or "none"
            raise PlannerOptionError(key, f"not an option of {name} (options: {allowed})")
        why = type_error(value, options[key])
        if why:
            raise PlannerOptionError(key, why)
    if name in QLK_PLANNERS:
        if kw.get("k_max", 1) < 1:
            raise PlannerOptionError("k_max", f"must be >= 1, got {kw['k_max']!r}")
        if any(x <= 0 for x in kw.get("lambdas", ())):
            raise PlannerOptionError("lambdas", f"must be > 0, got {kw['lambdas']!r}")
    kw_all = dict(kw)
    if "collision_margin" in kw:
        if why := bound_error(name, "collision_margin", kw["collision_margin"]):
            raise PlannerOptionError("collision_margin", why)
        try:
            _safety_grid(name, GridConfig(), kw.get("safety", True), kw["collision_margin"])
        except ValueError as exc:
            raise PlannerOptionError("collision_margin", str(exc)) from exc
    if "controller_kp" in kw:
        try:
            _controller(name, kw["controller_kp"])
        except ValueError as exc:
            raise PlannerOptionError("controller_kp", str(exc)) from exc
    for key in RSS_OPTIONS:
        if key in kw:
            try:
                _safety_layer(name, kw.get("safety", True), {key: kw[key]})
            except ValueError as exc:
                raise PlannerOptionError(key, str(exc)) from exc
    if "lane_change_speed" in kw:
        try:
            _crossing_grid(name, GridConfig(), kw["lane_change_speed"])
        except ValueError as exc:
            raise PlannerOptionError("lane_change_speed", str(exc)) from exc
    grid_options = (
        "safety",
        "collision_margin",
        *RSS_OPTIONS,
        "controller_kp",
        "ego_margin_weight",
        "lane_change_speed",
    )
    kw = {k: v for k, v in kw.items() if k not in grid_options}
    try:
        if name in QLK_PLANNERS:
            _qlk_config(None, kw)
        else:
            _option_classes(name)[0](**kw)
    except (TypeError, ValueError) as exc:
        raise PlannerOptionError(None, str(exc)) from exc
    for key, value in kw_all.items():  # after the config's own checks and messages
        if why := bound_error(name, key, value):
            raise PlannerOptionError(key, why)
    if name == "nnmpc":
        _check_weights(kw.get("weights", ""))


def _check_weights(path: str) -> None:
    """The NNMPC weights load: a file of the right arrays, shapes and finite values."""
    from planner.nnmpc.gru import DEFAULT_WEIGHTS, load_weights

    try:
        load_weights(path or DEFAULT_WEIGHTS)
    except ValueError as exc:
        raise PlannerOptionError("weights", str(exc)) from exc
