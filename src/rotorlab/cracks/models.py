r"""Breathing-crack models behind one stateless interface, :class:`CrackModel`.

A model is bound to one cracked element (:class:`rotorlab.elements.cracked_shaft.CrackedShaft`) and gives the
element's 12x12 stiffness in the **stationary** frame as a function of the shaft angle ``Phi`` (from X to the
crack normal xi) and, for the response-dependent models, of the element's current displacements ``q``
(12, stationary frame). Models hold only precomputed, read-only data: evaluating them changes nothing, so one
instance can be shared by any number of runs and threads.

For the Newmark solver (:mod:`rotorlab.integrate.newmark`) :meth:`CrackModel.stiffness_change` has exactly the
``LocalStiffness`` signature ``dK(angle, q_local) -> (12, 12)``; the solver iterates the step to a fixed point
(no one-step lag), which is why evaluation is cheap (benchmarks/bench_cracks.py).

Models (:class:`CrackModelName`)

* ``open``: always open (paper 000): the rotating asymmetric element ``K(Phi) = Q^T K_open Q``.
* ``mayes``: ``K = Q^T [K_c - f (K_c - K_o)] Q`` with ``f = (1 + cos Phi)/2`` (Mayes & Davies 1984).
* ``gasch``: same interpolation, ``f`` = 1 when the crack-opening moment ``P5`` at the crack (from the
  element's displacements) is positive, else 0 (hinge model, Gasch 1993). Without displacements the static sag
  along +X is assumed, giving the square wave ``f = (1 + sign cos Phi)/2``.
* ``weight_dominated``: exact breathing of the section under gravity-dominated bending: the part of the crack
  on the tension side (+X) of a horizontal neutral axis through the centroid of the effective section is open
  (physics reference 1c; Al-Shudeifat & Butcher 2011; paper 001 eq. 3), giving ``I_XX, I_YY, I_XY`` and the
  area vs ``Phi``; optionally as a truncated Fourier series (paper 002). Area-moment element only.
* ``response_dependent``: closure line(s) from the sign of ``K_I`` along the front under the crack-frame
  moments ``P4, P5`` (:mod:`rotorlab.cracks.closure`; Jun et al. 1992, Darpe et al. 2004), compliance of the
  open part, flexibility element. Without displacements the static sag is assumed.

``open``, ``mayes`` and ``gasch`` work with either element kind; the depth limits are those of the element
(a/D <= 0.5 flexibility-based, <= 0.8 area-moment-based).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from enum import StrEnum
from typing import ClassVar, Final, Protocol, runtime_checkable

import numpy as np
import numpy.typing as npt

from rotorlab.cracks.closure import partial_compliance, partial_strip_integrals
from rotorlab.cracks.section import (
    SectionMoments,
    _unit_region_terms,
    centroidal_moments,
    cracked_section,
    disc_minus_terms,
)
from rotorlab.elements.cracked_shaft import CrackedShaft, ElementKind, rotation_matrix
from rotorlab.elements.shaft import ElementMatrices

FloatArray = npt.NDArray[np.float64]

__all__ = [
    "CRACK_MODELS",
    "CrackModel",
    "CrackModelName",
    "GaschCrack",
    "MayesCrack",
    "OpenCrack",
    "ResponseDependentCrack",
    "WeightDominatedCrack",
    "gasch_breathing",
    "gasch_breathing_series",
    "make_crack_model",
    "mayes_breathing",
    "sag_moments",
    "station_stiffness",
    "weight_dominated_section",
]


class CrackModelName(StrEnum):
    """Registry keys of the breathing models."""

    OPEN = "open"
    MAYES = "mayes"
    GASCH = "gasch"
    WEIGHT_DOMINATED = "weight_dominated"
    RESPONSE_DEPENDENT = "response_dependent"


@runtime_checkable
class CrackModel(Protocol):
    """Stateless breathing-crack model bound to one cracked element."""

    name: ClassVar[CrackModelName]
    #: True when the stiffness depends on the element displacements (the solver must iterate the step).
    response_dependent: ClassVar[bool]

    @property
    def shaft(self) -> CrackedShaft:
        """The cracked element (geometry, material, depth, crack position, element kind)."""
        ...

    @property
    def intact_stiffness(self) -> FloatArray:
        """Stiffness of the uncracked element (12x12) [N/m, N, N m/rad]."""
        ...

    @property
    def max_depth_ratio(self) -> float:
        """Largest crack depth a/D [-] the model accepts (its element raises ValueError beyond it)."""
        ...

    def stiffness(self, angle: npt.ArrayLike, local_displacement: FloatArray | None = None) -> FloatArray:
        """Element stiffness in the stationary frame at shaft angle(s) ``Phi`` [rad].

        Angle-only models accept an array of angles and return shape ``(*angle.shape, 12, 12)``;
        response-dependent models take one angle and the element displacements ``q`` (12,) [m, rad]
        (``None``: the static sag alone).
        """
        ...

    def stiffness_change(self, angle: float, local_displacement: FloatArray) -> FloatArray:
        """``K(Phi, q) - K_intact`` (12x12): the integrator's local stiffness block [N/m, N, N m/rad]."""
        ...


