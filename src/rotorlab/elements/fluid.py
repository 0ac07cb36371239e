"""Hydrodynamic added mass and viscous damping of a cylinder vibrating in a viscous fluid.

A rigid circular cylinder (radius ``a``) translates harmonically, ``x = X exp(i omega t)``, in an
incompressible Newtonian fluid (density ``rho``, dynamic viscosity ``mu``, kinematic viscosity
``nu = mu / rho``). The linearised (Stokes) unsteady flow gives a force per unit length

    F = -rho pi a^2 H x'' ,   H = H_R - i H_I   =>   F = -rho pi a^2 (H_R x'' + omega H_I x')

so the added mass per length is ``rho pi a^2 H_R`` [kg/m] and the added damping per length is
``rho pi a^2 omega H_I`` [N s/m^2]. The governing parameter is ``s = a sqrt(omega / nu)`` (the Stokes
number ``s^2 = omega a^2 / nu`` is the oscillatory Reynolds number based on the radius).

Two geometries:

* **Unconfined** (Stokes 1851): ``H = 1 + 4 K1(z) / (z K0(z))``, ``z = a sqrt(i omega / nu)``, with the
  modified Bessel functions of complex argument.
* **Concentric rigid annulus** of outer radius ``b`` (Chen, Wambsganss & Jendrzejczyk 1976): stream function
  ``psi = f(r) sin(theta)`` with ``f = A r + B / r + C I1(k r) + D K1(k r)``, ``k = sqrt(i omega / nu)``;
  no slip on the cylinder (``f(a) / a = f'(a) = U``) and on the wall (``f(b) = f'(b) = 0``) give a 4x4
  linear system; the force per length is ``F = pi a [i omega rho (A a - B / a) + mu f''(a)]`` and
  ``H = -F / (rho pi a^2 i omega U)``. The inviscid limit is ``(b^2 + a^2) / (b^2 - a^2)`` and
  ``b -> infinity`` recovers Stokes.

The Bessel functions are used in their exponentially scaled forms (``ive``, ``kve``) and normalised to
their value at the wall where they are largest, so the 4x4 solve stays well conditioned for large ``s``
and large ``b / a``. Above ``|z| = ASYMPTOTIC_ABS_Z`` they are replaced by their Hankel expansions (Abramowitz
& Stegun 9.7.1-9.7.2, DLMF 10.40.1-10.40.2), whose ratios stay finite where scipy's complex ``kve`` returns
NaN (``s`` above ~1e9); ``s`` itself is bounded by ``MAX_STOKES_PARAMETER``, beyond which the continuum
model does not hold.

References
----------
G. G. Stokes, "On the effect of the internal friction of fluids on the motion of pendulums",
Trans. Camb. Phil. Soc. 9 (1851) 8-106.
S. S. Chen, M. W. Wambsganss, J. A. Jendrzejczyk, "Added mass and damping of a vibrating rod in confined
viscous fluids", J. Appl. Mech. 43 (1976) 325-329.
Paper 002 of this project (Cardan shaft in a viscous fluid), section 3: laminar flow only, Re < 2000.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import special

__all__ = [
    "LAMINAR_REYNOLDS_LIMIT",
    "MAX_STOKES_PARAMETER",
    "FluidCoefficients",
    "FluidProperties",
    "annulus_h",
    "fluid_coefficients",
    "stokes_h",
]

LAMINAR_REYNOLDS_LIMIT = 2000.0
"""Reynolds number above which the laminar (Stokes) solution is flagged as invalid [-] (paper 002, sec. 3)."""


MAX_STOKES_PARAMETER = 1e12
"""Largest Stokes parameter s = a sqrt(omega / nu) accepted [-]. The viscous boundary layer is ~ a / s thick:
at s = 1e12 it is 1e-11 m even on a 10 m radius, thinner than a water molecule (3e-10 m), where the continuum
(Navier-Stokes) flow this module solves no longer exists. Water on a 0.1 m shaft at 1e4 rad/s gives s = 1e4."""

ASYMPTOTIC_ABS_Z = 1e3
"""|z| above which the Bessel functions are taken from their Hankel expansions [-]. With ``HANKEL_TERMS``
terms the first omitted one is below 1e-30 relative there; scipy agrees to ~1e-15 up to |z| ~ 1e8
(tests/unit/test_fluid.py), so the switch is seamless."""

HANKEL_TERMS = 12
"""Terms of the Hankel expansions in 1/z (k = 0 .. HANKEL_TERMS - 1) [-]."""


def _hankel_coefficients(order: int) -> np.ndarray:
    """a_k(nu) = prod_{j=1..k} (4 nu^2 - (2j - 1)^2) / (k! 8^k), k = 0 .. HANKEL_TERMS - 1 (DLMF 10.17.1)."""
    out = np.ones(HANKEL_TERMS)
    for k in range(1, HANKEL_TERMS):
        out[k] = out[k - 1] * (4.0 * order**2 - (2.0 * k - 1.0) ** 2) / (8.0 * k)
    return out


_A0, _A1 = _hankel_coefficients(0), _hankel_coefficients(1)
_SIGNS = (-1.0) ** np.arange(HANKEL_TERMS)


def _series(coefficients: np.ndarray, z: complex) -> complex:
    """sum_k coefficients[k] z^-k by Horner's rule in 1/z."""
    w = 1.0 / z
    acc = 0j
    for c in coefficients[::-1]:
        acc = acc * w + c
    return complex(acc)


