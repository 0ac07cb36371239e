"""Jeffcott rotor and single-damper cases: FE rotor vs closed forms.

Sources
-------
- Jeffcott, "The lateral vibration of loaded shafts in the neighbourhood of a whirling speed", Phil. Mag. 37
  (1919) 304-314: a disk of mass m at mid-span of a massless, simply supported shaft whirls at
  w_n = sqrt(k / m) with k = 48 E I / L^3 (project physics reference, sec. 7.1).
- Single degree of freedom with viscous damper (any vibration text, e.g. Inman, *Engineering Vibration*,
  4th ed. 2014, sec. 1.3): zeta = c / (2 sqrt(k m)), w_d = w_n sqrt(1 - zeta^2), log decrement
  2 pi zeta / sqrt(1 - zeta^2).

The "massless" shaft has a density of 0.1 kg/m^3 (shaft mass m_s = 1e-5 m); its first-order effect is the
Rayleigh effective mass 17/35 m_s of a simply supported shaft deflecting in its static shape (Rayleigh,
*Theory of Sound*, 1877, sec. 182), so w = sqrt(k / (m + 17 m_s / 35)) with a remainder O((m_s/m)^2) = 1e-10.
(A lighter shaft makes M so ill-conditioned that the eigen-solver's round-off exceeds that remainder.)
"""

from __future__ import annotations

import math

import pytest

from rotorlab.analyses.modal import run_modal
from rotorlab.elements.bearing import Bearing
from rotorlab.elements.disk import Disk
from rotorlab.materials import Material
from rotorlab.models.fe_rotor import FERotor, ShaftSegment

pytestmark = pytest.mark.validation

E, D, L, MASS = 2.06e11, 0.02, 1.0, 3.0
LIGHT = Material.from_poisson(density=0.1, youngs_modulus=E, poisson_ratio=0.3)
SHAFT_MASS = 0.1 * math.pi * D**2 / 4 * L
# Remainder O((m_s/m)^2) ~ 1e-10 plus the shaft's rotary inertia (~1e-12); 1e-8 also absorbs eig round-off
# and the 8-element discretisation of the 17/35 correction (its own error ~1e-5 x 1e-5).
JEFFCOTT_RTOL = 1e-8
# Damper case: the stub's flexibility departs from rigid translation by O(k_b L^3 / (E I)); measured 1e-7
# here, scaling with k_b and L^3 as expected (2.8e-6 for a stub twice as long); 1e-6 bounds it.
DAMPER_RTOL = 1e-6


def _jeffcott(n_elements: int, disk: Disk) -> FERotor:
    seg = ShaftSegment(length=L / n_elements, outer_diameter=D, material=LIGHT)
    mid = n_elements // 2
    pins = (0, 1, 6 * n_elements, 6 * n_elements + 1)
    return FERotor(shaft=(seg,) * n_elements, disks=((mid, disk),), timoshenko=False, constraints=pins)


@pytest.mark.parametrize("n_elements", [2, 8])
def test_jeffcott_natural_frequency(n_elements: int) -> None:
    modal = run_modal(_jeffcott(n_elements, Disk(mass=MASS, polar_inertia=0.0, diametral_inertia=0.0)), 0.0)
    k = 48.0 * E * (math.pi * D**4 / 64.0) / L**3
    assert k == pytest.approx(77_660.0, rel=1e-3)  # the stiffness paper 000 prints for this shaft
    expected = math.sqrt(k / (MASS + 17.0 / 35.0 * SHAFT_MASS))
    assert modal.natural_frequencies[:2] == pytest.approx([expected, expected], rel=JEFFCOTT_RTOL)


def test_central_disk_gyroscopics_do_not_shift_jeffcott_mode() -> None:
    """A disk at mid-span does not tilt in mode 1, so its polar inertia leaves sqrt(k/m) unchanged at speed."""
    disk = Disk(mass=MASS, polar_inertia=0.02, diametral_inertia=0.01)
    modal = run_modal(_jeffcott(8, disk), 500.0)
    k = 48.0 * E * (math.pi * D**4 / 64.0) / L**3
    expected = math.sqrt(k / (MASS + 17.0 / 35.0 * SHAFT_MASS))
    assert modal.natural_frequencies[:2] == pytest.approx([expected] * 2, rel=JEFFCOTT_RTOL)


@pytest.mark.parametrize("damping", [50.0, 400.0])
def test_support_damper_damping_ratio(damping: float) -> None:
    """Stiff steel stub carrying a disk at its middle node, supported there by one bearing (k, c).

    By symmetry the translation decouples from rocking; rocking has no stiffness (rigid-body mode, removed by
    the solver). The translation is a 1-DOF oscillator of mass m + m_stub on (k, c).
    """
    k = 2.0e5
    steel = Material.from_poisson(density=7800.0, youngs_modulus=2.0e11, poisson_ratio=0.3)
    stub = ShaftSegment(length=0.025, outer_diameter=0.03, material=steel)
    rotor = FERotor(
        shaft=(stub, stub),
        disks=((1, Disk(mass=MASS, polar_inertia=0.0, diametral_inertia=0.0)),),
        bearings=((1, Bearing(kxx=k, kyy=k, cxx=damping, cyy=damping)),),
        timoshenko=False,
    )
    modal = run_modal(rotor, 0.0, n_modes=2)
    mass = MASS + 7800.0 * math.pi * 0.03**2 / 4 * 0.05
    zeta = damping / (2.0 * math.sqrt(k * mass))
    wn = math.sqrt(k / mass)
    assert modal.damping_ratios == pytest.approx([zeta, zeta], rel=DAMPER_RTOL)
    assert modal.natural_frequencies == pytest.approx([wn * math.sqrt(1 - zeta**2)] * 2, rel=DAMPER_RTOL)
    logdec = 2 * math.pi * zeta / math.sqrt(1 - zeta**2)
    assert modal.log_decrements == pytest.approx([logdec, logdec], rel=DAMPER_RTOL)
