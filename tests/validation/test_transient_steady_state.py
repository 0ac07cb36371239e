"""Long-time transient response at constant speed equals the steady harmonic solution.

Independent methods: the frequency-domain solve of ``rotorlab.analyses.harmonic`` (a different algorithm from
the time stepping) and, for the isotropic Jeffcott rotor, the closed form
``|z| / eps = W^2 / sqrt((1 - W^2)^2 + (2 zeta W)^2)`` (physics reference section 7.1; any vibration text).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotorlab.analyses.drives import ConstantSpeed
from rotorlab.analyses.harmonic import harmonic_response, unbalance_force
from rotorlab.integrate.newmark import integrate_newmark
from rotorlab.integrate.system import SecondOrderSystem

pytestmark = pytest.mark.validation

# The acceptance bound: steady amplitude = long-time transient amplitude within 1 %. Measured: Jeffcott
# (h = 0.05) <= 0.17 % (at W = 1.5), rigid gyroscopic rotor (h = 0.02) <= 0.12 % (at W = 1.3, next to a
# mode): the trapezoidal rule's frequency warping (W h)^2 / 12 amplified by the resonance.
STEADY_RTOL = 1e-2
# Closed form vs frequency-domain solve: both exact, only rounding differs.
CLOSED_FORM_RTOL = 1e-12
TIME_STEP = 0.05
RIGID_TIME_STEP = 0.02  # the rigid rotor's modes reach 1.6 rad/s: h = 0.05 costs 0.8 % of the 1 % budget
N_FIT_PERIODS = 10


def _fit_complex_amplitude(t: np.ndarray, q: np.ndarray, speed: float) -> np.ndarray:
    """Least-squares ``q = Re(q_hat exp(i speed t))`` over the given samples, per column."""
    basis = np.stack([np.cos(speed * t), np.sin(speed * t)], axis=1)
    coef, *_ = np.linalg.lstsq(basis, q, rcond=None)
    return np.asarray(coef[0] - 1j * coef[1])


def _unbalance_load(me: float, dof_x: int, dof_y: int, n: int):  # type: ignore[no-untyped-def]
    def load(t: np.ndarray, ang: np.ndarray, w: np.ndarray, acc: np.ndarray) -> np.ndarray:
        f = np.zeros((t.size, n))
        f[:, dof_x] = me * (w**2 * np.cos(ang) + acc * np.sin(ang))
        f[:, dof_y] = me * (w**2 * np.sin(ang) - acc * np.cos(ang))
        return f

    return load


def _rigid_rotor(zeta: float) -> SecondOrderSystem:
    """4-DOF rigid rotor (x, y, rx, ry) on anisotropic supports with gyroscopic coupling."""
    mass = np.diag([1.0, 1.0, 0.08, 0.08])
    k = np.array([[1.0, 0.0, 0.0, 0.1], [0.0, 1.6, -0.1, 0.0], [0.0, -0.1, 0.2, 0.0], [0.1, 0.0, 0.0, 0.15]])
    c = 2.0 * zeta * np.sqrt(np.diag(k) * np.diag(mass))
    g = np.zeros((4, 4))
    g[2, 3], g[3, 2] = 0.12, -0.12
    return SecondOrderSystem(mass=mass, stiffness=k, damping=np.diag(c), gyroscopic=g)


@pytest.mark.parametrize("speed", [0.6, 1.0, 1.5], ids=lambda w: f"W={w}")
def test_jeffcott_long_transient_equals_closed_form(speed: float) -> None:
    zeta = 0.05
    system = SecondOrderSystem(mass=np.eye(2), stiffness=np.eye(2), damping=2 * zeta * np.eye(2))
    harm = harmonic_response(system, [speed], unbalance_force(2, 0, 1, 1.0))
    closed = speed**2 / math.sqrt((1 - speed**2) ** 2 + (2 * zeta * speed) ** 2)
    assert harm.amplitude[0, 0] == pytest.approx(closed, rel=CLOSED_FORM_RTOL)
    duration = 20.0 / zeta  # transient decays as exp(-zeta t): exp(-20)
    res = integrate_newmark(
        system, _unbalance_load(1.0, 0, 1, 2), ConstantSpeed(speed=speed), duration, time_step=TIME_STEP
    )
    assert res.success
    assert res.n_factorizations == 1  # constant effective matrix: factorised once
    window = res.t > duration - N_FIT_PERIODS * 2 * math.pi / speed
    q_hat = _fit_complex_amplitude(res.t[window], res.displacement[window], speed)
    np.testing.assert_allclose(np.abs(q_hat), closed, rtol=STEADY_RTOL)


@pytest.mark.parametrize("speed", [0.5, 0.9, 1.3, 2.0], ids=lambda w: f"W={w}")
def test_gyroscopic_anisotropic_rotor_long_transient_equals_harmonic(speed: float) -> None:
    zeta = 0.04
    system = _rigid_rotor(zeta)
    harm = harmonic_response(system, [speed], unbalance_force(4, 0, 1, 0.01, phase=0.7))
    load = _unbalance_load(0.01, 0, 1, 4)
    res = integrate_newmark(
        system, load_with_phase(load, 0.7), ConstantSpeed(speed=speed), 25.0 / zeta / 0.5, time_step=RIGID_TIME_STEP
    )
    assert res.success
    window = res.t > res.t[-1] - N_FIT_PERIODS * 2 * math.pi / speed
    q_hat = _fit_complex_amplitude(res.t[window], res.displacement[window], speed)
    scale = np.max(np.abs(harm.response[0]))
    assert np.max(np.abs(q_hat - harm.response[0])) <= STEADY_RTOL * scale


def load_with_phase(load, phase: float):  # type: ignore[no-untyped-def]
    """Shift the unbalance to angle ``phase`` from the shaft reference."""

    def shifted(t: np.ndarray, ang: np.ndarray, w: np.ndarray, acc: np.ndarray) -> np.ndarray:
        return np.asarray(load(t, ang + phase, w, acc))

    return shifted
