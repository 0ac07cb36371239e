"""Local flexibility of an open transverse surface crack in a solid circular shaft (strip method).

The crack is straight-fronted, of depth ``a`` measured from the surface, in a shaft of radius ``R``
(``depth_ratio = a/D``, ``D = 2R``). Following Papadopoulos & Dimarogonas (paper 000, section 2) the crack is
cut into strips parallel to the shaft's symmetry axis ``xi``: the strip at ``x`` (coordinate along the crack
edge, ``|x| <= b``) has height ``H = 2 sqrt(R^2 - x^2)`` and local crack depth
``alpha(x) = sqrt(R^2 - x^2) - (R - a)``. Each strip is treated as a single-edge-notched strip with the
Tada-Paris-Irwin functions ``F1`` (tension), ``F2`` (bending), ``FII`` and ``FIII``; the strain energy
release rate integrated over the crack area gives, by Castigliano, the 6x6 compliance (loads P1 axial,
P2 shear along xi, P3 shear along eta, P4 moment about xi, P5 moment about eta, P6 torque).

Numerics
--------
With ``x = R sin(theta)`` and ``alpha = H lambda`` every integrand is analytic on the closed integration
domain, so tensor Gauss-Legendre quadrature converges exponentially (:func:`strip_integrals`); the
independent adaptive reference is :func:`strip_integrals_quad` (scipy ``dblquad`` in the original variables).
For the fast path, :func:`open_crack_compliance` evaluates a Chebyshev interpolant of
``I_k(a/R) / (a/R)^(5/2)``, which is analytic in the depth (the factor ``(a/R)^(5/2)`` is the exact
small-depth behaviour: ``b ~ sqrt(a)``, ``alpha ~ a``). The interpolant is built lazily, once per process,
from the Gauss integrator (a few milliseconds); no binary table is shipped, so it cannot drift from the
integrator and needs no package data.

Depth limit
-----------
The relative strip depth is ``lambda(x) = alpha/H``. For ``a <= R`` (``a/D <= 0.5``) it is largest at the
centre strip, ``lambda <= a/D <= 0.5``, far from the poles of ``F1, F2`` (``1/cos(pi lambda/2)``) and of
``FII, FIII`` (``1/sqrt(1 - lambda)``) at ``lambda = 1``. For ``a > R`` the strips at the ends of the crack
front are cut almost through: ``lambda -> 1`` there, ``F1, F2 ~ (1 - lambda)^(-3/2)`` and the mode-I
integrals (c11, c15, c44, c55) **diverge** (the strip energy grows like ``1/ligament^2`` and the ligament
vanishes linearly at the front ends). The values the paper plots up to a/D = 0.8 therefore come from
under-resolved quadrature of a divergent integral. This module refuses ``a/D > 0.5``
(:data:`MAX_DEPTH_RATIO`) rather than return a number that depends on the quadrature.

References
----------
C.A. Papadopoulos, A.D. Dimarogonas, "Coupled longitudinal and bending vibrations of a rotating shaft with
an open crack", J. Sound Vib. 117(1) (1987) 81-93, section 2, equations (2.1)-(2.6).
H. Tada, P.C. Paris, G.R. Irwin, The Stress Analysis of Cracks Handbook (1973).
"""

from __future__ import annotations

import bisect
import itertools
import math
from functools import cache
from typing import Final

import numpy as np
import numpy.typing as npt
from numpy.polynomial import chebyshev, legendre
from scipy import integrate

FloatArray = npt.NDArray[np.float64]

#: Largest crack depth ratio a/D for which the strip-method compliance exists (see the module docstring).
MAX_DEPTH_RATIO: Final[float] = 0.5

