"""The road along the ego's route, read from the network with ``sumolib.net``.

A :class:`Corridor` is what the planner's two-lane game needs of any SUMO network: the
ego's *lane chain* (its start lane and the lanes it continues into along its route,
junction lanes included), the *target chain* (the neighbour lane, left or right, that it
merges into, and where that lane goes), and one longitudinal frame ``s`` (m) that
continues across edges and junctions. Every lane of the route's edges, the junction lanes
between them and the chains' upstream lanes (up to :data:`UPSTREAM` m back) get a
:class:`LaneSpan`: where the lane starts in the frame, the factor from its own lane
positions to the frame (the chain's lane on an edge sets the frame's metres; netconvert
gives the lanes of a bend different lengths), and its lane in the game: 0 the ego chain,
1 the target chain, -1 the lane on the ego chain's far side, 2 the one beyond the target,
and so on. A vehicle on a lane outside the corridor is not in the game.

Lateral offsets are counted toward the target lane, positive, in units of the corridor's
``lane_width``: the centre distance (m) of the ego and the target lane where the ego
starts (for lanes of equal width, their width). The game has one lane width; a vehicle's
offset is its game lane times that width plus SUMO's own offset from its lane's centre
(positive to the left, turned toward the target).

The ego lane *ends* where its chain has no connection onward along the route, or where
it flows into the same lane as the target chain (a lane drop); :attr:`Corridor.lane_end`
is that point (m, frame), a reason to merge like a stopped car. Where the *target* chain
has no connection onward, the corridor (and its ``route``) ends with it
(:attr:`Corridor.target_end`): a merge must be over before that point, which the
scenario checks against the ego's reason to merge (an OSM road that narrows again a few
hundred metres on is usable for the merge before it). Only lanes that allow the ego's
vClass are neighbours or continuations of the chains: a sidewalk, bike or bus lane is not
a lane to merge into.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

#: Game lane of the ego chain and of the target chain.
EGO, TARGET = 0, 1
#: How far (m) the chains are followed upstream of the ego's first edge, so that a human
#: coming up a feeder road (the main road beside an on-ramp) is seen before it arrives.
UPSTREAM = 250.0
#: Values of the ego's vType or vehicle param ``qlk.targetLane``.
#: ``qlk.targetLane`` -> the side's sign (+1 left, -1 right).
TARGET_SIDES_SIGN = {"left": +1, "right": -1}
TARGET_SIDES = tuple(TARGET_SIDES_SIGN)
TARGET_KEY = "qlk.targetLane"


class RoadError(ValueError):
    """The network cannot carry the ego's route or merge; the message names file and field."""


@dataclass(frozen=True)
class LaneSpan:
    """One SUMO lane in the corridor's frame.

    ``start``: frame position (m) of the lane's start; ``scale``: frame metres per metre of
    lane position; ``game_lane``: its lane in the game (module doc); ``edge_id`` and
    ``index``: its edge and index in SUMO; ``width`` (m), ``speed`` (m/s, its limit),
    ``length`` (m).
    """

    lane_id: str
    edge_id: str
    index: int
    game_lane: int
    start: float
    scale: float
    length: float
    width: float
    speed: float

    def s(self, lane_pos: float) -> float:
        """Frame position (m) of a lane position (m) on this lane."""
        return self.start + lane_pos * self.scale

    @property
    def internal(self) -> bool:
        """A junction lane (SUMO's internal lanes have ids starting with ':')."""
        return self.lane_id.startswith(":")


@dataclass(frozen=True)
class TargetEnd:
    """Where the target chain ends: frame position (m), its last lane, and the route's
    next edge it has no connection onto."""

    s: float
    lane_id: str
    next_edge: str


@dataclass(frozen=True)
class YieldLink:
    """A junction where the ego's route has a minor link (SUMO's link state "m", "=",
    "s" or "w", no traffic light): ``line`` (m, frame) where the ego's front enters it,
    ``length`` (m) across it, and the lanes whose vehicles have the right of way over
    it, with their lengths (m): the approach lanes of the links that prohibit the route's
    (``sumolib`` Node.forbids) and those links' junction lanes (length 0: already in)."""

    line: float
    length: float
    foe_lanes: tuple[tuple[str, float], ...]


