"""Unit tests of the 12-DOF shaft element (rotorlab.elements.shaft)."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
import pytest

from rotorlab.elements.shaft import (
    SectionProperties,
    circular_section,
    cowper_shear_coefficient,
    section_element,
    tube_element,
)
from rotorlab.materials import Material

# Matrices are built from O(1e6..1e9) entries by quadrature; relative round-off of a few 1e-16 per term.
ROUND_OFF_RTOL = 1e-12
# Rigid-body residual K @ q relative to |K| |q|: the quadrature sums ~10 terms of size |K|.
RIGID_BODY_RTOL = 1e-12

STEEL = Material.from_poisson(density=7800.0, youngs_modulus=2.0e11, poisson_ratio=0.3)
LENGTH = 0.1
DIAMETER = 0.05


def _rigid_modes(length: float) -> npt.NDArray[np.float64]:
    """Six rigid-body motions of the element (columns): 3 translations, rotations about X, Y, Z."""
    modes = np.zeros((12, 6))
    for node in range(2):
        for k in range(3):
            modes[6 * node + k, k] = 1.0
    # rotation a about X through node 1: uy = -a z, rx = a; about Y: ux = a z, ry = a.
    modes[[3, 9], 3] = 1.0
    modes[7, 3] = -length
    modes[[4, 10], 4] = 1.0
    modes[6, 4] = length
    modes[[5, 11], 5] = 1.0
    return modes


@pytest.mark.parametrize("timoshenko", [True, False])
def test_symmetry_and_skew_gyroscopic(timoshenko: bool) -> None:
    e = tube_element(length=LENGTH, outer_diameter=DIAMETER, inner_diameter=0.02, material=STEEL, timoshenko=timoshenko)
    for mat in (e.mass, e.stiffness):
        np.testing.assert_allclose(mat, mat.T, rtol=0, atol=ROUND_OFF_RTOL * np.abs(mat).max())
    np.testing.assert_allclose(e.gyroscopic, -e.gyroscopic.T, rtol=0, atol=ROUND_OFF_RTOL * np.abs(e.gyroscopic).max())
    assert np.linalg.eigvalsh(e.mass).min() > 0.0


@pytest.mark.parametrize("timoshenko", [True, False])
@pytest.mark.parametrize("ixy_fraction", [0.0, 0.4])
def test_rigid_body_modes_in_null_space(timoshenko: bool, ixy_fraction: float) -> None:
    section = SectionProperties(
        area=1.5e-3,
        second_moment_x=2.0e-7,
        second_moment_y=1.0e-7,
        product_moment_xy=ixy_fraction * math.sqrt(2.0e-14),
        torsion_constant=3.0e-7,
        shear_coefficient=0.85,
    )
    e = section_element(length=LENGTH, section=section, material=STEEL, timoshenko=timoshenko)
    modes = _rigid_modes(LENGTH)
    residual = np.abs(e.stiffness @ modes).max()
    assert residual <= RIGID_BODY_RTOL * np.abs(e.stiffness).max() * LENGTH
    # exactly six zero eigenvalues: the remaining spectrum is well separated from zero
    eig = np.sort(np.abs(np.linalg.eigvalsh(e.stiffness)))
    assert eig[5] <= RIGID_BODY_RTOL * eig[-1] * 10
    assert eig[6] > 1e-6 * eig[-1]


def test_timoshenko_stiffness_closed_form() -> None:
    """Przemieniecki (Theory of Matrix Structural Analysis, 1968, eq. 5.116) Timoshenko bending stiffness."""
    e = tube_element(length=LENGTH, outer_diameter=DIAMETER, material=STEEL)
    s = circular_section(DIAMETER, poisson_ratio=STEEL.poisson_ratio)
    ei = STEEL.youngs_modulus * s.second_moment_y
    phi = 12 * ei / (s.shear_coefficient * STEEL.shear_modulus * s.area * LENGTH**2)
    ell = LENGTH
    closed = (ei / ((1 + phi) * ell**3)) * np.array(
        [
            [12, 6 * ell, -12, 6 * ell],
            [6 * ell, (4 + phi) * ell**2, -6 * ell, (2 - phi) * ell**2],
            [-12, -6 * ell, 12, -6 * ell],
            [6 * ell, (2 - phi) * ell**2, -6 * ell, (4 + phi) * ell**2],
        ]
    )
    idx = [0, 4, 6, 10]
    np.testing.assert_allclose(e.stiffness[np.ix_(idx, idx)], closed, rtol=ROUND_OFF_RTOL, atol=1e-9 * closed.max())
    idy = [1, 3, 7, 9]
    sign = np.outer([1, -1, 1, -1], [1, -1, 1, -1])
    np.testing.assert_allclose(
        e.stiffness[np.ix_(idy, idy)] * sign, closed, rtol=ROUND_OFF_RTOL, atol=1e-9 * closed.max()
    )


def test_euler_bernoulli_mass_closed_form() -> None:
    """Classical consistent translational mass (rho A L / 420) plus rotary inertia (rho I / (30 L))."""
    e = tube_element(length=LENGTH, outer_diameter=DIAMETER, material=STEEL, timoshenko=False)
    s = circular_section(DIAMETER)
    ell = LENGTH
    trans = (STEEL.density * s.area * ell / 420) * np.array(
        [
            [156, 22 * ell, 54, -13 * ell],
            [22 * ell, 4 * ell**2, 13 * ell, -3 * ell**2],
            [54, 13 * ell, 156, -22 * ell],
            [-13 * ell, -3 * ell**2, -22 * ell, 4 * ell**2],
        ]
    )
    rot = (STEEL.density * s.second_moment_y / (30 * ell)) * np.array(
        [
            [36, 3 * ell, -36, 3 * ell],
            [3 * ell, 4 * ell**2, -3 * ell, -(ell**2)],
            [-36, -3 * ell, 36, -3 * ell],
            [3 * ell, -(ell**2), -3 * ell, 4 * ell**2],
        ]
    )
    idx = [0, 4, 6, 10]
    expected = trans + rot
    np.testing.assert_allclose(e.mass[np.ix_(idx, idx)], expected, rtol=ROUND_OFF_RTOL, atol=1e-12 * expected.max())
    # Gyroscopic = 2 x rotary-inertia coupling between the planes (Nelson & McVaugh 1976): G[x-plane, y-plane]
    idy = [1, 3, 7, 9]
    sign_y = np.array([1, -1, 1, -1])
    np.testing.assert_allclose(
        e.gyroscopic[np.ix_(idx, idy)] * sign_y, 2 * rot, rtol=ROUND_OFF_RTOL, atol=1e-12 * rot.max()
    )


@pytest.mark.parametrize("timoshenko", [True, False])
def test_rigid_rotation_kinetic_energy(timoshenko: bool) -> None:
    """Rotation about Y through node 1: q^T M q = rho A L^3 / 3 + rho I_Y L, for any interpolation."""
    e = tube_element(length=LENGTH, outer_diameter=DIAMETER, material=STEEL, timoshenko=timoshenko)
    s = circular_section(DIAMETER)
    q = _rigid_modes(LENGTH)[:, 4]
    expected = STEEL.density * (s.area * LENGTH**3 / 3 + s.second_moment_y * LENGTH)
    assert q @ e.mass @ q == pytest.approx(expected, rel=ROUND_OFF_RTOL)
    spin = _rigid_modes(LENGTH)[:, 5]
    assert spin @ e.mass @ spin == pytest.approx(STEEL.density * s.polar_moment * LENGTH, rel=ROUND_OFF_RTOL)


@pytest.mark.parametrize("angle", [0.3, 1.1])
def test_product_moment_equals_rotated_principal_section(angle: float) -> None:
    """A section with I_XY is the principal section seen in axes rotated by angle (tensor transformation)."""
    i1, i2 = 3.0e-7, 1.0e-7
    c, s = math.cos(angle), math.sin(angle)
    # J = [[I_Y, I_XY], [I_XY, I_X]] = R diag(i1, i2) R^T
    j = np.array([[c, -s], [s, c]]) @ np.diag([i1, i2]) @ np.array([[c, s], [-s, c]])
    common = {"area": 1.2e-3, "torsion_constant": 4.0e-7, "shear_coefficient": 0.8}
    rotated = SectionProperties(second_moment_y=j[0, 0], second_moment_x=j[1, 1], product_moment_xy=j[0, 1], **common)
    principal = SectionProperties(second_moment_y=i1, second_moment_x=i2, **common)
    e_rot = section_element(length=LENGTH, section=rotated, material=STEEL)
    e_pri = section_element(length=LENGTH, section=principal, material=STEEL)
    # DOF rotation: (ux, uy) and (ry, -rx) are vectors rotated by R; q_principal = T q_global.
    rot2 = np.array([[c, s], [-s, c]])
    node = np.eye(6)
    node[np.ix_([0, 1], [0, 1])] = rot2
    slope = np.diag([1.0, -1.0])  # (ry, -rx) = slope @ (ry, rx)
    node[np.ix_([4, 3], [4, 3])] = slope @ rot2 @ slope
    t = np.kron(np.eye(2), node)
    for got, ref in ((e_rot.stiffness, e_pri.stiffness), (e_rot.mass, e_pri.mass)):
        np.testing.assert_allclose(got, t.T @ ref @ t, rtol=0, atol=1e-10 * np.abs(ref).max())


def test_cowper_solid_and_thin_walled_limits() -> None:
    """Cowper 1966: solid 6(1+nu)/(7+6nu); thin-walled tube (m -> 1) 2(1+nu)/(4+3nu)."""
    nu = 0.3
    assert cowper_shear_coefficient(1.0, 0.0, nu) == pytest.approx(6 * (1 + nu) / (7 + 6 * nu), rel=ROUND_OFF_RTOL)
    assert cowper_shear_coefficient(1.0, 1.0 - 1e-9, nu) == pytest.approx(2 * (1 + nu) / (4 + 3 * nu), rel=1e-8)


@pytest.mark.parametrize(
    ("field", "value", "fragment"),
    [
        ("area", 0.0, "area"),
        ("second_moment_x", -1.0, "second_moment_x"),
        ("shear_coefficient", 1.5, "shear_coefficient"),
        ("product_moment_xy", 5.0, "product_moment_xy"),
    ],
)
def test_section_validation_names_field(field: str, value: float, fragment: str) -> None:
    kwargs = {
        "area": 1e-3,
        "second_moment_x": 1e-7,
        "second_moment_y": 1e-7,
        "torsion_constant": 2e-7,
        "shear_coefficient": 0.9,
    }
    kwargs[field] = value
    with pytest.raises(ValueError, match=fragment):
        SectionProperties(**kwargs)


def test_circular_section_validation() -> None:
    with pytest.raises(ValueError, match="inner_diameter"):
        circular_section(0.05, 0.06)
    with pytest.raises(ValueError, match="length"):
        tube_element(length=0.0, outer_diameter=0.05, material=STEEL)
