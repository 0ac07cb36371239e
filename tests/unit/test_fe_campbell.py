"""Unit tests of run_modal / run_campbell / run_static on small FE rotors."""

from __future__ import annotations

import dataclasses
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from rotorlab.analyses.campbell import run_campbell
from rotorlab.analyses.modal import ritz_basis_size, run_modal, undamped_frequencies
from rotorlab.analyses.static import STANDARD_GRAVITY, run_static
from rotorlab.elements.bearing import Bearing
from rotorlab.elements.disk import Disk
from rotorlab.io import load_rotor
from rotorlab.materials import Material
from rotorlab.models.fe_rotor import FERotor, ShaftSegment, assemble

PRESETS = Path(__file__).resolve().parents[2] / "assets" / "presets"
STEEL = Material.from_poisson(density=7800.0, youngs_modulus=2.0e11, poisson_ratio=0.3)
MASS, K_B = 3.0, 2.0e5
# Ritz-reduced Campbell (modes + bearing static corrections) vs the exact eigenproblem on the paper 001
# rotor: measured 5e-11 on frequencies; damping ratios of the upper tracked modes are the least accurate.
# 1e-6 fails without the static corrections (3e-4 on zeta) and is 2000x inside the 0.2 % ROSS target.
RITZ_RTOL = 1e-6
# Ritz-reduced modes at one speed vs the exact ones, cracked paper 001 rotor at 1000 rpm, 8 modes: measured
# 4.6e-9 on frequencies, 3e-10 on damping ratios, 1 - MAC 1e-9 on the shapes (their largest entry is 1). The
# shapes' bound is the view's: a mode-shape plot resolves ~1e-3.
RITZ_SHAPE_MAC_TOL = 1e-6
# Ritz Campbell of the two-disk preset (big disks: strong gyroscopic coupling) at up to 6000 rpm, 12 modes vs the
# exact sweep: measured 1.7e-5 with the default basis (the modes below 3x the 12th one's frequency); a basis of
# 12 + 4 modes gave 1.2e-3.
GYROSCOPIC_RITZ_RTOL = 1e-4
# The 1-DOF rotor (stiff stub on one bearing) departs from its closed form by ~1e-7 (see test_fe_jeffcott).
ONE_DOF_RTOL = 1e-6


def _one_dof(c: float, q: float = 0.0) -> FERotor:
    """Disk on a very stiff stub, supported at its middle node by one bearing with cross-coupling q."""
    stub = ShaftSegment(length=0.025, outer_diameter=0.03, material=STEEL)
    return FERotor(
        shaft=(stub, stub),
        disks=((1, Disk(mass=MASS, polar_inertia=0.0, diametral_inertia=0.0)),),
        bearings=((1, Bearing(kxx=K_B, kyy=K_B, cxx=c, cyy=c, kxy=q, kyx=-q)),),
        timoshenko=False,
    )


def _one_dof_mass() -> float:
    return MASS + STEEL.density * math.pi * 0.03**2 / 4 * 0.05


@pytest.mark.parametrize(("factor", "unstable"), [(0.99, False), (1.01, True)])
def test_cross_coupling_threshold(factor: float, unstable: bool) -> None:
    """m z'' + c z' + k z - i q z = 0 loses stability at q = c sqrt(k/m), in the forward mode."""
    c = 40.0
    q = factor * c * math.sqrt(K_B / _one_dof_mass())
    camp = run_campbell(_one_dof(c, q), np.linspace(0.0, 100.0, 3), n_modes=2, basis_modes=None)
    assert bool(camp.unstable.any()) is unstable
    if unstable:
        forward = int(np.argmax(camp.whirl[0] == 1))
        assert camp.unstable[:, forward].all()
        np.testing.assert_array_equal(camp.unstable_speeds, camp.speeds)
    modal = run_modal(_one_dof(c, q), 0.0, n_modes=2)
    # closed form: lambda = (-c +/- sqrt(c^2 - 4 m (k -/+ i q))) / (2 m)
    m = _one_dof_mass()
    roots = np.concatenate([np.roots([m, c, K_B - 1j * q]), np.roots([m, c, K_B + 1j * q])])
    roots = np.sort_complex(roots[roots.imag > 0])
    np.testing.assert_allclose(np.sort_complex(modal.eigenvalues), roots, rtol=ONE_DOF_RTOL)


