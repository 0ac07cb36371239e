"""Sommerfeld effect: a torque-limited drive is captured at the critical speed of an unbalanced rotor.

Model: Jeffcott rotor with an unbalance ``m_u e`` whose spin angle is a degree of freedom (Kononenko, "Vibrating
systems with a limited power supply", Iliffe 1969, ch. 1; Lagrange's equations):

    M X'' + c X' + k X = m_u e (phi'^2 cos phi + phi'' sin phi)          (and Y with sin, -cos)
    J phi'' = T(phi') - m_u e (Y'' cos phi - X'' sin phi)

with the linear DC-motor line ``T = T_s (1 - phi' / w0)``. Independent estimate of the capture threshold: in
steady whirl at speed w the rotor absorbs the torque ``c w r(w)^2`` with the closed-form unbalance amplitude
``r(w)``; the motor cannot pass the resonance quasi-statically when ``T(w) < c w r(w)^2`` somewhere in the
resonance hump. The dynamic passage needs somewhat less torque than this quasi-static bound (the spin inertia
carries the rotor through), so the test asserts capture at half the bound and passage at 1.5 times it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotorlab.analyses.drives import LinearMotor, TorqueDrive
from rotorlab.integrate.newmark import NewmarkOptions, NewmarkResult, integrate_newmark
from rotorlab.integrate.system import FreeSpin, SecondOrderSystem

pytestmark = pytest.mark.validation

MASS, STIFFNESS, ZETA = 2.0, 2.0e4, 0.02  # [kg], [N/m], [-]: omega_n = 100 rad/s
MASS_RADIUS, RADIUS, INERTIA = 1.0e-3, 0.1, 0.002  # [kg m], [m], [kg m^2]
OMEGA_N = math.sqrt(STIFFNESS / MASS)
NO_LOAD_SPEED = 2.0 * OMEGA_N
DAMPING = 2.0 * ZETA * math.sqrt(STIFFNESS * MASS)
DURATION, TIME_STEP = 6.0, 5.0e-4  # [s]: 125 steps per period at the no-load speed
# Captured: the speed stays in a band around the critical speed (no-load speed would be 2 omega_n).
CAPTURED_BAND = (0.9, 1.05)
# Passed: the speed ends beyond 1.5 omega_n, far above the resonance band.
PASSED_MIN = 1.5


def _quasi_static_threshold() -> float:
    """Smallest stall torque [N m] whose motor line clears the resonance hump of c w r^2 (w < 1.2 w_n)."""
    w = np.linspace(1.0, 1.2 * OMEGA_N, 20000)
    r = MASS_RADIUS / MASS * w**2 / np.abs(OMEGA_N**2 - w**2 + 2j * ZETA * OMEGA_N * w)
    return float(np.max(DAMPING * w * r**2 / (1.0 - w / NO_LOAD_SPEED)))


def _run(stall_torque: float) -> NewmarkResult:
    system = SecondOrderSystem(mass=MASS * np.eye(2), stiffness=STIFFNESS * np.eye(2), damping=DAMPING * np.eye(2))

    def load(t: np.ndarray, ang: np.ndarray, w: np.ndarray, acc: np.ndarray) -> np.ndarray:
        c, s = np.cos(ang), np.sin(ang)
        return MASS_RADIUS * np.stack([w**2 * c + acc * s, w**2 * s - acc * c], axis=1)

    def reaction(t: float, ang: float, q: np.ndarray, qdd: np.ndarray) -> float:
        return -MASS_RADIUS * (qdd[1] * math.cos(ang) - qdd[0] * math.sin(ang))

    drive = TorqueDrive(motor=LinearMotor(stall_torque=stall_torque, no_load_speed=NO_LOAD_SPEED))
    spin = FreeSpin(inertia=INERTIA + MASS_RADIUS * RADIUS, torque=drive.torque_at, reaction=reaction)
    return integrate_newmark(system, load, spin, DURATION, time_step=TIME_STEP, options=NewmarkOptions(save_every=10))


def test_threshold_estimate_is_the_resonance_torque() -> None:
    # Independent check of the estimate: at w = omega_n, r = m_u e omega_n / c, so c w r^2 = (m_u e)^2 w^3 / c.
    peak = MASS_RADIUS**2 * OMEGA_N**3 / DAMPING
    assert _quasi_static_threshold() == pytest.approx(peak / (1.0 - OMEGA_N / NO_LOAD_SPEED), rel=2e-2)


def test_too_little_torque_is_captured_at_the_critical_speed() -> None:
    res = _run(0.5 * _quasi_static_threshold())
    assert res.success, res.message
    tail = res.speed[res.t > 0.7 * DURATION] / OMEGA_N
    assert CAPTURED_BAND[0] < tail.min() and tail.max() < CAPTURED_BAND[1]
    # The rotor whirls at resonance amplitude: a large share of the steady peak eps / (2 zeta).
    amp = np.hypot(res.displacement[:, 0], res.displacement[:, 1])
    assert amp[res.t > 0.7 * DURATION].mean() > 0.5 * MASS_RADIUS / MASS / (2 * ZETA)


def test_enough_torque_passes_the_critical_speed() -> None:
    res = _run(1.5 * _quasi_static_threshold())
    assert res.success, res.message
    assert res.speed[-1] / OMEGA_N > PASSED_MIN
    # It went through the resonance: a peak well above the final (supercritical) amplitude.
    amp = np.hypot(res.displacement[:, 0], res.displacement[:, 1])
    assert amp.max() > 2.0 * amp[-100:].max()
