"""Passage of a Jeffcott rotor through its critical speed at constant angular acceleration.

Source: F. M. Lewis, "Vibration during acceleration through a critical speed", Trans. ASME 54 (1932)
253-261; the non-dimensional equation of the project's physics reference, section 3:

    z'' + 2 zeta z' + z = (W^2 - i eta) exp(i eta tau^2 / 2),    W = eta tau,   eta = alpha / omega_n^2,

with z = (x + i y) / eps. The independent reference is scipy's DOP853 on the same first-order system with
tight tolerances, computed here. Known qualitative results checked too (Lewis 1932): the run-up peak is lower
than the steady resonance peak 1 / (2 zeta sqrt(1 - zeta^2)) and occurs above the critical speed; during a
run-down it occurs below it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rotorlab.analyses.drives import SpeedRamp
from rotorlab.integrate.newmark import NewmarkResult, integrate_newmark
from rotorlab.integrate.system import SecondOrderSystem

pytestmark = pytest.mark.validation

# The acceptance bound (0.5 %) for the peak amplitude. At 125 steps per natural period the measured
# Newmark error is <= 0.09 % (second order: 0.35 % at h = 0.1, 0.09 % at 0.05, 0.014 % at 0.02).
PEAK_RTOL = 5e-3
# Same bound for the speed at which the peak occurs (measured <= 0.06 %).
PEAK_SPEED_RTOL = 5e-3
# Non-dimensional time step: 2 pi / 0.05 = 126 steps per natural period.
TIME_STEP = 0.05
# DOP853 tolerances: the reference error (~1e-9) is negligible against PEAK_RTOL.
REF_RTOL, REF_ATOL = 1e-11, 1e-13


def _forcing(t: np.ndarray, angle: np.ndarray, speed: np.ndarray, acc: np.ndarray) -> np.ndarray:
    """Unbalance load per unit m eps: (W^2 cos + W' sin, W^2 sin - W' cos)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([speed**2 * c + acc * s, speed**2 * s - acc * c], axis=1)


def _reference(w0: float, acc: float, zeta: float, duration: float, t_eval: np.ndarray) -> np.ndarray:
    """DOP853 solution with the ramp kinematics written out (independent of the drive classes)."""

    def rhs(t: float, y: np.ndarray) -> list[float]:
        w, ang = w0 + acc * t, w0 * t + 0.5 * acc * t * t
        c, s = math.cos(ang), math.sin(ang)
        fx, fy = w * w * c + acc * s, w * w * s - acc * c
        return [y[2], y[3], fx - 2 * zeta * y[2] - y[0], fy - 2 * zeta * y[3] - y[1]]

    sol = solve_ivp(rhs, (0.0, duration), [0.0] * 4, method="DOP853", rtol=REF_RTOL, atol=REF_ATOL, t_eval=t_eval)
    assert sol.success
    return np.asarray(np.hypot(sol.y[0], sol.y[1]))


def _newmark(drive: SpeedRamp, zeta: float, duration: float) -> NewmarkResult:
    system = SecondOrderSystem(mass=np.eye(2), stiffness=np.eye(2), damping=2.0 * zeta * np.eye(2))
    return integrate_newmark(system, _forcing, drive, duration, time_step=TIME_STEP)


CASES = [
    pytest.param(0.002, 0.01, "up", id="eta=0.002-zeta=0.01-up"),
    pytest.param(0.01, 0.02, "up", id="eta=0.01-zeta=0.02-up"),
    pytest.param(0.01, 0.05, "up", id="eta=0.01-zeta=0.05-up"),
    pytest.param(0.05, 0.10, "up", id="eta=0.05-zeta=0.10-up"),
    pytest.param(0.01, 0.05, "down", id="eta=0.01-zeta=0.05-down"),
]


@pytest.mark.parametrize(("eta", "zeta", "direction"), CASES)
def test_peak_amplitude_and_speed_match_dop853(eta: float, zeta: float, direction: str) -> None:
    w0, w1 = (0.0, 3.0) if direction == "up" else (3.0, 0.0)
    drive = SpeedRamp(start_speed=w0, end_speed=w1, acceleration=eta)
    duration = drive.ramp_duration
    res = _newmark(drive, zeta, duration)
    assert res.success, res.message
    amp = np.hypot(res.displacement[:, 0], res.displacement[:, 1])
    ref = _reference(w0, eta if w1 > w0 else -eta, zeta, duration, res.t)
    i, j = int(np.argmax(amp)), int(np.argmax(ref))
    assert amp[i] == pytest.approx(ref[j], rel=PEAK_RTOL)
    assert res.speed[i] == pytest.approx(w0 + (w1 - w0) * res.t[j] / duration, rel=PEAK_SPEED_RTOL)
    # Lewis: lower than the steady resonance peak; above the critical on run-up, below it on run-down.
    assert amp[i] < 1.0 / (2.0 * zeta * math.sqrt(1.0 - zeta**2))
    assert (res.speed[i] > 1.0) if direction == "up" else (res.speed[i] < 1.0)


def test_faster_passage_lowers_the_peak() -> None:
    """Lewis 1932: the faster the acceleration, the lower the peak (same damping)."""
    peaks = []
    for eta in (0.002, 0.01, 0.05):
        drive = SpeedRamp(start_speed=0.0, end_speed=3.0, acceleration=eta)
        res = _newmark(drive, 0.02, drive.ramp_duration)
        peaks.append(float(np.max(np.hypot(res.displacement[:, 0], res.displacement[:, 1]))))
    assert peaks[0] > peaks[1] > peaks[2]