def test_whirl_direction_of_cross_coupled_modes() -> None:
    modal = run_modal(_one_dof(40.0, 5e3), 0.0, n_modes=2)
    # the forward mode is the one destabilised by q > 0: it has the lower damping ratio
    forward = int(np.argmin(modal.damping_ratios))
    assert modal.whirl[forward] == 1
    assert modal.whirl[1 - forward] == -1
    assert modal.whirl_names[forward] == "forward"


def test_ritz_campbell_matches_exact() -> None:
    rotor = load_rotor(PRESETS / "paper001_fe_rotor.toml")
    speeds = np.linspace(0.0, 1000.0, 11)
    fast = run_campbell(rotor, speeds)
    exact = run_campbell(rotor, speeds, basis_modes=None)
    np.testing.assert_allclose(fast.frequencies, exact.frequencies, rtol=RITZ_RTOL)
    np.testing.assert_allclose(fast.damping_ratios, exact.damping_ratios, rtol=RITZ_RTOL, atol=1e-12)
    assert [c.harmonic for c in fast.critical_speeds] == [c.harmonic for c in exact.critical_speeds]
    np.testing.assert_allclose(
        [c.speed for c in fast.critical_speeds], [c.speed for c in exact.critical_speeds], rtol=RITZ_RTOL
    )


def test_ritz_campbell_of_a_strongly_gyroscopic_rotor_matches_exact() -> None:
    """The default basis grows with the frequencies tracked (``ritz_basis_size``): the two-disk rotor's upper
    modes at speed mix in modes well above them."""
    rotor = load_rotor(PRESETS / "two_disk_rotor.toml")
    speeds = np.linspace(0.0, 6000.0 * math.pi / 30.0, 9)
    fast = run_campbell(rotor, speeds)
    exact = run_campbell(rotor, speeds, basis_modes=None)
    np.testing.assert_allclose(fast.frequencies, exact.frequencies, rtol=GYROSCOPIC_RITZ_RTOL)
    rest = undamped_frequencies(assemble(rotor))
    assert ritz_basis_size(rest, 12) > 12 + 4  # more than the wanted modes and the margin


def test_ritz_basis_size_counts_the_modes_below_three_times_the_highest_wanted() -> None:
    w = np.array([1.0, 1.0, 2.0, 2.0, 5.0, 5.9, 6.1, 7.0, 20.0, 30.0])
    assert ritz_basis_size(w, 4) == 8  # 4 + BASIS_MARGIN = 8, more than the 6 below 3 x 2.0
    assert ritz_basis_size(w, 6) == 10  # 8 below 3 x 5.9 = 17.7, 6 + 4 = 10
    assert ritz_basis_size(w, 1) == 5  # the margin alone
    dense = np.array([1.0, 1.0, 1.5, 1.5, 2.0, 2.0, 2.5, 2.5, 30.0])
    assert ritz_basis_size(dense, 2) == 8  # the 8 below 3 x 1.0, more than 2 + 4
    assert ritz_basis_size(np.zeros(0), 3) == 7


def test_ritz_modes_match_the_exact_modes() -> None:
    data = tomllib.loads((PRESETS / "paper001_fe_rotor.toml").read_text())
    rotor = load_rotor({**data, "crack": {"position": 0.6, "depth_ratio": 0.3, "model": "open"}})  # mid-span
    speed = 1000.0 * math.pi / 30.0
    exact = run_modal(rotor, speed, n_modes=8)
    fast = run_modal(rotor, speed, n_modes=8, basis_modes=-1)
    np.testing.assert_allclose(fast.natural_frequencies, exact.natural_frequencies, rtol=RITZ_RTOL)
    np.testing.assert_allclose(fast.damping_ratios, exact.damping_ratios, rtol=RITZ_RTOL, atol=1e-12)
    np.testing.assert_array_equal(fast.whirl, exact.whirl)
    for a, b in zip(fast.mode_shapes, exact.mode_shapes, strict=True):
        mac = abs(np.vdot(a, b)) ** 2 / (np.vdot(a, a).real * np.vdot(b, b).real)
        assert mac > 1.0 - RITZ_SHAPE_MAC_TOL
    with pytest.raises(ValueError, match="basis_modes"):
        run_modal(rotor, speed, n_modes=8, basis_modes=6)


