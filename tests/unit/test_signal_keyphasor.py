"""Unit tests of rotorlab.signal.keyphasor: marks from an angle and from pulses, angle reconstruction."""

import numpy as np
import pytest

from rotorlab.signal.keyphasor import angle_from_marks, keyphasor_from_pulses, keyphasor_marks

FS = 2000.0  # [Hz]
T = np.arange(8000) / FS


def test_marks_at_constant_speed() -> None:
    omega = 2 * np.pi * 10.0
    phi = omega * T - 0.5
    km = keyphasor_marks(phi, FS)
    # Phi = 2 pi m at t = (2 pi m + 0.5) / omega; linear interpolation of a linear angle is exact
    np.testing.assert_allclose(km.time, (2 * np.pi * km.revolution + 0.5) / omega, atol=1e-12)
    assert km.revolution[0] == 0 and km.time.size == 40  # Phi runs from -0.5 to 250.8 rad
    np.testing.assert_allclose(km.speed, omega, rtol=1e-9)
    assert km.x.size == 0


def test_marks_on_a_forward_orbit_show_the_phase() -> None:
    omega = 2 * np.pi * 10.0
    phi = omega * T
    lag = 0.8  # response lags the heavy spot by 0.8 rad
    x, y = np.cos(phi - lag), np.sin(phi - lag)
    km = keyphasor_marks(phi, FS, reference_angle=0.0, x=x, y=y)
    # linear interpolation between samples 2 pi 10 / 2000 = 0.031 rad apart: chord error <= h^2 / 8 = 1.2e-4
    np.testing.assert_allclose(km.x, np.cos(-lag), atol=2e-4)
    np.testing.assert_allclose(km.y, np.sin(-lag), atol=2e-4)


def test_marks_from_pulses() -> None:
    omega = 2 * np.pi * 7.0
    phi = omega * T
    pulse = (np.mod(phi, 2 * np.pi) < 0.3).astype(float) * 5.0  # 0/5 V notch at Phi in [0, 0.3)
    km = keyphasor_from_pulses(pulse, FS, threshold=2.5)
    # the rising edge is found between two samples, at their midpoint (threshold halfway): error <= 1/(2 fs)
    expected = 2 * np.pi * np.arange(1, 28) / omega
    np.testing.assert_allclose(km.time, expected, atol=0.5 / FS)
    np.testing.assert_allclose(km.speed, omega, rtol=0.01)


def test_angle_from_marks_is_exact_for_constant_acceleration() -> None:
    phi = 2 * np.pi * (3.0 * T + 1.5 * T**2)  # 3 -> 15 Hz
    km = keyphasor_marks(phi, FS)
    rebuilt = angle_from_marks(km, FS, T.size)
    # a not-a-knot cubic spline reproduces a quadratic exactly; the marks are found by linear interpolation
    # of the sampled angle, which errs by ~ alpha h^2 / 8 / omega in time -> ~1e-6 rad
    np.testing.assert_allclose(rebuilt, phi, atol=1e-5)


def test_invalid_inputs() -> None:
    with pytest.raises(ValueError, match="increase strictly"):
        keyphasor_marks(np.zeros(10), FS)
    with pytest.raises(ValueError, match="both x and y"):
        keyphasor_marks(np.arange(10.0), FS, x=np.ones(10))
    km = keyphasor_marks(np.linspace(0, 2.5 * np.pi, 100), FS)
    with pytest.raises(ValueError, match="four"):
        angle_from_marks(km, FS, 100)


def test_order_tracking_from_a_measured_keyphasor_only() -> None:
    # the realistic chain: a once-per-revolution pulse -> marks -> angle -> order tracking of a run-up
    from rotorlab.signal.order_tracking import order_track

    fs = 10_000.0
    t = np.arange(30_000) / fs
    phi = 2 * np.pi * (8.0 * t + 2.0 * t**2)  # 8 -> 20 Hz in 3 s
    x = 1e-4 * np.cos(phi + 0.7) + 2e-5 * np.cos(2 * phi - 0.2)
    pulse = (np.mod(phi, 2 * np.pi) < 0.2).astype(float)
    rebuilt = angle_from_marks(keyphasor_from_pulses(pulse, fs, threshold=0.5), fs, t.size)
    ot = order_track(x, fs, rebuilt, orders=(1, 2))
    # each mark is found to within half a sample: eps = 2 pi 20 Hz / (2 fs) = 6.3e-3 rad of angle at the top
    # speed, which the spline carries into the angle. An angle error eps moves the k-th order's phase by
    # <= k eps, and turns the strong 1X into spurious content of relative size <= eps that leaks into the
    # fitted orders: <= eps on the 1X, <= (A1 / A2) eps on the five times weaker 2X.
    eps = 2 * np.pi * 20.0 / (2 * fs)
    np.testing.assert_allclose(ot.amplitude[:, 0], 1e-4, rtol=eps)
    np.testing.assert_allclose(ot.amplitude[:, 1], 2e-5, rtol=5 * eps)
    np.testing.assert_allclose(ot.phase[:, 0], 0.7, atol=2 * eps)
    np.testing.assert_allclose(ot.phase[:, 1], -0.2, atol=2 * eps + 5 * eps)