#: Names of the dimensionless strip integrals, in the order returned by :func:`strip_integrals`.
STRIP_INTEGRAL_NAMES: Final[tuple[str, ...]] = (
    "I11",  # (2/pi)  int int            abar F1^2
    "I14",  # (8/pi)  int int xbar       abar F1^2        (odd in x: zero for the whole crack)
    "I15",  # (8/pi)  int int sqrt(1-x2) abar F1 F2
    "I44",  # (32/pi) int int xbar^2     abar F1^2
    "I45",  # (32/pi) int int xbar sqrt  abar F1 F2       (odd in x)
    "I55",  # (32/pi) int int (1-x2)     abar F2^2
    "J22",  # (2/pi)  int int            abar FII^2
    "J26",  # (4/pi)  int int xbar       abar FII^2       (odd in x)
    "J66a",  # (8/pi) int int xbar^2     abar FII^2
    "J33",  # (2/pi)  int int            abar FIII^2
    "J36",  # (4/pi)  int int sqrt(1-x2) abar FIII^2
    "J66b",  # (8/pi) int int (1-x2)     abar FIII^2
)
#: Indices of the integrals whose integrand is odd in x (exactly zero over the whole symmetric crack).
ODD_INTEGRALS: Final[tuple[int, ...]] = (1, 4, 7)
_EVEN: Final[tuple[int, ...]] = tuple(k for k in range(12) if k not in ODD_INTEGRALS)

# (prefactor, power of xbar, power of sqrt(1 - xbar^2), kernel) for each integral; kernels:
# 0 F1^2, 1 F1 F2, 2 F2^2, 3 FII^2, 4 FIII^2.
_SPEC: Final[tuple[tuple[float, int, int, int], ...]] = (
    (2 / math.pi, 0, 0, 0),
    (8 / math.pi, 1, 0, 0),
    (8 / math.pi, 0, 1, 1),
    (32 / math.pi, 2, 0, 0),
    (32 / math.pi, 1, 1, 1),
    (32 / math.pi, 0, 2, 2),
    (2 / math.pi, 0, 0, 3),
    (4 / math.pi, 1, 0, 3),
    (8 / math.pi, 2, 0, 3),
    (2 / math.pi, 0, 0, 4),
    (4 / math.pi, 0, 1, 4),
    (8 / math.pi, 0, 2, 4),
)

#: Gauss-Legendre orders (outer along the front, inner along the strip). 40 x 24 converges the integrals to
#: ~1e-15 relative for a/D <= 0.5 (checked against scipy dblquad in tests/unit/test_crack_compliance.py).
_N_OUTER: Final[int] = 40
_N_INNER: Final[int] = 24
#: Chebyshev degree per panel of the depth interpolant (see ``_PANELS``).
_CHEB_DEGREE: Final[int] = 20


def _tan_ratio(lam: FloatArray) -> FloatArray:
    """``tan(l)/l`` with ``l = pi lambda / 2`` and its limit 1 at ``lambda = 0`` [-]."""
    half = 0.5 * np.pi * lam
    safe = np.where(half == 0.0, 1.0, half)
    ratio: FloatArray = np.where(half == 0.0, 1.0, np.tan(safe) / safe)
    return ratio


def tpi_f1(lam: npt.ArrayLike) -> FloatArray:
    """Tada-Paris-Irwin tension function ``F1(lambda)`` of a single-edge-notched strip [-].

    Parameters
    ----------
    lam : array_like
        Relative crack depth ``alpha/H`` of the strip [-], ``0 <= lambda < 1``.

    References
    ----------
    Paper 000, equation (2.5).
    """
    x = np.asarray(lam, dtype=np.float64)
    half = 0.5 * np.pi * x
    out: FloatArray = np.sqrt(_tan_ratio(x)) * (0.752 + 2.02 * x + 0.37 * (1.0 - np.sin(half)) ** 3) / np.cos(half)
    return out


