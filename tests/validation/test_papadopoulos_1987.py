"""Validation against Papadopoulos & Dimarogonas (1987), the open-crack de Laval rotor.

C. A. Papadopoulos, A. D. Dimarogonas, "Coupled longitudinal and bending vibrations of a rotating shaft with an
open crack", J. Sound Vib. 117(1) (1987) 81-93.

Numbers from the paper: R = 0.01 m, L = 1 m, m = 3 kg, crack a/D = 0.5 at L/2; uncracked stiffnesses 77 660 N/m
(bending) and 6.47e7 N/m (axial), which correspond to E = 2.06e11 Pa; cracked axial stiffness 6.24e7 N/m and
xi-u coupling -1.64e5 N/m (section 3); longitudinal eigenvalue 4562 rad/s (section 3.3); sub-critical gravity
resonance at eq. (3.13). Where the paper's printed matrix is not self-consistent (its xi-eta and eta-u terms are
one-sided integrals that vanish for a symmetric crack) the module docstring of ``rotorlab.models.delaval`` says
what is used instead; those terms are checked here to be exactly zero.
"""

import dataclasses

import numpy as np
import pytest
from scipy.optimize import brentq

from rotorlab.analyses.delaval import (
    principal_critical_speeds,
    run_delaval_eigen,
    run_delaval_forced,
    run_delaval_time,
)
from rotorlab.models.delaval import DeLavalRotor

pytestmark = pytest.mark.validation

PAPER = DeLavalRotor(mass=3.0, length=1.0, radius=0.01, youngs_modulus=2.06e11, poisson_ratio=0.3)
CRACKED = dataclasses.replace(PAPER, crack_depth=0.5)

#: The paper prints 77 660 N/m (5 digits): half a unit in the last digit is 6.4e-6 relative.
PRINTED_5_DIGITS = 6.5e-6
#: 6.47e7 N/m is printed with 3 digits: half a unit in the last digit is 7.7e-4 relative.
PRINTED_3_DIGITS = 7.8e-4
#: The paper's cracked values come from its own 1987 quadrature of the same strip integrals and are printed with
#: 3 digits; our converged integrals differ from them by a few 1e-3 (0.34 % axial stiffness, 0.2 % longitudinal
#: eigenvalue). 0.5 % admits that, and would fail for a wrong load mapping (e.g. omitting c11 changes k_u by 4 %).
PAPER_QUADRATURE = 5e-3
#: The xi-u coupling K_15 is the paper's smallest printed term and inherits the inconsistent xi-eta term of its
#: matrix through the inversion; we agree to 2.4 %. 5 % would still fail for a missing L/4 lever (factor 4) or a
#: one-sided c15 (factor 2).
PAPER_COUPLING = 5e-2


def test_uncracked_stiffness_matches_paper():
    k = PAPER.stiffness_matrix()
    assert k[0, 0] == pytest.approx(77_660, rel=PRINTED_5_DIGITS)
    assert k[1, 1] == pytest.approx(77_660, rel=PRINTED_5_DIGITS)
    assert k[2, 2] == pytest.approx(6.47e7, rel=PRINTED_3_DIGITS)
    assert np.count_nonzero(k - np.diag(np.diag(k))) == 0


def test_cracked_axial_stiffness_and_coupling_match_paper():
    k = CRACKED.stiffness_matrix()
    assert k[2, 2] == pytest.approx(6.24e7, rel=PAPER_QUADRATURE)
    assert abs(k[0, 2]) == pytest.approx(1.64e5, rel=PAPER_COUPLING)
    assert k[0, 2] == k[2, 0]


def test_symmetric_crack_couples_only_xi_with_u():
    """c14 = c45 = 0 for a straight-fronted crack: eta is uncoupled, exactly."""
    k = CRACKED.stiffness_matrix()
    assert k[0, 1] == 0.0 and k[1, 2] == 0.0 and k[1, 0] == 0.0 and k[2, 1] == 0.0


def test_crack_softens_xi_more_than_eta():
    """P5 (moment about the edge, bending in the xi-z plane) opens the crack: c55 > c44."""
    k0, k = PAPER.stiffness_matrix(), CRACKED.stiffness_matrix()
    assert k[0, 0] < k[1, 1] < k0[1, 1]


