"""Human-driver rules as pure functions of observations (no SUMO)."""

from __future__ import annotations

import pytest

from qlk_cosim.sim.drivers import yield_rule_fires
from qlk_cosim.sim.mapping import Observation, VehicleObs

RANGE, NUDGE_TOL, MERGED = 15.0, 0.4, 3.0


def _obs(dx: float, ego_lat: float, ego_speed: float) -> Observation:
    """The ego's front bumper ``dx`` m ahead of human h0's, at ``ego_lat`` m and speed."""
    ego = VehicleObs("ego", 100.0, ego_speed, 0, ego_lat, 5.0, 1.8)
    human = VehicleObs("h0", 100.0 - dx, 4.0, 1, 3.5, 5.0, 1.8)
    return Observation(time=0.0, ego=ego, humans=(human,), obstacles=())


def _fires(dx: float, ego_lat: float = 0.5, ego_speed: float = 2.0, vid: str = "h0") -> bool:
    return yield_rule_fires(_obs(dx, ego_lat, ego_speed), vid, RANGE, NUDGE_TOL, MERGED, 5.0)


@pytest.mark.parametrize("dx", [5.0, 10.0, 15.0])
def test_yields_to_a_nudging_ego_ahead_within_range(dx: float) -> None:
    assert _fires(dx)
    assert _fires(dx, ego_speed=0.0)  # ahead of it: a gap helps even if the ego stands


@pytest.mark.parametrize("dx", [15.5, 30.0, -2.5, -10.0])
def test_ignores_an_ego_beyond_range_or_behind(dx: float) -> None:
    assert not _fires(dx)


@pytest.mark.parametrize("dx", [-2.0, 0.0, 4.9])
def test_drops_back_alongside_a_moving_ego(dx: float) -> None:
    assert _fires(dx, ego_speed=2.0)


@pytest.mark.parametrize("dx", [-2.0, 0.0, 4.9])
def test_drives_on_alongside_a_standing_ego(dx: float) -> None:
    assert not _fires(dx, ego_speed=0.5)


@pytest.mark.parametrize("lat", [0.0, 0.39, 3.0, 3.5])
def test_ignores_an_ego_that_neither_nudges_nor_crosses(lat: float) -> None:
    assert not _fires(10.0, ego_lat=lat)
    assert not _fires(0.0, ego_lat=lat)


def test_crossing_ego_counts_like_a_nudging_one() -> None:
    assert _fires(10.0, ego_lat=2.0) and _fires(0.0, ego_lat=2.9)


def test_unknown_human_never_yields() -> None:
    assert not _fires(10.0, vid="h9")
