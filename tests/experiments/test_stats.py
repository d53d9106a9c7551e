"""Intervals of the reports: Wilson for rates, Student t for means."""

from __future__ import annotations

import pytest

from qlk_cosim.experiments.stats import t_interval, wilson


def test_wilson_and_t_intervals_match_textbook_values() -> None:
    w = wilson(0, 50)
    assert (w.value, w.lo) == (0.0, 0.0) and w.hi == pytest.approx(0.0713, abs=1e-4)
    w = wilson(1, 50)
    assert (w.lo, w.hi) == pytest.approx((0.00354, 0.10501), abs=1e-4)
    t = t_interval([1.0, 2.0, 3.0])
    assert t.value == 2.0 and t.hi - t.value == pytest.approx(4.3027 / 3**0.5, rel=1e-4)
    assert t_interval([]).n == 0 and wilson(0, 0).n == 0
    assert t_interval([0.1, 5.0], floor=0.0).lo == 0.0
