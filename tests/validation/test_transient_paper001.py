"""Trends of paper 001 (support parameters and passage through the critical speed), FE rotor, intact shaft.

Source: A. Mehralian, R. D. Firouz-Abadi, M. Yousefi, "Effect of support parameters on the vibrations of a
cracked rotor passing through critical speed" (paper 001), Table 1 (rotor) and Figures 5-6, whose trends are
asserted (their curves are not digitised here): more support damping lowers the run-up peak; the critical
speed moves up with the support stiffness; a torque-limited drive is captured at the critical speed below a
torque threshold and passes above it.

Independent references used: the steady unbalance response (frequency domain, ``run_unbalance_response``)
for the location of the resonance and for the quasi-static torque threshold ``max T_res(w) / (1 - w / w0)``
with the steady resisting torque ``T_res = -m e w^2 Im(x_hat)`` (time average of the unbalance reaction).
The torque test uses a 30 g unbalance (10x Table 1) so that the spin-up to the critical takes seconds, not
minutes: with 3 g the resonance torque is 1e-3 N m against a polar inertia of 2e-3 kg m^2.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from tests.unit.test_transient import MID, paper001_rotor

from rotorlab.analyses.drives import LinearMotor, SpeedRamp, TorqueDrive
from rotorlab.analyses.harmonic import run_unbalance_response
from rotorlab.analyses.transient import TransientOptions, TransientOutputs, TransientResult, run_transient
from rotorlab.models.fe_rotor import FERotor, Unbalance

pytestmark = pytest.mark.validation

RAMP = SpeedRamp(start_speed=0.0, end_speed=471.0, acceleration=157.08)  # 0 -> 4500 rpm at 1500 rpm/s
TIME_STEP = 2e-4  # [s]: 67 steps per period at 471 rad/s, 190 at the first critical
CAPTURED_BAND = (0.85, 1.05)  # speed / first critical while captured
PASSED_MIN = 1.5  # speed / first critical after a passage (no-load speed 2)


def _run_up(rotor: FERotor) -> tuple[float, float]:
    res = run_transient(
        rotor, RAMP, RAMP.ramp_duration, outputs=TransientOutputs(nodes=(MID,)),
        options=TransientOptions(time_step=TIME_STEP, n_modes=8),
    )  # fmt: skip
    assert res.success, res.message
    amp = np.hypot(res.x[:, 0] - res.x[0, 0], res.y[:, 0])
    i = int(np.argmax(amp))
    return float(amp[i]), float(res.speed[i])


def _steady_peak_speed(rotor: FERotor) -> float:
    w = np.linspace(20.0, 470.0, 4501)
    return float(w[np.argmax(np.abs(run_unbalance_response(rotor, w).x[:, MID]))])


def test_more_support_damping_lowers_the_peak() -> None:
    peaks = [_run_up(paper001_rotor(damping=c))[0] for c in (20.0, 60.0, 200.0)]
    assert peaks[0] > peaks[1] > peaks[2]


def test_critical_speed_rises_with_support_stiffness() -> None:
    """Run-up peak speeds ordered like the steady resonances; each above its resonance (Lewis), by a
    relative lag that shrinks as the acceleration parameter alpha / w_c^2 falls with a stiffer support."""
    runs = [(_run_up(paper001_rotor(stiffness=k))[1], _steady_peak_speed(paper001_rotor(stiffness=k)))
            for k in (5e4, 1e5, 3e5)]  # fmt: skip
    run_up, steady = np.array(runs).T
    assert np.all(np.diff(steady) > 0.0) and np.all(np.diff(run_up) > 0.0)
    lag = run_up / steady - 1.0
    assert np.all(lag > 0.0) and np.all(np.diff(lag) < 0.0)


def _torque_run(fraction: float) -> tuple[TransientResult, float]:
    rotor = replace(paper001_rotor(), unbalances=(Unbalance(node=MID, mass=30e-3, radius=0.025),))
    critical = _steady_peak_speed(rotor)
    no_load = 2.0 * critical
    w = np.linspace(10.0, 1.2 * critical, 3000)
    t_res = -30e-3 * 0.025 * w**2 * np.imag(run_unbalance_response(rotor, w).x[:, MID])
    threshold = float(np.max(t_res / (1.0 - w / no_load)))
    drive = TorqueDrive(motor=LinearMotor(stall_torque=fraction * threshold, no_load_speed=no_load))
    res = run_transient(
        rotor, drive, 8.0, outputs=TransientOutputs(nodes=(MID,), save_every=10),
        options=TransientOptions(time_step=5e-4, n_modes=8),
    )  # fmt: skip
    assert res.success, res.message
    return res, critical


@pytest.mark.slow
def test_torque_limited_drive_is_captured_below_the_threshold() -> None:
    res, critical = _torque_run(0.5)
    tail = res.speed[res.t > 6.0] / critical
    assert CAPTURED_BAND[0] < tail.min() and tail.max() < CAPTURED_BAND[1]


@pytest.mark.slow
def test_torque_drive_passes_above_the_threshold() -> None:
    res, critical = _torque_run(1.5)
    assert res.speed[-1] / critical > PASSED_MIN