# ---------------------------------------------------------------------------------- breathing functions
def mayes_breathing(angle: npt.ArrayLike) -> FloatArray:
    """Mayes & Davies cosine breathing ``f = (1 + cos Phi)/2`` [-] (``Phi = 0`` fully open)."""
    phi = np.asarray(angle, dtype=np.float64)
    if phi.ndim == 0:
        return np.asarray(0.5 * (1.0 + math.cos(float(phi))))
    out: FloatArray = 0.5 * (1.0 + np.cos(phi))
    return out


def gasch_breathing(angle: npt.ArrayLike) -> FloatArray:
    """Gasch hinge breathing under static sag, the square wave ``f = (1 + sign cos Phi)/2`` [-]."""
    c = np.cos(np.asarray(angle, dtype=np.float64))
    out: FloatArray = 0.5 * (1.0 + np.sign(c))
    return out


def gasch_breathing_series(angle: npt.ArrayLike, n_terms: int) -> FloatArray:
    """Truncated Fourier series of the square wave: ``1/2 + (2/pi) sum (-1)^n cos((2n+1)Phi)/(2n+1)`` [-].

    Parameters
    ----------
    angle : array_like
        Shaft angle [rad].
    n_terms : int
        Number of odd harmonics kept (ROSS uses 18), >= 1.
    """
    if n_terms < 1:
        raise ValueError(f"n_terms must be >= 1, got {n_terms!r}")
    phi = np.asarray(angle, dtype=np.float64)
    n = np.arange(n_terms)
    terms = (-1.0) ** n * np.cos(np.multiply.outer(phi, 2 * n + 1)) / (2 * n + 1)
    out: FloatArray = 0.5 + (2.0 / math.pi) * terms.sum(axis=-1)
    return out


def sag_moments(angle: float) -> tuple[float, float]:
    """Crack-frame moments ``(P4, P5)`` [N m] of a unit static-sag moment (tension on the +X fibres).

    The bending stress is proportional to ``X = xi cos Phi - eta sin Phi``, hence ``P5 = cos Phi`` (opening,
    tension at +xi) and ``P4 = -sin Phi`` (tension at +eta).
    """
    return -math.sin(angle), math.cos(angle)


def station_stiffness(
    breathing: npt.ArrayLike, angle: npt.ArrayLike, k_closed: float, loss_xi: float, loss_eta: float
) -> FloatArray:
    """Lateral 2x2 stiffness of a crack station in the stationary frame (small models: de Laval, Cardan).

    ``K = T^T diag(k_c - f dk_xi, k_c - f dk_eta) T`` (physics reference section 1), i.e.
    ``K_XX = k_c - f (dk_xi cos^2 + dk_eta sin^2)``, ``K_XY = -f (dk_xi - dk_eta) sin cos``.

    Parameters
    ----------
    breathing : array_like
        Open fraction ``f`` in [0, 1] [-] (e.g. :func:`mayes_breathing`), broadcast with ``angle``.
    angle : array_like
        Shaft angle ``Phi`` [rad].
    k_closed : float
        Stiffness of the closed (intact) station [N/m].
    loss_xi, loss_eta : float
        Stiffness losses of the open crack normal to and along the crack edge [N/m].

    Returns
    -------
    numpy.ndarray
        Shape ``(..., 2, 2)`` [N/m].
    """
    f = np.asarray(breathing, dtype=np.float64)
    phi = np.asarray(angle, dtype=np.float64)
    c, s = np.cos(phi), np.sin(phi)
    f, c, s = np.broadcast_arrays(f, c, s)
    out = np.empty((*f.shape, 2, 2))
    out[..., 0, 0] = k_closed - f * (loss_xi * c * c + loss_eta * s * s)
    out[..., 1, 1] = k_closed - f * (loss_xi * s * s + loss_eta * c * c)
    out[..., 0, 1] = out[..., 1, 0] = -f * (loss_xi - loss_eta) * s * c
    return out


