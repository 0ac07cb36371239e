"""Property tests of the shaft element: invariants for arbitrary sections, lengths and materials."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from rotorlab.elements.shaft import SectionProperties, section_element
from rotorlab.materials import Material

# Entries span ~12 decades (EA/L vs rho I L); eigenvalue round-off relative to the largest is ~1e-13.
NULL_RTOL = 1e-9


@st.composite
def elements(draw: st.DrawFn) -> tuple[float, SectionProperties, Material, bool]:
    length = draw(st.floats(0.01, 1.0))
    ix = draw(st.floats(1e-9, 1e-5))
    iy = ix * draw(st.floats(0.2, 5.0))
    ixy = draw(st.floats(-0.95, 0.95)) * math.sqrt(ix * iy)
    area = math.sqrt(4 * math.pi * (ix + iy) / 2) * draw(st.floats(0.8, 1.2))
    section = SectionProperties(
        area=area,
        second_moment_x=ix,
        second_moment_y=iy,
        product_moment_xy=ixy,
        torsion_constant=ix + iy,
        shear_coefficient=draw(st.floats(0.5, 1.0)),
    )
    material = Material.from_poisson(
        density=draw(st.floats(1000.0, 9000.0)),
        youngs_modulus=draw(st.floats(5e10, 3e11)),
        poisson_ratio=draw(st.floats(0.2, 0.45)),
    )
    return length, section, material, draw(st.booleans())


@settings(max_examples=60, deadline=None)
@given(elements())
def test_stiffness_psd_with_six_rigid_modes(case: tuple[float, SectionProperties, Material, bool]) -> None:
    length, section, material, timoshenko = case
    e = section_element(length=length, section=section, material=material, timoshenko=timoshenko)
    # scale rotations by the length so the eigenvalues of K are comparable in every DOF
    scale = np.tile([1, 1, 1, length, length, length], 2)
    k = e.stiffness / np.outer(scale, scale)
    vals = np.linalg.eigvalsh(0.5 * (k + k.T))
    assert vals[0] > -NULL_RTOL * vals[-1]
    assert np.all(np.abs(vals[:6]) < NULL_RTOL * vals[-1])
    assert vals[6] > NULL_RTOL * vals[-1]
    assert np.linalg.eigvalsh(e.mass)[0] > 0.0
    np.testing.assert_array_equal(e.gyroscopic, -e.gyroscopic.T)


@settings(max_examples=40, deadline=None)
@given(elements(), st.floats(0.0, 2 * math.pi))
def test_energy_invariant_under_section_rotation(
    case: tuple[float, SectionProperties, Material, bool], angle: float
) -> None:
    """Rotating the section by theta and the DOFs by theta leaves the strain and kinetic energies unchanged."""
    length, s, material, timoshenko = case
    c, sn = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -sn], [sn, c]])
    j = rot @ np.array([[s.second_moment_y, s.product_moment_xy], [s.product_moment_xy, s.second_moment_x]]) @ rot.T
    turned = SectionProperties(
        area=s.area,
        second_moment_x=j[1, 1],
        second_moment_y=j[0, 0],
        product_moment_xy=j[0, 1],
        torsion_constant=s.torsion_constant,
        shear_coefficient=s.shear_coefficient,
    )
    e0 = section_element(length=length, section=s, material=material, timoshenko=timoshenko)
    e1 = section_element(length=length, section=turned, material=material, timoshenko=timoshenko)
    node = np.eye(6)
    node[np.ix_([0, 1], [0, 1])] = rot
    node[np.ix_([4, 3], [4, 3])] = np.diag([1.0, -1.0]) @ rot @ np.diag([1.0, -1.0])
    t = np.kron(np.eye(2), node)
    for a, b in ((e0.stiffness, e1.stiffness), (e0.mass, e1.mass)):
        np.testing.assert_allclose(t @ a @ t.T, b, atol=1e-9 * np.abs(b).max())
