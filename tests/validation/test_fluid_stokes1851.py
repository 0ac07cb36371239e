"""Validation of the unconfined added mass and damping against Stokes' closed form and its asymptotics.

Source: G. G. Stokes, "On the effect of the internal friction of fluids on the motion of pendulums",
Trans. Camb. Phil. Soc. 9 (1851) 8-106. For a cylinder of radius a oscillating at omega in a fluid of
kinematic viscosity nu, H = 1 + 4 K1(z)/(z K0(z)), z = s exp(i pi/4), s = a sqrt(omega/nu); the large-s
expansion (from K1/K0 = 1 + 1/(2z) + 3/(8 z^2) + ...) is H_R = 1 + 2 sqrt2/s + O(s^-3),
H_I = 2 sqrt2/s + 2/s^2 + O(s^-3); the inviscid limit is the potential-flow added mass rho pi a^2.
"""

from __future__ import annotations

import math

import pytest

from rotorlab.elements.fluid import fluid_coefficients, stokes_h

pytestmark = pytest.mark.validation

# The next term of both expansions is O(s^-3); its coefficient tends to 1/(2 sqrt2) = 0.354 (measured
# |error| s^3 = 0.330 ... 0.3536 for s = 20 ... 1000), so the bound 0.5/s^3 fails for a wrong O(1/s^2) term.
ASYMPTOTIC_C3 = 0.5
INVISCID_RTOL = 1e-3  # at s > 1e4 the viscous correction 2 sqrt2 / s is < 3e-4, inside 1e-3


@pytest.mark.parametrize("s", [20.0, 50.0, 200.0, 1000.0], ids=lambda s: f"s={s:g}")
def test_high_frequency_asymptotics(s: float) -> None:
    h = stokes_h(s)
    assert abs(h.real - (1.0 + 2.0 * math.sqrt(2.0) / s)) < ASYMPTOTIC_C3 / s**3
    assert abs(-h.imag - (2.0 * math.sqrt(2.0) / s + 2.0 / s**2)) < ASYMPTOTIC_C3 / s**3


def test_inviscid_limit_is_displaced_fluid_mass() -> None:
    a, rho = 0.02, 1000.0
    c = fluid_coefficients(radius=a, frequency=400.0, density=rho, viscosity=1e-6 * rho / 1000.0)
    assert c.stokes_parameter > 1e4
    assert c.added_mass_per_length == pytest.approx(rho * math.pi * a**2, rel=INVISCID_RTOL)


def test_reference_value_at_s_10() -> None:
    # Independent evaluation recorded in the project's physics reference, section 4 (6 printed digits).
    h = stokes_h(10.0)
    assert h.real == pytest.approx(1.283152, abs=5e-7)
    assert h.imag == pytest.approx(-0.302493, abs=5e-7)