# ---------------------------------------------------------------------------------- interpolation models
def _harmonics(delta: FloatArray) -> FloatArray:
    """Matrices ``H`` (5, 12, 12) with ``Q(Phi)^T delta Q(Phi) = H0 + H1c cos + H1s sin + H2c cos2 + H2s sin2``.

    Exact: entries of ``Q^T X Q`` are trigonometric polynomials of degree <= 2 in ``Phi``; 8 samples resolve
    them without aliasing.
    """
    phi = 2.0 * math.pi * np.arange(8) / 8.0
    q = rotation_matrix(phi)
    samples = np.swapaxes(q, 1, 2) @ delta @ q  # Q^T delta Q per angle (a 3-operand einsum was 40x slower)
    h = np.empty((5, 12, 12))
    h[0] = samples.mean(axis=0)
    for k, (n, trig) in enumerate(((1, np.cos), (1, np.sin), (2, np.cos), (2, np.sin)), start=1):
        h[k] = (2.0 / 8.0) * np.einsum("n,nij->ij", trig(n * phi), samples)
    h = 0.5 * (h + np.swapaxes(h, 1, 2))  # exactly symmetric, so every K(Phi) is
    h.setflags(write=False)
    return h


def _trig_basis(phi: FloatArray) -> FloatArray:
    if phi.ndim == 0:  # scalar fast path (math is ~10x cheaper than numpy ufuncs on 0-d arrays)
        p = float(phi)
        c, s = math.cos(p), math.sin(p)
        return np.array([1.0, c, s, c * c - s * s, 2.0 * s * c])
    return np.stack([np.ones_like(phi), np.cos(phi), np.sin(phi), np.cos(2 * phi), np.sin(2 * phi)], axis=-1)


@dataclass(frozen=True, slots=True, kw_only=True)
class _Interpolated(ABC):
    """``K(Phi) = K_c - f Q^T (K_c - K_o) Q``; subclasses define the breathing ``f``."""

    shaft: CrackedShaft
    _k_intact: FloatArray = field(init=False, repr=False, compare=False)
    _h: FloatArray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        k_c = np.array(self.shaft.intact.stiffness)
        k_c.setflags(write=False)
        object.__setattr__(self, "_k_intact", k_c)
        object.__setattr__(self, "_h", _harmonics(k_c - self.shaft.open_stiffness()).reshape(5, 144))

    @property
    def max_depth_ratio(self) -> float:
        """Largest crack depth a/D [-]: 0.5 on a flexibility element, 0.8 on an area-moment element."""
        return self.shaft.max_depth_ratio

    @property
    def intact_stiffness(self) -> FloatArray:
        """Stiffness of the uncracked element [N/m, N, N m/rad]."""
        return self._k_intact

    def _loss(self, phi: FloatArray, f: FloatArray) -> FloatArray:
        weights = _trig_basis(phi) * f[..., None]
        out: FloatArray = (weights @ self._h).reshape(*phi.shape, 12, 12)
        return out

    @abstractmethod
    def breathing(self, angle: npt.ArrayLike, local_displacement: FloatArray | None = None) -> FloatArray:
        """Open fraction ``f`` in [0, 1] [-] at ``Phi`` [rad] (and displacements ``q`` [m, rad])."""

    def stiffness(self, angle: npt.ArrayLike, local_displacement: FloatArray | None = None) -> FloatArray:
        """Element stiffness in the stationary frame, shape ``(*angle.shape, 12, 12)`` [N/m, N, N m/rad]."""
        phi = np.asarray(angle, dtype=np.float64)
        out: FloatArray = self._k_intact - self._loss(phi, self.breathing(phi, local_displacement))
        return out

    def stiffness_change(self, angle: float, local_displacement: FloatArray) -> FloatArray:
        """``K(Phi, q) - K_intact`` [N/m, N, N m/rad]."""
        phi = np.asarray(angle, dtype=np.float64)
        out: FloatArray = -self._loss(phi, self.breathing(phi, local_displacement))
        return out


