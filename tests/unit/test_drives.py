"""Unit tests for rotorlab.analyses.drives: kinematic consistency and parameter validation."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from rotorlab.analyses.drives import (
    ConstantSpeed,
    ConstantTorque,
    LinearMotor,
    SpeedRamp,
    SpeedSchedule,
    TorqueDrive,
)

# The angle is an exact closed-form integral; quad of a piecewise-linear integrand (with the knots given as
# breakpoints) is accurate to a few ulps of the largest angle; 1e-10 relative leaves room for rounding only.
ANGLE_RTOL = 1e-10
# Central differences of a quadratic (the angle within a segment) are exact up to rounding of O(eps/h).
DIFF_RTOL = 1e-6


def _quad_angle(drive: SpeedRamp | SpeedSchedule, t: float, knots: list[float]) -> float:
    pts = [k for k in knots if 0.0 < k < t]
    val, _ = quad(lambda s: float(drive.speed_at(s)), 0.0, t, points=pts or None, epsabs=0.0, epsrel=1e-13)
    return float(val)


@pytest.mark.parametrize(
    ("start", "end", "accel", "t0"),
    [(0.0, 314.0, 157.0, 0.0), (300.0, 50.0, 100.0, 0.3), (10.0, 10.0, 5.0, 0.2)],
    ids=["run-up", "run-down-delayed", "flat"],
)
def test_ramp_angle_is_integral_of_speed(start: float, end: float, accel: float, t0: float) -> None:
    drive = SpeedRamp(start_speed=start, end_speed=end, acceleration=accel, start_time=t0, initial_angle=0.4)
    knots = [t0, t0 + drive.ramp_duration]
    for t in (0.1, 0.5, 1.7, 4.0):
        expected = 0.4 + _quad_angle(drive, t, knots)
        assert float(drive.angle(t)) == pytest.approx(expected, rel=ANGLE_RTOL, abs=1e-12)


def test_ramp_speed_and_acceleration_profile() -> None:
    drive = SpeedRamp(start_speed=300.0, end_speed=100.0, acceleration=50.0, start_time=1.0)
    t = np.array([0.5, 1.0, 2.0, 4.9, 6.0])
    ang, w, acc = drive.kinematics(t)
    np.testing.assert_allclose(w, [300.0, 300.0, 250.0, 105.0, 100.0])
    np.testing.assert_allclose(acc, [0.0, -50.0, -50.0, -50.0, 0.0])
    assert drive.ramp_duration == pytest.approx(4.0)
    # speed is the derivative of the angle, acceleration that of the speed (inside a segment)
    h = 1e-4
    tm = 2.5
    dphi = (drive.angle(tm + h) - drive.angle(tm - h)) / (2 * h)
    assert float(dphi) == pytest.approx(float(drive.speed_at(tm)), rel=DIFF_RTOL)
    assert drive.max_speed(10.0) == pytest.approx(300.0)


def test_schedule_piecewise() -> None:
    sched = SpeedSchedule(times=(0.0, 1.0, 2.0, 3.0), speeds=(0.0, 100.0, 100.0, 20.0))
    knots = [1.0, 2.0, 3.0]
    for t in (0.5, 1.5, 2.5, 3.5):
        assert float(sched.angle(t)) == pytest.approx(_quad_angle(sched, t, knots), rel=ANGLE_RTOL)
    np.testing.assert_allclose(sched.acceleration_at([0.5, 1.5, 2.5, 3.5]), [100.0, 0.0, -80.0, 0.0])


def test_schedule_starting_late_holds_first_speed() -> None:
    sched = SpeedSchedule(times=(1.0, 2.0), speeds=(10.0, 30.0), initial_angle=1.0)
    assert float(sched.angle(1.0)) == pytest.approx(1.0)
    assert float(sched.angle(0.0)) == pytest.approx(1.0 - 10.0)
    assert float(sched.speed_at(0.5)) == pytest.approx(10.0)


def test_constant_speed() -> None:
    drive = ConstantSpeed(speed=50.0, initial_angle=0.1)
    ang, w, acc = drive.kinematics(np.array([0.0, 2.0]))
    np.testing.assert_allclose(ang, [0.1, 100.1])
    np.testing.assert_allclose(w, [50.0, 50.0])
    np.testing.assert_allclose(acc, [0.0, 0.0])


def test_motor_lines() -> None:
    motor = LinearMotor(stall_torque=2.0, no_load_speed=400.0)
    assert motor.torque_at(0.0) == pytest.approx(2.0)
    assert motor.torque_at(400.0) == pytest.approx(0.0)
    assert motor.slope() == pytest.approx(-2.0 / 400.0)
    drive = TorqueDrive(motor=ConstantTorque(torque=1.5), drag=0.01)
    assert drive.torque_at(50.0) == pytest.approx(1.0)


@pytest.mark.parametrize(
    ("factory", "field"),
    [
        (lambda: SpeedRamp(start_speed=0.0, end_speed=10.0, acceleration=0.0), "acceleration"),
        (lambda: SpeedRamp(start_speed=0.0, end_speed=10.0, acceleration=1.0, start_time=-1.0), "start_time"),
        (lambda: ConstantSpeed(speed=float("nan")), "speed"),
        (lambda: SpeedSchedule(times=(0.0, 0.0), speeds=(1.0, 2.0)), "strictly increasing"),
        (lambda: SpeedSchedule(times=(0.0,), speeds=(1.0,)), "length"),
        (lambda: LinearMotor(stall_torque=-1.0, no_load_speed=1.0), "stall_torque"),
        (lambda: TorqueDrive(motor=ConstantTorque(torque=1.0), drag=-1.0), "drag"),
    ],
    ids=["accel", "start_time", "nan", "increasing", "length", "stall", "drag"],
)
def test_validation_names_field(factory: object, field: str) -> None:
    with pytest.raises(ValueError, match=field):
        factory()  # type: ignore[operator]
