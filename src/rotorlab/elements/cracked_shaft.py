r"""Cracked shaft element (12 DOF), flexibility-based or area-moment-based.

Node DOF order ``(ux, uy, uz, rx, ry, rz)``, element DOFs node 1 then node 2 (as
:mod:`rotorlab.elements.shaft`, whose intact element this module builds on).

(a) Flexibility-based (paper 000 carried into the FE model). Clamp node 1 and load node 2 with
``F = (Fx, Fy, Fz, Mx, My, Mz)``. The node-2 flexibility is the intact element's cantilever flexibility
``C_b = (K_intact[6:, 6:])^-1`` plus the crack's

.. math:: C_{crack} = B(\Phi)^T C_c B(\Phi),\qquad P = B(\Phi) F,

where ``C_c`` is the 6x6 crack compliance in the crack frame (:mod:`rotorlab.cracks.compliance`) and
``B = T_c(\Phi) A``: ``A`` moves the node-2 loads to the crack section at ``z_c`` (lever ``a = L - z_c``:
``Mx_c = Mx - a Fy``, ``My_c = My + a Fx``) and ``T_c`` resolves them in the crack frame,

    P1 = Fz,  P2 = F . xi,  P3 = F . eta,  P4 = M_c . xi,  P5 = -M_c . eta,  P6 = Mz,

with ``xi = (cos Phi, sin Phi)``, ``eta = (-sin Phi, cos Phi)``. The sign of ``P5`` makes it positive when the
``+xi`` fibres (the cracked side) are in tension: on the part ``z > z_c``, equilibrium gives
``M_c . eta = -integral sigma xi dA``. The stiffness is ``K22 = (C_b + C_crack)^-1`` and, by equilibrium
(node-1 loads balance node-2 loads), ``K = G^T K22 G`` with ``G = [-R, I]``, ``R`` the rigid-body transfer
from node 1 to node 2 (``ux2 = ux1 + L ry1``, ``uy2 = uy1 - L rx1``). All six crack loads enter, so the
axial and torsional stiffness, the axial-bending coupling ``c15`` and the shear-torsion coupling ``c36`` are
kept; with ``C_c = 0`` the element equals the intact one (to round-off; depth 0 returns it exactly).

(b) Area-moment-based (paper 001, Al-Shudeifat & Butcher): the whole element gets the section of the cracked
shaft, ``I_X, I_Y, I_XY`` rotating with the shaft (or breathing, :mod:`rotorlab.cracks.models`), area and
polar moment reduced, hence also the modified translational and rotary inertia. The centroid offset is not
modelled (the element is centroidal), so (b) has no axial-bending coupling. Its stiffness loss grows with the
element length, (a)'s does not: for the same crack they agree for one "equivalent length" only
(:func:`equivalent_length`; it is about 0.5 R at a/D = 0.1 and 0.9 R at a/D = 0.25).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
import numpy.typing as npt

from rotorlab.cracks.compliance import MAX_DEPTH_RATIO, open_crack_compliance
from rotorlab.cracks.section import cracked_section
from rotorlab.elements.shaft import ElementMatrices, SectionProperties, circular_section, section_element
from rotorlab.materials import Material

FloatArray = npt.NDArray[np.float64]

__all__ = [
    "AREA_MOMENT_MAX_DEPTH_RATIO",
    "CrackedShaft",
    "ElementKind",
    "equivalent_length",
    "rotation_matrix",
]

#: Depth limit a/D of the area-moment element (paper 000's stated range; the section itself is valid to 1).
AREA_MOMENT_MAX_DEPTH_RATIO = 0.8
#: Element DOF pairs that rotate with the shaft angle (translations and rotations in X, Y, both nodes).
_LATERAL_PAIRS = ((0, 1), (3, 4), (6, 7), (9, 10))


class ElementKind(StrEnum):
    """How the crack enters the element."""

    FLEXIBILITY = "flexibility"
    AREA_MOMENT = "area_moment"


def rotation_matrix(angle: npt.ArrayLike) -> FloatArray:
    """``Q(Phi)`` (..., 12, 12) with ``q_rotating = Q q_stationary``; lateral pairs rotate by ``T(Phi)`` [-].

    Parameters
    ----------
    angle : array_like
        Shaft angle ``Phi`` from X to xi [rad].
    """
    phi = np.asarray(angle, dtype=np.float64)
    q = np.zeros((*phi.shape, 12, 12))
    c, s = np.cos(phi), np.sin(phi)
    for i, j in _LATERAL_PAIRS:
        q[..., i, i] = c
        q[..., i, j] = s
        q[..., j, i] = -s
        q[..., j, j] = c
    for k in (2, 5, 8, 11):
        q[..., k, k] = 1.0
    return q


@dataclass(frozen=True, slots=True, kw_only=True)
class CrackedShaft:
    """A solid circular shaft element of length ``L`` with a straight-fronted transverse crack.

    Parameters
    ----------
    length : float
        Element length ``L`` [m], > 0.
    radius : float
        Shaft radius ``R`` [m], > 0.
    material : Material
        Density [kg/m^3], Young's and shear moduli [Pa].
    depth_ratio : float
        Crack depth ``a/D`` [-]; ``<= 0.5`` for the flexibility-based element (strip-method limit),
        ``<= 0.8`` for the area-moment-based element.
    crack_position : float
        Axial position ``z_c`` of the crack from node 1 [m], ``0 <= z_c <= L`` (flexibility-based element;
        the area-moment element smears the crack over the element).
    kind : ElementKind
        ``"flexibility"`` (a) or ``"area_moment"`` (b).
    timoshenko : bool
        Timoshenko (True) or Euler-Bernoulli (False) intact element.
    """

    length: float
    radius: float
    material: Material
    depth_ratio: float
    crack_position: float = math.nan
    kind: ElementKind = ElementKind.FLEXIBILITY
    timoshenko: bool = True
    _cache: dict[str, object] = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name, unit in (("length", "m"), ("radius", "m")):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"CrackedShaft.{name} must be finite and > 0 [{unit}], got {value!r}")
        object.__setattr__(self, "kind", ElementKind(self.kind))
        limit = self.max_depth_ratio
        if not (math.isfinite(self.depth_ratio) and 0.0 <= self.depth_ratio <= limit):
            raise ValueError(
                f"CrackedShaft.depth_ratio (a/D) must be in [0, {limit}] [-] for the {self.kind.value} "
                f"element, got {self.depth_ratio!r}"
            )
        zc = self.length / 2.0 if math.isnan(self.crack_position) else self.crack_position
        if not (math.isfinite(zc) and 0.0 <= zc <= self.length):
            raise ValueError(f"CrackedShaft.crack_position must be in [0, length = {self.length!r}] [m], got {zc!r}")
        object.__setattr__(self, "crack_position", zc)

    @property
    def max_depth_ratio(self) -> float:
        """Largest crack depth a/D [-] of this element kind (0.5 flexibility, 0.8 area-moment)."""
        return MAX_DEPTH_RATIO if ElementKind(self.kind) is ElementKind.FLEXIBILITY else AREA_MOMENT_MAX_DEPTH_RATIO

    # ------------------------------------------------------------------ intact element
    @property
    def intact(self) -> ElementMatrices:
        """Intact element matrices (:func:`rotorlab.elements.shaft.section_element`)."""
        if "intact" not in self._cache:
            self._cache["intact"] = section_element(
                length=self.length, section=self.intact_section, material=self.material,
                timoshenko=self.timoshenko,
            )  # fmt: skip
        out = self._cache["intact"]
        assert isinstance(out, ElementMatrices)
        return out

    @property
    def intact_section(self) -> SectionProperties:
        """Section properties of the intact shaft [SI]."""
        return circular_section(2.0 * self.radius, poisson_ratio=self.material.poisson_ratio)

    # ------------------------------------------------------------------ (a) flexibility-based
    @property
    def load_map(self) -> FloatArray:
        """``A`` (6x6): node-2 loads to crack-section loads in the stationary frame [-, m]."""
        if "load_map" not in self._cache:
            a = np.eye(6)
            lever = self.length - self.crack_position
            a[3, 1] = -lever
            a[4, 0] = lever
            a.setflags(write=False)
            self._cache["load_map"] = a
        out = self._cache["load_map"]
        assert isinstance(out, np.ndarray)
        return out

    @property
    def rigid_transfer(self) -> FloatArray:
        """``G = [-R, I]`` (6x12): node-2 displacement relative to the rigid motion of node 1 [-, m]."""
        if "rigid" not in self._cache:
            r = np.eye(6)
            r[0, 4] = self.length
            r[1, 3] = -self.length
            g = np.hstack([-r, np.eye(6)])
            g.setflags(write=False)
            self._cache["rigid"] = g
        out = self._cache["rigid"]
        assert isinstance(out, np.ndarray)
        return out

    @property
    def cantilever_flexibility(self) -> FloatArray:
        """Intact node-2 flexibility ``(K_intact[6:, 6:])^-1`` [m/N, 1/N, rad/(N m)] (computed once)."""
        if "flex" not in self._cache:
            flex = np.linalg.inv(self.intact.stiffness[6:, 6:])
            flex = 0.5 * (flex + flex.T)
            flex.setflags(write=False)
            self._cache["flex"] = flex
        out = self._cache["flex"]
        assert isinstance(out, np.ndarray)
        return out

    def crack_compliance(self) -> FloatArray:
        """Open-crack compliance ``C_c`` (6x6) in the crack frame [SI] (paper 000 section 2)."""
        return open_crack_compliance(
            self.depth_ratio, self.radius, self.material.youngs_modulus, self.material.poisson_ratio
        )

    def flexibility_stiffness(self, crack_compliance: FloatArray, angle: npt.ArrayLike = 0.0) -> FloatArray:
        """Element stiffness (..., 12, 12) in the stationary frame from a crack-frame compliance.

        Parameters
        ----------
        crack_compliance : numpy.ndarray, shape (..., 6, 6)
            Crack compliance in the crack frame, load order P1..P6 [SI].
        angle : array_like
            Shaft angle ``Phi`` [rad] (broadcast against the compliance's leading axes).

        Returns
        -------
        numpy.ndarray
            ``G^T (C_b + B^T C_c B)^-1 G`` [N/m, N, N m/rad].
        """
        b = crack_frame_map(angle) @ self.load_map
        total = self.cantilever_flexibility + np.swapaxes(b, -1, -2) @ crack_compliance @ b
        k22 = np.linalg.inv(total)
        g = self.rigid_transfer
        k = g.T @ k22 @ g
        out: FloatArray = 0.5 * (k + np.swapaxes(k, -1, -2))
        return out

    def section_loads(self, local_displacement: FloatArray, angle: float) -> FloatArray:
        """Crack loads ``P1..P6`` [N, N m] transmitted by the *intact* element at ``local_displacement``.

        The node-2 forces are ``K_intact[6:, :] q``; they are moved to the crack and resolved in the crack
        frame as in the module docstring. Used by the response-dependent breathing laws (sign of ``P5``,
        ratio ``P4/P5``).

        Parameters
        ----------
        local_displacement : numpy.ndarray, shape (12,)
            Element displacements in the stationary frame [m, rad].
        angle : float
            Shaft angle ``Phi`` [rad].
        """
        f2 = self.intact.stiffness[6:, :] @ np.asarray(local_displacement, dtype=np.float64)
        out: FloatArray = crack_frame_map(angle) @ (self.load_map @ f2)
        return out

    # ------------------------------------------------------------------ (b) area-moment-based
    def area_moment_element(
        self, *, area: float, i_xx: float, i_yy: float, i_xy: float, polar: float | None = None
    ) -> ElementMatrices:
        """Element matrices with a reduced section (paper 001): stiffness and modified inertia.

        Parameters
        ----------
        area : float
            Load-bearing area [m^2].
        i_xx, i_yy, i_xy : float
            Centroidal ``int X^2 dA``, ``int Y^2 dA``, ``int X Y dA`` in the stationary frame [m^4].
        polar : float, optional
            Torsion constant [m^4]; default ``i_xx + i_yy`` (the modified polar moment of paper 001).
        """
        section = SectionProperties(
            area=area,
            second_moment_x=i_yy,
            second_moment_y=i_xx,
            product_moment_xy=i_xy,
            torsion_constant=i_xx + i_yy if polar is None else polar,
            shear_coefficient=self.intact_section.shear_coefficient,
        )
        return section_element(length=self.length, section=section, material=self.material, timoshenko=self.timoshenko)

    def open_area_moment_element(self) -> ElementMatrices:
        """Area-moment element of the fully open crack at ``Phi = 0`` (crack normal along +X)."""
        if self.depth_ratio == 0.0:
            return self.intact
        sec = cracked_section(2.0 * self.depth_ratio, self.radius)
        return self.area_moment_element(
            area=sec.area, i_xx=sec.second_moment_parallel, i_yy=sec.second_moment_normal, i_xy=0.0
        )

    # ------------------------------------------------------------------ both
    def open_stiffness(self) -> FloatArray:
        """Stiffness (12x12) of the fully open crack at ``Phi = 0`` for this element's kind [SI]."""
        if self.depth_ratio == 0.0:
            return np.array(self.intact.stiffness)
        if self.kind is ElementKind.FLEXIBILITY:
            return self.flexibility_stiffness(self.crack_compliance(), 0.0)
        return np.array(self.open_area_moment_element().stiffness)


def crack_frame_map(angle: npt.ArrayLike) -> FloatArray:
    """``T_c(Phi)`` (..., 6, 6): stationary section loads to crack loads ``P1..P6`` [-].

    Rows: ``P1 = Fz``, ``P2 = c Fx + s Fy``, ``P3 = -s Fx + c Fy``, ``P4 = c Mx + s My``,
    ``P5 = s Mx - c My``, ``P6 = Mz`` (``c, s = cos Phi, sin Phi``).

    Parameters
    ----------
    angle : array_like
        Shaft angle ``Phi`` [rad].
    """
    phi = np.asarray(angle, dtype=np.float64)
    if phi.ndim == 0:  # scalar fast path
        c0, s0 = math.cos(float(phi)), math.sin(float(phi))
        return np.array(
            [[0, 0, 1, 0, 0, 0], [c0, s0, 0, 0, 0, 0], [-s0, c0, 0, 0, 0, 0],
             [0, 0, 0, c0, s0, 0], [0, 0, 0, s0, -c0, 0], [0, 0, 0, 0, 0, 1]],
            dtype=np.float64,
        )  # fmt: skip
    c, s = np.cos(phi), np.sin(phi)
    t = np.zeros((*phi.shape, 6, 6))
    t[..., 0, 2] = 1.0
    t[..., 1, 0], t[..., 1, 1] = c, s
    t[..., 2, 0], t[..., 2, 1] = -s, c
    t[..., 3, 3], t[..., 3, 4] = c, s
    t[..., 4, 3], t[..., 4, 4] = s, -c
    t[..., 5, 5] = 1.0
    return t


def equivalent_length(depth_ratio: float, radius: float, poisson_ratio: float) -> float:
    """Element length [m] at which (b) adds the same bending flexibility as (a) for the open crack.

    ``L_eq = c55 E / (1/I_xbar - 1/I0)``: the rotation compliance ``c55`` of the crack (a) against the extra
    curvature compliance ``L (1/I_xbar - 1/I0)/E`` of a reduced section over ``L`` (b).

    Parameters
    ----------
    depth_ratio : float
        Crack depth ``a/D`` [-], ``0 < a/D <= 0.5``.
    radius : float
        Shaft radius [m].
    poisson_ratio : float
        Poisson ratio [-].
    """
    c55 = open_crack_compliance(depth_ratio, radius, 1.0, poisson_ratio)[4, 4]
    sec = cracked_section(2.0 * depth_ratio, radius)
    return float(c55 / (1.0 / sec.second_moment_parallel - 1.0 / sec.intact_second_moment))
