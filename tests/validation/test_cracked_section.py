"""Cracked cross-section properties against direct numerical integration and exact limits.

Sources
-------
1. M.A. Al-Shudeifat, E.A. Butcher, J. Sound Vib. 330 (2011) 526-544, and paper 001 (Mehralian,
   Firouz-Abadi & Yousefi) eqs. (4)-(7): the closed forms (as re-derived in the physics reference, section 1c).
2. Independent method: ``scipy.integrate.dblquad`` over the uncracked region ``{x^2 + y^2 <= R^2, x <= R - h}``.
3. Exact geometry: the intact circle (h -> 0) and the half disc (h = R: A = pi R^2/2, e = 4R/(3 pi),
   I_xbar = (pi/8 - 8/(9 pi)) R^4, I_y = pi R^4/8).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate

from rotorlab.cracks.section import cracked_section, region_moments

pytestmark = pytest.mark.validation

#: dblquad is run at epsrel 1e-12 (finer triggers round-off warnings); the brief asks 1e-9.
QUAD_RTOL = 1e-9
#: Closed forms at the exact limits: only floating-point round-off of O(10) operations.
EXACT_RTOL = 1e-14
#: Physics-reference table printed to 10 digits.
TABLE_ATOL = 1e-9


def _quad_moments(mu: float, radius: float) -> tuple[float, float, float, float]:
    """Area, centroid x (along xi), I about the centroidal axis parallel to the edge, I about the symmetry axis."""
    d = radius * (1.0 - mu)

    def integral(f):  # x along xi (normal to the edge), y along the edge
        val, _ = integrate.dblquad(
            lambda y, x: f(x, y),
            -radius,
            d,
            lambda x: -math.sqrt(max(radius**2 - x * x, 0.0)),
            lambda x: math.sqrt(max(radius**2 - x * x, 0.0)),
            epsabs=0.0,
            epsrel=1e-12,
        )
        return val

    area = integral(lambda x, y: 1.0)
    sx = integral(lambda x, y: x)
    xc = sx / area
    i_par = integral(lambda x, y: (x - xc) ** 2)
    i_norm = integral(lambda x, y: y * y)
    return area, xc, i_par, i_norm


@pytest.mark.parametrize("mu", [0.05, 0.2, 0.5, 0.8, 1.0, 1.3, 1.9], ids=lambda m: f"h/R={m}")
def test_closed_forms_match_direct_integration(mu: float) -> None:
    radius = 0.025
    sec = cracked_section(mu, radius)
    area, xc, i_par, i_norm = _quad_moments(mu, radius)
    assert sec.area == pytest.approx(area, rel=QUAD_RTOL)
    assert -sec.centroid_offset == pytest.approx(xc, rel=QUAD_RTOL)  # offset points away from the crack
    assert sec.second_moment_parallel == pytest.approx(i_par, rel=QUAD_RTOL)
    assert sec.second_moment_normal == pytest.approx(i_norm, rel=QUAD_RTOL)


@pytest.mark.parametrize("mu", [0.05, 0.5, 1.0, 1.7])
def test_closed_forms_match_green_theorem_moments(mu: float) -> None:
    """Second independent route: exact boundary integrals of the cut disc (used by the breathing model)."""
    sec = cracked_section(mu, 1.0)
    crack = region_moments(1.0, [[1.0, 0.0]], [1.0 - mu])
    # uncracked part = disc - crack segment, from the origin moments
    area = math.pi - crack.area
    sx = -crack.area * crack.centroid[0]
    i_about_y_axis = math.pi / 4 - (crack.i_xx + crack.area * crack.centroid[0] ** 2)
    assert sec.area == pytest.approx(area, rel=1e-13)
    assert sec.centroid_offset == pytest.approx(-sx / area, rel=1e-12)
    assert sec.second_moment_parallel == pytest.approx(i_about_y_axis - area * (sx / area) ** 2, rel=1e-12)
    assert sec.second_moment_normal == pytest.approx(math.pi / 4 - crack.i_yy, rel=1e-12)


def test_half_disc_exact() -> None:
    r = 0.03
    sec = cracked_section(1.0, r)
    assert sec.area == pytest.approx(math.pi * r**2 / 2, rel=EXACT_RTOL)
    assert sec.centroid_offset == pytest.approx(4 * r / (3 * math.pi), rel=EXACT_RTOL)
    assert sec.second_moment_parallel == pytest.approx((math.pi / 8 - 8 / (9 * math.pi)) * r**4, rel=1e-13)
    assert sec.second_moment_normal == pytest.approx(math.pi * r**4 / 8, rel=EXACT_RTOL)


def test_zero_depth_is_the_circle_and_continuous() -> None:
    r = 0.02
    circle = cracked_section(0.0, r)
    i0 = math.pi * r**4 / 4
    assert (circle.area, circle.centroid_offset) == (math.pi * r**2, 0.0)
    assert circle.second_moment_parallel == circle.second_moment_normal == i0
    # continuity: the leading deficits are (4 sqrt 2 / 3) mu^(3/2) (area, I_xbar) and O(mu^(5/2)) (I_y)
    for mu in (1e-4, 1e-6, 1e-8):
        s = cracked_section(mu, r)
        lead = 4 * math.sqrt(2) / 3 * mu**1.5
        assert (math.pi * r**2 - s.area) / r**2 == pytest.approx(lead, rel=2 * mu)
        assert abs(s.second_moment_parallel - i0) / r**4 <= 1.01 * lead
        assert (
            abs(s.second_moment_normal - i0) / r**4 <= mu**2.5 + 1e-14
        )  # + round-off: 3 asin(1-mu) + pi/2 cancel to O(mu^2.5)


@pytest.mark.parametrize(
    ("mu", "a1", "e", "ixbar", "iy"),
    [
        (0.1, 3.0828667467, 0.0179095383, 0.7324592664, 0.7831395487),
        (0.2, 2.9780915448, 0.0483531140, 0.6511600378, 0.7733228862),
        (0.5, 2.5274078043, 0.1713268042, 0.3952855055, 0.6859785388),
        (0.8, 1.9681134270, 0.3186144485, 0.1981745878, 0.5233818255),
    ],
)
def test_physics_reference_table(mu: float, a1: float, e: float, ixbar: float, iy: float) -> None:
    s = cracked_section(mu, 1.0)
    got = (s.area, s.centroid_offset, s.second_moment_parallel, s.second_moment_normal)
    np.testing.assert_allclose(got, (a1, e, ixbar, iy), rtol=0.0, atol=TABLE_ATOL)


@pytest.mark.parametrize("bad", [-0.1, 2.0, float("nan")])
def test_out_of_range(bad: float) -> None:
    with pytest.raises(ValueError, match=r"h/R\) must be in \[0, 2\)"):
        cracked_section(bad, 0.01)