#: SUMO's link states of a link that yields to others (minor, equal, stop, all-way stop).
MINOR_STATES = frozenset("m=sw")


@dataclass(frozen=True)
class Corridor:
    """The road along the ego's route (module doc; lengths m, speeds m/s).

    ``side``: +1 when the target lane is left of the ego lane, -1 when right (SUMO's
    lateral positions are positive to the left); ``lane_end``: frame position where the
    ego lane ends, None if it runs to the route's end; ``length``: the frame position of
    the route's end; ``speed_limit``: the lowest limit on the two chains' lanes of the
    route's edges (a feeder's, such as an on-ramp's, does not count).
    """

    route: tuple[str, ...]
    side: int
    spans: tuple[LaneSpan, ...]
    lane_end: float | None
    length: float
    lane_width: float
    min_width: float
    speed_limit: float
    ego_start_lane: str
    target_start_lane: str
    #: Whether a traffic light controls a link out of a lane of the route's edges (the
    #: episode then reads the ego's next signal each step: ``mapping.Observation.signal``).
    signals: bool = False
    #: The junctions where the ego's or the target lane's link yields to others (the
    #: safety layer stops the ego there for a vehicle with the right of way).
    yields: tuple[YieldLink, ...] = ()
    #: Where the target lane stops before the route's end (the corridor, and ``route``,
    #: end there); None: it runs to the route's end.
    target_end: TargetEnd | None = None
    #: Where the ego's *lead-in* ends (m, frame; None: it departs beside its target lane):
    #: an ego departing on a lane without a neighbour (an on-ramp before its acceleration
    #: lane) drives its route's first edges up to the first one where its lane has one;
    #: ``route`` and the frame start there, the lead-in lanes are ego-chain spans before it.
    lead_in: float | None = None

    @cached_property
    def by_id(self) -> dict[str, LaneSpan]:
        return {sp.lane_id: sp for sp in self.spans}

    def span(self, lane_id: str) -> LaneSpan | None:
        """The span of a SUMO lane id, None if the lane is not in the corridor."""
        return self.by_id.get(lane_id)

    def lateral(self, game_lane: int, lane_lat: float) -> float:
        """Offset (m) toward the target lane from the ego-lane centre of a body at SUMO
        lateral position ``lane_lat`` (m, left positive) on a lane of ``game_lane``."""
        return game_lane * self.lane_width + self.side * lane_lat

    @cached_property
    def target_index(self) -> dict[str, int]:
        """The target lane's index (SUMO) on each route edge where it runs, by edge id."""
        return {
            sp.edge_id: sp.index for sp in self.spans if sp.game_lane == TARGET and not sp.internal
        }

    @cached_property
    def two_sided(self) -> bool:
        """Whether the ego's lane has lanes on both sides somewhere along the route (so a
        lane-change model choosing by itself may leave for the wrong one)."""
        return any(sp.game_lane < EGO and not sp.internal for sp in self.spans)

    def chain(self, game_lane: int) -> tuple[LaneSpan, ...]:
        """The spans of one game lane in frame order."""
        return tuple(
            sorted((sp for sp in self.spans if sp.game_lane == game_lane), key=lambda sp: sp.start)
        )


# ---------------------------------------------------------------------------- building


def _via_lanes(net: Any, conn: Any) -> list[Any]:
    """The junction lanes (internal, in order) a connection drives through."""
    out = []
    via = conn.getViaLaneID()
    while via:
        lane = net.getLane(via)
        out.append(lane)
        nxt = lane.getOutgoing()
        via = nxt[0].getViaLaneID() if nxt else ""
    return out


def _pick(conns: Sequence[Any], want: int) -> Any | None:
    """The connection whose to-lane index is nearest ``want`` (the lower on a tie)."""
    if not conns:
        return None
    return min(
        conns, key=lambda c: (abs(c.getToLane().getIndex() - want), c.getToLane().getIndex())
    )