@dataclass(frozen=True, slots=True, kw_only=True)
class OpenCrack(_Interpolated):
    """Always-open crack (paper 000): the rotating asymmetric element."""

    name: ClassVar[CrackModelName] = CrackModelName.OPEN
    response_dependent: ClassVar[bool] = False

    def breathing(self, angle: npt.ArrayLike, local_displacement: FloatArray | None = None) -> FloatArray:
        """``f = 1`` [-]."""
        return np.ones_like(np.asarray(angle, dtype=np.float64))


@dataclass(frozen=True, slots=True, kw_only=True)
class MayesCrack(_Interpolated):
    """Cosine breathing ``f = (1 + cos Phi)/2`` (Mayes & Davies 1984)."""

    name: ClassVar[CrackModelName] = CrackModelName.MAYES
    response_dependent: ClassVar[bool] = False

    def breathing(self, angle: npt.ArrayLike, local_displacement: FloatArray | None = None) -> FloatArray:
        """``f = (1 + cos Phi)/2`` [-]."""
        return mayes_breathing(angle)


@dataclass(frozen=True, slots=True, kw_only=True)
class GaschCrack(_Interpolated):
    """Hinge (switching) crack: open when the opening moment ``P5`` at the crack is positive (Gasch 1993)."""

    name: ClassVar[CrackModelName] = CrackModelName.GASCH
    response_dependent: ClassVar[bool] = True

    def breathing(self, angle: npt.ArrayLike, local_displacement: FloatArray | None = None) -> FloatArray:
        """``f = 1`` if ``P5 > 0`` else 0 [-]; without displacements the static-sag square wave."""
        if local_displacement is None:
            return gasch_breathing(angle)
        phi = float(np.asarray(angle))
        p5 = float(self.shaft.section_loads(local_displacement, phi)[4])
        return np.asarray(1.0 if p5 > 0.0 else 0.0)


# ---------------------------------------------------------------------------------- weight dominated
def weight_dominated_section(angle: float, depth_ratio_h_over_R: float, radius: float) -> SectionMoments:  # noqa: N803
    """Exact effective section of the breathing crack under gravity-dominated bending, at ``Phi`` [rad].

    Open part: crack region ``{xi >= R (1 - mu)}`` on the tension side ``X >= X_n`` of a horizontal neutral
    axis through the centroid ``X_n`` of the effective section (disc minus open part), found by fixed-point
    iteration from ``X_n = 0``. The tilt of the neutral axis caused by ``I_XY`` is neglected (physics
    reference 1c). Moments are centroidal, in the stationary frame. The crack is fully open for
    ``|Phi| <= Phi1``, ``tan(Phi1) = (1 - mu + e/R)/(b/R)`` (the open section's centroid is at
    ``X = -e cos(Phi)``; the physics reference's ``asin(1 - mu) + asin(e/R)`` takes it at ``-e`` and is 1-2 deg
    too large), and fully closed for ``|Phi| >= Phi2 = pi - asin(1 - mu)``.

    Parameters
    ----------
    angle : float
        Shaft angle ``Phi`` [rad] (0: crack at the bottom, fully open).
    depth_ratio_h_over_R : float
        ``mu = h/R`` [-], ``0 <= mu < 2``.
    radius : float
        Shaft radius [m].
    """
    mu = float(depth_ratio_h_over_R)
    if not (math.isfinite(mu) and 0.0 <= mu < 2.0):
        raise ValueError(f"depth_ratio_h_over_R (h/R) must be in [0, 2) [-], got {depth_ratio_h_over_R!r}")
    normals = np.array([[math.cos(angle), math.sin(angle)], [1.0, 0.0]])
    x_n = 0.0
    terms = disc_minus_terms(np.zeros(6))
    for _ in range(100):
        terms = disc_minus_terms(_unit_region_terms(normals, np.array([1.0 - mu, x_n])))
        new = float(terms[1] / terms[0])
        if abs(new - x_n) <= 1e-15:
            break
        x_n = new
    return centroidal_moments(terms, radius)