def _k_series(order: int, z: complex) -> complex:
    """K_nu(z) sqrt(2 z / pi) e^z for large |z|, |arg z| < 3 pi / 2 (DLMF 10.40.2)."""
    return _series(_A1 if order else _A0, z)


def _i_series(order: int, z: complex) -> complex:
    """I_nu(z) sqrt(2 pi z) e^-z for large |z|, Re z > 0 (DLMF 10.40.1; the e^-z branch is below e^-2 Re z)."""
    return _series(_SIGNS * (_A1 if order else _A0), z)


def _check_positive(name: str, value: float, unit: str) -> None:
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be finite and > 0 [{unit}], got {value!r}")


def _check_stokes_parameter(s: float) -> None:
    _check_positive("s", s, "-")
    if s > MAX_STOKES_PARAMETER:
        raise ValueError(
            f"s (Stokes parameter a sqrt(omega / nu)) must be <= {MAX_STOKES_PARAMETER:g} [-] (a boundary layer "
            f"thinner than a molecule), got {s!r}"
        )


@dataclass(frozen=True, slots=True, kw_only=True)
class FluidProperties:
    """A Newtonian fluid, optionally confined by a rigid concentric outer cylinder.

    Parameters
    ----------
    density : float
        Fluid density rho [kg/m^3], > 0.
    viscosity : float
        Dynamic viscosity mu [Pa s], > 0.
    outer_radius : float or None
        Radius b of the rigid concentric wall [m]; ``None`` for an unconfined fluid. Must exceed the
        radius of the cylinder it surrounds (checked by :func:`fluid_coefficients`).
    """

    density: float
    viscosity: float
    outer_radius: float | None = None

    def __post_init__(self) -> None:
        _check_positive("density", self.density, "kg/m^3")
        _check_positive("viscosity", self.viscosity, "Pa s")
        if self.outer_radius is not None:
            _check_positive("outer_radius", self.outer_radius, "m")

    @property
    def kinematic_viscosity(self) -> float:
        """Kinematic viscosity nu = mu / rho [m^2/s]."""
        return self.viscosity / self.density


@dataclass(frozen=True, slots=True, kw_only=True)
class FluidCoefficients:
    """Hydrodynamic coefficients per unit length of a cylinder vibrating at one frequency.

    Attributes
    ----------
    added_mass_per_length : float
        rho pi a^2 H_R [kg/m].
    damping_per_length : float
        rho pi a^2 omega H_I [N s/m^2].
    h : complex
        Complex hydrodynamic function H = H_R - i H_I [-].
    stokes_parameter : float
        s = a sqrt(omega / nu) [-].
    stokes_number : float
        s^2 = omega a^2 / nu [-].
    reynolds : float
        Reynolds number rho V L / mu of the flow [-] (V and L as given to :func:`fluid_coefficients`).
    laminar : bool
        ``reynolds < LAMINAR_REYNOLDS_LIMIT``; the coefficients are only valid when True.
    radius, frequency, density, viscosity : float
        Inputs: a [m], omega [rad/s], rho [kg/m^3], mu [Pa s].
    outer_radius : float or None
        Input b [m], ``None`` when unconfined.
    """

    added_mass_per_length: float
    damping_per_length: float
    h: complex
    stokes_parameter: float
    stokes_number: float
    reynolds: float
    laminar: bool
    radius: float
    frequency: float
    density: float
    viscosity: float
    outer_radius: float | None


