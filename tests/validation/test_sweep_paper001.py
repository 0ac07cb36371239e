"""Paper 001's support study as swept results of rotorlab.sweep, checked against trends and independent methods.

Source: A. Mehralian, R. D. Firouz-Abadi, M. Yousefi, "Effect of support parameters on the vibrations of a
cracked rotor passing through critical speed" (paper 001), Table 1 (the preset
``assets/presets/paper001_fe_rotor.toml``) and Figures 5-6: more support damping lowers the peak amplitude, and
the critical speed moves up with the support stiffness. Their curves are not digitised; the trends are asserted
on the swept datasets, and the swept values are checked against two independent references:

* the resonance of the steady unbalance response (``run_unbalance_response``) against the forward 1X critical
  speed of the Campbell diagram (``run_campbell``), case by case;
* the rigid-body bounce frequency ``sqrt(2 k / m)`` of the shaft on soft supports (closed form), whose error
  must fall like the flexibility parameter ``(w_bounce / w_free-free)^2`` when the supports soften.

If a value landed on the wrong coordinate of the dataset, these per-case comparisons would fail.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotorlab.analyses.drives import SpeedRamp
from rotorlab.metrics import CriticalSpeed, NaturalFrequency, PeakAmplitude, PeakSpeed
from rotorlab.study import CampbellAnalysis, ModalAnalysis, TransientAnalysis, UnbalanceAnalysis, sweep

pytestmark = pytest.mark.validation

PRESET = "paper001_fe_rotor"
MID = 6  # mid-span node (Table 1)
K = "bearing.*.kxx,bearing.*.kyy"
C = "bearing.*.cxx,bearing.*.cyy"
STIFFNESS = [5e4, 1e5, 3e5]  # [N/m] around Table 1's 1e5
DAMPING = [20.0, 60.0, 200.0]  # [N s/m] from Table 1's 20
SPEEDS = np.linspace(100.0, 300.0, 4001)  # [rad/s], 0.05 rad/s step around the three critical speeds
# Resonance of the unbalance response vs the damped forward critical speed: for one mode the peak of an
# m e w^2 forced response lies 1.5 zeta^2 above the damped frequency (2.4e-4 at the zeta = 0.0126 of this
# mode), plus the pull of the other modes and the 0.05 rad/s grid (3e-4 relative at 166 rad/s). Observed
# up to 8.7e-4 at the softest support; 2e-3 bounds it with margin and is still 20x below the 4 % step between
# the stiffness cases.
CRITICAL_RTOL = 2e-3
# Bounce on soft supports: first-order flexibility correction (w_b / w_ff)^2 times an O(1) coefficient
# (2.1 observed for this beam); 3 leaves margin.
FLEXIBILITY_COEFF = 3.0
# Each decade of softer support divides the flexibility error by 10 (first order in k); 10 % for the next order.
DECADE_RTOL = 0.1
RAMP = SpeedRamp(start_speed=0.0, end_speed=471.0, acceleration=157.08)  # 0 -> 4500 rpm at 1500 rpm/s
RUNUP_STEP = 5e-4  # [s]: 27 steps per period at the top speed; the peak differs by 2e-3 from a 2e-4 step


@pytest.fixture(scope="module")
def steady() -> object:
    return sweep(PRESET, {K: STIFFNESS, C: DAMPING}, UnbalanceAnalysis(speeds=SPEEDS),
                 [PeakAmplitude(node=MID), PeakSpeed(node=MID)])  # fmt: skip


def test_every_case_ran(steady) -> None:
    assert np.all(steady["status"].values == 0)


def test_peak_falls_with_support_damping(steady) -> None:
    peak = steady["peak_amplitude"].transpose(K, C).values
    assert np.all(np.diff(peak, axis=1) < 0.0)


def test_critical_speed_rises_with_support_stiffness(steady) -> None:
    speed = steady["peak_speed"].transpose(K, C).values
    assert np.all(np.diff(speed, axis=0) > 0.0)


def test_resonance_is_the_campbell_critical_speed(steady) -> None:
    campbell = sweep(PRESET, {K: STIFFNESS}, CampbellAnalysis(speeds=np.linspace(0.0, 470.0, 24), n_modes=4),
                     [CriticalSpeed()])  # fmt: skip
    resonance = steady["peak_speed"].sel({C: DAMPING[0]}).values  # the lightest damping, Table 1's 20 N s/m
    np.testing.assert_allclose(resonance, campbell["critical_speed"].values, rtol=CRITICAL_RTOL)


def test_bounce_frequency_on_soft_supports() -> None:
    soft = [10.0, 100.0, 1000.0]  # [N/m]
    ds = sweep(PRESET, {K: soft, C: [0.0]}, ModalAnalysis(speed=0.0, n_modes=2), [NaturalFrequency(mode=0)])
    mass = 2700.0 * math.pi * 0.025**2 * 1.2  # Table 1: rho pi r^2 L [kg]
    ei = 70e9 * math.pi * 0.025**4 / 4.0  # [N m^2]
    w_ff = 4.730041**2 * math.sqrt(ei / (2700.0 * math.pi * 0.025**2 * 1.2**4))  # free-free beam [rad/s]
    bounce = np.sqrt(2.0 * np.array(soft) / mass)
    error = np.abs(ds["natural_frequency"].values[:, 0] / bounce - 1.0)
    assert np.all(error < FLEXIBILITY_COEFF * (bounce / w_ff) ** 2)
    np.testing.assert_allclose(error[1:] / error[:-1], 10.0, rtol=DECADE_RTOL)


def test_run_up_peak_falls_with_damping_and_lags_the_resonance(steady) -> None:
    spec = TransientAnalysis(drive=RAMP, time_step=RUNUP_STEP, n_modes=8, nodes=(MID,))
    ds = sweep(PRESET, {C: [20.0, 200.0]}, spec, [PeakAmplitude(node=MID), PeakSpeed(node=MID)])
    assert np.all(ds["status"].values == 0)
    peak, speed = ds["peak_amplitude"].values, ds["peak_speed"].values
    assert peak[1] < peak[0]
    # Lewis (1932): under acceleration the peak comes after the steady resonance at the same support
    resonance = steady["peak_speed"].sel({K: 1e5, C: [20.0, 200.0]}).values
    assert np.all(speed > resonance)