def tpi_f2(lam: npt.ArrayLike) -> FloatArray:
    """Tada-Paris-Irwin bending function ``F2(lambda)`` [-] (paper 000, equation (2.5))."""
    x = np.asarray(lam, dtype=np.float64)
    half = 0.5 * np.pi * x
    out: FloatArray = np.sqrt(_tan_ratio(x)) * (0.923 + 0.199 * (1.0 - np.sin(half)) ** 4) / np.cos(half)
    return out


def tpi_f_ii(lam: npt.ArrayLike) -> FloatArray:
    """Tada-Paris-Irwin mode-II function ``FII(lambda)`` [-] (paper 000, equation (2.5))."""
    x = np.asarray(lam, dtype=np.float64)
    out: FloatArray = (1.122 - 0.561 * x + 0.085 * x**2 + 0.180 * x**3) / np.sqrt(1.0 - x)
    return out


def tpi_f_iii(lam: npt.ArrayLike) -> FloatArray:
    """Tada-Paris-Irwin mode-III function ``FIII(lambda)`` [-] (paper 000, equation (2.5))."""
    out: FloatArray = np.sqrt(_tan_ratio(np.asarray(lam, dtype=np.float64)))
    return out


def _kernels(lam: FloatArray) -> FloatArray:
    """The five squared/product SIF kernels at ``lam``, stacked on a new leading axis [-]."""
    f1, f2 = tpi_f1(lam), tpi_f2(lam)
    return np.stack([f1 * f1, f1 * f2, f2 * f2, tpi_f_ii(lam) ** 2, tpi_f_iii(lam) ** 2])


def validate_depth_ratio(depth_ratio: float, max_depth_ratio: float = MAX_DEPTH_RATIO) -> float:
    """Return ``depth_ratio`` as float, or raise ValueError if it is not finite in ``[0, max]`` [-]."""
    value = float(depth_ratio)
    if not (math.isfinite(value) and 0.0 <= value <= max_depth_ratio):
        why = " (the strip-method mode-I integrals diverge beyond it)" if max_depth_ratio == 0.5 else ""
        raise ValueError(f"depth_ratio (a/D) must be in [0, {max_depth_ratio}] [-]{why}, got {depth_ratio!r}")
    return value


def front_half_width(depth_ratio: float) -> float:
    """Half width of the crack front ``b/R = sqrt(1 - (1 - a/R)^2)`` [-] for ``a/D <= 0.5``."""
    abar = 2.0 * depth_ratio
    return math.sqrt(max(0.0, 1.0 - (1.0 - abar) ** 2))


def strip_integrals(depth_ratio: float, x_lo: float | None = None, x_hi: float | None = None) -> FloatArray:
    """Dimensionless strip integrals of the open crack by Gauss-Legendre quadrature [-].

    Parameters
    ----------
    depth_ratio : float
        Crack depth ``a/D`` [-], ``0 <= a/D <= 0.5``.
    x_lo, x_hi : float, optional
        Part of the crack front to integrate over, as ``x/R`` [-] (default: the whole front ``[-b/R, b/R]``).
        Values outside the front are clipped to it (a range outside the crack integrates to zero).

    Returns
    -------
    numpy.ndarray
        Shape (12,), ordered as :data:`STRIP_INTEGRAL_NAMES`. For the whole front the odd integrals are set to
        exactly 0 (their integrands are odd in ``x``).

    References
    ----------
    Paper 000, equation (2.6); physics reference section 2 for the normalisation.
    """
    d = validate_depth_ratio(depth_ratio)
    bbar = front_half_width(d)
    whole = x_lo is None and x_hi is None
    lo = -bbar if x_lo is None else min(max(x_lo, -bbar), bbar)
    hi = bbar if x_hi is None else min(max(x_hi, -bbar), bbar)
    out = np.zeros(12)
    if d == 0.0 or hi <= lo:
        return out
    out[:] = _gauss_integrals(2.0 * d, math.asin(lo), math.asin(hi))
    if whole:
        out[list(ODD_INTEGRALS)] = 0.0
    return out


