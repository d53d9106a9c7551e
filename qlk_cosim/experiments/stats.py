"""95% confidence intervals: Student t for a mean, Wilson score for a proportion."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from scipy import stats


@dataclass(frozen=True)
class Estimate:
    """A point estimate with its interval [lo, hi] from n observations (nan when n = 0)."""

    value: float
    lo: float
    hi: float
    n: int


NAN = float("nan")


def t_interval(xs: Sequence[float], level: float = 0.95, floor: float = -math.inf) -> Estimate:
    """Mean and t-interval, its lower end clipped at ``floor`` (e.g. 0 for durations);
    n = 1 gives the mean with an unbounded (nan) interval."""
    n = len(xs)
    if n == 0:
        return Estimate(NAN, NAN, NAN, 0)
    mean = math.fsum(xs) / n
    if n == 1:
        return Estimate(mean, NAN, NAN, 1)
    sd = math.sqrt(math.fsum((x - mean) ** 2 for x in xs) / (n - 1))
    half = float(stats.t.ppf(0.5 + level / 2, n - 1)) * sd / math.sqrt(n)
    return Estimate(mean, max(floor, mean - half), mean + half, n)


def wilson(successes: int, n: int, level: float = 0.95) -> Estimate:
    """Proportion and Wilson score interval (well behaved at 0 and 1)."""
    if n == 0:
        return Estimate(NAN, NAN, NAN, 0)
    if not 0 <= successes <= n:
        raise ValueError(f"successes must be in 0..{n}, got {successes}")
    z = float(stats.norm.ppf(0.5 + level / 2))
    p = successes / n
    den = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z / den * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return Estimate(p, max(0.0, centre - half), min(1.0, centre + half), n)
