"""Load and validate a scenario: a .sumocfg, its net and route files, vehicle roles.

Roles come from the vType param ``qlk.role`` (``ego`` | ``human`` | ``obstacle``).
Human vTypes carry their target-speed range (``qlk.targetSpeedMin``/``Max``, m/s) and
gap range (``qlk.gapMin``/``Max``, m); the platoon lead's ``qlk.leadShiftMin``/``Max``
(m) bound its seeded shift from its departPos, and ``qlk.departSpeed`` (``route`` |
``target``) says whether a human starts at the route's departSpeed or at its drawn
target speed. ``qlk.fault`` (``brake`` | ``accelerate``, default none) makes a human a
fault-injected driver (``qlk_cosim.sim.drivers.FaultDriver``, issue 9). Relative paths are
relative to the .sumocfg.

The scenario is the one source of the road's geometry: lane widths, the ego's and the
target lane, vehicle sizes and speed limits are read here from the network and route
files (the planner's grid is built from them, see ``qlk_cosim.sim.geometry``). The road is
the ego's route through the network (``qlk_cosim.sim.road``, read with sumolib): any number
of edges, junctions and lanes; the target lane is the ego's neighbour that continues
along the route, left unless only the right one does, or the one its vType or vehicle
param ``qlk.targetLane`` (``left`` | ``right``) names. The ego must have a reason to merge:
a vehicle with role ``obstacle`` standing in its lane, or its lane ending along the route
(no connection onward, or a lane drop).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import cached_property
from pathlib import Path
from typing import Any

from qlk_cosim.sim.road import (
    TARGET_KEY,
    Corridor,
    RoadError,
    build_corridor,
    depart_lane_index,
    read_net,
)
from qlk_cosim.sim.routes import RouteError, route_index, vehicle_route
from qlk_cosim.sim.scenario_checks import Placed, PositionError, check_positions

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
    depart_lane: str = ""  # SUMO lane id it departs on ("" : the ego's target lane)
    depart_s: float = math.nan  # departPos in the corridor's frame (m); nan: off the corridor


@dataclass(frozen=True)
class ObstacleSpec:
    """One obstacle (a vehicle standing in the ego lane) from the route file (m)."""

    vid: str
    length: float
    width: float


@dataclass(frozen=True)
class Scenario:
    """A validated scenario (paths absolute; lengths m, speeds m/s).

    ``corridor`` is the road along the ego's route (``qlk_cosim.sim.road``); ``edge_id``
    its first edge, ``ego_lane`` / ``target_lane`` the two lanes' indices there;
    ``lane_width`` the centre distance of the ego and the target lane (the game's lane
    width; for equal lanes their width); ``speed_limit`` the lowest limit on the ego's and
    the target lane along the route; ``ego_max_speed`` the ego vType's maxSpeed,
    ``ego_accel`` / ``ego_decel`` its accel and decel (m/s^2).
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
    corridor: Corridor | None = None

    @property
    def road(self) -> Corridor:
        """The corridor (always set by ``load_scenario``)."""
        if self.corridor is None:
            raise ValueError(f"{self.name}: scenario built without its road")
        return self.corridor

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


def _size(path: Path, tid: str, vt: ET.Element) -> tuple[float, float, float]:
    """Length, width (m) and maxSpeed (m/s) of a vType, SUMO's vClass defaults if unset."""
    vclass = _vclass(vt)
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
    default = VCLASS_DYNAMICS.get(_vclass(vt), VCLASS_DYNAMICS["passenger"])
    where = f"{path.name}: vType {tid}"
    values = []
    for i, key in enumerate(("accel", "decel")):
        v = _float(vt.get(key), default[i], f"{where} {key}")
        if v <= 0:
            raise ScenarioError(f"{where}: {key}: must be > 0, got {v:g}")
        values.append(v)
    return values[0], values[1]


def _road(net: Path, network: Any, ego: _Cast, routes: dict[str, tuple[str, ...]]) -> Corridor:
    """The corridor of the ego (its route, departLane and ``qlk.targetLane``)."""
    where = f"{ego.path.name}: vehicle {ego.vid}"
    try:
        edges = vehicle_route(ego.path, ego.veh, routes)
        lane = _depart_lane(ego, edges, network, where)
        target = ego.params.get(TARGET_KEY)
        return build_corridor(net, edges, lane, target, where, network, _vclass(ego.vt))
    except (RouteError, RoadError) as exc:
        raise ScenarioError(str(exc)) from None