def _onward(lane: Any, to_edge: Any, vclass: str | None = None) -> list[Any]:
    """``lane``'s connections onto ``to_edge`` (with ``vclass``: into lanes it may drive)."""
    return [
        c
        for c in lane.getOutgoing()
        if c.getTo() is to_edge and (vclass is None or c.getToLane().allows(vclass))
    ]


@dataclass
class _Builder:
    net: Any
    spans: dict[str, LaneSpan]

    def add(self, lane: Any, game_lane: int, start: float, scale: float) -> None:
        if lane.getID() in self.spans:
            return
        self.spans[lane.getID()] = LaneSpan(
            lane_id=lane.getID(),
            edge_id=lane.getEdge().getID(),
            index=lane.getIndex(),
            game_lane=game_lane,
            start=start,
            scale=scale,
            length=lane.getLength(),
            width=lane.getWidth(),
            speed=lane.getSpeed(),
        )

    def add_edge(self, edge: Any, ref: Any, ref_game: int, side: int, start: float) -> None:
        """Every lane of ``edge``, in game lanes counted from ``ref`` (game lane ``ref_game``)."""
        for lane in edge.getLanes():
            game = ref_game + side * (lane.getIndex() - ref.getIndex())
            self.add(lane, game, start, ref.getLength() / lane.getLength())

    def add_vias(self, vias: Sequence[Any], game: int, start: float, total: float) -> None:
        """Junction lanes of one connection, stretched over ``total`` m of frame."""
        own = sum(v.getLength() for v in vias) or 1.0
        s = start
        for v in vias:
            scale = total / own
            self.add(v, game, s, scale)
            s += v.getLength() * scale


def _upstream(b: _Builder, lane: Any, game: int, start: float) -> None:
    """Lanes leading into ``lane`` (frame position ``start``), back to UPSTREAM m."""
    s = start
    while s > start - UPSTREAM:
        incoming = [c for c in lane.getIncomingConnections() if c.getFromLane().isNormal()]
        if not incoming:
            return
        straight = [c for c in incoming if c.getDirection() == "s"] or incoming
        conn = min(straight, key=lambda c: c.getFromLane().getID())
        vias = _via_lanes(b.net, conn)
        via_len = sum(v.getLength() for v in vias)
        b.add_vias(vias, game, s - via_len, via_len)
        prev = conn.getFromLane()
        s -= via_len + prev.getLength()
        b.add(prev, game, s, 1.0)
        lane = prev


def read_net(path: Path) -> Any:
    """The sumolib network of ``path``, junction lanes included, with the lanes'
    lane-change restrictions (:func:`_change_rules`); RoadError if unreadable."""
    import sumolib

    try:
        net = sumolib.net.readNet(str(path), withInternal=True)
        net.qlk_change_rules = _change_rules(path)
    except Exception as exc:  # sumolib raises what its SAX parser raises
        raise RoadError(f"{path.name}: cannot read the network ({exc})") from exc
    return net


def _change_rules(path: Path) -> dict[str, tuple[str | None, str | None]]:
    """Lane id -> its ``changeLeft`` / ``changeRight`` attributes (the vClasses that may
    change to that side; None: every class), for the lanes that restrict it (a solid
    line, netedit's lane-change restrictions). sumolib does not read them; the file is
    parsed again only if it holds such an attribute."""
    import gzip
    import xml.etree.ElementTree as ET

    raw = path.read_bytes()
    if raw[:2] == b"\x1f\x8b":  # a .net.xml.gz
        raw = gzip.decompress(raw)
    if b"changeLeft" not in raw and b"changeRight" not in raw:
        return {}
    rules = {}
    for el in ET.fromstring(raw).iter("lane"):
        left, right = el.get("changeLeft"), el.get("changeRight")
        if left is not None or right is not None:
            rules[el.get("id", "")] = (left, right)
    return rules


def may_change(net: Any, lane: Any, side: int, vclass: str) -> bool:
    """Whether a ``vclass`` vehicle may change from ``lane`` to its neighbour on ``side``
    (+1 left, -1 right) by the lane's ``changeLeft`` / ``changeRight``."""
    rule = getattr(net, "qlk_change_rules", {}).get(lane.getID())
    if rule is None:
        return True
    allowed = rule[0] if side > 0 else rule[1]
    return allowed is None or vclass in allowed.split() or allowed == "all"


