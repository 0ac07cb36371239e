"""Unit tests of the FE rotor model and its assembly (rotorlab.models.fe_rotor, elements.disk/bearing)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotorlab.elements.bearing import Bearing
from rotorlab.elements.disk import Disk, disk_from_geometry
from rotorlab.materials import Material
from rotorlab.models.fe_rotor import FERotor, FluidSpan, ShaftSegment, assemble

STEEL = Material.from_poisson(density=7800.0, youngs_modulus=2.0e11, poisson_ratio=0.3)
SEG = ShaftSegment(length=0.25, outer_diameter=0.04, inner_diameter=0.01, material=STEEL)
# Assembled sums of O(1..1e9) entries: relative round-off ~1e-15 per entry.
ASSEMBLY_RTOL = 1e-12


def _translation(rotor: FERotor, local: int) -> np.ndarray:
    q = np.zeros(rotor.n_dof)
    q[local : 6 * rotor.n_nodes : 6] = 1.0
    return q


def test_total_mass_and_polar_inertia() -> None:
    disk = Disk(mass=5.0, polar_inertia=0.04, diametral_inertia=0.02)
    rotor = FERotor(shaft=(SEG,) * 4, disks=((2, disk),))
    system = assemble(rotor)
    shaft_mass = STEEL.density * math.pi / 4 * (0.04**2 - 0.01**2) * 1.0
    for local in (0, 1, 2):
        q = _translation(rotor, local)
        assert q @ system.mass @ q == pytest.approx(shaft_mass + 5.0, rel=ASSEMBLY_RTOL)
    spin = _translation(rotor, 5)
    polar = STEEL.density * math.pi / 32 * (0.04**4 - 0.01**4) * 1.0
    assert spin @ system.mass @ spin == pytest.approx(polar + 0.04, rel=ASSEMBLY_RTOL)


def test_matrices_symmetric_and_gyroscopic_skew() -> None:
    rotor = FERotor(
        shaft=(SEG,) * 3,
        disks=((1, Disk(mass=2.0, polar_inertia=0.01, diametral_inertia=0.006)),),
        bearings=((0, Bearing(kxx=1e6, kyy=2e6, cxx=10.0, cyy=20.0, pedestal_mass=3.0, pedestal_stiffness=1e7)),),
        rayleigh_beta=1e-5,
    )
    s = assemble(rotor)
    assert s.mass.shape == (rotor.n_dof, rotor.n_dof) == (26, 26)
    for mat in (s.mass, s.stiffness, s.damping):
        np.testing.assert_allclose(mat, mat.T, atol=ASSEMBLY_RTOL * np.abs(mat).max())
    np.testing.assert_allclose(s.gyroscopic, -s.gyroscopic.T, atol=0.0)
    assert s.families["lateral"].size == 4 * 4 + 2


def test_rigid_translation_loads_only_bearings() -> None:
    """A uniform X translation strains nothing but the supports: K q = bearing forces."""
    rotor = FERotor(shaft=(SEG,) * 3, bearings=((0, Bearing(kxx=1e6, kyy=1e6)), (3, Bearing(kxx=3e6, kyy=3e6))))
    force = assemble(rotor).stiffness @ _translation(rotor, 0)
    expected = np.zeros(rotor.n_dof)
    expected[0], expected[18] = 1e6, 3e6
    np.testing.assert_allclose(force, expected, atol=1e-6)


def test_pedestal_in_series_with_bearing() -> None:
    """Static X stiffness seen at the journal: bearing and pedestal spring in series."""
    b = Bearing(kxx=2e6, kyy=2e6, pedestal_mass=1.0, pedestal_stiffness=6e6)
    rotor = FERotor(shaft=(SEG,), bearings=((0, b),), constraints=(6, 7, 9, 10))
    k = assemble(rotor).stiffness
    free = [0, 12]  # journal X, pedestal X
    kk = k[np.ix_(free, free)]
    series = 1.0 / (1.0 / 2e6 + 1.0 / 6e6)
    condensed = kk[0, 0] - kk[0, 1] ** 2 / kk[1, 1]  # pedestal X condensed out
    shaft_only = kk[0, 0] - 2e6  # the shaft element's own contribution at the journal
    assert condensed - shaft_only == pytest.approx(series, rel=ASSEMBLY_RTOL)


def test_fluid_adds_lateral_mass_only() -> None:
    dry = FERotor(shaft=(SEG,) * 2)
    wet = FERotor(
        shaft=(SEG,) * 2, fluid=(FluidSpan(elements=(0, 1), added_mass_per_length=4.0, damping_per_length=2.0),)
    )
    dm = assemble(wet).mass - assemble(dry).mass
    q = _translation(dry, 0)
    assert q @ dm @ q == pytest.approx(4.0 * 0.5, rel=ASSEMBLY_RTOL)
    for local in (2, 5):
        q = _translation(dry, local)
        assert q @ dm @ q == 0.0
    dc = assemble(wet).damping
    q = _translation(dry, 1)
    assert q @ dc @ q == pytest.approx(2.0 * 0.5, rel=ASSEMBLY_RTOL)


def test_disk_from_geometry_thin_disk_limit() -> None:
    disk = disk_from_geometry(outer_diameter=0.3, inner_diameter=0.0, thickness=1e-4, material=STEEL)
    assert disk.mass == pytest.approx(STEEL.density * math.pi * 0.15**2 * 1e-4)
    assert disk.polar_inertia == pytest.approx(disk.mass * 0.15**2 / 2)
    assert disk.diametral_inertia == pytest.approx(disk.polar_inertia / 2, rel=1e-6)


@pytest.mark.parametrize(
    ("factory", "match"),
    [
        (lambda: Disk(mass=-1.0, polar_inertia=0.0, diametral_inertia=0.0), r"Disk.mass .*kg"),
        (lambda: Disk(mass=1.0, polar_inertia=1.0, diametral_inertia=0.1), r"polar_inertia .*2 \* diametral"),
        (lambda: Bearing(kxx=-1.0), r"Bearing.kxx must be >= 0 \[N/m\]"),
        (lambda: Bearing(cyy=-1.0), r"Bearing.cyy must be >= 0 \[N s/m\]"),
        (lambda: Bearing(pedestal_mass=1.0), r"pedestal_stiffness must be > 0 \[N/m\]"),
        (lambda: ShaftSegment(length=0.0, outer_diameter=0.1, material=STEEL), r"length .*\[m\]"),
        (lambda: FERotor(shaft=(SEG,), disks=((5, Disk(mass=1.0, polar_inertia=0, diametral_inertia=0)),)), "node 5"),
        (lambda: FERotor(shaft=(SEG,), rayleigh_beta=-1.0), r"rayleigh_beta .*\[s\]"),
        (lambda: Material(density=1.0, youngs_modulus=1e9, shear_modulus=1e8), r"shear_modulus .*Poisson"),
    ],
)
def test_validation_errors_name_field_and_unit(factory: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        factory()  # type: ignore[operator]


def test_cross_coupled_bearing_stiffness_is_unsymmetric() -> None:
    rotor = FERotor(shaft=(SEG,), bearings=((0, Bearing(kxx=1e6, kyy=1e6, kxy=3e5, kyx=-3e5)),))
    k = assemble(rotor).stiffness
    assert k[0, 1] == 3e5
    assert k[1, 0] == -3e5
