"""Load and validate a scenario: a .sumocfg, its net and route files, vehicle roles.

Roles come from the vType param ``qlk.role`` (``ego`` | ``human`` | ``obstacle``).
Human vTypes carry their target-speed range (``qlk.targetSpeedMin``/``Max``, m/s) and
gap range (``qlk.gapMin``/``Max``, m); the platoon lead's ``qlk.leadShiftMin``/``Max``
(m) bound its seeded shift from its departPos, and ``qlk.departSpeed`` (``route`` |
``target``) says whether a human starts at the route's departSpeed or at its drawn
target speed. ``qlk.fault`` (``brake`` | ``accelerate``, default none) makes a human a
fault-injected driver (``qlk_cosim.sim.drivers.FaultDriver``, issue 9). Relative paths are
relative to the .sumocfg.

The scenario is the one source of the road's geometry: lane width, lane count, ego and
target lane, vehicle sizes and speed limits are read here from the network and route
files (the planner's grid is built from them, see ``qlk_cosim.sim.geometry``). The network
must be one edge of exactly two lanes of equal width, the ego starting on the right one
(lane 0) and changing to the left one (lane 1); anything else is a ScenarioError.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

ROLE_KEY = "qlk.role"
ROLES = ("ego", "human", "obstacle")
HUMAN_DEFAULTS = {
    "qlk.targetSpeedMin": 3.0,
    "qlk.targetSpeedMax": 6.0,
    "qlk.gapMin": 5.0,
    "qlk.gapMax": 10.0,
    "qlk.leadShiftMin": -4.0,
    "qlk.leadShiftMax": 4.0,
}
#: SUMO's default vType length, width (m) and maxSpeed (m/s) per vClass, for vTypes that
#: leave them out (sumo.dlr.de/docs/Vehicle_Type_Parameter_Defaults.html).
VCLASS_DEFAULTS: dict[str, tuple[float, float, float]] = {
    "passenger": (5.0, 1.8, 55.55),
    "private": (5.0, 1.8, 55.55),
    "taxi": (5.0, 1.8, 55.55),
    "bicycle": (1.6, 0.65, 13.89),
    "moped": (2.1, 0.8, 11.11),
    "motorcycle": (2.2, 0.9, 55.55),
    "delivery": (6.5, 2.16, 55.55),
    "truck": (7.1, 2.4, 36.11),
    "bus": (12.0, 2.5, 27.78),
}
#: SUMO's default vType accel and decel (m/s^2) per vClass (the same page).
VCLASS_DYNAMICS: dict[str, tuple[float, float]] = {
    "passenger": (2.6, 4.5),
    "private": (2.6, 4.5),
    "taxi": (2.6, 4.5),
    "bicycle": (1.2, 3.0),
    "moped": (1.1, 7.0),
    "motorcycle": (6.0, 10.0),
    "delivery": (2.6, 4.5),
    "truck": (1.3, 4.0),
    "bus": (1.2, 4.0),
}
#: Lane width (m) and speed (m/s) SUMO uses when the network does not give them.
SUMO_DEFAULT_LANE_WIDTH = 3.2
SUMO_DEFAULT_LANE_SPEED = 13.89
DEPART_SPEED_KEY = "qlk.departSpeed"
DEPART_SPEEDS = ("route", "target")
FAULT_KEY = "qlk.fault"
FAULTS = ("brake", "accelerate")
#: Latest ``depart`` (s) of a vehicle with a role: an episode waits this long for SUMO
#: to insert them (``qlk_cosim.sim.episode.INSERT_WAIT``) and starts when all are in.
DEPART_MAX = 5.0


class ScenarioError(ValueError):
    """A scenario file is missing, unparsable or inconsistent; the message names file and field."""


@dataclass(frozen=True)
class HumanSpec:
    """One human vehicle from the route file (m, m/s)."""

    vid: str
    depart_pos: float
    length: float
    width: float
    target_speed_min: float
    target_speed_max: float
    gap_min: float
    gap_max: float
    shift_min: float = -4.0  # seeded shift of departPos (m); used for the platoon lead
    shift_max: float = 4.0
    depart_at_target: bool = False  # start at the drawn target speed, not departSpeed
    fault: str = ""  # "" | "brake" | "accelerate" (qlk.fault)


@dataclass(frozen=True)
class ObstacleSpec:
    """One obstacle (a vehicle standing in the ego lane) from the route file (m)."""

    vid: str
    length: float
    width: float


@dataclass(frozen=True)
class Scenario:
    """A validated scenario (paths absolute; lengths m, speeds m/s).

    ``lane_width`` is the width of both lanes; ``speed_limit`` the lower of the two lanes'
    speeds; ``ego_max_speed`` the ego vType's maxSpeed, ``ego_accel`` / ``ego_decel`` its
    accel and decel (m/s^2).
    """

    name: str
    sumocfg: Path
    net_file: Path
    route_files: tuple[Path, ...]
    edge_id: str
    ego_id: str
    ego_length: float
    ego_width: float
    ego_max_speed: float
    humans: tuple[HumanSpec, ...]
    obstacles: tuple[ObstacleSpec, ...]
    lane_width: float
    speed_limit: float
    ego_accel: float = 2.6
    ego_decel: float = 4.5
    ego_lane: int = 0
    target_lane: int = 1

    @property
    def human_ids(self) -> tuple[str, ...]:
        return tuple(h.vid for h in self.humans)

    @property
    def obstacle_ids(self) -> tuple[str, ...]:
        return tuple(o.vid for o in self.obstacles)

    @cached_property
    def sizes(self) -> dict[str, tuple[float, float]]:
        """(length, width) in m of the ego, every human and every obstacle, by id."""
        out = {self.ego_id: (self.ego_length, self.ego_width)}
        out.update({h.vid: (h.length, h.width) for h in self.humans})
        out.update({o.vid: (o.length, o.width) for o in self.obstacles})
        return out

    def lane_id(self, index: int) -> str:
        return f"{self.edge_id}_{index}"


def _resolve(path: Path) -> Path:
    """``path`` made absolute with its links followed; ScenarioError on a symlink loop."""
    try:
        return path.resolve()
    except (RuntimeError, OSError) as exc:  # Python 3.11: RuntimeError "Symlink loop"
        raise ScenarioError(f"{path}: cannot resolve the path ({exc})") from None


def _parse(path: Path) -> ET.Element:
    if not path.is_file():
        if path.is_dir():
            raise ScenarioError(f"{path}: is a directory, not a file")
        if path.exists():
            raise ScenarioError(f"{path}: not a regular file (a device or a pipe?)")
        if path.is_symlink():
            raise ScenarioError(f"{path}: a broken symbolic link")
        raise ScenarioError(f"{path}: file not found")
    try:
        return ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise ScenarioError(f"{path.name}: cannot parse XML ({exc})") from exc


def _option(root: ET.Element, section: str, key: str) -> str | None:
    for sec in root.iter(section):
        el = sec.find(key)
        if el is not None:
            return el.get("value")
    el = root.find(f".//{key}")
    return None if el is None else el.get("value")


def _float(text: str | None, default: float, where: str) -> float:
    if text is None:
        return default
    try:
        v = float(text)
    except ValueError as exc:
        raise ScenarioError(f"{where}: not a number: {text!r}") from exc
    if not math.isfinite(v):
        raise ScenarioError(f"{where}: not a finite number: {text!r}")
    return v


def _vtypes(roots: list[tuple[Path, ET.Element]]) -> dict[str, tuple[Path, ET.Element]]:
    return {vt.get("id", ""): (p, vt) for p, r in roots for vt in r.iter("vType")}


def _params(el: ET.Element) -> dict[str, str]:
    return {p.get("key", ""): p.get("value", "") for p in el.findall("param")}


@dataclass(frozen=True)
class _Road:
    edge_id: str
    lane_width: float
    speed_limit: float


def _net_geometry(net: Path) -> _Road:
    """The single edge of ``net``: two lanes of equal width (m) and their speed limit (m/s)."""
    root = _parse(net)
    edges = [e for e in root.iter("edge") if e.get("function") != "internal"]
    if len(edges) != 1:
        ids = ", ".join(e.get("id", "?") for e in edges) or "none"
        raise ScenarioError(f"{net.name}: edges: need exactly one edge, found {ids}")
    edge = edges[0]
    eid = edge.get("id", "")
    lanes = sorted(edge.findall("lane"), key=lambda ln: int(ln.get("index", "0")))
    if len(lanes) != 2:
        raise ScenarioError(
            f"{net.name}: edge {eid}: numLanes: need exactly 2 lanes, found {len(lanes)}"
        )
    widths = [
        _float(ln.get("width"), SUMO_DEFAULT_LANE_WIDTH, f"{net.name}: lane {ln.get('id')} width")
        for ln in lanes
    ]
    if abs(widths[0] - widths[1]) > 1e-6:
        raise ScenarioError(
            f"{net.name}: edge {eid}: lane width: lanes of different widths "
            f"({widths[0]:g} m, {widths[1]:g} m); the grid needs two equal lanes"
        )
    speeds = [
        _float(ln.get("speed"), SUMO_DEFAULT_LANE_SPEED, f"{net.name}: lane {ln.get('id')} speed")
        for ln in lanes
    ]
    return _Road(edge_id=eid, lane_width=widths[0], speed_limit=min(speeds))


def _size(path: Path, tid: str, vt: ET.Element) -> tuple[float, float, float]:
    """Length, width (m) and maxSpeed (m/s) of a vType, SUMO's vClass defaults if unset."""
    vclass = vt.get("vClass", "passenger")
    default = VCLASS_DEFAULTS.get(vclass)
    where = f"{path.name}: vType {tid}"
    values = []
    for i, key in enumerate(("length", "width", "maxSpeed")):
        text = vt.get(key)
        if text is None and default is None:
            raise ScenarioError(f"{where}: {key}: set it (no default known for vClass {vclass})")
        v = _float(text, default[i] if default else 0.0, f"{where} {key}")
        if v <= 0:
            raise ScenarioError(f"{where}: {key}: must be > 0, got {v:g}")
        values.append(v)
    return values[0], values[1], values[2]