def test_longitudinal_eigenvalue_matches_paper():
    res = run_delaval_eigen(CRACKED, [0.0, 10.0])
    assert res.longitudinal_frequency == pytest.approx(4562.0, rel=PAPER_QUADRATURE)
    # at rest the six curves are +-w1, +-w2, +-w_axial
    w1, w2 = principal_critical_speeds(CRACKED)
    at_rest = np.sort(np.abs(res.stationary_frequencies[0]))
    expected = np.sort([w1, w1, w2, w2, res.longitudinal_frequency, res.longitudinal_frequency])
    # at rest the axial coupling shifts the bending roots by K15^2/(K11 K55) * w^2/w11^2 ~ 1e-5 relative
    np.testing.assert_allclose(at_rest, expected, rtol=1e-4)


#: Band edges are found by bisection of the largest growth rate (EDGE_RTOL = 1e-10 plus the threshold effect).
EDGE_TOLERANCE = 1e-8


def test_second_kind_instability_lies_between_the_principal_critical_speeds():
    """Undamped, the band's edges are where a rotating-frame eigenvalue is zero: det(K - m w^2 P) = 0.

    That determinant is computed here independently from the stiffness matrix (axial DOF condensed), while the
    band comes from bisecting the largest real part of the 6x6 state-space eigenvalues.
    """
    k = CRACKED.stiffness_matrix()
    condensed = k[:2, :2] - np.outer(k[:2, 2], k[2, :2]) / k[2, 2]
    edges = np.sqrt(np.linalg.eigvalsh(condensed) / CRACKED.mass)
    res = run_delaval_eigen(CRACKED, np.linspace(0.0, 300.0, 301))
    assert len(res.bands) == 1
    np.testing.assert_allclose(res.bands[0], edges, rtol=EDGE_TOLERANCE)
    np.testing.assert_allclose(res.critical_speeds, edges, rtol=EDGE_TOLERANCE)
    inside = (res.speeds > edges[0]) & (res.speeds < edges[1])
    assert np.array_equal(res.unstable, inside)


def test_first_kind_instability_near_the_longitudinal_eigenvalue():
    res = run_delaval_eigen(CRACKED, np.linspace(0.0, 6000.0, 601))
    assert len(res.bands) == 2
    lo, hi = res.bands[1]
    w_axial = res.longitudinal_frequency
    w1, w2 = principal_critical_speeds(CRACKED)
    # the axial mode meets the rotating-frame bending modes near omega = w_axial + w_bending
    assert lo < w_axial + w1 < hi and lo < w_axial + w2 < hi
    assert hi - lo < 0.05 * w_axial


def test_uncracked_rotor_is_stable_everywhere():
    res = run_delaval_eigen(PAPER, np.linspace(0.0, 6000.0, 601))
    assert res.bands == () and not res.unstable.any()
    # isotropic: the forward critical speed is the single sqrt(k/m) (double root)
    assert res.critical_speeds[0] == pytest.approx(np.sqrt(77_660.17 / 3.0), rel=1e-6)


#: Peak location of the damped gravity response on a 0.005 rad/s grid with zeta = 1e-3: the grid step is 7e-5
#: relative and light damping moves the peak by ~zeta^2; the axial coupling moves the 2-DOF root of eq. (3.13) by
#: ~(K15^2 / (K11 K55)) (w_s / w_axial)^2 ~ 2e-6. So 2e-4 relative.
PEAK_LOCATION = 2e-4


def test_subcritical_gravity_resonance_near_half_the_critical_speed():
    rotor = dataclasses.replace(CRACKED, gravity=True, damping_ratio=1e-3)
    w1, w2 = principal_critical_speeds(rotor)
    speeds = np.arange(60.0, 90.0, 0.005)
    res = run_delaval_forced(rotor, speeds)
    peak = speeds[np.argmax(res.gravity[:, 0])]
    assert peak == pytest.approx(res.subcritical_speed, rel=PEAK_LOCATION)
    # eq. (3.13) lies between half of each principal critical speed
    assert w1 / 2 <= res.subcritical_speed <= w2 / 2


def test_second_gravity_resonance_at_the_longitudinal_eigenvalue():
    """The weight is static in the stationary frame, i.e. a load at -omega in the rotating frame; the second
    resonance is where the undamped 3x3 system of eq. (3.10) is singular near the axial eigenvalue."""
    rotor = dataclasses.replace(CRACKED, gravity=True, damping_ratio=1e-3)
    speeds = np.arange(4300.0, 4800.0, 0.05)
    res = run_delaval_forced(rotor, speeds)
    peak = speeds[np.argmax(res.gravity[:, 2])]
    undamped = dataclasses.replace(rotor, damping_ratio=0.0)

    def det(w):
        m, d, s = undamped.rotating_frame_matrices(w)
        return np.linalg.det(-(w**2) * m - 1j * w * d + s).real

    root = brentq(det, 4400.0, 4600.0)
    assert peak == pytest.approx(root, abs=0.1)  # grid step 0.05 rad/s; zeta = 1e-3 shifts it by ~zeta^2
    assert res.longitudinal_speed == pytest.approx(root, rel=1e-9)
    assert root == pytest.approx(4562.0, rel=PAPER_QUADRATURE)  # the paper's longitudinal eigenvalue
    assert res.gravity_resonances[0] == pytest.approx(res.subcritical_speed, rel=1e-5)


