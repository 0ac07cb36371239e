"""Breathing-crack models: exact harmonic content, tabulated exact breathing, and model cross-checks.

Sources
-------
1. I.W. Mayes, W.G.R. Davies, J. Vib. Acoust. Stress Reliab. Des. 106 (1984) 139-145 (cosine breathing);
   exact Fourier content of the fixed-frame stiffness derived in the physics reference, section 1b.
2. R. Gasch, J. Sound Vib. 160 (1993) 313-332 (hinge model); square-wave Fourier series, physics ref. 1a.
3. M.A. Al-Shudeifat, E.A. Butcher, J. Sound Vib. 330 (2011) 526-544: weight-dominated breathing of the
   section; tabulated independently in the physics reference, section 1c (5 decimals), incl. the truncated
   Fourier coefficients used by paper 002.
4. Jun et al., J. Sound Vib. 155 (1992) 273-290; Darpe, Gupta, Chawla, J. Sound Vib. 269 (2004) 33-60:
   response-dependent closure (physics ref. 1d), compared with (3) under static sag.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotorlab.cracks import models as cm
from rotorlab.cracks.closure import front_table, open_front_intervals, partial_strip_integrals
from rotorlab.cracks.section import cracked_section
from rotorlab.elements.cracked_shaft import CrackedShaft
from rotorlab.materials import Material

pytestmark = pytest.mark.validation

#: Trigonometric polynomials of degree <= 5 sampled at 64 points: the DFT is exact up to round-off.
EXACT_FFT_ATOL = 1e-13
#: Midpoint samples of a square wave: the DFT 1X coefficient differs from 2/pi by O((pi/N)^2) = 4e-8 (N = 2^14).
SQUARE_WAVE_ATOL = 1e-7
#: The physics-reference tables print 5 decimals.
TABLE_ATOL = 6e-6
#: Fourier table: 5e-6 rounding plus the reference's own (unstated) discretisation, see the test.
FOURIER_ATOL = 1e-5
I0 = math.pi / 4.0  # R = 1

STEEL = Material.from_poisson(density=7850.0, youngs_modulus=2.06e11, poisson_ratio=0.3)


def _cos_sin_coefficients(samples: np.ndarray, phi: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(a_n, b_n) of samples = a_0 + sum a_n cos(n Phi) + b_n sin(n Phi) on a uniform grid ``phi``."""
    n = samples.shape[0]
    phi = 2 * np.pi * np.arange(n) / n if phi is None else phi
    k = np.arange(min(n // 2, 40))  # the tests look at harmonics <= 37
    cos, sin = np.cos(np.outer(k, phi)), np.sin(np.outer(k, phi))
    a, b = (2.0 / n) * cos @ samples, (2.0 / n) * sin @ samples
    a[0] /= 2.0
    return a, b


def test_mayes_station_harmonics_exact() -> None:
    """K = k0 - dk [1/4 + 3/8 cos + 1/4 cos 2 + 1/8 cos 3] (XX), YY and XY as physics ref. 1b."""
    phi = 2 * np.pi * np.arange(64) / 64
    k0, dk = 7.766e4, 2.0e4
    k = cm.station_stiffness(cm.mayes_breathing(phi), phi, k0, dk, 0.0)
    a_xx, _ = _cos_sin_coefficients(k[:, 0, 0])
    a_yy, _ = _cos_sin_coefficients(k[:, 1, 1])
    _, b_xy = _cos_sin_coefficients(k[:, 0, 1])
    np.testing.assert_allclose(a_xx[:5], [k0 - dk / 4, -3 * dk / 8, -dk / 4, -dk / 8, 0], atol=EXACT_FFT_ATOL * k0)
    np.testing.assert_allclose(a_yy[:5], [k0 - dk / 4, -dk / 8, dk / 4, dk / 8, 0], atol=EXACT_FFT_ATOL * k0)
    np.testing.assert_allclose(b_xy[:5], [0, -dk / 8, -dk / 4, -dk / 8, 0], atol=EXACT_FFT_ATOL * k0)


@pytest.mark.parametrize("kind", ["flexibility", "area_moment"])
def test_mayes_element_harmonics_exact(kind: str) -> None:
    """Element entry ux1-ux1: losses dxi (normal to the edge) and deta (along it) with the exact weights."""
    shaft = CrackedShaft(length=0.05, radius=0.01, material=STEEL, depth_ratio=0.3, kind=kind)
    model = cm.MayesCrack(shaft=shaft)
    loss = model.intact_stiffness - shaft.open_stiffness()
    d_xi, d_eta = loss[0, 0], loss[1, 1]
    phi = 2 * np.pi * np.arange(64) / 64
    a, _ = _cos_sin_coefficients(model.stiffness(phi)[:, 0, 0])
    expected = -d_xi * np.array([1 / 4, 3 / 8, 1 / 4, 1 / 8]) - d_eta * np.array([1 / 4, 1 / 8, -1 / 4, -1 / 8])
    expected[0] += model.intact_stiffness[0, 0]
    np.testing.assert_allclose(a[:4], expected, atol=EXACT_FFT_ATOL * model.intact_stiffness[0, 0])
    assert np.all(np.abs(a[4:]) < EXACT_FFT_ATOL * model.intact_stiffness[0, 0])


def test_gasch_square_wave_mean_and_first_harmonic() -> None:
    n = 2**14
    phi = 2 * np.pi * (np.arange(n) + 0.5) / n
    a, b = _cos_sin_coefficients(cm.gasch_breathing(phi), phi)
    assert a[0] == pytest.approx(0.5, abs=1e-15)
    assert a[1] == pytest.approx(2 / math.pi, abs=SQUARE_WAVE_ATOL)
    assert abs(a[2]) < 1e-12  # a square wave has no even harmonics
    assert a[3] == pytest.approx(-2 / (3 * math.pi), abs=SQUARE_WAVE_ATOL)
    assert np.all(np.abs(b) < 1e-12)


def test_gasch_series_coefficients_exact() -> None:
    phi = 2 * np.pi * np.arange(128) / 128
    a, _ = _cos_sin_coefficients(cm.gasch_breathing_series(phi, 18))
    assert a[0] == pytest.approx(0.5, abs=EXACT_FFT_ATOL)
    assert a[1] == pytest.approx(2 / math.pi, abs=EXACT_FFT_ATOL)
    assert a[35] == pytest.approx(2 / (35 * math.pi) * (-1) ** 17, abs=EXACT_FFT_ATOL)
    assert abs(a[37]) < EXACT_FFT_ATOL


def test_gasch_and_mayes_share_the_mean_stiffness() -> None:
    """Mean of f cos^2 is 1/4 for both f (physics ref. 1b): mean K_XX = k0 - (dxi + deta)/4."""
    shaft = CrackedShaft(length=0.05, radius=0.01, material=STEEL, depth_ratio=0.25)
    n = 2**14
    phi = 2 * np.pi * (np.arange(n) + 0.5) / n
    mean_g = cm.GaschCrack(shaft=shaft).stiffness(phi)[:, 0, 0].mean()
    mean_m = cm.MayesCrack(shaft=shaft).stiffness(phi)[:, 0, 0].mean()
    k = cm.MayesCrack(shaft=shaft).intact_stiffness[0, 0]
    loss = k - shaft.open_stiffness()
    expected = k - (loss[0, 0] + loss[1, 1]) / 4
    assert mean_m == pytest.approx(expected, rel=1e-13)
    assert mean_g == pytest.approx(expected, rel=SQUARE_WAVE_ATOL)


@pytest.mark.parametrize(
    ("mu", "deg", "ix", "iy", "ixy"),
    [
        (0.5, 0, 0.50329, 0.87342, 0.0),
        (0.5, 45, 0.68840, 0.70449, 0.18578),
        (0.5, 90, 0.93182, 0.76121, 0.10001),
        (0.5, 120, 0.99306, 0.88973, 0.02296),
        (0.5, 150, 1.0, 1.0, 0.0),
        (1.0, 0, 0.13975, 0.50000, 0.0),
        (1.0, 45, 0.32486, 0.47094, 0.20309),
        (1.0, 90, 0.68870, 0.59385, 0.22787),
        (1.0, 135, 0.95014, 0.75008, 0.09071),
        (1.0, 180, 1.0, 1.0, 0.0),
    ],
    ids=lambda v: str(v),
)
def test_weight_dominated_table(mu: float, deg: int, ix: float, iy: float, ixy: float) -> None:
    """Reference labels by deflection direction: its I_X is our i_xx = int X^2 dA; it prints |I_XY|."""
    m = cm.weight_dominated_section(math.radians(deg), mu, 1.0)
    np.testing.assert_allclose([m.i_xx / I0, m.i_yy / I0, abs(m.i_xy) / I0], [ix, iy, ixy], atol=TABLE_ATOL)
    if 0 < deg < 180 and ixy > 0:
        assert m.i_xy < 0  # the crack sits in the +X +Y quadrant: the remaining section has int XY < 0


@pytest.mark.parametrize(
    ("mu", "col", "coeffs"),
    [
        (0.2, 1, [0.95340, -0.07565, -0.03884, -0.01036, -0.00004]),
        (0.2, 2, [0.95340, -0.03783, 0.03884, 0.03627, 0.00026]),
        (0.5, 1, [0.84275, -0.23429, -0.09026, -0.01318, -0.00107]),
        (0.5, 2, [0.84275, -0.11714, 0.09026, 0.04614, 0.00750]),
        (1.0, 1, [0.63359, -0.43617, -0.05853, 0.00620, -0.00410]),
        (1.0, 2, [0.63359, -0.21809, 0.05853, -0.02171, 0.02870]),
    ],
)
def test_weight_dominated_fourier_coefficients(mu: float, col: int, coeffs: list[float]) -> None:
    shaft = CrackedShaft(length=0.05, radius=1.0, material=STEEL, depth_ratio=mu / 2, kind="area_moment")
    rows = cm._section_table(shaft, 2 * np.pi * np.arange(1440) / 1440)
    a, _ = _cos_sin_coefficients(rows[:, col] / I0)
    # 1440 samples of a function with kinks at Phi1, Phi2: aliasing < 1e-6 (720 -> 1440 -> 2880 checked).
    # One reference entry (mu = 1, I_Y, n = 3: -0.02171) is 8e-6 from the converged -0.021702, beyond its own
    # rounding: FOURIER_ATOL allows for the reference's unstated discretisation.
    np.testing.assert_allclose(a[:5], coeffs, atol=FOURIER_ATOL)


@pytest.mark.parametrize(("mu", "phi1_deg", "phi2_deg"), [(0.2, 54.730, 126.870), (0.5, 37.782, 150.000)])
def test_weight_dominated_open_and_closed_ranges(mu: float, phi1_deg: float, phi2_deg: float) -> None:
    """Fully open for |Phi| <= Phi1, fully closed for |Phi| >= Phi2 = pi - asin(1 - mu).

    The open section's centroid sits at X = -e cos(Phi), so the last corner ``(1 - mu, -b)`` of the crack
    reaches the neutral axis at ``tan(Phi1) = (1 - mu + e/R) / (b/R)``. The physics reference quotes
    ``Phi1 = asin(1 - mu) + asin(e/R)`` (55.90 and 39.86 deg), which takes the axis at X = -e: it is about
    1-2 degrees too large (the section is already partly closed there, checked below).
    """
    sec = cracked_section(mu, 1.0)
    b = math.sqrt(2 * mu - mu * mu)
    phi1 = math.atan2(1 - mu + sec.centroid_offset, b)
    phi2 = math.pi - math.asin(1 - mu)
    assert math.degrees(phi1) == pytest.approx(phi1_deg, abs=5e-4)
    assert math.degrees(phi2) == pytest.approx(phi2_deg, abs=5e-4)
    ix, iy = sec.second_moment_parallel, sec.second_moment_normal
    for phi in (0.3 * phi1, (1 - 1e-6) * phi1):
        m = cm.weight_dominated_section(phi, mu, 1.0)
        c, s = math.cos(phi), math.sin(phi)
        assert m.area == pytest.approx(sec.area, rel=1e-14)
        assert m.i_xx == pytest.approx(ix * c * c + iy * s * s, rel=1e-12)
        assert m.i_yy == pytest.approx(ix * s * s + iy * c * c, rel=1e-12)
        assert m.i_xy == pytest.approx(-(iy - ix) * s * c, rel=1e-12)
    assert cm.weight_dominated_section((1 + 1e-4) * phi1, mu, 1.0).area > sec.area
    reference_phi1 = math.asin(1 - mu) + math.asin(sec.centroid_offset)
    assert cm.weight_dominated_section(reference_phi1, mu, 1.0).area > sec.area * (1 + 1e-6)
    closed = cm.weight_dominated_section((1 + 1e-6) * phi2, mu, 1.0)
    assert (closed.area, closed.i_xx, closed.i_yy, closed.i_xy) == pytest.approx((math.pi, I0, I0, 0.0), abs=1e-15)
    assert cm.weight_dominated_section((1 - 1e-4) * phi2, mu, 1.0).area < math.pi


@pytest.mark.parametrize("depth", [0.1, 0.25, 0.5])
def test_weight_dominated_agrees_with_response_dependent_under_sag(depth: float) -> None:
    """Under the static sag alone both models close the crack by the same rule near the limits.

    Exact agreement: fully open at Phi = 0, fully closed for Phi >= Phi2 = pi - asin(1 - 2 a/D) with the same
    onset (the last crack corner crosses the neutral axis), and the open region on the same side of the front.
    In between the neutral axis of weight_dominated passes through the centroid of the effective section while
    K_I uses the nominal stress about the shaft centre: the open fractions then differ by at most the crack
    area between the two axes, 2 b e / A_crack (chord width 2b, axis shift <= e).
    """
    mu = 2 * depth
    shaft = CrackedShaft(length=0.05, radius=1.0, material=STEEL, depth_ratio=depth, kind="area_moment")
    wd = cm.WeightDominatedCrack(shaft=shaft)
    sec = cracked_section(mu, 1.0)
    b = math.sqrt(2 * mu - mu * mu)
    band = 2 * b * sec.centroid_offset / (math.pi - sec.area)
    phi2 = math.pi - math.asin(1 - mu)

    def rd(phi: float) -> float:
        return partial_strip_integrals(depth, *cm.sag_moments(phi))[1]

    assert rd(0.0) == 1.0 and float(wd.open_fraction(0.0)) == pytest.approx(1.0, abs=1e-12)
    if phi2 < math.pi:
        for phi in (phi2 + 1e-6, 0.5 * (phi2 + math.pi)):
            assert rd(phi) == 0.0
            assert cm.weight_dominated_section(phi, mu, 1.0).area == pytest.approx(math.pi, rel=1e-15)
        phi = phi2 - 1e-4  # both just open
        assert rd(phi) > 0.0 and cm.weight_dominated_section(phi, mu, 1.0).area < math.pi
    grid = np.linspace(0.05, 3.1, 40)
    diff = [abs(float(wd.open_fraction(p)) - rd(float(p))) for p in grid]
    assert max(diff) <= band
    table = front_table(depth)
    for phi in (1.0, 1.5, 2.0):
        intervals = open_front_intervals(table, *cm.sag_moments(phi))
        # the front end at x < 0 is the lower one (larger X) for 0 < Phi < pi: it opens first
        assert intervals and intervals[0][0] == table.theta[0]


def test_response_dependent_half_open_under_pure_p4() -> None:
    """Phi = 90 deg under sag: P5 = 0 and P4 alone opens exactly the half front x < 0 (odd stress)."""
    integrals, fraction = partial_strip_integrals(0.3, *cm.sag_moments(math.pi / 2))
    assert fraction == pytest.approx(0.5, abs=1e-12)
