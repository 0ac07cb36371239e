"""Simply supported uniform shaft: FE rotor vs closed-form beam theory.

Sources
-------
- Euler-Bernoulli: w_n = (n pi / L)^2 sqrt(E I / (rho A)) (e.g. Rao, *Vibration of Continuous Systems*,
  2nd ed., Wiley 2019, sec. 11.5).
- Spinning Rayleigh beam (rotary inertia + gyroscopic), pinned ends, k = n pi / L:
  (rho A + rho I k^2) w^2 -/+ 2 rho I k^2 Omega w - E I k^4 = 0 (project physics reference, sec. 7.2, derived
  from the Rayleigh-beam equation; e.g. Lalanne & Ferraris, *Rotordynamics Prediction in Engineering*,
  1998, ch. 2). With E = 2.11e11 Pa, rho = 7810 kg/m^3, D = 0.05 m, L = 1 m it gives 640.7533, 2557.1141,
  5731.5870 rad/s at rest and (B, F) = (639.2154, 642.2949) rad/s for mode 1 at 1000 rad/s.
- Mesh convergence: the cubic Hermite element converges as h^4 in eigenvalue, i.e. the frequency error
  decreases by 2^4 = 16 per halving of the element length (Strang & Fix, *An Analysis of the Finite Element
  Method*, 1973, sec. 6.3: eigenvalue error O(h^{2(k+1-m)}) with k = 3, m = 2).

The supports are exact pins (``FERotor.constraints`` on ux, uy of both end nodes) and the Euler-Bernoulli
option (``timoshenko=False``) keeps rotary inertia, so the FE model is the Rayleigh beam.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotorlab.analyses.campbell import run_campbell
from rotorlab.analyses.modal import run_modal, undamped_frequencies
from rotorlab.materials import Material
from rotorlab.models.fe_rotor import FERotor, ShaftSegment, assemble

pytestmark = pytest.mark.validation

E, RHO, D, L = 2.11e11, 7810.0, 0.05, 1.0
STEEL = Material.from_poisson(density=RHO, youngs_modulus=E, poisson_ratio=0.3)
AREA, INERTIA = math.pi * D**2 / 4, math.pi * D**4 / 64

# physics.md prints 7 significant digits; its own 60-element FE agreed to 4e-7.
PRINTED_DIGITS_RTOL = 1e-6
# 60 cubic elements: discretisation error of mode 3 is 4.2e-7 (h^4 extrapolation from 40 and 80 elements:
# 2.1e-6 and 1.3e-7); 6e-7 leaves room for round-off but fails for 40 elements.
N_ELEMENTS = 60
FE_VS_CLOSED_FORM_RTOL = 6e-7
# The expected ratio of successive errors is 16 (h^4), approached from below (15.2, 15.8, 15.9 for 4..32
# elements); 14 < ratio < 18 rejects h^2 (ratio 4) or h^6 (ratio 64) convergence.
CONVERGENCE_RATIO_BOUNDS = (14.0, 18.0)
# Rotary inertia lowers the Euler-Bernoulli frequency by 1/sqrt(1 + I k^2 / A) ~ 1 - 7.7e-4 n^2: the FE
# Rayleigh beam must sit below E-B by that factor to 1e-6.
RAYLEIGH_SHIFT_RTOL = 1e-6


def _pinned_shaft(n_elements: int) -> FERotor:
    seg = ShaftSegment(length=L / n_elements, outer_diameter=D, material=STEEL)
    pins = (0, 1, 6 * n_elements, 6 * n_elements + 1)
    return FERotor(shaft=(seg,) * n_elements, timoshenko=False, constraints=pins)


def _rayleigh(n: int, speed: float) -> tuple[float, float]:
    """(backward, forward) closed-form frequencies of mode n [rad/s]."""
    k = n * math.pi / L
    gyro = RHO * INERTIA * k**2 * speed
    inertia = RHO * AREA + RHO * INERTIA * k**2
    root = math.sqrt(gyro**2 + inertia * E * INERTIA * k**4)
    return (-gyro + root) / inertia, (gyro + root) / inertia


def _lateral_pairs(speed: float, n_elements: int = N_ELEMENTS) -> np.ndarray:
    modal = run_modal(_pinned_shaft(n_elements), speed, n_modes=12)
    lateral = [w for w, kind in zip(modal.natural_frequencies, modal.kinds, strict=True) if kind == "lateral"]
    return np.array(lateral[:6])


def test_closed_form_reproduces_printed_numbers() -> None:
    """Guard on the closed form itself against the independently printed values."""
    printed_rest = (640.7533, 2557.1141, 5731.5870)
    for n, expected in enumerate(printed_rest, start=1):
        assert _rayleigh(n, 0.0)[0] == pytest.approx(expected, rel=PRINTED_DIGITS_RTOL)
    assert _rayleigh(1, 1000.0) == pytest.approx((639.2154, 642.2949), rel=PRINTED_DIGITS_RTOL)


def test_rayleigh_at_rest() -> None:
    fe = _lateral_pairs(0.0)
    expected = np.repeat([_rayleigh(n, 0.0)[0] for n in (1, 2, 3)], 2)
    np.testing.assert_allclose(fe, expected, rtol=FE_VS_CLOSED_FORM_RTOL)


def test_undamped_frequencies_at_rest_are_the_bending_pairs() -> None:
    """The lowest undamped frequencies are the three closed-form bending pairs (the free axial and torsional
    motions are rigid and left out; their first elastic modes, pi/L sqrt(E/rho) ~ 1.6e4 and pi/L sqrt(G/rho) ~
    1.0e4 rad/s, lie above the third pair, 5.7e3 rad/s)."""
    fe = undamped_frequencies(assemble(_pinned_shaft(N_ELEMENTS)))
    expected = np.repeat([_rayleigh(n, 0.0)[0] for n in (1, 2, 3)], 2)
    np.testing.assert_allclose(fe[:6], expected, rtol=FE_VS_CLOSED_FORM_RTOL)
    assert fe[0] > 0.0  # no rigid-body zero (the free spin, the axial translation)


def test_campbell_under_a_ceiling_tracks_the_pairs_below_it() -> None:
    """A ceiling between the second and third pairs keeps the four modes below it, which still follow the
    closed form at every speed; the critical speeds are those of the 12-mode sweep."""
    speeds = np.linspace(0.0, 3000.0, 7)
    rotor = _pinned_shaft(N_ELEMENTS)
    ceiling = 0.5 * (_rayleigh(2, 0.0)[0] + _rayleigh(3, 0.0)[0])
    camp = run_campbell(rotor, speeds, max_frequency=ceiling)
    assert camp.frequencies.shape == (speeds.size, 4)
    for i, s in enumerate(speeds):
        expected = np.ravel([_rayleigh(n, s) for n in (1, 2)])
        np.testing.assert_allclose(np.sort(camp.frequencies[i]), expected, rtol=FE_VS_CLOSED_FORM_RTOL)
    full = run_campbell(rotor, speeds)
    below = [c for c in full.critical_speeds if c.frequency < ceiling]
    assert [c.harmonic for c in camp.critical_speeds] == [c.harmonic for c in below]
    np.testing.assert_allclose([c.speed for c in camp.critical_speeds], [c.speed for c in below], rtol=1e-9)


def test_rotary_inertia_shift_from_euler_bernoulli() -> None:
    fe = _lateral_pairs(0.0)[::2]
    for n, w in enumerate(fe, start=1):
        k = n * math.pi / L
        euler = k**2 * math.sqrt(E * INERTIA / (RHO * AREA))
        assert w / euler == pytest.approx(1.0 / math.sqrt(1.0 + INERTIA * k**2 / AREA), rel=RAYLEIGH_SHIFT_RTOL)


@pytest.mark.parametrize("speed", [1000.0, 5000.0])
def test_forward_backward_split(speed: float) -> None:
    modal = run_modal(_pinned_shaft(N_ELEMENTS), speed, n_modes=6)
    expected = np.ravel([_rayleigh(n, speed) for n in (1, 2, 3)])
    np.testing.assert_allclose(modal.natural_frequencies, expected, rtol=FE_VS_CLOSED_FORM_RTOL)
    # lower member of each pair whirls backward, upper forward
    np.testing.assert_array_equal(modal.whirl, [-1, 1, -1, 1, -1, 1])


def test_campbell_tracks_follow_closed_form() -> None:
    speeds = np.linspace(0.0, 3000.0, 7)
    camp = run_campbell(_pinned_shaft(N_ELEMENTS), speeds, n_modes=4)
    for i, s in enumerate(speeds):
        back, fwd = _rayleigh(1, s)
        np.testing.assert_allclose(sorted(camp.frequencies[i, :2]), [back, fwd], rtol=FE_VS_CLOSED_FORM_RTOL)
    # forward-synchronous critical speed of mode 1: w_F(Omega) = Omega, closed form by fixed point
    crit = [c for c in camp.critical_speeds if c.harmonic == 1 and c.whirl == 1]
    omega = 640.0
    for _ in range(50):
        omega = _rayleigh(1, omega)[1]
    assert crit[0].speed == pytest.approx(omega, rel=FE_VS_CLOSED_FORM_RTOL)


def test_mesh_convergence_order() -> None:
    """Error of mode 2 at rest for 4, 8, 16, 32 elements falls as h^4."""
    exact = _rayleigh(2, 0.0)[0]
    errors = [abs(_lateral_pairs(0.0, n)[2] - exact) / exact for n in (4, 8, 16, 32)]
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    low, high = CONVERGENCE_RATIO_BOUNDS
    assert np.all(ratios > low), ratios
    assert np.all(ratios < high), ratios
