"""The routes of a scenario's vehicles, read from its route files (edge ids)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path


class RouteError(ValueError):
    """A vehicle's route is missing or unusable; the message names file and vehicle."""


def route_index(roots: list[tuple[Path, ET.Element]]) -> dict[str, tuple[str, ...]]:
    """Edge ids of every top-level ``<route id=...>`` of the route files, by route id."""
    out: dict[str, tuple[str, ...]] = {}
    for _, root in roots:
        for r in root.findall("route"):
            rid = r.get("id")
            if rid:
                out[rid] = tuple(r.get("edges", "").split())
    return out


def vehicle_route(
    path: Path, veh: ET.Element, routes: dict[str, tuple[str, ...]]
) -> tuple[str, ...]:
    """The edges a ``<vehicle>`` drives: its ``route`` attribute (a route id) or its own
    nested ``<route edges=...>``. RouteError if it has neither or the route is empty."""
    vid = veh.get("id", "")
    nested = veh.find("route")
    if nested is not None:
        edges = tuple(nested.get("edges", "").split())
    else:
        rid = veh.get("route")
        if rid is None:
            raise RouteError(
                f"{path.name}: vehicle {vid}: route: give it a route (a route id or a nested "
                f"<route edges=...>); trips routed by SUMO are not supported"
            )
        if rid not in routes:
            raise RouteError(f"{path.name}: vehicle {vid}: route: unknown route id {rid!r}")
        edges = routes[rid]
    if not edges:
        raise RouteError(f"{path.name}: vehicle {vid}: route: no edges")
    return edges