def _dynamics(path: Path, tid: str, vt: ET.Element) -> tuple[float, float]:
    """accel and decel (m/s^2) of a vType, SUMO's vClass defaults (passenger's for an
    unknown class) if unset."""
    default = VCLASS_DYNAMICS.get(vt.get("vClass", "passenger"), VCLASS_DYNAMICS["passenger"])
    where = f"{path.name}: vType {tid}"
    values = []
    for i, key in enumerate(("accel", "decel")):
        v = _float(vt.get(key), default[i], f"{where} {key}")
        if v <= 0:
            raise ScenarioError(f"{where}: {key}: must be > 0, got {v:g}")
        values.append(v)
    return values[0], values[1]


def _ego_lane(path: Path, vid: str, veh: ET.Element) -> int:
    """The ego's start lane: must be lane 0 (the target lane, 1, is to its left)."""
    lane = veh.get("departLane", "0")
    if lane == "first":
        lane = "0"
    if lane != "0":
        raise ScenarioError(
            f"{path.name}: vehicle {vid}: departLane: need 0 (the ego changes to the left "
            f"lane 1; a target lane to the right is not supported), got {lane!r}"
        )
    return 0


def _human_spec(
    fname: str, vid: str, veh: ET.Element, params: dict[str, str], length: float, width: float
) -> HumanSpec:
    def num(key: str) -> float:
        return _float(params.get(key), HUMAN_DEFAULTS[key], f"{fname}: {vid} {key}")

    spec = HumanSpec(
        vid=vid,
        depart_pos=_float(veh.get("departPos"), 0.0, f"{fname}: {vid} departPos"),
        length=length,
        width=width,
        target_speed_min=num("qlk.targetSpeedMin"),
        target_speed_max=num("qlk.targetSpeedMax"),
        gap_min=num("qlk.gapMin"),
        gap_max=num("qlk.gapMax"),
        shift_min=num("qlk.leadShiftMin"),
        shift_max=num("qlk.leadShiftMax"),
        depart_at_target=_depart_at_target(fname, vid, params),
        fault=params.get(FAULT_KEY, ""),
    )
    if spec.fault not in ("", *FAULTS):
        raise ScenarioError(
            f"{fname}: {vid}: {FAULT_KEY} must be one of {FAULTS}, got {spec.fault!r}"
        )
    if not 0 <= spec.target_speed_min <= spec.target_speed_max:
        raise ScenarioError(f"{fname}: {vid}: need 0 <= qlk.targetSpeedMin <= qlk.targetSpeedMax")
    if not 0 <= spec.gap_min <= spec.gap_max:
        raise ScenarioError(f"{fname}: {vid}: need 0 <= qlk.gapMin <= qlk.gapMax")
    if not spec.shift_min <= spec.shift_max:
        raise ScenarioError(f"{fname}: {vid}: need qlk.leadShiftMin <= qlk.leadShiftMax")
    return spec


