"""The ego's speed PID: saturation at the vehicle type's own limits, never below 0 m/s."""

from __future__ import annotations

import pytest

from qlk_cosim.sim.control import Limits, PidGains, PidState, pid_accel

LIMITS = Limits(accel=3.0, decel=5.0, max_speed_lat=1.0)
STEP = 0.1  # s


def test_pid_brakes_at_the_decel_limit_not_the_accel_limit() -> None:
    a, _ = pid_accel(PidGains(), PidState(), speed=10.0, target=0.0, limits=LIMITS, step=STEP)
    assert a == pytest.approx(-5.0)


def test_pid_accelerates_at_most_at_the_accel_limit() -> None:
    a, _ = pid_accel(PidGains(), PidState(), speed=0.0, target=10.0, limits=LIMITS, step=STEP)
    assert a == pytest.approx(3.0)


def test_pid_never_brakes_below_standstill() -> None:
    stiff = PidGains(kp=100.0)  # asks for -20 m/s^2: saturates at -5, then stops at 0 m/s
    a, _ = pid_accel(stiff, PidState(), speed=0.2, target=0.0, limits=LIMITS, step=STEP)
    assert a == pytest.approx(-2.0)  # 0.2 m/s gone in one 0.1 s step, not -5 m/s^2


def test_pid_does_not_integrate_while_saturated() -> None:
    state = PidState(integral=0.7)
    _, after = pid_accel(PidGains(), state, speed=10.0, target=0.0, limits=LIMITS, step=STEP)
    assert after.integral == 0.7
    _, small = pid_accel(PidGains(), state, speed=1.0, target=1.1, limits=LIMITS, step=STEP)
    assert small.integral == pytest.approx(0.7 + 0.1 * STEP)
