r"""Response-dependent crack closure: the open part of the crack front from the sign of ``K_I``.

Under crack-frame bending moments ``P4`` (about xi) and ``P5`` (about eta, opening), the mode-I stress
intensity factor at the tip of the strip at ``x = R sin(theta)`` is (physics reference section 1d; Jun et al.
1992; Darpe, Gupta & Chawla 2004)

.. math:: K_I(x) \propto \left[P_5 \cos\theta\, F_2(\lambda) + P_4 \sin\theta\, F_1(\lambda)\right]\sqrt{\alpha},

``lambda = alpha(x)/H(x)``. The strip is open where ``K_I > 0``; the crack closure line(s) are the roots. The
compliance is the strip integral over the open part only, so a closed strip transmits all loads (shear and
torsion included: frictionless-but-bonded lips, the simplest assumption that makes the fully closed crack
the intact shaft).

Numerics. For each depth a table is built once (cached): on a uniform grid of front angles the cumulative
strip integrals ``C_k(theta)`` (Gauss-Legendre per interval) and their integrands; a partial integral is
then ``C_k(theta_hi) - C_k(theta_lo)`` with cubic Hermite interpolation between grid nodes (error
``O(h^4)``, below 1e-8 relative with 128 intervals). Roots of ``K_I`` are bracketed on the grid and refined
by a few Illinois (regula falsi) steps on the exact expression.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache
from typing import Final

import numpy as np
import numpy.typing as npt

from rotorlab.cracks.compliance import (
    _gauss_integrals,
    dimensionless_compliance,
    front_half_width,
    scale_compliance,
    theta_integrand,
    tpi_f1,
    tpi_f2,
    validate_depth_ratio,
)

FloatArray = npt.NDArray[np.float64]

__all__ = ["FrontTable", "front_table", "open_front_intervals", "partial_strip_integrals", "partial_compliance"]

#: Intervals of the front-angle grid.
N_FRONT_INTERVALS: Final[int] = 128
_ILLINOIS_STEPS: Final[int] = 30


@dataclass(frozen=True, slots=True)
class FrontTable:
    """Per-depth table along the crack front (see the module docstring).

    Attributes
    ----------
    depth_ratio : float
        Crack depth ``a/D`` [-].
    theta : numpy.ndarray, shape (n + 1,)
        Front angles, ``x/R = sin(theta)`` [rad].
    cumulative : numpy.ndarray, shape (13, n + 1)
        ``C_k(theta)``: the 12 strip integrals from the left end, then the crack area ``int alpha dx / R^2``.
    rate : numpy.ndarray, shape (13, n + 1)
        ``dC_k/dtheta`` [-/rad].
    s4, s5 : numpy.ndarray, shape (n + 1,)
        ``sin(theta) F1(lambda)`` and ``cos(theta) F2(lambda)`` at the strip tips [-].
    hermite : numpy.ndarray, shape (n, 4, 13)
        Cubic Hermite polynomial of ``C_k`` on each interval, in powers of the local coordinate ``t in [0, 1]``.
    """

    depth_ratio: float
    theta: FloatArray
    cumulative: FloatArray
    rate: FloatArray
    s4: FloatArray
    s5: FloatArray
    hermite: FloatArray


def _lambda_tip(abar: float, theta: FloatArray) -> FloatArray:
    cth = np.cos(theta)
    out: FloatArray = np.maximum(cth - (1.0 - abar), 0.0) / (2.0 * cth)
    return out


@cache
def front_table(depth_ratio: float) -> FrontTable:
    """Build (once per depth) the front table of the crack of depth ``a/D`` [-], ``0 < a/D <= 0.5``."""
    d = validate_depth_ratio(depth_ratio)
    if d == 0.0:
        raise ValueError("front_table needs depth_ratio (a/D) > 0 [-]")
    abar = 2.0 * d
    tb = math.asin(front_half_width(d))
    theta = np.linspace(-tb, tb, N_FRONT_INTERVALS + 1)
    pieces = [_gauss_integrals(abar, float(lo), float(hi)) for lo, hi in zip(theta[:-1], theta[1:], strict=True)]
    area_rate = np.maximum(np.cos(theta) - (1.0 - abar), 0.0) * np.cos(theta)
    area_pieces = [_area(abar, float(lo), float(hi)) for lo, hi in zip(theta[:-1], theta[1:], strict=True)]
    cumulative = np.zeros((13, theta.size))
    cumulative[:12, 1:] = np.cumsum(np.array(pieces).T, axis=1)
    cumulative[12, 1:] = np.cumsum(area_pieces)
    rate = np.vstack([theta_integrand(abar, theta), area_rate])
    lam = _lambda_tip(abar, theta)
    h = np.diff(theta)[:, None]
    c0, c1 = cumulative[:, :-1].T, cumulative[:, 1:].T
    r0, r1 = rate[:, :-1].T * h, rate[:, 1:].T * h
    hermite = np.stack([c0, r0, -3 * c0 - 2 * r0 + 3 * c1 - r1, 2 * c0 + r0 - 2 * c1 + r1], axis=1)
    for arr in (theta, cumulative, rate, hermite):
        arr.setflags(write=False)
    return FrontTable(
        depth_ratio=d,
        theta=theta,
        cumulative=cumulative,
        rate=rate,
        s4=np.sin(theta) * tpi_f1(lam),
        s5=np.cos(theta) * tpi_f2(lam),
        hermite=hermite,
    )


def _area(abar: float, lo: float, hi: float) -> float:
    """``int (cos t - (1 - abar)) cos t dt`` over ``[lo, hi]`` (crack area element, closed form) [-]."""

    def anti(t: float) -> float:
        return 0.5 * (t + 0.5 * math.sin(2.0 * t)) - (1.0 - abar) * math.sin(t)

    return anti(hi) - anti(lo)


def _g(abar: float, theta: float, p4: float, p5: float) -> float:
    """``P5 cos(theta) F2 + P4 sin(theta) F1`` at the strip tip (sign of ``K_I``); scalar math for speed."""
    c = math.cos(theta)
    lam = max(c - (1.0 - abar), 0.0) / (2.0 * c)
    half = 0.5 * math.pi * lam
    root = math.sqrt(math.tan(half) / half) if half > 0.0 else 1.0
    f1 = root * (0.752 + 2.02 * lam + 0.37 * (1.0 - math.sin(half)) ** 3) / math.cos(half)
    f2 = root * (0.923 + 0.199 * (1.0 - math.sin(half)) ** 4) / math.cos(half)
    return p5 * c * f2 + p4 * math.sin(theta) * f1


def _root(abar: float, a: float, b: float, ga: float, gb: float, p4: float, p5: float) -> float:
    """Illinois regula falsi for ``g = 0`` on ``[a, b]`` with ``g(a) g(b) < 0``."""
    side = 0
    for _ in range(_ILLINOIS_STEPS):
        if gb == ga:  # both ends' values underflowed to one subnormal (|P5| ~ 1e-324): no secant, take the middle
            return 0.5 * (a + b)
        c = (a * gb - b * ga) / (gb - ga)
        gc = _g(abar, c, p4, p5)
        if gc == 0.0 or abs(b - a) < 1e-13:
            return c
        if gc * gb < 0.0:
            a, ga = b, gb
            b, gb = c, gc
            side = 0
        else:
            b, gb = c, gc
            if side == 1:
                ga *= 0.5
            side = 1
    return 0.5 * (a + b) if abs(gb) > abs(ga) else b


def open_front_intervals(table: FrontTable, p4: float, p5: float) -> list[tuple[float, float]]:
    """Front-angle intervals [rad] where ``K_I > 0`` under the crack-frame moments ``P4, P5`` [N m].

    Zero moments give no open interval (an unloaded crack is taken as closed).
    """
    g = p5 * table.s5 + p4 * table.s4
    pos = g > 0.0
    if not pos.any():
        return []
    if pos.all():
        return [(float(table.theta[0]), float(table.theta[-1]))]
    abar = 2.0 * table.depth_ratio
    edges = [float(table.theta[0])] if pos[0] else []
    for i in np.flatnonzero(pos[1:] != pos[:-1]):
        a, b = float(table.theta[i]), float(table.theta[i + 1])
        edges.append(_root(abar, a, b, float(g[i]), float(g[i + 1]), p4, p5))
    if pos[-1]:
        edges.append(float(table.theta[-1]))
    return list(zip(edges[::2], edges[1::2], strict=True))


def _cumulative_at(table: FrontTable, theta: FloatArray) -> FloatArray:
    """Cubic Hermite interpolation of ``C_k`` (13,) at each of the angles ``theta`` (m,) -> (m, 13) [-]."""
    th = table.theta
    idx = np.clip(np.searchsorted(th, theta) - 1, 0, th.size - 2)
    t = ((theta - th[idx]) / (th[idx + 1] - th[idx]))[:, None]
    p = table.hermite[idx]
    out: FloatArray = p[:, 0] + t * (p[:, 1] + t * (p[:, 2] + t * p[:, 3]))
    return out


def partial_strip_integrals(depth_ratio: float, p4: float, p5: float) -> tuple[FloatArray, float]:
    """Strip integrals over the open part of the crack, and the open fraction of the crack area.

    Parameters
    ----------
    depth_ratio : float
        Crack depth ``a/D`` [-], ``0 <= a/D <= 0.5``.
    p4, p5 : float
        Crack-frame bending moments about xi and about eta (positive ``P5`` opens the crack) [N m]; only
        their ratio and signs matter.

    Returns
    -------
    integrals : numpy.ndarray, shape (12,)
        As :func:`rotorlab.cracks.compliance.strip_integrals`, over the open part [-].
    open_fraction : float
        Open area over crack area [-].
    """
    d = validate_depth_ratio(depth_ratio)
    if d == 0.0:
        return np.zeros(12), 0.0
    table = front_table(d)
    intervals = open_front_intervals(table, p4, p5)
    if not intervals:
        return np.zeros(12), 0.0
    if intervals == [(float(table.theta[0]), float(table.theta[-1]))]:
        total = np.array(table.cumulative[:, -1])
    else:
        ends = _cumulative_at(table, np.array(intervals).ravel())
        total = (ends[1::2] - ends[0::2]).sum(axis=0)
    return total[:12], float(total[12] / table.cumulative[12, -1])


def partial_compliance(
    depth_ratio: float, radius: float, youngs_modulus: float, poisson_ratio: float, p4: float, p5: float
) -> FloatArray:
    """Crack-frame 6x6 compliance of the open part under the moments ``P4, P5`` [SI].

    Parameters
    ----------
    depth_ratio : float
        Crack depth ``a/D`` [-], ``0 <= a/D <= 0.5``.
    radius : float
        Shaft radius [m].
    youngs_modulus : float
        Young's modulus [Pa].
    poisson_ratio : float
        Poisson ratio [-].
    p4, p5 : float
        Crack-frame bending moments [N m] (see :func:`partial_strip_integrals`).
    """
    integrals, _ = partial_strip_integrals(depth_ratio, p4, p5)
    return scale_compliance(dimensionless_compliance(integrals, poisson_ratio), radius, youngs_modulus)