def _check_depart(path: Path, vid: str, veh: ET.Element, tid: str, max_speed: float) -> None:
    """``depart`` within DEPART_MAX s; a numeric departSpeed at most ``max_speed`` m/s
    (SUMO refuses to insert a faster vehicle, a fatal error inside the episode)."""
    where = f"{path.name}: vehicle {vid}"
    text = veh.get("depart", "0")
    try:
        t = float(text)
    except ValueError:
        t = math.nan
    if not (math.isfinite(t) and 0 <= t <= DEPART_MAX):
        raise ScenarioError(
            f"{where} depart: {text!r}: need a number of seconds in 0..{DEPART_MAX:g} (an "
            f"episode waits {DEPART_MAX:g} s for its vehicles to be inserted, then starts)"
        )
    speed = veh.get("departSpeed")
    try:
        v = float(speed) if speed is not None else math.nan
    except ValueError:
        return  # a keyword, or not a number: scenario_checks names it
    if math.isfinite(v) and v > max_speed + 1e-9:
        raise ScenarioError(
            f"{where} departSpeed: {speed} m/s is above {max_speed:g} m/s, the lower of vType "
            f"{tid}'s maxSpeed and the road's speed limit (SUMO would refuse to insert it)"
        )


def _check_target_speed(
    path: Path, tpath: Path, veh: ET.Element, tid: str, human: HumanSpec, max_speed: float
) -> None:
    """The human's ``qlk.targetSpeedMax`` at most its vType's maxSpeed (scenario_checks);
    the error names the file and the vType (or the vehicle) that set the param."""
    from qlk_cosim.sim.scenario_checks import TARGET_SPEED_MAX_KEY, target_speed_error

    on_vehicle = TARGET_SPEED_MAX_KEY in _params(veh)
    where = (
        f"{path.name}: vehicle {human.vid} (vType {tid})"
        if on_vehicle
        else f"{tpath.name}: vType {tid}"
    )
    if msg := target_speed_error(where, human.target_speed_max, tid, max_speed):
        raise ScenarioError(msg)