@pytest.mark.parametrize("load", ["unbalance", "gravity"])
def test_axial_response_exists_only_with_a_crack(load):
    speeds = np.linspace(10.0, 300.0, 59)
    kwargs = {"eccentricities": (0.001, 0.004)} if load == "unbalance" else {"gravity": True}
    healthy = run_delaval_forced(dataclasses.replace(PAPER, damping_ratio=0.02, **kwargs), speeds)
    cracked = run_delaval_forced(dataclasses.replace(CRACKED, damping_ratio=0.02, **kwargs), speeds)
    assert np.all(getattr(healthy, load)[:, 2] == 0.0)
    assert np.all(getattr(cracked, load)[:, 2] > 1e-9)


@pytest.mark.parametrize(("eccentricities", "direction"), [((0.001, 0.0), 0), ((0.0, 0.004), 1)])
def test_unbalance_response_peaks_at_the_principal_critical_speeds(eccentricities, direction):
    """Unbalance along xi excites the weak direction, along eta the stiff one (paper Figure 5)."""
    rotor = dataclasses.replace(CRACKED, eccentricities=eccentricities, damping_ratio=0.01)
    w = principal_critical_speeds(rotor)[direction]
    res = run_delaval_forced(rotor, np.arange(100.0, 200.0, 0.01))
    # The two critical speeds are 2.4 % apart; the circulatory damping term (c omega) couples the directions
    # and pulls each peak towards the other by ~0.5 %. 1 % would still fail for the wrong direction.
    assert res.speeds[np.argmax(res.unbalance[:, direction])] == pytest.approx(w, rel=1e-2)


#: Two methods for the same damped time response (paper eq. 4.4): matrix exponential vs scipy DOP853 at
#: rtol = 1e-10; the difference is the Runge-Kutta error, ~1e-9 relative over this horizon.
TIME_METHODS = 1e-7


@pytest.mark.parametrize("speed", [60.0, 120.0])
def test_time_response_exact_propagation_matches_runge_kutta(speed):
    rotor = dataclasses.replace(CRACKED, gravity=True, eccentricities=(0.001, 0.004), damping_ratio=0.02)
    exact = run_delaval_time(rotor, speed, 1.0, n_samples=501)
    rk = run_delaval_time(rotor, speed, 1.0, n_samples=501, method="DOP853", rtol=1e-10)
    scale = np.abs(exact.x).max()
    for name in ("x", "y", "z"):
        assert np.abs(getattr(exact, name) - getattr(rk, name)).max() < TIME_METHODS * scale


def test_damped_time_response_settles_on_the_harmonic_solution():
    """The orbit after the transient equals the steady solution of eqs. (3.8) and (3.10) (second method)."""
    rotor = dataclasses.replace(CRACKED, gravity=True, eccentricities=(0.001, 0.004), damping_ratio=0.05)
    speed = 60.0
    tr = run_delaval_time(rotor, speed, 12.0, n_samples=12001)
    fr = run_delaval_forced(rotor, [speed, speed + 1.0])
    q = fr.unbalance_phasor[0][:, None] + (fr.gravity_phasor[0][:, None] * np.exp(-1j * speed * tr.t)).real
    tail = tr.t > 10.0  # the slowest mode decays as exp(-zeta w t): e^-(0.05 * 149 * 10) ~ 1e-32
    for k, name in enumerate(("xi", "eta", "u")):
        got = getattr(tr, name)[tail]
        np.testing.assert_allclose(got, q[k, tail].real, rtol=0, atol=1e-9 * np.abs(q[k]).max())


def test_axial_motion_of_the_orbit_exists_only_with_a_crack():
    kwargs = {"gravity": True, "damping_ratio": 0.02}
    healthy = run_delaval_time(dataclasses.replace(PAPER, **kwargs), 60.0, 1.0)
    cracked = run_delaval_time(dataclasses.replace(CRACKED, **kwargs), 60.0, 1.0)
    assert np.all(healthy.z == 0.0)
    assert np.abs(cracked.z).max() > 1e-3 * np.abs(cracked.x).max()