def build_corridor(
    net_path: Path,
    route: Sequence[str],
    depart_lane: int,
    target: str | None,
    where: str,
    net: Any | None = None,
    vclass: str = "passenger",
) -> Corridor:
    """The corridor of an ego departing on lane ``depart_lane`` of ``route[0]`` and driving
    ``route`` (edge ids) on the network ``net_path``.

    ``target``: "left" | "right" (the ego's ``qlk.targetLane``), None to choose: the left
    neighbour if it continues along the route, else the right one (if neither runs to the
    route's end, the one that runs the farthest). An ego lane without a neighbour on the
    route's first edges is a lead-in (:attr:`Corridor.lead_in`). Only lanes that allow the
    ego's ``vclass`` (its vType's vClass) count: a sidewalk, a bike or a bus lane beside
    the ego (OSM imports have them) is no lane to merge into, and the target lane ends
    where it runs on only into such a lane. ``where`` names the route file and vehicle in
    errors. Raises RoadError naming the file and field.
    """
    net = net if net is not None else read_net(net_path)
    nname = net_path.name
    edges = []
    for eid in route:
        if not net.hasEdge(eid):
            raise RoadError(f"{where} route: edge {eid!r} is not in {nname}")
        edges.append(net.getEdge(eid))
    for a, b in zip(edges, edges[1:], strict=False):
        if b not in a.getOutgoing():
            raise RoadError(
                f"{where} route: {nname} has no connection from edge {a.getID()} to "
                f"{b.getID()}: the ego cannot follow its route"
            )
    first = edges[0]
    n = first.getLaneNumber()
    if not 0 <= depart_lane < n:
        raise RoadError(
            f"{where} departLane: {depart_lane} is not a lane of edge {first.getID()} "
            f"({n} lanes in {nname})"
        )
    if not first.getLane(depart_lane).allows(vclass):
        raise RoadError(
            f"{where} departLane: lane {first.getLane(depart_lane).getID()} of {nname} does "
            f"not allow the ego's vClass {vclass} ({_allowed(first.getLane(depart_lane))})"
        )
    lead = _lead_in(edges, depart_lane, target, vclass)
    if lead:  # the corridor starts where the ego's lane first has a neighbour
        edges = edges[len(lead) :]
        first, depart_lane = edges[0], lead[-1][1].getToLane().getIndex()
    sides = _target_sides(first, depart_lane, target, where, nname, vclass)
    errors: list[str] = []
    built: list[Corridor] = []
    for side in sides:
        try:
            road = _build(net, nname, edges, depart_lane, side, where, lead, vclass)
        except RoadError as exc:
            errors.append(str(exc))
            continue
        if road.target_end is None:
            return road
        built.append(road)
    if built:  # no neighbour runs to the route's end: the one that runs on the farthest
        return max(built, key=lambda r: r.length)
    raise RoadError(errors[0])


def _lead_in(
    edges: list[Any], depart_lane: int, target: str | None, vclass: str
) -> list[tuple[Any, Any]]:
    """The ego's lanes before the first route edge where its lane has a neighbour that
    allows ``vclass`` (on the side ``target`` names, else either): (lane, its connection
    onward), in driving order; empty where the depart lane has one (or never gets one: the
    caller names the error)."""

    def beside(lane: Any) -> bool:
        have = _neighbours(lane.getEdge(), lane.getIndex(), vclass)
        return (
            have[TARGET_SIDES_SIGN[target]] if target in TARGET_SIDES_SIGN else any(have.values())
        )

    lane = edges[0].getLane(depart_lane)
    chain: list[tuple[Any, Any]] = []
    for nxt in edges[1:]:
        if beside(lane):
            return chain
        conn = _pick(_onward(lane, nxt, vclass), lane.getIndex())
        if conn is None:
            return []
        chain.append((lane, conn))
        lane = conn.getToLane()
    return chain if beside(lane) else []


