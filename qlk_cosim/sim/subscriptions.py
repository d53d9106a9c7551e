"""Per-step vehicle state from TraCI subscriptions, so a socket client is not a round trip
per getter.

:class:`Subscribed` wraps a connection (a traci ``Connection`` or the libsumo module):
after each ``simulationStep`` it reads the vehicle ID list once, subscribes every vehicle
(the scenario's role vehicles and any other the network carries, which the observation
looks at too) the first time it is present, and keeps
``getAllSubscriptionResults()`` (over traci they come back with the step's answer, no
extra round trip). ``vehicle.getSpeed``, ``getLanePosition``, ``getLaneIndex``,
``getLateralLanePosition``, ``getLength``, ``getWidth``, ``vehicle.getIDList`` and
``simulation.getTime`` are then
served from those values; every other call goes to SUMO. The values are SUMO's own
doubles, the same as the getters give (the golden rows do not change).

A command that changes a vehicle's state at once (``moveTo``, ``moveToXY``,
``setPreviousSpeed``, ``add``, ``remove``) drops the cache until the next step, so a
getter after it reads SUMO again. Attached to a SUMO with other clients, the values
are those at the end of the last step (another client's moveTo in between is seen at
the next step).
"""

from __future__ import annotations

from typing import Any

import traci.constants as tc

#: Subscribed vehicle variables, by the getter they stand for.
GETTERS = {
    "getSpeed": tc.VAR_SPEED,
    "getLanePosition": tc.VAR_LANEPOSITION,
    "getLaneIndex": tc.VAR_LANE_INDEX,
    "getLaneID": tc.VAR_LANE_ID,
    "getLateralLanePosition": tc.VAR_LANEPOSITION_LAT,
    "getLength": tc.VAR_LENGTH,
    "getWidth": tc.VAR_WIDTH,
}
VARS = tuple(GETTERS.values())
#: Vehicle commands whose effect a getter sees before the next step.
IMMEDIATE = frozenset({"moveTo", "moveToXY", "setPreviousSpeed", "add", "addFull", "remove"})


class Subscribed:
    """A connection whose per-step vehicle state comes from subscriptions (module doc)."""

    def __init__(self, conn: Any) -> None:
        self._conn = conn
        self._subscribed: set[str] = set()
        self._ids: tuple[str, ...] | None = None
        self._time: float | None = None
        self._values: dict[str, dict[int, Any]] = {}
        self.vehicle = _Vehicle(conn.vehicle, self)
        self.simulation = _Simulation(conn.simulation, self)
        conn.simulation.subscribe((tc.VAR_TIME,))

    def simulationStep(self, *args: Any) -> Any:  # noqa: N802 (TraCI's name)
        out = self._conn.simulationStep(*args)
        self._refresh()
        return out

    def _refresh(self) -> None:
        ids = tuple(self._conn.vehicle.getIDList())
        for vid in set(ids) - self._subscribed:
            self._conn.vehicle.subscribe(vid, VARS)
            self._subscribed.add(vid)
        self._subscribed.intersection_update(ids)  # a vehicle that left is unsubscribed
        self._ids = ids
        self._values = {
            vid: dict(vals) for vid, vals in self._conn.vehicle.getAllSubscriptionResults().items()
        }
        self._time = float(self._conn.simulation.getSubscriptionResults()[tc.VAR_TIME])

    def drop(self) -> None:
        """Forget the cached values until the next step."""
        self._ids = None
        self._time = None
        self._values = {}

    def __getattr__(self, name: str) -> Any:
        return getattr(self._conn, name)


class _Vehicle:
    def __init__(self, domain: Any, owner: Subscribed) -> None:
        self._domain = domain
        self._owner = owner
        for name, var in GETTERS.items():
            setattr(self, name, self._cached(name, var))

    def _cached(self, name: str, var: int) -> Any:
        direct = getattr(self._domain, name)

        def get(vid: str) -> Any:
            vals = self._owner._values.get(vid)
            return direct(vid) if vals is None else vals[var]

        return get

    def getIDList(self) -> tuple[str, ...]:  # noqa: N802
        ids = self._owner._ids
        return tuple(self._domain.getIDList()) if ids is None else ids

    def __getattr__(self, name: str) -> Any:
        target = getattr(self._domain, name)
        if name not in IMMEDIATE:
            return target

        def changing(*a: Any, **kw: Any) -> Any:
            self._owner.drop()
            return target(*a, **kw)

        return changing


class _Simulation:
    def __init__(self, domain: Any, owner: Subscribed) -> None:
        self._domain = domain
        self._owner = owner

    def getTime(self) -> float:  # noqa: N802
        t = self._owner._time
        return self._domain.getTime() if t is None else t

    def __getattr__(self, name: str) -> Any:
        return getattr(self._domain, name)


def subscribed(conn: Any) -> Subscribed:
    """``conn`` with every vehicle subscribed."""
    return Subscribed(conn)
