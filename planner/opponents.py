"""Opponent selection (the paper's rule)."""

from __future__ import annotations

from planner.grid import GridState


def select_opponents(state: GridState, lane: int = 1) -> tuple[str, ...]:
    """Ids of the opponents among the humans in ``lane``.

    Take the two nearest humans (by |x|, ties by x then id); if both are ahead of the
    ego (x >= 0) or both behind (x < 0), only the nearest one is an opponent; otherwise
    both are. Everyone else is an obstacle at constant velocity.
    """
    cands = sorted((abs(h.x), h.x, h.vid) for h in state.humans if h.lane == lane)
    if not cands:
        return ()
    if len(cands) == 1:
        return (cands[0][2],)
    (_, x0, id0), (_, x1, id1) = cands[0], cands[1]
    if (x0 >= 0) == (x1 >= 0):
        return (id0,)
    return (id0, id1)