def _gauss_integrals(abar: float, theta_lo: float, theta_hi: float) -> FloatArray:
    """Tensor Gauss-Legendre evaluation of the 12 integrals over ``theta in [lo, hi]`` [-]."""
    t_out, w_out = _nodes(_N_OUTER)
    half = 0.5 * (theta_hi - theta_lo)
    theta = theta_lo + half * (t_out + 1.0)
    out: FloatArray = theta_integrand(abar, theta) @ (w_out * half)
    return out


def theta_integrand(abar: float, theta: FloatArray) -> FloatArray:
    """Integrands ``dI_k/dtheta`` (12, n) of the strip integrals at front angles ``x/R = sin(theta)`` [-].

    The inner integral along the strip, ``int_0^alpha abar' F^2 dabar' = H^2 int_0^Lambda lam F(lam)^2 dlam``
    (``H = 2 cos(theta)``, ``Lambda = alpha/H``), is done with Gauss-Legendre of order ``_N_INNER``.

    Parameters
    ----------
    abar : float
        Crack depth over radius ``a/R`` [-], ``0 < a/R <= 1``.
    theta : numpy.ndarray
        Front angles [rad] inside ``[-acos(1 - a/R), acos(1 - a/R)]``.
    """
    t_in, w_in = _nodes(_N_INNER)
    xbar, cth = np.sin(theta), np.cos(theta)
    lam_max = np.maximum(cth - (1.0 - abar), 0.0) / (2.0 * cth)
    lam = 0.5 * lam_max[:, None] * (t_in[None, :] + 1.0)
    inner = np.einsum("kij,j->ki", _kernels(lam) * lam, w_in) * (0.5 * lam_max) * (4.0 * cth * cth) * cth
    out = np.empty((12, theta.size))
    for k, (pref, px, pc, kern) in enumerate(_SPEC):
        out[k] = pref * xbar**px * cth**pc * inner[kern]
    return out


@cache
def _nodes(n: int) -> tuple[FloatArray, FloatArray]:
    nodes, weights = legendre.leggauss(n)
    return np.asarray(nodes, dtype=np.float64), np.asarray(weights, dtype=np.float64)


def strip_integrals_quad(depth_ratio: float, *, rtol: float = 1e-10) -> FloatArray:
    """Reference strip integrals of the whole crack by adaptive ``scipy.integrate.dblquad`` [-].

    Independent of :func:`strip_integrals`: integrates in the original variables ``(x/R, alpha/R)``.
    Slow (about a second); for tests. Odd integrals are computed (not set), so they check the symmetry.

    Parameters
    ----------
    depth_ratio : float
        Crack depth ``a/D`` [-], ``0 <= a/D <= 0.5``.
    rtol : float
        Relative tolerance passed to dblquad [-].
    """
    d = validate_depth_ratio(depth_ratio)
    abar, bbar = 2.0 * d, front_half_width(d)
    out = np.zeros(12)
    if d == 0.0:
        return out
    for k, (pref, px, pc, kern) in enumerate(_SPEC):

        def integrand(a: float, x: float, px: int = px, pc: int = pc, kern: int = kern) -> float:
            c = math.sqrt(1.0 - x * x)
            return float(x**px * c**pc * a * _kernels(np.array(a / (2.0 * c)))[kern])

        val, _ = integrate.dblquad(
            integrand,
            -bbar,
            bbar,
            0.0,
            lambda x: math.sqrt(1.0 - x * x) - (1.0 - abar),
            epsabs=1e-14,  # the odd integrals are ~0: an absolute floor keeps quadpack from warning
            epsrel=rtol,
        )
        out[k] = pref * val
    return out


def shear_coefficient(poisson_ratio: float) -> float:
    """Shape coefficient ``k = 6(1 + nu)/(7 + 6 nu)`` of the circular section [-] (paper 000, eq. (2.5))."""
    return 6.0 * (1.0 + poisson_ratio) / (7.0 + 6.0 * poisson_ratio)