def _neighbours(edge: Any, index: int, vclass: str) -> dict[int, bool]:
    """Whether lane ``index`` of ``edge`` has a neighbour that allows ``vclass``, per side
    (+1 left, -1 right)."""
    n = edge.getLaneNumber()
    return {s: 0 <= index + s < n and edge.getLane(index + s).allows(vclass) for s in (+1, -1)}


def _allowed(lane: Any) -> str:
    """What a lane allows, for an error message (SUMO's vClass names)."""
    perms = sorted(lane.getPermissions())
    return f"it allows {' '.join(perms)}" if perms else "it allows no vehicle class"


def _not_for(lane: Any, vclass: str) -> str:
    """Why ``lane`` is no lane to merge into, for an error message."""
    return f"lane {lane.getID()}: {_allowed(lane)}, not the ego's vClass {vclass}"


def _target_sides(
    first: Any, depart_lane: int, target: str | None, where: str, nname: str, vclass: str
) -> list[int]:
    have = _neighbours(first, depart_lane, vclass)
    if target is not None:
        if target not in TARGET_SIDES:
            raise RoadError(f"{where} {TARGET_KEY}: {target!r} not in {TARGET_SIDES}")
        side = TARGET_SIDES_SIGN[target]
        if not have[side]:
            j = depart_lane + side
            why = (
                f" ({_not_for(first.getLane(j), vclass)})" if 0 <= j < first.getLaneNumber() else ""
            )
            raise RoadError(
                f"{where} {TARGET_KEY}: no lane to the {target} of lane {depart_lane} on "
                f"edge {first.getID()} of {nname}{why}"
            )
        return [side]
    sides = [s for s in (+1, -1) if have[s]]
    if not sides:
        others = [
            first.getLane(depart_lane + s)
            for s in (+1, -1)
            if 0 <= depart_lane + s < first.getLaneNumber()
        ]
        why = "".join(f"; {_not_for(o, vclass)}" for o in others)
        raise RoadError(
            f"{where} departLane: edge {first.getID()} of {nname} has no lane beside lane "
            f"{depart_lane}: no lane to merge into{why}"
        )
    return sides


