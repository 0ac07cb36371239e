"""Cracked 12-DOF shaft element (rotorlab.elements.cracked_shaft): flexibility- and area-moment-based."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotorlab.cracks.compliance import open_crack_compliance, strip_integrals
from rotorlab.cracks.section import cracked_section
from rotorlab.elements.cracked_shaft import CrackedShaft, equivalent_length, rotation_matrix
from rotorlab.materials import Material

STEEL = Material.from_poisson(density=7850.0, youngs_modulus=2.06e11, poisson_ratio=0.3)
L, R = 0.04, 0.01
#: Inverting/condensing 6x6 blocks with condition number ~1e6: relative round-off well below 1e-9.
ALGEBRA_RTOL = 1e-9


def _shaft(depth: float = 0.3, **kw: object) -> CrackedShaft:
    return CrackedShaft(length=L, radius=R, material=STEEL, depth_ratio=depth, **kw)  # type: ignore[arg-type]


def _tip_flexibility(k: np.ndarray) -> np.ndarray:
    return np.linalg.inv(k[6:, 6:])


def test_zero_compliance_reproduces_intact_element() -> None:
    s = _shaft()
    k = s.flexibility_stiffness(np.zeros((6, 6)), 0.8)
    np.testing.assert_allclose(k, s.intact.stiffness, rtol=0, atol=ALGEBRA_RTOL * np.abs(k).max())
    assert np.array_equal(_shaft(0.0).open_stiffness(), _shaft(0.0).intact.stiffness)


def test_symmetric_and_rigid_body_modes() -> None:
    k = _shaft().flexibility_stiffness(_shaft().crack_compliance(), 0.4)
    assert np.array_equal(k, k.T)
    modes = np.zeros((12, 6))
    for node in (0, 1):
        modes[6 * node : 6 * node + 3, :3] = np.eye(3)  # translations
        modes[6 * node + 3 : 6 * node + 6, 3:] = np.eye(3)  # rotations...
    z2 = L  # ...with the translation they induce at node 2: (rx, ry) -> (uy, ux) = (-z rx, +z ry)
    modes[7, 3], modes[6, 4] = -z2, z2
    assert np.abs(k @ modes).max() <= ALGEBRA_RTOL * np.abs(k).max() * L


def test_rotation_equivariance() -> None:
    s = _shaft()
    c = s.crack_compliance()
    q = rotation_matrix(1.1)
    np.testing.assert_allclose(
        s.flexibility_stiffness(c, 1.1), q.T @ s.flexibility_stiffness(c, 0.0) @ q, atol=1e-9 * 1e10
    )


def test_flexibility_element_tip_compliances_closed_form() -> None:
    """Node-2 flexibility = intact + crack: axial L/EA + c11, torsion L/GJ + c66, bending L/EI + c55, and the
    axial-bending coupling -c15 (P5 = -My at Phi = 0). Axial and torsional stiffness are kept, not lost."""
    s = _shaft(0.35, crack_position=0.013)
    c = s.crack_compliance()
    flex = _tip_flexibility(s.flexibility_stiffness(c, 0.0))
    e, g = STEEL.youngs_modulus, STEEL.shear_modulus
    area, i0 = math.pi * R**2, math.pi * R**4 / 4
    assert flex[2, 2] == pytest.approx(L / (e * area) + c[0, 0], rel=ALGEBRA_RTOL)
    assert flex[5, 5] == pytest.approx(L / (g * 2 * i0) + c[5, 5], rel=ALGEBRA_RTOL)
    assert flex[4, 4] == pytest.approx(L / (e * i0) + c[4, 4], rel=ALGEBRA_RTOL)
    assert flex[2, 4] == pytest.approx(-c[0, 4], rel=ALGEBRA_RTOL)
    assert flex[3, 3] == pytest.approx(L / (e * i0) + c[3, 3], rel=ALGEBRA_RTOL)
    k = s.flexibility_stiffness(c, 0.0)
    assert k[2, 2] > 0.5 * s.intact.stiffness[2, 2] and k[5, 5] > 0.5 * s.intact.stiffness[5, 5]


def test_crack_position_lever_arm() -> None:
    """A tip force Fx bends the crack by the moment (L - z_c) Fx: extra tip deflection (L - z_c)^2 c55."""
    for zc in (0.0, 0.01, 0.03):
        s = _shaft(0.25, crack_position=zc)
        c = s.crack_compliance()
        extra = _tip_flexibility(s.flexibility_stiffness(c, 0.0)) - _tip_flexibility(s.intact.stiffness)
        assert extra[0, 0] == pytest.approx((L - zc) ** 2 * c[4, 4] + c[1, 1], rel=1e-7)


def test_area_moment_element_tip_compliances() -> None:
    s = _shaft(0.3, kind="area_moment")
    sec = cracked_section(0.6, R)
    flex = _tip_flexibility(s.open_stiffness())
    e, g = STEEL.youngs_modulus, STEEL.shear_modulus
    assert flex[4, 4] == pytest.approx(L / (e * sec.second_moment_parallel), rel=ALGEBRA_RTOL)
    assert flex[3, 3] == pytest.approx(L / (e * sec.second_moment_normal), rel=ALGEBRA_RTOL)
    assert flex[2, 2] == pytest.approx(L / (e * sec.area), rel=ALGEBRA_RTOL)
    assert flex[5, 5] == pytest.approx(L / (g * sec.polar_moment), rel=ALGEBRA_RTOL)
    m = s.open_area_moment_element().mass
    assert m[2, 2] == pytest.approx(STEEL.density * sec.area * L / 3, rel=1e-12)  # modified inertia


def test_equivalent_length_small_depth_asymptote() -> None:
    """(a) vs (b): L_eq = c55 E / (1/I_xbar - 1/I0). As mu = a/R -> 0, c55 E R^3 = (1-nu^2) phi55 mu^(5/2)
    and 1/I_xbar - 1/I0 = (16/pi^2)(4 sqrt2/3) mu^(3/2) / R^4, so L_eq/(mu R) -> 3 pi^2 (1-nu^2) phi55/(64 sqrt 2).
    The two elements therefore differ most for shallow cracks (L_eq -> 0): documented in the module."""
    nu = STEEL.poisson_ratio
    phi55 = strip_integrals(1e-7)[5] / (2e-7) ** 2.5
    limit = 3 * math.pi**2 * (1 - nu**2) * phi55 / (64 * math.sqrt(2))
    for depth in (1e-4, 1e-3):
        mu = 2 * depth
        ratio = equivalent_length(depth, R, nu) / (mu * R)
        assert ratio == pytest.approx(limit, rel=3 * mu**0.5)  # next term of the expansion is O(sqrt(mu))
    # the measured values quoted in the module docstring
    assert equivalent_length(0.1, R, nu) / R == pytest.approx(0.50, abs=0.01)
    assert equivalent_length(0.25, R, nu) / R == pytest.approx(0.89, abs=0.01)


def test_section_loads_sign_of_static_sag() -> None:
    """Sag (deflection towards +X, ry' < 0) puts the +X fibres in tension: P5 > 0 at Phi = 0, P4 < 0 at 90 deg."""
    s = _shaft()
    q = np.zeros(12)
    q[4], q[10] = 1e-3, -1e-3
    p0 = s.section_loads(q, 0.0)
    p90 = s.section_loads(q, math.pi / 2)
    assert p0[4] > 0 and abs(p0[3]) < 1e-12 * abs(p0[4])
    assert p90[3] == pytest.approx(-p0[4], rel=1e-12) and abs(p90[4]) < 1e-12 * abs(p0[4])


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"depth_ratio": 0.6}, r"depth_ratio \(a/D\) must be in \[0, 0.5\]"),
        ({"depth_ratio": 0.85, "kind": "area_moment"}, r"must be in \[0, 0.8\]"),
        ({"crack_position": 0.05}, "crack_position"),
        ({"length": 0.0}, "length"),
        ({"radius": -1.0}, "radius"),
    ],
)
def test_validation(kw: dict[str, object], match: str) -> None:
    args: dict[str, object] = {"length": L, "radius": R, "material": STEEL, "depth_ratio": 0.2} | kw
    with pytest.raises(ValueError, match=match):
        CrackedShaft(**args)  # type: ignore[arg-type]


def test_open_crack_compliance_is_what_the_element_uses() -> None:
    s = _shaft(0.2)
    np.testing.assert_array_equal(s.crack_compliance(), open_crack_compliance(0.2, R, 2.06e11, STEEL.poisson_ratio))
