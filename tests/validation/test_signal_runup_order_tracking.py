"""Order tracking of a synthetic run-up with known 1X and 2X amplitudes and phases.

Source: a closed-form synthetic signal. The shaft accelerates uniformly from 10 to 60 Hz in 2 s
(``Phi = w0 t + alpha t^2 / 2``, sampled at 10 kHz). The 1X phasor is the steady-state unbalance response of a
Jeffcott rotor (physics.md 7.1), ``P1(W) = e r^2 / (1 - r^2 + 2 i zeta r)``, ``r = W / w_n``, with
``w_n = 2 pi 35`` rad/s and ``zeta = 0.2``, so the run passes through a resonance (amplitude x2.5, phase
through -90 deg); the 2X phasor grows linearly with the speed and turns by 0.5 rad. The signal is
``x = Re(P1 exp(i Phi)) + Re(P2 exp(2 i Phi))``, i.e. known amplitude ``|P|`` and phase ``arg P`` at every
speed, with the phase referenced to the shaft angle as rotorlab defines it.

Bounds. The least-squares order fit follows a linear drift of every phasor across a block, so its error is
the phasors' curvature: the fitted centre value of ``P(Phi)`` over a block of ``L`` rad is its block mean, which
differs from the centre value by ``|P''| L^2 / 24`` (second-order Taylor term). The unmodelled quadratic parts of
all fitted orders also project onto the other orders' columns (nearly orthogonal over whole revolutions), so
the error of order k is bounded by ``sum_j max|P_j''| L^2 / 24`` over the block, divided by ``|P_k|``; that bound,
computed below from the known phasors with L = 2 revolutions, is asserted for the phasor and for the phase
(|d arg P| <= |dP| / |P|). It is < 0.8 % for the 1X. For the weak 2X beside the resonant 1X it is looser (the 1X
curvature leaks), so the issue's 1 % amplitude bound is asserted as well, on both orders.
"""

import numpy as np
import pytest

from rotorlab.signal.order_tracking import order_track

pytestmark = pytest.mark.validation

FS = 10_000.0  # [Hz]
T = np.arange(20_000) / FS
W0, W1 = 2 * np.pi * 10.0, 2 * np.pi * 60.0  # [rad/s]
ALPHA = (W1 - W0) / T[-1]  # [rad/s^2]
PHI = W0 * T + 0.5 * ALPHA * T**2
WN, ZETA = 2 * np.pi * 35.0, 0.2
REVS = 2
AMPLITUDE_RTOL = 0.01  # the bound; the curvature bound below is tighter and also asserted


def p1(w: np.ndarray) -> np.ndarray:
    r = w / WN
    return 1e-4 * r**2 / (1 - r**2 + 2j * ZETA * r)


def p2(w: np.ndarray) -> np.ndarray:
    return 2e-5 * (1 + w / W1) * np.exp(1j * (-1.0 + 0.5 * w / W1))


def speed_at(angle: np.ndarray) -> np.ndarray:
    return np.sqrt(W0**2 + 2 * ALPHA * angle)  # W(Phi) of a uniform acceleration


X = np.real(p1(speed_at(PHI)) * np.exp(1j * PHI)) + np.real(p2(speed_at(PHI)) * np.exp(2j * PHI))


def curvature(phasor, centres: np.ndarray) -> np.ndarray:
    """max |d^2 P / dPhi^2| over each block times L^2 / 24, in the signal's unit."""
    length = 2 * np.pi * REVS
    fine = np.linspace(0.0, PHI[-1], 400_001)
    h = fine[1] - fine[0]
    d2 = np.abs(np.gradient(np.gradient(phasor(speed_at(fine)), h), h))
    return np.array([d2[np.abs(fine - c) <= length / 2].max() for c in centres]) * length**2 / 24


@pytest.fixture(scope="module")
def track():
    return order_track(X, FS, PHI, orders=(1, 2, 3), revolutions_per_block=REVS)


@pytest.mark.parametrize(("column", "phasor"), [(0, p1), (1, p2)], ids=["1X", "2X"])
def test_amplitude_and_phase_vs_speed(track, column: int, phasor) -> None:
    truth = phasor(speed_at(track.angle))
    rel = np.abs(track.phasor[:, column] - truth) / np.abs(truth)
    bound = (curvature(p1, track.angle) + curvature(p2, track.angle)) / np.abs(truth)
    if column == 0:
        assert bound.max() < AMPLITUDE_RTOL  # the design of the case: for the 1X the bound itself is < 1 %
    # the numerical second derivative and the spline resampling (~1e-6) add a little: 10 % slack
    assert np.all(rel <= 1.1 * bound + 1e-5)
    phase_err = np.abs(np.angle(track.phasor[:, column] / truth))
    assert np.all(phase_err <= 1.1 * bound + 1e-5)
    amp_err = np.abs(track.amplitude[:, column] / np.abs(truth) - 1)
    assert amp_err.max() <= AMPLITUDE_RTOL


def test_resonance_is_crossed(track) -> None:
    # the 1X phase falls through -90 deg where the speed crosses w_n, as the Jeffcott phase does
    phase = track.phase_unwrapped[:, 0]
    i = int(np.flatnonzero((phase[:-1] >= -np.pi / 2) & (phase[1:] < -np.pi / 2))[0])
    frac = (phase[i] + np.pi / 2) / (phase[i] - phase[i + 1])
    crossing = track.speed[i] + frac * (track.speed[i + 1] - track.speed[i])
    # blocks are 1 revolution apart (about 2 % of the speed there): linear interpolation of the phase
    assert crossing == pytest.approx(WN, rel=0.01)


def test_speed_axis(track) -> None:
    # the block speed is (Phi_last - Phi_first) / (t_last - t_first): the mean over the block, within the
    # speed change across a block (L alpha / W^2 relative, largest at 10 Hz) of the speed at its centre angle
    rel = np.abs(track.speed / speed_at(track.angle) - 1)
    assert np.all(rel <= (2 * np.pi * REVS) * ALPHA / track.speed**2)


def test_absent_order_reads_zero(track) -> None:
    # no 3X in the signal: what is read is leakage from the fitted 1X and 2X curvature, << their size
    assert track.amplitude[:, 2].max() < 1e-3 * np.abs(p1(WN))
