"""Hooke's joint kinematics and statics (rotorlab.models._cardan_joint), checked against independent forms:
the tan relation, finite differences, the exact Fourier series of the speed ratio (physics reference
section 5, q = tan^2(beta/2)), a 3-D vector construction of the cross, and energy conservation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rotorlab.models._cardan_joint import (
    bending_moments,
    output_angle,
    rigid_joint_acceleration,
    speed_ratio,
    speed_ratio_derivative,
    torque_ratio,
)

BETAS = [0.05, 0.2, 0.5, 1.0]
ROUND_OFF = 1e-12  # closed forms evaluated two ways; only round-off differs
FD_STEP = 1e-5  # [rad] central difference: truncation ~ h^2 g''' ~ 1e-10 * O(10) for beta <= 1 rad
FD_TOL = 1e-8
ENERGY_RTOL = 1e-9  # DOP853 run at rtol 1e-12 over 20 revolutions; drift observed ~1e-12
FFT_TOL = 1e-12  # 256 samples of a smooth periodic function: aliasing of q^n (q<0.3) beyond n=64 negligible

theta = np.linspace(-7.0, 7.0, 1401)


@pytest.mark.parametrize("beta", BETAS)
def test_tan_relation_and_continuity(beta: float) -> None:
    t2 = output_angle(theta, beta)
    away = np.abs(np.cos(theta)) > 1e-3
    assert np.allclose(np.tan(t2[away]), np.tan(theta[away]) / math.cos(beta), rtol=1e-9, atol=1e-9)
    assert np.all(np.diff(t2) > 0.0)  # continuous and monotonic: no 2 pi jumps
    quarter = np.arange(-4, 5) * 0.5 * math.pi
    assert np.allclose(output_angle(quarter, beta), quarter, atol=ROUND_OFF)


@pytest.mark.parametrize("beta", BETAS)
def test_speed_ratio_is_derivative_of_output_angle(beta: float) -> None:
    fd = (output_angle(theta + FD_STEP, beta) - output_angle(theta - FD_STEP, beta)) / (2 * FD_STEP)
    assert np.allclose(speed_ratio(theta, beta), fd, atol=FD_TOL)
    fd2 = (speed_ratio(theta + FD_STEP, beta) - speed_ratio(theta - FD_STEP, beta)) / (2 * FD_STEP)
    assert np.allclose(speed_ratio_derivative(theta, beta), fd2, atol=FD_TOL * 10)


@pytest.mark.parametrize("beta", BETAS)
def test_speed_ratio_extremes(beta: float) -> None:
    g = speed_ratio(np.array([0.0, 0.5 * math.pi, math.pi, 1.5 * math.pi]), beta)
    assert np.allclose(g, [1 / math.cos(beta), math.cos(beta)] * 2, rtol=ROUND_OFF)
    dense = speed_ratio(np.linspace(0, 2 * math.pi, 10001), beta)
    assert dense.max() - dense.min() == pytest.approx(math.sin(beta) ** 2 / math.cos(beta), rel=1e-9)
    assert np.allclose(torque_ratio(theta, beta) * speed_ratio(theta, beta), 1.0, rtol=ROUND_OFF)


@pytest.mark.parametrize("beta", BETAS)
def test_fourier_series_of_speed_ratio(beta: float) -> None:
    n = 256
    coeffs = np.fft.rfft(speed_ratio(2 * math.pi * np.arange(n) / n, beta)) / n
    q = math.tan(0.5 * beta) ** 2
    assert coeffs[0].real == pytest.approx(1.0, abs=FFT_TOL)  # mean speed ratio is exactly 1
    for k in (1, 2, 3):
        # omega2/omega1 = 1 + 2 sum q^n cos(2 n theta1): one-sided amplitude 2 q^n at order 2n
        assert 2 * abs(coeffs[2 * k]) == pytest.approx(2 * q**k, abs=FFT_TOL)
        assert abs(coeffs[2 * k - 1]) < FFT_TOL  # no odd orders


def test_zero_misalignment_decouples() -> None:
    assert np.allclose(output_angle(theta, 0.0), theta, atol=ROUND_OFF)
    assert np.all(speed_ratio(theta, 0.0) == 1.0)
    assert np.all(speed_ratio_derivative(theta, 0.0) == 0.0)
    assert all(np.all(m == 0.0) for m in bending_moments(theta, 0.0, 100.0))


@pytest.mark.parametrize("beta", BETAS)
def test_bending_moments_from_an_independent_cross_construction(beta: float) -> None:
    """Build pins p1, p2 in 3-D; the transmitted moment must be normal to both, carry T1 along the input axis
    and T2 = T1 / g along the output axis."""
    torque = 250.0
    e2 = np.array([0.0, math.sin(beta), math.cos(beta)])
    y2 = np.array([0.0, math.cos(beta), -math.sin(beta)])
    for t1 in np.linspace(0.1, 6.2, 13):
        p1 = np.array([-math.sin(t1), math.cos(t1), 0.0])
        p2 = np.cross(e2, p1)
        m1x, m1y, m2x, m2y = (float(v) for v in bending_moments(t1, beta, torque))
        moment = np.array([-m1x, -m1y, torque])  # the shaft's moment on the cross
        assert abs(moment @ p1) < ROUND_OFF * torque
        assert abs(moment @ p2) < ROUND_OFF * torque
        assert moment @ e2 == pytest.approx(torque * float(torque_ratio(t1, beta)), rel=ROUND_OFF)
        assert (m2x, m2y) == pytest.approx((moment[0], moment @ y2), rel=ROUND_OFF, abs=ROUND_OFF)
        # magnitudes of physics reference section 5
        assert math.hypot(m1x, m1y) == pytest.approx(torque * math.tan(beta) * abs(math.sin(t1)), rel=1e-12)
        expected2 = (
            torque
            * math.sin(beta)
            * abs(math.cos(t1))
            * math.sqrt(1 - math.sin(beta) ** 2 * math.cos(t1) ** 2)
            / math.cos(beta)
        )
        assert math.hypot(m2x, m2y) == pytest.approx(expected2, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("beta", [0.2, 0.6])
def test_rigid_two_inertia_conserves_energy(beta: float) -> None:
    i1, i2 = 0.62, 0.9

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        acc = rigid_joint_acceleration(y[0], y[1], beta=beta, inertia_in=i1, inertia_out=i2)
        return [y[1], acc]

    omega0 = 150.0
    sol = solve_ivp(
        rhs,
        (0.0, 20 * 2 * math.pi / omega0),
        [0.3, omega0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        dense_output=False,
        max_step=0.01,
    )
    assert sol.success
    g = speed_ratio(sol.y[0], beta)
    energy = 0.5 * (i1 + i2 * g * g) * sol.y[1] ** 2
    assert np.ptp(energy) / energy[0] < ENERGY_RTOL
    assert np.ptp(sol.y[1]) / omega0 > 1e-3  # the input speed itself does fluctuate: the test has teeth


def test_bad_misalignment_rejected() -> None:
    with pytest.raises(ValueError, match="beta"):
        speed_ratio(0.0, 0.5 * math.pi)
    with pytest.raises(ValueError, match="inertia"):
        rigid_joint_acceleration(0.0, 1.0, beta=0.1, inertia_in=0.0, inertia_out=1.0)
