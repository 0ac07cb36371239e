r"""Cross-section of a shaft with a straight-fronted transverse crack: area and area moments.

Geometry (physics reference section 1c; Al-Shudeifat & Butcher 2011): shaft radius ``R``, crack depth ``h``,
``mu = h/R`` in ``[0, 2)``. The crack occupies the circular segment beyond the chord at distance
``d = R (1 - mu)`` from the centre, on the ``+xi`` side. :func:`cracked_section` gives the closed forms of the
fully open crack (the uncracked, load-bearing part of the section). :func:`region_moments` integrates
exactly (Green's theorem on arcs and chords) over the disc cut by half-planes; it is used for the partly open
crack of the weight-dominated breathing model and is independent of the closed forms.

References
----------
M.A. Al-Shudeifat, E.A. Butcher, "New breathing functions for the transverse breathing crack of the cracked
rotor system: approach for critical and subcritical harmonic analysis", J. Sound Vib. 330 (2011) 526-544.
A. Mehralian, R.D. Firouz-Abadi, M. Yousefi (paper 001), equations (4)-(7).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

__all__ = ["CrackedSection", "SectionMoments", "cracked_section", "region_moments"]


@dataclass(frozen=True, slots=True, kw_only=True)
class CrackedSection:
    """Load-bearing part of a circular section with a fully open straight-fronted crack.

    Attributes
    ----------
    radius : float
        Shaft radius ``R`` [m].
    depth_ratio_h_over_r : float
        Crack depth over radius ``mu = h/R`` [-].
    area : float
        Area of the uncracked part ``A1`` [m^2].
    centroid_offset : float
        Distance ``e`` of its centroid from the shaft centre, away from the crack (along ``-xi``) [m].
    second_moment_parallel : float
        Centroidal area moment about the axis parallel to the crack edge, ``I_xbar`` [m^4] (the weak axis;
        it resists deflection normal to the edge).
    second_moment_normal : float
        Area moment about the symmetry axis normal to the crack edge, ``I_y`` [m^4].
    intact_second_moment : float
        ``pi R^4 / 4`` [m^4].
    """

    radius: float
    depth_ratio_h_over_r: float
    area: float
    centroid_offset: float
    second_moment_parallel: float
    second_moment_normal: float
    intact_second_moment: float

    @property
    def polar_moment(self) -> float:
        """Centroidal polar moment ``I_xbar + I_y`` [m^4]."""
        return self.second_moment_parallel + self.second_moment_normal


def cracked_section(depth_ratio_h_over_R: float, radius: float) -> CrackedSection:  # noqa: N803
    """Closed-form section properties of the fully open crack, ``0 <= h/R < 2``.

    Parameters
    ----------
    depth_ratio_h_over_R : float
        Crack depth over shaft **radius** ``mu = h/R`` [-] (note: ``h/R = 2 a/D``), ``0 <= mu < 2``.
    radius : float
        Shaft radius ``R`` [m], > 0.

    Returns
    -------
    CrackedSection
        ``A1 = R^2 [(1-mu) g + pi/2 + asin(1-mu)]``, ``e = 2 R^3 g^3 / (3 A1)``,
        ``I_x = R^4/4 [(1-mu)(2mu^2 - 4mu + 1) g + asin(1-mu)] + pi R^4/8``, ``I_xbar = I_x - A1 e^2``,
        ``I_y = R^4/12 [(1-mu)(3 + 4mu - 2mu^2) g + 3 asin(1-mu)] + pi R^4/8``, ``g = sqrt(2mu - mu^2)``.
        ``mu = 0`` is the intact circle and ``mu = 1`` the half disc, exactly.

    References
    ----------
    Physics reference section 1c (derived there and checked against 2-D quadrature); paper 001 eqs. (4)-(7).
    """
    mu = float(depth_ratio_h_over_R)
    if not (math.isfinite(mu) and 0.0 <= mu < 2.0):
        raise ValueError(f"depth_ratio_h_over_R (h/R) must be in [0, 2) [-], got {depth_ratio_h_over_R!r}")
    if not (math.isfinite(radius) and radius > 0.0):
        raise ValueError(f"radius must be finite and > 0 [m], got {radius!r}")
    r2, r4 = radius**2, radius**4
    intact = math.pi * r4 / 4.0
    if mu == 0.0:
        return CrackedSection(
            radius=radius,
            depth_ratio_h_over_r=0.0,
            area=math.pi * r2,
            centroid_offset=0.0,
            second_moment_parallel=intact,
            second_moment_normal=intact,
            intact_second_moment=intact,
        )
    g = math.sqrt(2.0 * mu - mu * mu)
    # asin(1 - mu) = pi/2 - 2 asin(sqrt(mu/2)): well conditioned as mu -> 0 (asin' blows up at 1)
    s = 0.5 * math.pi - 2.0 * math.asin(math.sqrt(0.5 * mu))
    area = r2 * ((1.0 - mu) * g + 0.5 * math.pi + s)
    offset = 2.0 * radius**3 * g**3 / (3.0 * area)
    i_x = 0.25 * r4 * ((1.0 - mu) * (2.0 * mu * mu - 4.0 * mu + 1.0) * g + s) + math.pi * r4 / 8.0
    i_y = r4 / 12.0 * ((1.0 - mu) * (3.0 + 4.0 * mu - 2.0 * mu * mu) * g + 3.0 * s) + math.pi * r4 / 8.0
    return CrackedSection(
        radius=radius,
        depth_ratio_h_over_r=mu,
        area=area,
        centroid_offset=offset,
        second_moment_parallel=i_x - area * offset**2,
        second_moment_normal=i_y,
        intact_second_moment=intact,
    )


@dataclass(frozen=True, slots=True, kw_only=True)
class SectionMoments:
    """Area, centroid and centroidal area moments of a plane region (in the frame it was given in).

    Attributes
    ----------
    area : float
        ``A`` [m^2].
    centroid : tuple of float
        ``(X_c, Y_c)`` [m].
    i_xx : float
        ``integral (X - X_c)^2 dA`` [m^4] (resists deflection along X; the FE element's ``second_moment_y``).
    i_yy : float
        ``integral (Y - Y_c)^2 dA`` [m^4] (the FE element's ``second_moment_x``).
    i_xy : float
        ``integral (X - X_c)(Y - Y_c) dA`` [m^4] (the FE element's ``product_moment_xy``).
    """

    area: float
    centroid: tuple[float, float]
    i_xx: float
    i_yy: float
    i_xy: float


def _arc_terms(t0: float, t1: float) -> FloatArray:
    """Boundary integrals over the unit-circle arc ``t0 -> t1`` of (A, Sx, Sy, Ixx, Iyy, Ixy) [-].

    Green's theorem: A = 1/2 oint (x dy - y dx), int x = 1/2 oint x^2 dy, int y = -1/2 oint y^2 dx,
    int x^2 = 1/3 oint x^3 dy, int y^2 = -1/3 oint y^3 dx, int xy = 1/2 oint x^2 y dy.
    """

    def anti(t: float) -> FloatArray:
        s, c = math.sin(t), math.cos(t)
        return np.array(
            [
                0.5 * t,
                0.5 * (s - s**3 / 3.0),
                0.5 * (-c + c**3 / 3.0),
                (3.0 * t / 8.0 + math.sin(2 * t) / 4.0 + math.sin(4 * t) / 32.0) / 3.0,
                (3.0 * t / 8.0 - math.sin(2 * t) / 4.0 + math.sin(4 * t) / 32.0) / 3.0,
                -0.125 * c**4,
            ]
        )

    return anti(t1) - anti(t0)


_G2 = (0.5 - 0.5 / math.sqrt(3.0), 0.5 + 0.5 / math.sqrt(3.0))


def _segment_terms(p0: FloatArray, p1: FloatArray) -> FloatArray:
    """Same boundary integrals along the straight segment ``p0 -> p1`` (2-point Gauss: exact for cubics)."""
    dx, dy = p1 - p0
    out = np.zeros(6)
    for u in _G2:
        x, y = p0 + u * (p1 - p0)
        out += 0.5 * np.array(
            [0.5 * (x * dy - y * dx), 0.5 * x * x * dy, -0.5 * y * y * dx, x**3 * dy / 3, -(y**3) * dx / 3,
             0.5 * x * x * y * dy]
        )  # fmt: skip
    return out


def _arc_intervals(normals: FloatArray, offsets: FloatArray) -> list[tuple[float, float]]:
    """Angles of the unit circle with ``n_i . p >= c_i`` for every i, as intervals in [0, 2 pi)."""
    intervals = [(0.0, 2.0 * math.pi)]
    for n, c in zip(normals, offsets, strict=True):
        if c <= -1.0:
            continue
        if c >= 1.0:
            return []
        centre, half = math.atan2(n[1], n[0]), math.acos(c)
        lo = (centre - half) % (2.0 * math.pi)
        pieces = [(lo, lo + 2 * half)] if lo + 2 * half <= 2 * math.pi else [
            (lo, 2 * math.pi), (0.0, lo + 2 * half - 2 * math.pi)]  # fmt: skip
        intervals = [(max(a, b), min(e, f)) for a, e in intervals for b, f in pieces if max(a, b) < min(e, f)]
    return intervals


def _unit_region_terms(normals: FloatArray, offsets: FloatArray) -> FloatArray:
    """(A, Sx, Sy, Ixx, Iyy, Ixy) about the origin of ``{|p| <= 1, n_i . p >= c_i}`` (convex) [-]."""
    total = np.zeros(6)
    for t0, t1 in _arc_intervals(normals, offsets):
        total += _arc_terms(t0, t1)
    for i, (n, c) in enumerate(zip(normals, offsets, strict=True)):
        if abs(c) >= 1.0:
            continue
        tangent = np.array([n[1], -n[0]])  # region n.p >= c lies to the left
        half = math.sqrt(1.0 - c * c)
        lo, hi = -half, half
        for j, (m, cm) in enumerate(zip(normals, offsets, strict=True)):
            if j == i:
                continue
            a, b = float(m @ (c * n)), float(m @ tangent)  # constraint a + b s >= cm
            if abs(b) < 1e-300:
                if a < cm:
                    lo, hi = 1.0, 0.0
            elif b > 0:
                lo = max(lo, (cm - a) / b)
            else:
                hi = min(hi, (cm - a) / b)
        if hi > lo:
            total += _segment_terms(c * n + lo * tangent, c * n + hi * tangent)
    return total


def region_moments(radius: float, normals: npt.ArrayLike, offsets: npt.ArrayLike) -> SectionMoments:
    """Exact moments of the disc of ``radius`` cut to ``{p : n_i . p >= c_i R}`` (intersection, convex).

    Parameters
    ----------
    radius : float
        Disc radius ``R`` [m].
    normals : array_like, shape (k, 2)
        Unit normals ``n_i`` of the half-planes [-].
    offsets : array_like, shape (k,)
        Offsets ``c_i`` in units of the radius [-].

    Returns
    -------
    SectionMoments
        Area [m^2], centroid [m] and centroidal moments [m^4]; zero moments (and the origin as centroid) for
        an empty region.
    """
    t = _unit_region_terms(np.asarray(normals, dtype=np.float64).reshape(-1, 2), np.asarray(offsets, float))
    return _centroidal(t, radius)


def _centroidal(t: FloatArray, radius: float) -> SectionMoments:
    area, sx, sy, ixx, iyy, ixy = t
    if area <= 0.0:
        return SectionMoments(area=0.0, centroid=(0.0, 0.0), i_xx=0.0, i_yy=0.0, i_xy=0.0)
    xc, yc = sx / area, sy / area
    r4 = radius**4
    return SectionMoments(
        area=float(area * radius**2),
        centroid=(float(xc * radius), float(yc * radius)),
        i_xx=float((ixx - area * xc * xc) * r4),
        i_yy=float((iyy - area * yc * yc) * r4),
        i_xy=float((ixy - area * xc * yc) * r4),
    )


def disc_minus_terms(removed: FloatArray) -> FloatArray:
    """Origin moments (A, Sx, Sy, Ixx, Iyy, Ixy) of the unit disc minus a removed region [-]."""
    disc = np.array([math.pi, 0.0, 0.0, math.pi / 4.0, math.pi / 4.0, 0.0])
    return disc - removed


def centroidal_moments(terms: FloatArray, radius: float) -> SectionMoments:
    """Scale origin moments of a unit-disc region to ``radius`` and move them to the centroid [SI]."""
    return _centroidal(terms, radius)