#: Angle grid (intervals over one revolution) of the tabulated weight-dominated element.
N_WEIGHT_GRID: Final[int] = 720


@dataclass(frozen=True, slots=True, kw_only=True)
class WeightDominatedCrack:
    """Weight-dominated breathing of the section (area-moment element).

    Parameters
    ----------
    shaft : CrackedShaft
        Area-moment-based cracked element, a/D <= 0.8.
    n_harmonics : int or None
        None: the exact section on a grid of :data:`N_WEIGHT_GRID` angles, linearly interpolated;
        an integer: the truncated Fourier series of ``A, I_XX, I_YY, I_XY`` up to that harmonic (paper 002).
    """

    shaft: CrackedShaft
    n_harmonics: int | None = None
    name: ClassVar[CrackModelName] = CrackModelName.WEIGHT_DOMINATED
    response_dependent: ClassVar[bool] = False
    _grid: FloatArray = field(init=False, repr=False, compare=False)
    _sections: FloatArray = field(init=False, repr=False, compare=False)
    _k: FloatArray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.shaft.kind is not ElementKind.AREA_MOMENT:
            raise ValueError("WeightDominatedCrack.shaft must be an area_moment element")
        if self.n_harmonics is not None and not 0 <= self.n_harmonics <= N_WEIGHT_GRID // 2 - 1:
            raise ValueError(f"n_harmonics must be in [0, {N_WEIGHT_GRID // 2 - 1}], got {self.n_harmonics!r}")
        grid = 2.0 * math.pi * np.arange(N_WEIGHT_GRID + 1) / N_WEIGHT_GRID
        sections = _section_table(self.shaft, grid[:-1])
        if self.n_harmonics is not None:
            sections = _truncate(sections, self.n_harmonics)
        sections = np.vstack([sections, sections[:1]])
        k = np.array([self._element(row).stiffness for row in sections])
        for name, arr in (("_grid", grid), ("_sections", sections), ("_k", k)):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    def _element(self, row: FloatArray) -> ElementMatrices:
        if self.shaft.depth_ratio == 0.0:
            return self.shaft.intact
        return self.shaft.area_moment_element(area=row[0], i_xx=row[1], i_yy=row[2], i_xy=row[3])

    @property
    def max_depth_ratio(self) -> float:
        """Largest crack depth a/D [-]: 0.5 on a flexibility element, 0.8 on an area-moment element."""
        return self.shaft.max_depth_ratio

    @property
    def intact_stiffness(self) -> FloatArray:
        """Stiffness of the uncracked element [N/m, N, N m/rad]."""
        return np.asarray(self.shaft.intact.stiffness)

    def section_moments(self, angle: npt.ArrayLike) -> FloatArray:
        """``(A, I_XX, I_YY, I_XY)`` (..., 4) at ``Phi`` [m^2, m^4] (interpolated table)."""
        idx, w = self._locate(np.asarray(angle, dtype=np.float64))
        out: FloatArray = (1.0 - w)[..., None] * self._sections[idx] + w[..., None] * self._sections[idx + 1]
        return out

    def _locate(self, phi: FloatArray) -> tuple[npt.NDArray[np.intp], FloatArray]:
        u = np.mod(phi, 2.0 * math.pi) * (N_WEIGHT_GRID / (2.0 * math.pi))
        idx = np.minimum(u.astype(np.intp), N_WEIGHT_GRID - 1)
        return idx, u - idx

    def open_fraction(self, angle: npt.ArrayLike) -> FloatArray:
        """Open part of the crack area, ``(pi R^2 - A(Phi)) / (pi R^2 - A1)`` [-]."""
        if self.shaft.depth_ratio == 0.0:
            return np.zeros_like(np.asarray(angle, dtype=np.float64))
        full = math.pi * self.shaft.radius**2
        a1 = cracked_section(2.0 * self.shaft.depth_ratio, self.shaft.radius).area
        out: FloatArray = (full - self.section_moments(angle)[..., 0]) / (full - a1)
        return out

    def stiffness(self, angle: npt.ArrayLike, local_displacement: FloatArray | None = None) -> FloatArray:
        """Element stiffness, shape ``(*angle.shape, 12, 12)`` [N/m, N, N m/rad] (linear in the table)."""
        if self.shaft.depth_ratio == 0.0:
            phi0 = np.asarray(angle, dtype=np.float64)
            return np.broadcast_to(self.intact_stiffness, (*phi0.shape, 12, 12)).copy()
        idx, w = self._locate(np.asarray(angle, dtype=np.float64))
        out: FloatArray = (1.0 - w)[..., None, None] * self._k[idx] + w[..., None, None] * self._k[idx + 1]
        return out

    def stiffness_change(self, angle: float, local_displacement: FloatArray) -> FloatArray:
        """``K(Phi) - K_intact`` [N/m, N, N m/rad]."""
        out: FloatArray = self.stiffness(angle) - self.intact_stiffness
        return out