def stokes_h(s: float) -> complex:
    """Hydrodynamic function of an unconfined cylinder, H = 1 + 4 K1(z) / (z K0(z)).

    Parameters
    ----------
    s : float
        Stokes parameter a sqrt(omega / nu) [-], > 0.

    Returns
    -------
    complex
        H = H_R - i H_I [-]; ``H_R -> 1 + 2 sqrt(2) / s`` and ``H_I -> 2 sqrt(2) / s + 2 / s^2`` for large s.

    References
    ----------
    Stokes (1851); physics reference section 4 of this project.
    """
    _check_stokes_parameter(s)
    z = complex(s * np.exp(0.25j * np.pi))
    # Below the switch the exp(z) scaling of kve cancels in the ratio K1 / K0.
    big = abs(z) > ASYMPTOTIC_ABS_Z
    ratio = _k_series(1, z) / _k_series(0, z) if big else special.kve(1, z) / special.kve(0, z)
    return complex(1.0 + 4.0 * ratio / z)


def _bessel_columns(kbar: complex, r: float, beta: float) -> tuple[complex, ...]:
    """Values and first two derivatives at r of I1(kr)/I1(kb) and K1(kr)/K1(ka), radii in units of a.

    Both modified Bessel functions obey z^2 w'' + z w' - (z^2 + 1) w = 0, which gives w''.
    """
    z, zb, za = kbar * r, kbar * beta, kbar
    if abs(za) > ASYMPTOTIC_ABS_Z:  # |z|, |zb| >= |za| too (r, beta >= 1)
        # I(z) / I1(zb) = e^(z - zb) sqrt(zb / z) S(z) / S1(zb), and likewise K(z) / K1(za) with e^(za - z)
        scale_i = np.exp(z - zb) * np.sqrt(zb / z) / _i_series(1, zb)
        scale_k = np.exp(za - z) * np.sqrt(za / z) / _k_series(1, za)
        i1, i0 = _i_series(1, z) * scale_i, _i_series(0, z) * scale_i
        k1, k0 = _k_series(1, z) * scale_k, _k_series(0, z) * scale_k
    else:
        scale_i = np.exp(abs(z.real) - abs(zb.real)) / special.ive(1, zb)
        # kve(n, z) = K_n(z) e^z with the complex e^z (ive scales by the real e^|Re z|): K1(z) / K1(za) needs
        # the complex e^(za - z); the real part alone left a phase error exp(i Im(za - z)) at the outer wall
        scale_k = np.exp(za - z) / special.kve(1, za)
        i1, i0 = special.ive(1, z) * scale_i, special.ive(0, z) * scale_i
        k1, k0 = special.kve(1, z) * scale_k, special.kve(0, z) * scale_k
    di1 = i0 - i1 / z  # I1'(z)
    dk1 = -k0 - k1 / z  # K1'(z)
    # w'' = ((z^2 + 1) w - z w') / z^2, written without z^2, which overflows for |z| > 1e154
    d2i1 = (1.0 + 1.0 / z / z) * i1 - di1 / z
    d2k1 = (1.0 + 1.0 / z / z) * k1 - dk1 / z
    return (
        complex(i1),
        complex(kbar * di1),
        complex(kbar**2 * d2i1),
        complex(k1),
        complex(kbar * dk1),
        complex(kbar**2 * d2k1),
    )


def annulus_h(s: float, radius_ratio: float) -> complex:
    """Hydrodynamic function of a cylinder in a concentric rigid annulus (Chen-Wambsganss-Jendrzejczyk).

    Parameters
    ----------
    s : float
        Stokes parameter a sqrt(omega / nu) [-], > 0.
    radius_ratio : float
        b / a, outer wall radius over cylinder radius [-], > 1.

    Returns
    -------
    complex
        H = H_R - i H_I [-]. Inviscid limit (b^2 + a^2) / (b^2 - a^2); b / a -> infinity gives
        :func:`stokes_h`.

    Notes
    -----
    Lengths are scaled by a and velocities by U, so f(r) = U a fbar(r / a) and
    H = -(Abar - Bbar) - fbar''(1) / (i s^2). Unknowns (Abar, Bbar, Cbar, Dbar) multiply
    (r, 1 / r, I1(kr)/I1(kb), K1(kr)/K1(ka)).

    References
    ----------
    Chen, Wambsganss & Jendrzejczyk, J. Appl. Mech. 43 (1976) 325-329; physics reference section 4.
    """
    _check_stokes_parameter(s)
    if not (math.isfinite(radius_ratio) and radius_ratio > 1.0):
        raise ValueError(f"radius_ratio b/a must be finite and > 1 [-], got {radius_ratio!r}")
    kbar = s * np.exp(0.25j * np.pi)
    ia, dia, d2ia, ka, dka, d2ka = _bessel_columns(kbar, 1.0, radius_ratio)
    ib, dib, _, kb, dkb, _ = _bessel_columns(kbar, radius_ratio, radius_ratio)
    b = radius_ratio
    system = np.array(
        [
            [1.0, 1.0, ia, ka],  # fbar(1) = 1
            [1.0, -1.0, dia, dka],  # fbar'(1) = 1
            [b, 1.0 / b, ib, kb],  # fbar(b) = 0
            [1.0, -1.0 / b**2, dib, dkb],  # fbar'(b) = 0
        ],
        dtype=np.complex128,
    )
    rhs = np.array([1.0, 1.0, 0.0, 0.0], dtype=np.complex128)
    coef = np.asarray(np.linalg.solve(system, rhs), dtype=np.complex128)
    f2 = 2.0 * coef[1] + coef[2] * d2ia + coef[3] * d2ka  # fbar''(1); (1/r)'' = 2 / r^3
    return complex(-(coef[0] - coef[1]) - f2 / (1j * s * s))