def dimensionless_compliance(integrals: FloatArray, poisson_ratio: float) -> FloatArray:
    """Dimensionless 6x6 compliance ``Cbar`` from the strip integrals [-].

    The dimensional compliance is ``C = S Cbar S / (E R)`` with ``S = diag(1, 1, 1, 1/R, 1/R, 1/R)``
    (forces in N, moments in N m, displacements in m, rotations in rad).

    Parameters
    ----------
    integrals : numpy.ndarray
        Shape (12,), as returned by :func:`strip_integrals` [-].
    poisson_ratio : float
        Poisson ratio ``nu`` [-].
    """
    nu = poisson_ratio
    s, k = 1.0 - nu * nu, shear_coefficient(nu)
    i = integrals
    c = np.zeros((6, 6))
    c[0, 0] = s * i[0]
    c[0, 3] = c[3, 0] = s * i[1]
    c[0, 4] = c[4, 0] = s * i[2]
    c[3, 3] = s * i[3]
    c[3, 4] = c[4, 3] = s * i[4]
    c[4, 4] = s * i[5]
    c[1, 1] = k * k * s * i[6]
    # torsion shears the strip at x along -xi (tau_xi = -2 P6 x / (pi R^4)): c26 = -k (1-nu^2) J26 / (E R^2)
    c[1, 5] = c[5, 1] = -k * s * i[7]
    c[2, 2] = k * k * (1.0 + nu) * i[9]
    c[2, 5] = c[5, 2] = k * (1.0 + nu) * i[10]
    c[5, 5] = s * i[8] + (1.0 + nu) * i[11]
    return c


def compliance_integrals(depth_ratio: float, poisson_ratio: float) -> FloatArray:
    """Dimensionless 6x6 open-crack compliance from the exact (Gauss) integrator [-].

    ``C = S Cbar S / (E R)``, ``S = diag(1, 1, 1, 1/R, 1/R, 1/R)``; see :func:`dimensionless_compliance`.

    Parameters
    ----------
    depth_ratio : float
        Crack depth ``a/D`` [-], ``0 <= a/D <= 0.5``.
    poisson_ratio : float
        Poisson ratio [-], ``-1 < nu < 0.5``.
    """
    _check_poisson(poisson_ratio)
    return dimensionless_compliance(strip_integrals(depth_ratio), poisson_ratio)


def _check_poisson(poisson_ratio: float) -> None:
    if not (math.isfinite(poisson_ratio) and -1.0 < poisson_ratio < 0.5):
        raise ValueError(f"poisson_ratio must be in (-1, 0.5) [-], got {poisson_ratio!r}")


#: Panels of the piecewise Chebyshev interpolant in a/D. ``I_k/(a/R)^(5/2)`` is analytic at a/D = 0 but has
#: a weak singularity at a/D = 0.5 (the front ends reach the shaft's horizontal diameter, where the strip
#: height vanishes), so the panels are graded geometrically towards 0.5.
_PANELS: Final[tuple[float, ...]] = (0.0, 0.25, 0.4, 0.46, 0.485, 0.495, 0.499, 0.4999, 0.5)


@cache
def _chebyshev_table() -> FloatArray:
    """Chebyshev coefficients, shape (panels, degree+1, 9), of ``I_k / (a/R)^(5/2)`` [-]."""
    nodes = chebyshev.chebpts1(_CHEB_DEGREE + 1)
    panels = []
    for lo, hi in itertools.pairwise(_PANELS):
        depths = lo + 0.5 * (hi - lo) * (nodes + 1.0)  # first-kind nodes never hit a/D = 0
        values = np.array([strip_integrals(d)[list(_EVEN)] / (2.0 * d) ** 2.5 for d in depths])
        panels.append(chebyshev.chebfit(nodes, values, _CHEB_DEGREE))
    return np.ascontiguousarray(np.array(panels))


