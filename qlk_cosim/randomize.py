"""Per-seed scenario randomness: humans' target speeds, gaps and the yielding flag.

Everything is drawn from one ``numpy.random.default_rng(seed)`` in a fixed order, so a
seed fixes the episode. The route file stays authoritative for everything else.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from qlk_cosim.scenario import Scenario

#: Half range (m) of the seeded shift of the platoon lead from its departPos.
LEAD_SHIFT = 4.0


@dataclass(frozen=True)
class Draw:
    """Seeded per-episode values: target speed (m/s) and gap to the leader (m) per human.

    ``gaps[i]`` is the gap from human i's front bumper to its leader's rear bumper; the
    platoon lead (i = 0) has gap 0 and stands ``lead_shift`` m (uniform in
    +-LEAD_SHIFT) from its departPos, so the ego meets the platoon at a seeded offset.
    """

    seed: int
    yielding: bool
    target_speeds: dict[str, float]
    gaps: dict[str, float]
    lead_shift: float = 0.0


def draw(scenario: Scenario, seed: int, yielding: bool | None = None) -> Draw:
    """Draw the episode's randomness; ``yielding`` overrides the drawn flag when given."""
    rng = np.random.default_rng(seed)
    drawn_yield = bool(rng.random() < 0.5)
    speeds: dict[str, float] = {}
    gaps: dict[str, float] = {}
    for i, h in enumerate(scenario.humans):
        speeds[h.vid] = float(rng.uniform(h.target_speed_min, h.target_speed_max))
        g = float(rng.uniform(h.gap_min, h.gap_max))
        gaps[h.vid] = 0.0 if i == 0 else g
    lead_shift = float(rng.uniform(-LEAD_SHIFT, LEAD_SHIFT))
    return Draw(
        seed=seed,
        yielding=drawn_yield if yielding is None else yielding,
        target_speeds=speeds,
        gaps=gaps,
        lead_shift=lead_shift,
    )


def platoon_positions(scenario: Scenario, d: Draw) -> dict[str, float]:
    """Lane positions (m, front bumper) of the humans: lead at departPos + shift, then gaps."""
    pos: dict[str, float] = {}
    prev: tuple[float, float] | None = None  # (front pos, length) of the leader
    for h in scenario.humans:
        p = h.depart_pos + d.lead_shift if prev is None else prev[0] - prev[1] - d.gaps[h.vid]
        pos[h.vid] = p
        prev = (p, h.length)
    return pos
