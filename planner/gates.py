"""When a human's speed change tells about its level: the belief-update gate.

One rule for the real observer (``agent.QlkPlanner.observe``) and the search's in-tree
updates (``mcts.MCTS``), so the information-gain bonus rewards only what the real
beliefs will learn. Grid units: offsets in lateral units, speeds in grid speeds,
positions in m relative to the ego's front.
"""

from __future__ import annotations

from dataclasses import dataclass

from planner.grid import GridConfig

#: Values of ``Gate.until``.
OBSERVE_UNTIL = ("merged", "overlap")


@dataclass(frozen=True)
class Gate:
    """The gate's settings (``agent.could_influence`` says what each one means)."""

    until: str = "merged"
    alongside: bool = True
    slower: bool = True

    def __post_init__(self) -> None:
        if self.until not in OBSERVE_UNTIL:
            raise ValueError(
                f"Gate: invalid field(s) until (got {self.until!r}, "
                f"want one of {', '.join(OBSERVE_UNTIL)})"
            )


def ego_can_influence(grid: GridConfig, gate: Gate, lat0: int, lat1: int) -> bool:
    """The ego part of the gate over a period from offset ``lat0`` to ``lat1``: it
    signalled or crossed (reached the nudge), and was not yet merged at the start
    (``until="merged"``) or its body did not enter the target lane (``"overlap"``)."""
    if max(lat0, lat1) < grid.nudge_units:
        return False
    if gate.until == "overlap":
        return lat1 * grid.lat_unit <= grid.y_enter_target
    return lat0 < grid.merge_units


def human_can_be_influenced(grid: GridConfig, gate: Gate, x: float, v: int, ego_v: int) -> bool:
    """The human part at the start of the period: its front at ``x`` m from the ego's,
    behind or alongside it (less than a car length ahead; ``alongside=False``: at least
    a car length behind), and no slower than the ego (grid speeds) unless ``slower``."""
    near = x < grid.car_cells if gate.alongside else x <= -grid.car_cells
    return near and (gate.slower or v >= ego_v)