def _section_table(shaft: CrackedShaft, phi: FloatArray) -> FloatArray:
    """Exact ``(A, I_XX, I_YY, I_XY)`` rows at the angles ``phi`` (half computed, half mirrored)."""
    mu, r = 2.0 * shaft.depth_ratio, shaft.radius
    rows = np.empty((phi.size, 4))
    half = phi.size // 2
    for i in range(half + 1):
        m = weight_dominated_section(float(phi[i]), mu, r)
        rows[i] = (m.area, m.i_xx, m.i_yy, m.i_xy)
    # Phi -> 2 pi - Phi mirrors Y: same A, I_XX, I_YY; I_XY changes sign
    rows[half + 1 :] = rows[1:half][::-1] * np.array([1.0, 1.0, 1.0, -1.0])
    return rows


def _truncate(rows: FloatArray, n_harmonics: int) -> FloatArray:
    """Keep harmonics ``0..n`` of each column (exact Fourier series of the uniform samples)."""
    spectrum = np.fft.rfft(rows, axis=0)
    spectrum[n_harmonics + 1 :] = 0.0
    out: FloatArray = np.fft.irfft(spectrum, n=rows.shape[0], axis=0)
    return out


# ---------------------------------------------------------------------------------- response dependent
#: Intervals of the moment-direction grid of :class:`ResponseDependentCrack`'s table; linear interpolation
#: error measured 1.2e-5 of ``max |dK|`` (a/D = 0.3; ``O(h^2)``, largest at the onset of closure),
#: tests/unit/test_crack_models.py::test_response_dependent_table_matches_exact.
N_DIRECTION_GRID: Final[int] = 1024
#: Direction tables by element (see ``ResponseDependentCrack.direction_table``); cleared when this many.
_MAX_DIRECTION_TABLES: Final[int] = 64
_DIRECTION_TABLES: dict[str, FloatArray] = {}
#: ``rotation_matrix(Phi) = R0 + cos(Phi) R1 + sin(Phi) R2`` (constant parts, for the scalar fast path).
_ROTATION_PARTS: Final[FloatArray] = np.stack(
    [
        0.5 * (rotation_matrix(0.5 * math.pi) + rotation_matrix(-0.5 * math.pi)),
        0.5 * (rotation_matrix(0.0) - rotation_matrix(math.pi)),
        0.5 * (rotation_matrix(0.5 * math.pi) - rotation_matrix(-0.5 * math.pi)),
    ]
)


