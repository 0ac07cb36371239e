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
