"""Beliefs over a human's hidden (k, lambda): uniform prior, Bayes update, entropy.

A belief is a tuple of probabilities in the order of ``PolicyTable.thetas``. The
likelihood of an observed action is mixed with a uniform ``floor`` (real humans are not
ql-k agents), and the posterior is floored at ``min_prob``, so no hypothesis ever
reaches zero or NaN.
"""

from __future__ import annotations

import math

from planner.grid import HumanAction

Belief = tuple[float, ...]

#: Speed change (m/s over one decision period) beyond which a human accelerated/braked.
ACTION_THRESHOLD = 0.5


def uniform(n: int) -> Belief:
    if n < 1:
        raise ValueError("a belief needs at least one hypothesis")
    return tuple([1.0 / n] * n)


def update(
    belief: Belief,
    rows: tuple[tuple[float, ...], ...],
    action: int,
    floor: float = 0.05,
    min_prob: float = 1e-6,
) -> Belief:
    """Posterior after observing ``action``; ``rows[theta]`` is pi_theta(.|s)."""
    n_a = len(rows[0])
    post = [
        b * ((1.0 - floor) * r[action] + floor / n_a) for b, r in zip(belief, rows, strict=True)
    ]
    total = sum(post)
    if not total > 0 or math.isnan(total):
        return uniform(len(belief))
    post = [max(p / total, min_prob) for p in post]
    total = sum(post)
    return tuple(p / total for p in post)


def entropy(belief: Belief) -> float:
    """Shannon entropy (nats)."""
    return -sum(p * math.log(p) for p in belief if p > 0)


def mixture(belief: Belief, rows: tuple[tuple[float, ...], ...]) -> tuple[float, ...]:
    """Belief-weighted action distribution sum_theta b(theta) pi_theta(.|s)."""
    n_a = len(rows[0])
    return tuple(sum(b * r[a] for b, r in zip(belief, rows, strict=True)) for a in range(n_a))


def marginal_k(belief: Belief, thetas: tuple[tuple[int, float], ...]) -> dict[int, float]:
    """P(k) summed over lambda."""
    out: dict[int, float] = {}
    for p, (k, _) in zip(belief, thetas, strict=True):
        out[k] = out.get(k, 0.0) + p
    return out


def observed_action(v_prev: float, v_now: float, threshold: float = ACTION_THRESHOLD) -> int:
    """The human action implied by a speed change (m/s) over one decision period."""
    dv = v_now - v_prev
    if dv > threshold:
        return HumanAction.ACCEL
    if dv < -threshold:
        return HumanAction.DECEL
    return HumanAction.KEEP