def _depart_at_target(fname: str, vid: str, params: dict[str, str]) -> bool:
    value = params.get(DEPART_SPEED_KEY, "route")
    if value not in DEPART_SPEEDS:
        raise ScenarioError(f"{fname}: {vid} {DEPART_SPEED_KEY}: {value!r} not in {DEPART_SPEEDS}")
    return value == "target"


def _check_positions(
    net: Path,
    roots: list[tuple[Path, ET.Element]],
    ego: str,
    obstacles: list[str],
    humans: set[str],
) -> None:
    """departPos/departSpeed of the ego, humans and obstacles against the road (scenario_checks)."""
    from qlk_cosim.sim.scenario_checks import PositionError, check_positions

    wanted = {ego, *obstacles, *humans}
    vehicles = [(p.name, v) for p, r in roots for v in r.iter("vehicle") if v.get("id") in wanted]
    try:
        check_positions(net, _parse(net), vehicles, ego, obstacles)
    except PositionError as exc:
        raise ScenarioError(str(exc)) from exc


def load_scenario(sumocfg: str | Path) -> Scenario:
    """Parse ``sumocfg`` and its files; identify ego, humans and obstacles.

    Raises ScenarioError naming the file and field on any problem.
    """
    cfg = _resolve(Path(sumocfg))
    root = _parse(cfg)
    base = cfg.parent
    net_value = _option(root, "input", "net-file")
    if not net_value:
        raise ScenarioError(f"{cfg.name}: missing input field net-file")
    routes_value = _option(root, "input", "route-files")
    if not routes_value:
        raise ScenarioError(f"{cfg.name}: missing input field route-files")
    net = _resolve(base / net_value)
    route_files = tuple(_resolve(base / r.strip()) for r in routes_value.split(",") if r.strip())
    road = _net_geometry(net)
    roots = [(p, _parse(p)) for p in route_files]
    vtypes = _vtypes(roots)
    rou = ", ".join(p.name for p in route_files)

    egos: list[tuple[str, tuple[float, float, float]]] = []
    ego_dynamics = VCLASS_DYNAMICS["passenger"]
    humans: list[HumanSpec] = []
    obstacles: list[ObstacleSpec] = []
    for path, r in roots:
        for veh in r.iter("vehicle"):
            vid = veh.get("id", "")
            tid = veh.get("type", "DEFAULT_VEHTYPE")
            if tid not in vtypes:
                raise ScenarioError(f"{path.name}: vehicle {vid}: unknown type {tid!r}")
            tpath, vt = vtypes[tid]
            params = _params(vt) | _params(veh)
            role = params.get(ROLE_KEY)
            if role is None:
                continue
            if role not in ROLES:
                raise ScenarioError(
                    f"{tpath.name}: vType {tid}: param {ROLE_KEY}={role!r} not in {ROLES}"
                )
            size = _size(tpath, tid, vt)
            if size[1] >= road.lane_width:
                raise ScenarioError(
                    f"{tpath.name}: vType {tid}: width {size[1]:g} m does not fit a "
                    f"{road.lane_width:g} m lane of {net.name}"
                )
            _check_depart(path, vid, veh, tid, min(size[2], road.speed_limit))
            if role == "ego":
                _ego_lane(path, vid, veh)
                egos.append((vid, size))
                ego_dynamics = _dynamics(tpath, tid, vt)
            elif role == "obstacle":
                obstacles.append(ObstacleSpec(vid, size[0], size[1]))
            else:
                humans.append(_human_spec(path.name, vid, veh, params, size[0], size[1]))
                _check_target_speed(path, tpath, veh, tid, humans[-1], size[2])
    if not egos:
        raise ScenarioError(f"{rou}: no vehicle with vType param {ROLE_KEY}=ego")
    if len(egos) > 1:
        raise ScenarioError(f"{rou}: more than one vehicle with {ROLE_KEY}=ego")
    if not obstacles:
        raise ScenarioError(f"{rou}: no vehicle with vType param {ROLE_KEY}=obstacle")
    humans.sort(key=lambda h: -h.depart_pos)
    _check_positions(net, roots, egos[0][0], [o.vid for o in obstacles], {h.vid for h in humans})
    ego_id, (ego_length, ego_width, ego_max_speed) = egos[0]
    scenario = Scenario(
        name=cfg.stem,
        sumocfg=cfg,
        net_file=net,
        route_files=route_files,
        edge_id=road.edge_id,
        ego_id=ego_id,
        ego_length=ego_length,
        ego_width=ego_width,
        ego_max_speed=ego_max_speed,
        ego_accel=ego_dynamics[0],
        ego_decel=ego_dynamics[1],
        humans=tuple(humans),
        obstacles=tuple(obstacles),
        lane_width=road.lane_width,
        speed_limit=road.speed_limit,
    )
    check_platoon_fits(scenario)  # at load, not when an episode draws its positions
    return scenario


def check_platoon_fits(scenario: Scenario) -> None:
    """Raise ScenarioError if some draw could put a human's rear bumper before the lane start.

    Worst case: the lead at departPos + shift_min and every follower at its gap_max.
    """
    if not scenario.humans:
        return
    lead = scenario.humans[0]
    front = lead.depart_pos + lead.shift_min
    prev = lead
    for h in scenario.humans:
        if h is not lead:
            front -= prev.length + h.gap_max
        if front - h.length < 0.0:
            rou = ", ".join(p.name for p in scenario.route_files)
            raise ScenarioError(
                f"{rou}: {h.vid}: the platoon does not fit on the lane (rear bumper at "
                f"{front - h.length:.1f} m with the lead at departPos + qlk.leadShiftMin and "
                "every gap at qlk.gapMax); move the lead forward or shorten the gaps"
            )
        prev = h