def fluid_coefficients(
    *,
    radius: float,
    frequency: float,
    density: float,
    viscosity: float,
    outer_radius: float | None = None,
    velocity: float | None = None,
) -> FluidCoefficients:
    """Added mass and viscous damping per unit length of a cylinder vibrating in a viscous fluid.

    Parameters
    ----------
    radius : float
        Cylinder (shaft) radius a [m], > 0.
    frequency : float
        Vibration angular frequency omega [rad/s], > 0 (the viscous problem has no steady limit).
    density : float
        Fluid density rho [kg/m^3], > 0.
    viscosity : float
        Dynamic viscosity mu [Pa s], > 0.
    outer_radius : float or None
        Radius b of a rigid concentric wall [m], > radius; ``None`` (default) for an unconfined fluid.
    velocity : float or None
        Characteristic flow velocity V for the Reynolds number [m/s]; default ``omega * a``, the surface
        speed of a shaft whirling or spinning synchronously at omega.

    Returns
    -------
    FluidCoefficients
        ``reynolds = rho V L / mu`` with the length L = b - a (annular gap) when confined, else 2 a
        (diameter); ``laminar`` is ``reynolds < 2000``.

    References
    ----------
    Stokes (1851); Chen, Wambsganss & Jendrzejczyk (1976); paper 002, section 3 (laminar limit 2000).

    Examples
    --------
    >>> c = fluid_coefficients(radius=0.02, frequency=100.0, density=1000.0, viscosity=1e-3)
    >>> round(c.added_mass_per_length / (1000.0 * 3.141592653589793 * 0.02**2), 3)
    1.014
    """
    _check_positive("radius", radius, "m")
    _check_positive("frequency", frequency, "rad/s")
    fluid = FluidProperties(density=density, viscosity=viscosity, outer_radius=outer_radius)
    s = radius * math.sqrt(frequency / fluid.kinematic_viscosity)
    if not s <= MAX_STOKES_PARAMETER:
        raise ValueError(
            f"radius, frequency, density and viscosity give a Stokes parameter s = a sqrt(omega / nu) = {s!r} [-], "
            f"above {MAX_STOKES_PARAMETER:g}: the viscous boundary layer a / s would be thinner than a molecule"
        )
    if outer_radius is None:
        h = stokes_h(s)
        length = 2.0 * radius
    else:
        if outer_radius <= radius:
            raise ValueError(f"outer_radius must be > radius = {radius} [m], got {outer_radius!r}")
        h = annulus_h(s, outer_radius / radius)
        length = outer_radius - radius
    speed = frequency * radius if velocity is None else velocity
    if not (math.isfinite(speed) and speed >= 0.0):
        raise ValueError(f"velocity must be finite and >= 0 [m/s], got {velocity!r}")
    reynolds = density * speed * length / viscosity
    area = math.pi * radius**2
    return FluidCoefficients(
        added_mass_per_length=density * area * h.real,
        damping_per_length=density * area * frequency * (-h.imag),
        h=h,
        stokes_parameter=s,
        stokes_number=s * s,
        reynolds=reynolds,
        laminar=reynolds < LAMINAR_REYNOLDS_LIMIT,
        radius=radius,
        frequency=frequency,
        density=density,
        viscosity=viscosity,
        outer_radius=outer_radius,
    )