def _vclass(vt: ET.Element) -> str:
    """A vType's vClass (SUMO's default: passenger)."""
    return vt.get("vClass", "passenger")


def _depart_lane(c: _Cast, edges: Sequence[str], network: Any, where: str) -> int:
    """The index of ``c``'s departLane on its route's first edge (``first`` and unset:
    the first lane its vClass may drive there)."""
    edge = network.getEdge(edges[0]) if network.hasEdge(edges[0]) else None
    return depart_lane_index(c.veh.get("departLane"), where, edge, _vclass(c.vt))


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


def _check_depart(
    path: Path,
    vid: str,
    veh: ET.Element,
    tid: str,
    max_speed: float,
    begin: tuple[str, float] = ("", 0.0),
) -> None:
    """``depart`` within DEPART_MAX s of the configuration's ``begin`` (its file name and
    s: SUMO drops a vehicle that departs before it); a numeric departSpeed at most
    ``max_speed`` m/s (SUMO refuses to insert a faster vehicle, a fatal error inside the
    episode)."""
    where = f"{path.name}: vehicle {vid}"
    text = veh.get("depart", "0")
    try:
        t = float(text)
    except ValueError:
        t = math.nan
    t0 = begin[1]
    if not (math.isfinite(t) and t0 <= t <= t0 + DEPART_MAX):
        since = f"; {begin[0]} begins at {t0:g} s" if t0 else ""
        raise ScenarioError(
            f"{where} depart: {text!r}: need a number of seconds in {t0:g}..{t0 + DEPART_MAX:g}"
            f" (an episode waits {DEPART_MAX:g} s for its vehicles to be inserted, then "
            f"starts{since})"
        )
    speed = veh.get("departSpeed")
    try:
        v = float(speed) if speed is not None else math.nan
    except ValueError:
        return  # a keyword, or not a number: scenario_checks names it
    if math.isfinite(v) and v > max_speed + 1e-9:
        raise ScenarioError(
            f"{where} departSpeed: {speed} m/s is above {max_speed:g} m/s, the lower of vType "
            f"{tid}'s maxSpeed and its lane's speed limit (SUMO would refuse to insert it)"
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
    roots = [(p, _parse(p)) for p in route_files]
    vtypes = _vtypes(roots)
    rou = ", ".join(p.name for p in route_files)
    routes = route_index(roots)
    cast = _cast(roots, vtypes)
    begin = (cfg.name, _float(_option(root, "time", "begin"), 0.0, f"{cfg.name}: begin"))
    egos = [c for c in cast if c.role == "ego"]
    if not egos:
        raise ScenarioError(
            f"{rou}: no vehicle with vType param {ROLE_KEY}=ego{_ego_elsewhere(roots, vtypes)}"
        )
    if len(egos) > 1:
        raise ScenarioError(f"{rou}: more than one vehicle with {ROLE_KEY}=ego")
    ego = egos[0]
    try:
        network = read_net(net)
    except RoadError as exc:
        raise ScenarioError(str(exc)) from None
    road = _road(net, network, ego, routes)

    ego_size = _size(ego.tpath, ego.tid, ego.vt)
    ego_dynamics = _dynamics(ego.tpath, ego.tid, ego.vt)
    humans: list[HumanSpec] = []
    obstacles: list[ObstacleSpec] = []
    placed: list[Placed] = []
    for c in cast:
        size = ego_size if c is ego else _size(c.tpath, c.tid, c.vt)
        if size[1] >= road.min_width:
            raise ScenarioError(
                f"{c.tpath.name}: vType {c.tid}: width {size[1]:g} m does not fit the "
                f"{road.min_width:g} m lane of {net.name} along the ego's route"
            )
        pv = _placed(c, road, network, routes)
        _check_depart(c.path, c.vid, c.veh, c.tid, min(size[2], pv.lane_speed), begin)
        placed.append(pv)
        if c.role == "obstacle":
            obstacles.append(ObstacleSpec(c.vid, size[0], size[1]))
        elif c.role == "human":
            spec = _human_spec(c.path.name, c.vid, c.veh, c.params, size[0], size[1])
            _check_target_speed(c.path, c.tpath, c.veh, c.tid, spec, size[2])
            pos = _float(c.veh.get("departPos"), 0.0, f"{c.path.name}: {c.vid} departPos")
            s = pv.s_of(pos)
            humans.append(
                replace(spec, depart_lane=pv.lane_id, depart_s=math.nan if s is None else s)
            )
    if not obstacles and road.lane_end is None:
        raise ScenarioError(
            f"{rou}: no reason to merge: no vehicle with vType param {ROLE_KEY}=obstacle "
            f"and the ego's lane does not end along its route in {net.name}"
        )
    _check_order(roots, {c.vid for c in cast})
    humans.sort(key=lambda h: -h.depart_s if math.isfinite(h.depart_s) else math.inf)
    if road.target_end is not None:
        full = vehicle_route(ego.path, ego.veh, routes)
        beyond = set(full[full.index(road.route[-1]) + 1 :])
        _check_target_end(rou, net.name, road, placed, [o.vid for o in obstacles], beyond)
    try:
        check_positions(placed, ego.vid, [o.vid for o in obstacles])
    except PositionError as exc:
        raise ScenarioError(str(exc)) from exc
    ego_length, ego_width, ego_max_speed = ego_size
    scenario = Scenario(
        name=cfg.stem,
        sumocfg=cfg,
        net_file=net,
        route_files=route_files,
        edge_id=road.route[0],
        ego_id=ego.vid,
        ego_length=ego_length,
        ego_width=ego_width,
        ego_max_speed=ego_max_speed,
        ego_accel=ego_dynamics[0],
        ego_decel=ego_dynamics[1],
        humans=tuple(humans),
        obstacles=tuple(obstacles),
        lane_width=road.lane_width,
        speed_limit=road.speed_limit,
        ego_lane=road.by_id[road.ego_start_lane].index,
        target_lane=road.by_id[road.target_start_lane].index,
        corridor=road,
    )
    check_platoon_fits(scenario)  # at load, not when an episode draws its positions
    return scenario


def _off(pos: float) -> float | None:
    return None  # a lane off the corridor has no frame position


@dataclass(frozen=True)
class _Cast:
    """A vehicle with a role: where it is written, its vType and its merged params."""

    path: Path
    veh: ET.Element
    vid: str
    tid: str
    tpath: Path
    vt: ET.Element
    params: dict[str, str]
    role: str


#: The vTypes SUMO defines itself, with their vClass (a route file may use them
#: undeclared, as randomTrips.py's output does).
SUMO_DEFAULT_TYPES = {
    "DEFAULT_VEHTYPE": "passenger",
    "DEFAULT_PEDTYPE": "pedestrian",
    "DEFAULT_BIKETYPE": "bicycle",
    "DEFAULT_TAXITYPE": "taxi",
    "DEFAULT_RAILTYPE": "rail",
    "DEFAULT_CONTAINERTYPE": "ignoring",
}


def _cast(
    roots: list[tuple[Path, ET.Element]], vtypes: dict[str, tuple[Path, ET.Element]]
) -> list[_Cast]:
    """Every vehicle of the route files with a ``qlk.role``, in file order."""
    out = []
    for path, r in roots:
        for veh in r.iter("vehicle"):
            vid = veh.get("id", "")
            tid = veh.get("type", "DEFAULT_VEHTYPE")
            if tid in vtypes:
                tpath, vt = vtypes[tid]
            elif tid in SUMO_DEFAULT_TYPES:  # SUMO's own, undeclared: its vClass, no params
                tpath, vt = (
                    path,
                    ET.Element("vType", {"id": tid, "vClass": SUMO_DEFAULT_TYPES[tid]}),
                )
            else:
                raise ScenarioError(f"{path.name}: vehicle {vid}: unknown type {tid!r}")
            params = _params(vt) | _params(veh)
            role = params.get(ROLE_KEY)
            if role is None:
                continue
            if role not in ROLES:
                raise ScenarioError(
                    f"{tpath.name}: vType {tid}: param {ROLE_KEY}={role!r} not in {ROLES}"
                )
            out.append(_Cast(path, veh, vid, tid, tpath, vt, params, role))
    return out


#: Route-file elements that depart (``depart``, a flow's ``begin``), in SUMO's order check.
DEPARTING = ("vehicle", "trip", "flow", "person", "container")


def _check_order(roots: list[tuple[Path, ET.Element]], roles: set[str]) -> None:
    """ScenarioError if a role vehicle departs earlier than an element before it in its
    route file: SUMO reads route files in departure order and ignores such a vehicle
    ("Route file should be sorted by departure time"), so the episode would wait for it."""
    for path, r in roots:
        latest: tuple[float, str] | None = None
        for el in r:
            if el.tag not in DEPARTING:
                continue
            try:
                t = float(el.get("begin" if el.tag == "flow" else "depart", "0"))
            except ValueError:
                continue  # "triggered", "now", ...: no time to compare
            vid = el.get("id", "")
            if latest is not None and t < latest[0] and el.tag == "vehicle" and vid in roles:
                raise ScenarioError(
                    f"{path.name}: vehicle {vid} departs at {t:g} s, after {latest[1]} "
                    f"({latest[0]:g} s) in the file: SUMO reads a route file in departure "
                    f"order and would ignore it; sort the file by depart"
                )
            if latest is None or t > latest[0]:
                latest = (t, f"{el.tag} {vid}")


def _ego_elsewhere(
    roots: list[tuple[Path, ET.Element]], vtypes: dict[str, tuple[Path, ET.Element]]
) -> str:
    """Where the ego role sits on an element the runner does not read (a trip or a
    flow), for the error that there is no ego vehicle; else ''."""
    for path, r in roots:
        for tag in ("trip", "flow"):
            for el in r.iter(tag):
                vt = vtypes.get(el.get("type", "DEFAULT_VEHTYPE"))
                params = (_params(vt[1]) if vt else {}) | _params(el)
                if params.get(ROLE_KEY) == "ego":
                    return (
                        f" ({path.name}: {tag} {el.get('id', '')} has it, but the ego must be "
                        f"a <vehicle> with a route: write its edges as a route)"
                    )
    return ""


def _check_target_end(
    rou: str,
    net_name: str,
    road: Corridor,
    placed: list[Placed],
    obstacles: list[str],
    beyond: set[str],
) -> None:
    """ScenarioError unless the ego's reason to merge (its lane's end, the nearest obstacle)
    comes before the end of the target lane (``road.target_end``); ``beyond``: the ego's
    route edges past it (an obstacle there stands where there is no lane to merge into)."""
    end = road.target_end
    assert end is not None
    reasons = [road.lane_end] if road.lane_end is not None else []
    for p in placed:
        vid = p.veh.get("id", "")
        if vid in obstacles and p.lane_id.rpartition("_")[0] in beyond:
            reasons.append(math.inf)
        elif vid in obstacles and p.game_lane == 0:
            s = p.s_of(_float(p.veh.get("departPos"), 0.0, f"{p.fname}: {vid} departPos"))
            if s is not None:
                reasons.append(s)
    if reasons and min(reasons) < end.s:
        return
    first = min(reasons, default=math.inf)
    where = (
        f"{first:.0f} m" if math.isfinite(first) else f"beyond it, on edge {end.next_edge} or later"
    )
    raise ScenarioError(
        f"{rou}: the target lane {end.lane_id} of {net_name} ends at {end.s:.0f} m along the "
        f"ego's route (no connection onto edge {end.next_edge}), before the ego's reason to "
        f"merge ({where}): no lane to merge into there"
    )


def _placed(c: _Cast, road: Corridor, network: Any, routes: dict[str, tuple[str, ...]]) -> Placed:
    """Where ``c`` departs: its lane (route's first edge, departLane) in the corridor."""
    where = f"{c.path.name}: vehicle {c.vid}"
    try:
        edges = vehicle_route(c.path, c.veh, routes)
        index = _depart_lane(c, edges, network, where)
    except (RouteError, RoadError) as exc:
        raise ScenarioError(str(exc)) from None
    lane_id = f"{edges[0]}_{index}"
    span = road.span(lane_id)
    if span is None:
        if not network.hasEdge(edges[0]):
            raise ScenarioError(f"{where} route: edge {edges[0]!r} is not in the network")
        lanes = network.getEdge(edges[0]).getLanes()
        if not 0 <= index < len(lanes):
            raise ScenarioError(
                f"{where} departLane: {index} is not a lane of edge {edges[0]} ({len(lanes)} lanes)"
            )
        lane = lanes[index]
        return Placed(c.path.name, c.veh, lane_id, lane.getLength(), _off, None, lane.getSpeed())
    return Placed(c.path.name, c.veh, lane_id, span.length, span.s, span.game_lane, span.speed)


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
