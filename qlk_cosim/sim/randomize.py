"""Per-seed scenario randomness: humans' target speeds, gaps, the lead's shift, yielding.

Everything is drawn from one ``numpy.random.default_rng(seed)`` in a fixed order, so a
seed fixes the episode. The route file stays authoritative for everything else.

The humans form one platoon in departPos order (descending): the lead stands at its
departPos shifted by a seeded offset, every follower at its drawn gap behind its
leader. A lead placed ahead of the ego therefore gives humans both ahead of and behind
the ego (``platoon_beside``, ``dense_stream``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from qlk_cosim.sim.scenario import Scenario, check_platoon_fits

#: Default half range (m) of the lead's seeded shift (the paper scenarios use +-4 m).
LEAD_SHIFT = 4.0


@dataclass(frozen=True)
class Draw:
    """Seeded per-episode values: target speed (m/s) and gap to the leader (m) per human.

    ``gaps[i]`` is the gap from human i's front bumper to its leader's rear bumper; the
    platoon lead (i = 0) has gap 0 and stands ``lead_shift`` m (uniform in the lead's
    [shift_min, shift_max], default +-LEAD_SHIFT) from its departPos, so the ego meets
    the platoon at a seeded offset.
    """

    seed: int
    yielding: bool
    target_speeds: dict[str, float]
    gaps: dict[str, float]
    lead_shift: float = 0.0


def draw(scenario: Scenario, seed: int, yielding: bool | None = None) -> Draw:
    """Draw the episode's randomness; ``yielding`` overrides the drawn flag when given.

    Order: yielding flag, then (target speed, gap) per human in platoon order, then the
    lead's shift. The paper scenarios' draws are pinned by a test.
    """
    check_platoon_fits(scenario)
    rng = np.random.default_rng(seed)
    drawn_yield = bool(rng.random() < 0.5)
    speeds: dict[str, float] = {}
    gaps: dict[str, float] = {}
    for i, h in enumerate(scenario.humans):
        speeds[h.vid] = float(rng.uniform(h.target_speed_min, h.target_speed_max))
        g = float(rng.uniform(h.gap_min, h.gap_max))
        gaps[h.vid] = 0.0 if i == 0 else g
    lo, hi = (
        (scenario.humans[0].shift_min, scenario.humans[0].shift_max)
        if scenario.humans
        else (-LEAD_SHIFT, LEAD_SHIFT)
    )
    lead_shift = float(rng.uniform(lo, hi))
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


def depart_speeds(scenario: Scenario, d: Draw) -> dict[str, float]:
    """Start speeds (m/s) of the humans whose ``qlk.departSpeed`` is ``target``.

    Each starts at its drawn target speed, capped by its leader's start speed: a platoon
    in steady state, so that no follower starts closing on its leader at a few metres
    (IDM would brake it at up to emergencyDecel in the first step, which the planner
    would read as a yielding human).
    """
    out: dict[str, float] = {}
    leader: str | None = None
    for h in scenario.humans:
        if h.depart_at_target:
            v = d.target_speeds[h.vid]
            out[h.vid] = min(v, out[leader]) if leader in out else v
        leader = h.vid
    return out
