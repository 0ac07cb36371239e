"""Property tests of run_modal / run_campbell on random rotors: eigen-residual, pairs, tracking."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from rotorlab.analyses.campbell import run_campbell
from rotorlab.analyses.modal import run_modal
from rotorlab.elements.bearing import Bearing
from rotorlab.elements.disk import Disk
from rotorlab.materials import Material
from rotorlab.models.fe_rotor import FERotor, ShaftSegment, assemble

# Residual of the quadratic eigenproblem relative to |lambda^2 M phi| + |K phi|: eig round-off ~1e-13.
RESIDUAL_RTOL = 1e-8
# Degenerate X/Y pairs of an isotropic rotor at rest split only by round-off.
PAIR_RTOL = 1e-8


@st.composite
def rotors(draw: st.DrawFn, isotropic: bool = True) -> FERotor:
    n = draw(st.integers(2, 6))
    mat = Material.from_poisson(density=draw(st.floats(2000, 8000)), youngs_modulus=draw(st.floats(5e10, 2.5e11)),
                                poisson_ratio=0.3)  # fmt: skip
    segs = tuple(
        ShaftSegment(length=draw(st.floats(0.05, 0.3)), outer_diameter=draw(st.floats(0.02, 0.08)), material=mat)
        for _ in range(n)
    )
    k = draw(st.floats(1e5, 1e8))
    kyy = k if isotropic else k * draw(st.floats(1.2, 3.0))
    c = draw(st.floats(0.0, 500.0))
    bearing = Bearing(kxx=k, kyy=kyy, cxx=c, cyy=c)
    mass = draw(st.floats(0.5, 20.0))
    disk = Disk(mass=mass, polar_inertia=0.02 * mass, diametral_inertia=0.012 * mass)
    return FERotor(shaft=segs, disks=((draw(st.integers(1, n - 1)), disk),), bearings=((0, bearing), (n, bearing)))


@settings(max_examples=25, deadline=None)
@given(rotors(isotropic=False), st.floats(0.0, 2000.0))
def test_modes_satisfy_the_quadratic_eigenproblem(rotor: FERotor, speed: float) -> None:
    modal = run_modal(rotor, speed, n_modes=6)
    s = assemble(rotor)
    for lam, phi in zip(modal.eigenvalues, modal.mode_shapes, strict=True):
        res = (lam**2 * s.mass + lam * (s.damping + speed * s.gyroscopic) + s.stiffness) @ phi
        scale = np.linalg.norm(lam**2 * s.mass @ phi) + np.linalg.norm(s.stiffness @ phi)
        assert np.linalg.norm(res) <= RESIDUAL_RTOL * scale


@settings(max_examples=20, deadline=None)
@given(rotors())
def test_isotropic_rotor_at_rest_has_degenerate_lateral_pairs(rotor: FERotor) -> None:
    modal = run_modal(rotor, 0.0, n_modes=12)
    lateral = np.array([w for w, k in zip(modal.natural_frequencies, modal.kinds, strict=True) if k == "lateral"])
    pairs = lateral[: 2 * (lateral.size // 2)].reshape(-1, 2)
    np.testing.assert_allclose(pairs[:, 0], pairs[:, 1], rtol=PAIR_RTOL)


@settings(max_examples=15, deadline=None)
@given(rotors())
def test_campbell_first_speed_equals_modal(rotor: FERotor) -> None:
    """Track values at the first speed are the modal frequencies there (tracking only reorders later)."""
    camp = run_campbell(rotor, [0.0, 300.0, 600.0], n_modes=4, basis_modes=None)
    modal = run_modal(rotor, 0.0, n_modes=4)
    np.testing.assert_allclose(np.sort(camp.frequencies[0]), modal.natural_frequencies, rtol=PAIR_RTOL)
    # whirl at speed: every lateral track is forward or backward for an isotropic rotor with a disk
    lateral = [j for j, k in enumerate(camp.kinds) if k == "lateral"]
    assert set(camp.whirl[-1, lateral].tolist()) <= {-1, 1}