_DEGREES: Final[FloatArray] = np.arange(_CHEB_DEGREE + 1, dtype=np.float64)
_EVEN_INDEX: Final[npt.NDArray[np.intp]] = np.array(_EVEN, dtype=np.intp)


def tabulated_strip_integrals(depth_ratio: float) -> FloatArray:
    """Whole-crack strip integrals from the piecewise Chebyshev interpolant (fast path) [-].

    Parameters
    ----------
    depth_ratio : float
        Crack depth ``a/D`` [-], ``0 <= a/D <= 0.5``.

    Returns
    -------
    numpy.ndarray
        Shape (12,), as :func:`strip_integrals` (odd integrals exactly 0).
    """
    d = validate_depth_ratio(depth_ratio)
    out = np.zeros(12)
    if d == 0.0:
        return out
    p = min(bisect.bisect_right(_PANELS, d) - 1, len(_PANELS) - 2)
    lo, hi = _PANELS[p], _PANELS[p + 1]
    t = min(1.0, max(-1.0, (2.0 * d - lo - hi) / (hi - lo)))
    basis = np.cos(_DEGREES * math.acos(t))  # T_n(t)
    out[_EVEN_INDEX] = (basis @ _chebyshev_table()[p]) * (2.0 * d) ** 2.5
    return out


def open_crack_compliance(depth_ratio: float, radius: float, youngs_modulus: float, poisson_ratio: float) -> FloatArray:
    """Local 6x6 compliance of an open straight-fronted transverse crack in a circular shaft.

    Parameters
    ----------
    depth_ratio : float
        Crack depth ``a/D`` [-], ``0 <= a/D <= 0.5`` (:data:`MAX_DEPTH_RATIO`; beyond it the strip
        integrals diverge, see the module docstring).
    radius : float
        Shaft radius ``R`` [m], > 0.
    youngs_modulus : float
        Young's modulus ``E`` [Pa], > 0.
    poisson_ratio : float
        Poisson ratio ``nu`` [-], ``-1 < nu < 0.5``.

    Returns
    -------
    numpy.ndarray
        Shape (6, 6), symmetric, in SI units ([m/N], [1/N], [rad/(N m)]), load order P1 axial force, P2 shear
        along xi (mode II), P3 shear along eta (mode III), P4 moment about xi, P5 moment about eta (opens the
        crack), P6 torque. Non-zero entries: c11, c15, c22, c33, c36, c44, c55, c66;
        ``c14 = c45 = c26 = 0`` exactly by symmetry, and ``a/D = 0`` gives the exact zero matrix.

    References
    ----------
    Paper 000, section 2, equations (2.1)-(2.6).

    Examples
    --------
    >>> c = open_crack_compliance(0.25, 0.01, 2.06e11, 0.3)
    >>> bool(c[0, 3] == 0.0 and c[3, 4] == 0.0 and c[1, 5] == 0.0)
    True
    """
    if not (math.isfinite(radius) and radius > 0.0):
        raise ValueError(f"radius must be finite and > 0 [m], got {radius!r}")
    if not (math.isfinite(youngs_modulus) and youngs_modulus > 0.0):
        raise ValueError(f"youngs_modulus must be finite and > 0 [Pa], got {youngs_modulus!r}")
    _check_poisson(poisson_ratio)
    cbar = dimensionless_compliance(tabulated_strip_integrals(depth_ratio), poisson_ratio)
    return scale_compliance(cbar, radius, youngs_modulus)


def scale_compliance(cbar: FloatArray, radius: float, youngs_modulus: float) -> FloatArray:
    """Dimensional compliance ``C = S Cbar S / (E R)``, ``S = diag(1, 1, 1, 1/R, 1/R, 1/R)`` [SI]."""
    s = np.array([1.0, 1.0, 1.0, 1.0 / radius, 1.0 / radius, 1.0 / radius])
    out: FloatArray = cbar * np.outer(s, s) / (youngs_modulus * radius)
    return out