def _build(
    net: Any,
    nname: str,
    edges: list[Any],
    depart_lane: int,
    side: int,
    where: str,
    lead: Sequence[tuple[Any, Any]] = (),
    vclass: str = "passenger",
) -> Corridor:
    b = _Builder(net=net, spans={})
    first_ego: Any = edges[0].getLane(depart_lane)
    first_tgt: Any = edges[0].getLane(depart_lane + side)
    ego: Any | None = first_ego
    tgt: Any = first_tgt
    s = 0.0
    lane_end: float | None = None
    target_end: TargetEnd | None = None
    yields: list[YieldLink] = []
    for i, edge in enumerate(edges):
        ref, ref_game = (ego, EGO) if ego is not None else (tgt, TARGET)
        b.add_edge(edge, ref, ref_game, side, s)
        end = s + ref.getLength()
        if i + 1 == len(edges):
            s = end
            break
        nxt = edges[i + 1]
        t_conn = _pick(_onward(tgt, nxt, vclass), tgt.getIndex())
        if t_conn is None:  # the corridor ends with the target lane (module doc)
            s = end
            target_end = TargetEnd(end, tgt.getID(), nxt.getID())
            edges = edges[: i + 1]
            break
        e_conn = None
        if ego is not None:
            want = t_conn.getToLane().getIndex() - side
            e_conn = _pick(_onward(ego, nxt, vclass), want)
            if e_conn is not None and e_conn.getToLane() is t_conn.getToLane():
                e_conn = None  # the lanes flow into one: a lane drop
            if e_conn is None:
                lane_end = end
        t_vias = _via_lanes(net, t_conn)
        e_vias = _via_lanes(net, e_conn) if e_conn is not None else t_vias
        gap = sum(v.getLength() for v in e_vias)  # the frame runs along the ego chain
        link = _yield_link(net, edge, (t_conn, e_conn), end, gap)
        if link is not None:
            yields.append(link)
        b.add_vias(t_vias, TARGET, end, gap)
        if e_conn is not None:
            b.add_vias(e_vias, EGO, end, gap)
        for lane in edge.getLanes():  # the other lanes' junction lanes onto the route
            game = b.spans[lane.getID()].game_lane
            for conn in _onward(lane, nxt):
                b.add_vias(_via_lanes(net, conn), game, end, gap)
        s = end + gap
        ego = e_conn.getToLane() if e_conn is not None else None
        tgt = t_conn.getToLane()
    start, first_lane = 0.0, first_ego
    for lane, conn in reversed(lead):  # the ego's lead-in lanes, back from the corridor
        vias = _via_lanes(net, conn)
        via_len = sum(v.getLength() for v in vias)
        b.add_vias(vias, EGO, start - via_len, via_len)
        start -= via_len + lane.getLength()
        b.add(lane, EGO, start, 1.0)
        first_lane = lane
    _upstream(b, first_lane, EGO, start)
    _upstream(b, first_tgt, TARGET, 0.0)
    chains = [sp for sp in b.spans.values() if sp.game_lane in (EGO, TARGET)]
    route_ids = {e.getID() for e in edges}
    ego_lanes = [
        net.getLane(sp.lane_id)
        for sp in b.spans.values()
        if sp.game_lane == EGO and not sp.internal and sp.edge_id in route_ids
    ]
    if not any(may_change(net, lane, side, vclass) for lane in ego_lanes):
        toward = "left" if side > 0 else "right"
        attr = "changeLeft" if side > 0 else "changeRight"
        raise RoadError(
            f"{where}: no lane of the ego's route in {nname} lets a {vclass} change to the "
            f"{toward} ({attr} of {ego_lanes[0].getID()}: "
            f"{net.qlk_change_rules[ego_lanes[0].getID()][0 if side > 0 else 1]!r}): "
            f"no lane to merge into"
        )
    return Corridor(
        route=tuple(e.getID() for e in edges),
        side=side,
        spans=tuple(b.spans.values()),
        lane_end=lane_end,
        length=s,
        lane_width=(first_ego.getWidth() + first_tgt.getWidth()) / 2,
        min_width=min(sp.width for sp in chains),
        speed_limit=min(sp.speed for sp in chains if not sp.internal and sp.edge_id in route_ids),
        ego_start_lane=first_ego.getID(),
        target_start_lane=first_tgt.getID(),
        signals=any(
            c.getTLSID() for e in edges for lane in e.getLanes() for c in lane.getOutgoing()
        ),
        target_end=target_end,
        lead_in=0.0 if lead else None,
        yields=tuple(yields),
    )


def _yield_link(
    net: Any, edge: Any, conns: Sequence[Any], line: float, length: float
) -> YieldLink | None:
    """The :class:`YieldLink` at the junction after ``edge`` where one of the chains'
    connections ``conns`` (None skipped) is minor and not signalled; None if none is."""
    minor = [
        c for c in conns if c is not None and c.getState() in MINOR_STATES and not c.getTLSID()
    ]
    if not minor:
        return None
    node = edge.getToNode()
    lanes: dict[str, float] = {}
    for d in node.getConnections():
        if d.getFromLane().getID().startswith(":") or not any(node.forbids(d, c) for c in minor):
            continue
        lanes[d.getFromLane().getID()] = d.getFromLane().getLength()
        for via in _via_lanes(net, d):
            lanes[via.getID()] = 0.0
    return YieldLink(line, length, tuple(lanes.items()))


def depart_lane_index(
    text: str | None, where: str, edge: Any | None = None, vclass: str = "passenger"
) -> int:
    """A vehicle's departLane as an index. ``first`` and unset are SUMO's: the first lane
    of its departure ``edge`` (a sumolib edge) that allows its ``vclass`` (lane 1 on a
    road with a sidewalk); 0 without an edge."""
    if text is None or text in ("", "first"):
        lanes = edge.getLanes() if edge is not None else []
        return next((la.getIndex() for la in lanes if la.allows(vclass)), 0)
    try:
        return int(text)
    except ValueError:
        raise RoadError(
            f"{where} departLane: {text!r}: need a lane index (the runner places vehicles "
            f"on fixed lanes)"
        ) from None