@dataclass(frozen=True, slots=True, kw_only=True)
class ResponseDependentCrack:
    """Closure line from the sign of ``K_I`` under the current moments (flexibility element).

    The crack-frame moments ``P4, P5`` are those transmitted by the intact element at the current
    displacements (:meth:`CrackedShaft.section_loads`); the crack compliance is integrated over the open part
    (:func:`rotorlab.cracks.closure.partial_compliance`).

    ``K_I`` along the front is linear in ``(P4, P5)``, so the open part, and hence the crack-frame stiffness,
    depends only on the moment direction ``psi = atan2(P4, P5)`` (``psi = 0``: pure opening moment, fully
    open), not on its magnitude; zero moments are taken as a closed crack (the intact element), as in
    :func:`rotorlab.cracks.closure.open_front_intervals`. The stationary-frame stiffness is the crack-frame
    one rotated by ``Phi``: ``K(Phi, q) = Q(Phi)^T K_rot(psi) Q(Phi)`` (the intact element is axisymmetric).

    Parameters
    ----------
    shaft : CrackedShaft
        Flexibility-based cracked element, a/D <= 0.5.
    tabulated : bool
        True (default): :meth:`stiffness` and :meth:`stiffness_change` (the integrator's block) interpolate
        ``K_rot(psi) - K_intact`` linearly on :data:`N_DIRECTION_GRID` directions (built on first use, ~0.2 s;
        ~10 us per evaluation instead of ~100, and the compiled Newmark loop applies). False: exact
        evaluation, as :meth:`exact_stiffness` always is.
    """

    shaft: CrackedShaft
    tabulated: bool = True
    name: ClassVar[CrackModelName] = CrackModelName.RESPONSE_DEPENDENT
    response_dependent: ClassVar[bool] = True
    _cache: dict[str, FloatArray] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.shaft.kind is not ElementKind.FLEXIBILITY:
            raise ValueError("ResponseDependentCrack.shaft must be a flexibility element")
        object.__setattr__(self, "_cache", {})

    @property
    def max_depth_ratio(self) -> float:
        """Largest crack depth a/D [-]: 0.5 on a flexibility element, 0.8 on an area-moment element."""
        return self.shaft.max_depth_ratio

    @property
    def intact_stiffness(self) -> FloatArray:
        """Stiffness of the uncracked element [N/m, N, N m/rad]."""
        return np.asarray(self.shaft.intact.stiffness)

    @property
    def moment_map(self) -> FloatArray:
        """``W`` (2, 12): stationary section moments ``(M_X, M_Y) = W q`` at the crack [N m per m, rad].

        Crack frame: ``P4 = c M_X + s M_Y``, ``P5 = s M_X - c M_Y`` (:func:`crack_frame_map`).
        """
        if "moment_map" not in self._cache:
            w = np.ascontiguousarray((self.shaft.load_map @ self.intact_stiffness[6:, :])[3:5])
            w.setflags(write=False)
            self._cache["moment_map"] = w
        return self._cache["moment_map"]

    @property
    def direction_table(self) -> FloatArray:
        """``K_rot(psi_k) - K_intact`` (N + 1, 12, 12) on ``psi_k = -pi + 2 pi k / N`` (last = first) [SI].

        Built on first use and shared by all models of an equal element (keyed by its repr, which holds
        every defining field).
        """
        if "table" not in self._cache:
            key = repr(self.shaft)
            tab = _DIRECTION_TABLES.get(key)
            if tab is None:
                tab = self._build_direction_table()
                if len(_DIRECTION_TABLES) >= _MAX_DIRECTION_TABLES:
                    _DIRECTION_TABLES.clear()
                _DIRECTION_TABLES[key] = tab
            self._cache["table"] = tab
        return self._cache["table"]

    def _build_direction_table(self) -> FloatArray:
        """Exact crack-frame (``Phi = 0``) stiffness change on the direction grid [SI]."""
        s, mat, n = self.shaft, self.shaft.material, N_DIRECTION_GRID
        psi = -math.pi + 2.0 * math.pi * np.arange(n) / n
        comp = np.array(
            [partial_compliance(s.depth_ratio, s.radius, mat.youngs_modulus, mat.poisson_ratio, math.sin(p),
                                math.cos(p)) for p in psi]
        )  # fmt: skip
        tab = s.flexibility_stiffness(comp, 0.0) - self.intact_stiffness
        tab = np.ascontiguousarray(np.concatenate([tab, tab[:1]]))
        tab.setflags(write=False)
        return tab

    def moments(self, angle: float, local_displacement: FloatArray | None) -> tuple[float, float]:
        """Crack-frame ``(P4, P5)`` [N m]: from the displacements, or a unit static sag if None."""
        if local_displacement is None:
            return sag_moments(angle)
        p = self.shaft.section_loads(local_displacement, angle)
        return float(p[3]), float(p[4])

    def open_fraction(self, angle: float, local_displacement: FloatArray | None = None) -> float:
        """Open part of the crack area [-]."""
        return partial_strip_integrals(self.shaft.depth_ratio, *self.moments(angle, local_displacement))[1]

    def stiffness(self, angle: npt.ArrayLike, local_displacement: FloatArray | None = None) -> FloatArray:
        """Element stiffness (12, 12) at one angle [N/m, N, N m/rad] (interpolated if ``tabulated``)."""
        if self.tabulated:
            out: FloatArray = self.intact_stiffness + self.tabulated_change(
                float(np.asarray(angle)), local_displacement
            )
            return out
        return self.exact_stiffness(angle, local_displacement)

    def exact_stiffness(self, angle: npt.ArrayLike, local_displacement: FloatArray | None = None) -> FloatArray:
        """Element stiffness (12, 12) at one angle from the exact open front [N/m, N, N m/rad]."""
        phi = float(np.asarray(angle))
        s = self.shaft
        if s.depth_ratio == 0.0:
            return np.asarray(s.intact.stiffness)
        mat = s.material
        p4, p5 = self.moments(phi, local_displacement)
        c = partial_compliance(s.depth_ratio, s.radius, mat.youngs_modulus, mat.poisson_ratio, p4, p5)
        return s.flexibility_stiffness(c, phi)

    def tabulated_change(self, angle: float, local_displacement: FloatArray | None) -> FloatArray:
        """``K(Phi, q) - K_intact`` interpolated in the moment direction (see the class docstring) [SI]."""
        phi = float(angle)
        c, s = math.cos(phi), math.sin(phi)
        if local_displacement is None:
            p4, p5 = sag_moments(phi)
        else:
            mx, my = self.moment_map @ np.asarray(local_displacement, dtype=np.float64)
            p4, p5 = c * mx + s * my, s * mx - c * my
        if self.shaft.depth_ratio == 0.0 or (p4 == 0.0 and p5 == 0.0):
            return np.zeros((12, 12))
        n = N_DIRECTION_GRID
        u = (math.atan2(p4, p5) + math.pi) * (n / (2.0 * math.pi))
        k = min(int(u), n - 1)
        w = u - k
        tab = self.direction_table
        rot = (1.0 - w) * tab[k] + w * tab[k + 1]
        q = _ROTATION_PARTS[0] + c * _ROTATION_PARTS[1] + s * _ROTATION_PARTS[2]
        m = q.T @ rot @ q
        out: FloatArray = 0.5 * (m + m.T)  # exactly symmetric, as the exact element
        return out

    def stiffness_change(self, angle: float, local_displacement: FloatArray) -> FloatArray:
        """``K(Phi, q) - K_intact`` [N/m, N, N m/rad] (interpolated if ``tabulated``, else exact)."""
        if self.tabulated:
            return self.tabulated_change(angle, local_displacement)
        out: FloatArray = self.exact_stiffness(angle, local_displacement) - self.intact_stiffness
        return out


#: Registry: model name -> class (all take ``shaft=`` and are stateless).
CRACK_MODELS: Final[dict[CrackModelName, type]] = {
    CrackModelName.OPEN: OpenCrack,
    CrackModelName.MAYES: MayesCrack,
    CrackModelName.GASCH: GaschCrack,
    CrackModelName.WEIGHT_DOMINATED: WeightDominatedCrack,
    CrackModelName.RESPONSE_DEPENDENT: ResponseDependentCrack,
}


def make_crack_model(name: CrackModelName | str, shaft: CrackedShaft) -> CrackModel:
    """Instantiate the registered model ``name`` for ``shaft``.

    Parameters
    ----------
    name : CrackModelName or str
        One of ``open``, ``mayes``, ``gasch``, ``weight_dominated``, ``response_dependent``.
    shaft : CrackedShaft
        The cracked element.
    """
    try:
        key = CrackModelName(name)
    except ValueError:
        raise ValueError(f"unknown crack model {name!r}; expected one of {[m.value for m in CrackModelName]}") from None
    model: CrackModel = CRACK_MODELS[key](shaft=shaft)
    return model
