"""Unit tests of rotorlab.elements.fluid: validation, units, Reynolds flag, monotonic trends."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from rotorlab.elements.fluid import (
    LAMINAR_REYNOLDS_LIMIT,
    FluidProperties,
    annulus_h,
    fluid_coefficients,
    stokes_h,
)

WATER = {"density": 1000.0, "viscosity": 1.0e-3}
RADIUS = 0.02  # [m]
EXACT_RTOL = 1e-12  # same floating-point expression evaluated two ways: only round-off may differ


@pytest.mark.parametrize(
    ("field", "value"),
    [("radius", 0.0), ("frequency", -1.0), ("density", 0.0), ("viscosity", math.nan)],
)
def test_bad_inputs_name_the_field(field: str, value: float) -> None:
    kwargs = {"radius": RADIUS, "frequency": 100.0, **WATER, field: value}
    with pytest.raises(ValueError, match=field):
        fluid_coefficients(**kwargs)


def test_outer_radius_must_exceed_radius() -> None:
    with pytest.raises(ValueError, match="outer_radius"):
        fluid_coefficients(radius=RADIUS, frequency=100.0, outer_radius=RADIUS, **WATER)
    with pytest.raises(ValueError, match="radius_ratio"):
        annulus_h(10.0, 1.0)


def test_fluid_properties_are_frozen_and_validated() -> None:
    fluid = FluidProperties(density=800.0, viscosity=0.08)
    assert fluid.kinematic_viscosity == pytest.approx(1e-4, rel=EXACT_RTOL)
    with pytest.raises(dataclasses.FrozenInstanceError):
        fluid.density = 1.0  # type: ignore[misc]
    with pytest.raises(ValueError, match="outer_radius"):
        FluidProperties(density=800.0, viscosity=0.08, outer_radius=-1.0)


def test_coefficients_are_consistent_with_h() -> None:
    omega = 157.0
    c = fluid_coefficients(radius=RADIUS, frequency=omega, outer_radius=0.05, **WATER)
    area = math.pi * RADIUS**2
    assert c.added_mass_per_length == pytest.approx(1000.0 * area * c.h.real, rel=EXACT_RTOL)
    assert c.damping_per_length == pytest.approx(-1000.0 * area * omega * c.h.imag, rel=EXACT_RTOL)
    assert c.stokes_number == pytest.approx(c.stokes_parameter**2, rel=EXACT_RTOL)
    assert c.stokes_parameter == pytest.approx(RADIUS * math.sqrt(omega / 1e-6), rel=EXACT_RTOL)
    assert c.damping_per_length > 0.0
    assert c.added_mass_per_length > 0.0


def test_reynolds_number_and_laminar_flag() -> None:
    # Default velocity omega*a and length: gap b - a (confined) or diameter 2a (unconfined).
    confined = fluid_coefficients(radius=RADIUS, frequency=5.0, outer_radius=0.03, **WATER)
    assert confined.reynolds == pytest.approx(1000.0 * 5.0 * RADIUS * 0.01 / 1e-3, rel=EXACT_RTOL)
    assert confined.laminar  # Re = 1000
    doubled = fluid_coefficients(radius=RADIUS, frequency=20.0, outer_radius=0.03, **WATER)
    assert not doubled.laminar  # Re = 4000
    free = fluid_coefficients(radius=RADIUS, frequency=10.0, velocity=0.01, **WATER)
    assert free.reynolds == pytest.approx(1000.0 * 0.01 * 2 * RADIUS / 1e-3, rel=EXACT_RTOL)
    assert free.laminar
    fast = fluid_coefficients(radius=RADIUS, frequency=157.0, **WATER)
    assert fast.reynolds > LAMINAR_REYNOLDS_LIMIT
    assert not fast.laminar


@pytest.mark.parametrize("outer_radius", [None, 0.025, 0.1], ids=["unconfined", "b/a=1.25", "b/a=5"])
def test_damping_increases_with_viscosity(outer_radius: float | None) -> None:
    viscosities = np.geomspace(1e-4, 1.0, 25)
    damping = [
        fluid_coefficients(
            radius=RADIUS, frequency=100.0, density=1000.0, viscosity=mu, outer_radius=outer_radius
        ).damping_per_length
        for mu in viscosities
    ]
    assert np.all(np.diff(damping) > 0.0)


def test_confinement_increases_added_mass() -> None:
    s = 50.0
    h = [annulus_h(s, beta).real for beta in (1.1, 1.5, 3.0, 10.0)]
    assert np.all(np.diff(h) < 0.0)
    assert h[-1] > stokes_h(s).real


# ------------------------------------------------------------------ large Stokes parameters (issue 9)
#: Hankel path against scipy's Amos path at the same s: both are accurate to ~1e-15 there (measured worst
#: 6e-16 per Bessel function for 1e3 <= |z| <= 1e8); the 4x4 annulus solve and the ratio multiply that by
#: at most a few hundred, so 1e-12 leaves margin and still catches a wrong sign or a missing term (~1/s^12).
PATHS_RTOL = 1e-12


@pytest.mark.parametrize("s", [50.0, 300.0, 5e3, 1e5, 1e7])
@pytest.mark.parametrize("beta", [None, 1.1, 2.0, 10.0])
def test_hankel_path_agrees_with_scipy(monkeypatch: pytest.MonkeyPatch, s: float, beta: float | None) -> None:
    from rotorlab.elements import fluid

    def h() -> complex:
        return stokes_h(s) if beta is None else annulus_h(s, beta)

    monkeypatch.setattr(fluid, "ASYMPTOTIC_ABS_Z", math.inf)
    with_scipy = h()
    monkeypatch.setattr(fluid, "ASYMPTOTIC_ABS_Z", 10.0)
    with_hankel = h()
    assert abs(with_hankel - with_scipy) <= PATHS_RTOL * abs(with_scipy)


@pytest.mark.parametrize("s", [1e6, 1e9, 1e10, 1e12])
def test_stokes_h_follows_its_boundary_layer_asymptote_at_large_s(s: float) -> None:
    """H_R = 1 + 2 sqrt2 / s + O(s^-3), H_I = 2 sqrt2 / s + 2 / s^2 + O(s^-3) (the docstring's limits, from
    K1/K0 = 1 + 1/(2z) - 1/(8z^2) + ...): finite where scipy's complex kve gives NaN (s >~ 1e9)."""
    h = stokes_h(s)
    r2 = 2.0 * math.sqrt(2.0)
    assert h.real - 1.0 == pytest.approx(r2 / s, rel=1e-5)  # relative next term ~ 1/s^2, round-off ~1e-16 s
    assert -h.imag == pytest.approx(r2 / s + 2.0 / s**2, rel=1e-5)