def test_campbell_tracks_degenerate_pairs_backward_first() -> None:
    """At rest the isotropic pairs are degenerate; tracks are ordered so the backward member comes first."""
    rotor = load_rotor(PRESETS / "two_disk_rotor.toml")
    camp = run_campbell(rotor, np.linspace(0.0, 800.0, 21), n_modes=4)
    np.testing.assert_array_equal(camp.whirl[-1], [-1, 1, -1, 1])
    assert np.all(np.diff(camp.frequencies[1:, 0]) < 0)  # backward falls with speed (disk gyroscopics)
    assert np.all(np.diff(camp.frequencies[1:, 1]) > 0)  # forward rises


def test_critical_speed_lies_on_the_harmonic_line() -> None:
    rotor = load_rotor(PRESETS / "two_disk_rotor.toml")
    speeds = np.linspace(0.0, 400.0, 9)
    camp = run_campbell(rotor, speeds, harmonics=(1, 2), n_modes=4, basis_modes=None)
    assert camp.critical_speeds
    for crit in camp.critical_speeds:
        modal = run_modal(rotor, crit.speed, n_modes=4)
        gap = np.min(np.abs(modal.natural_frequencies / (crit.harmonic * crit.speed) - 1.0))
        assert gap < 1e-8  # refined by secant + inverse iteration to CRITICAL_SPEED_RTOL = 1e-10
        assert crit.frequency == pytest.approx(crit.harmonic * crit.speed)


def test_campbell_rejects_bad_grid() -> None:
    rotor = _one_dof(10.0)
    with pytest.raises(ValueError, match="increasing"):
        run_campbell(rotor, [0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="harmonics"):
        run_campbell(rotor, [0.0, 1.0], harmonics=(0,))
    for bad in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="max_frequency"):
            run_campbell(rotor, [0.0, 1.0], max_frequency=bad)


def test_a_ceiling_below_every_mode_still_tracks_one_pair() -> None:
    rotor = load_rotor(PRESETS / "paper001_fe_rotor.toml")
    camp = run_campbell(rotor, np.linspace(0.0, 100.0, 5), max_frequency=1.0)
    assert camp.frequencies.shape == (5, 2)
    np.testing.assert_allclose(camp.frequencies[0], undamped_frequencies(assemble(rotor))[:2], rtol=1e-3)


def test_static_sag_simply_supported_timoshenko() -> None:
    """w_max = 5 w L^4 / (384 E I) + w L^2 / (8 kappa G A) for a uniform load on a pinned shaft."""
    n, length, d = 16, 1.0, 0.05
    seg = ShaftSegment(length=length / n, outer_diameter=d, material=STEEL)
    rotor = FERotor(shaft=(seg,) * n, constraints=(0, 1, 6 * n, 6 * n + 1))
    res = run_static(rotor)
    area, inertia = math.pi * d**2 / 4, math.pi * d**4 / 64
    w = STEEL.density * area * STANDARD_GRAVITY
    nu = STEEL.poisson_ratio
    kappa = 6 * (1 + nu) / (7 + 6 * nu)
    expected = 5 * w * length**4 / (384 * STEEL.youngs_modulus * inertia) + w * length**2 / (
        8 * kappa * STEEL.shear_modulus * area
    )
    # exact Timoshenko interpolation: nodal deflections are exact for polynomial loads up to round-off
    assert res.displacements[n // 2, 0] == pytest.approx(expected, rel=1e-9)
    assert res.displacements[n // 2, 1] == 0.0
    assert res.weight == pytest.approx(w * length, rel=1e-12)


def test_static_bearing_reactions_balance_weight() -> None:
    rotor = load_rotor(PRESETS / "paper001_fe_rotor.toml")
    res = run_static(rotor)
    assert -res.bearing_forces[:, 0].sum() == pytest.approx(res.weight, rel=1e-9)
    # bearings 1e5 N/m carry W/2 each: rigid-body drop W / (2 k) plus the shaft's own sag
    assert res.displacements[0, 0] == pytest.approx(res.weight / 2 / 1e5, rel=1e-9)
    unsupported = dataclasses.replace(rotor, bearings=())
    with pytest.raises(ValueError, match="restrain"):
        run_static(unsupported)