@pytest.mark.parametrize("s", [1e9, 1e11, 1e12])
@pytest.mark.parametrize("beta", [1.1, 2.0, 10.0])
def test_annulus_h_tends_to_the_inviscid_limit(s: float, beta: float) -> None:
    h = annulus_h(s, beta)
    inviscid = (beta**2 + 1.0) / (beta**2 - 1.0)
    # the viscous correction is O(1/s) times a factor below 1e3 for these beta (b/a = 1.1: gap/a = 0.1)
    assert abs(h - inviscid) <= 1e3 / s
    assert h.real > inviscid and h.imag < 0.0  # boundary layers add mass and dissipate


@pytest.mark.parametrize("frequency", [1e22, 1e200, 1.7e308])  # s = 2e12, 2e101, 2.6e151
def test_stokes_parameter_beyond_the_continuum_is_refused(frequency: float) -> None:
    with pytest.raises(ValueError, match=r"Stokes parameter"):
        fluid_coefficients(radius=RADIUS, frequency=frequency, **WATER)
    with pytest.raises(ValueError, match=r"s \(Stokes parameter"):
        stokes_h(1e13)
    with pytest.raises(ValueError, match=r"s \(Stokes parameter"):
        annulus_h(1e13, 2.0)


def test_largest_accepted_stokes_parameter_gives_finite_coefficients() -> None:
    # s = a sqrt(omega / nu) = 1e12 exactly at the bound, in water on the 20 mm shaft
    omega = (1e12 / RADIUS) ** 2 * 1e-6 * (1 - 1e-12)
    for outer in (None, 2 * RADIUS):
        c = fluid_coefficients(radius=RADIUS, frequency=omega, outer_radius=outer, **WATER)
        values = [c.added_mass_per_length, c.damping_per_length, c.h.real, c.h.imag, c.stokes_number, c.reynolds]
        assert all(math.isfinite(v) for v in values)


def _annulus_h_unscaled(s: float, beta: float) -> complex:
    """The 4x4 system of the module docstring built from scipy's unscaled iv / kv (fine while e^s fits)."""
    from scipy import special

    k = s * np.exp(0.25j * np.pi)

    def columns(r: float) -> list[complex]:
        z = k * r
        i1, i0, k1, k0 = special.iv(1, z), special.iv(0, z), special.kv(1, z), special.kv(0, z)
        di, dk = i0 - i1 / z, -k0 - k1 / z
        d2i, d2k = ((z * z + 1) * i1 - z * di) / (z * z), ((z * z + 1) * k1 - z * dk) / (z * z)
        return [i1, k * di, k * k * d2i, k1, k * dk, k * k * d2k]

    ia, dia, d2ia, ka, dka, d2ka = columns(1.0)
    ib, dib, _, kb, dkb, _ = columns(beta)
    system = np.array([[1, 1, ia, ka], [1, -1, dia, dka], [beta, 1 / beta, ib, kb], [1, -1 / beta**2, dib, dkb]])
    c = np.linalg.solve(system.astype(np.complex128), np.array([1, 1, 0, 0], dtype=np.complex128))
    return complex(-(c[0] - c[1]) - (2 * c[1] + c[2] * d2ia + c[3] * d2ka) / (1j * s * s))


@pytest.mark.parametrize(("s", "beta"), [(5.0, 2.0), (10.0, 1.5), (20.0, 1.2), (50.0, 1.1), (300.0, 1.1)])
def test_annulus_h_matches_the_unscaled_bessel_solution(s: float, beta: float) -> None:
    """Regression of issue 9's finding: the K columns at the outer wall carried a phase exp(i Im(ka - kb))
    (kve is scaled by the complex e^z), which moved H by up to 16 % (H_I at s = 20, b/a = 1.2) where the
    inner boundary layer reaches the wall. The unscaled solution is independent of that scaling; the
    systems agree to round-off times their condition (~1e6 here), so 1e-8."""
    assert abs(annulus_h(s, beta) - _annulus_h_unscaled(s, beta)) <= 1e-8 * abs(_annulus_h_unscaled(s, beta))
