"""Finite-element rotor-bearing model (paper 001 and the general case) and its assembly.

The rotor is a chain of 2-node shaft elements (``rotorlab.elements.shaft``) numbered left to right; node ``i``
sits at ``node_positions[i]`` [m] from the left end. Rigid disks and bearings attach to nodes. Global DOF index
``6 * node + local`` with the local order ``(ux, uy, uz, rx, ry, rz)``; the two DOFs (X, Y) of each pedestal
follow the shaft DOFs in the order of the bearings.

Equations of motion (Mehralian, Firouz-Abadi & Yousefi, paper 001, eq. 1; Nelson 1980):

    M q'' + (C + speed * G) q' + K q = F

Damping ``C`` = bearings + pedestals + fluid damping + Rayleigh structural damping
``rayleigh_alpha * M_s + rayleigh_beta * K_s`` of the shaft and disks (``M_s``, ``K_s`` exclude bearings and
fluid added mass).

Boundary conditions for the rigid-body motions: axial translation is restrained only by the bearings' ``kzz``
and the rigid spin (torsion) is free, as on a real machine. Modal analyses remove these rigid-body modes
(zero stiffness) from their results; ``run_static`` holds ``uz`` and ``rz`` of node 0 (gravity is lateral, so
this restraint carries no load). The elements never couple the axial/torsional DOFs with the lateral ones
(no centroid offset), so the three families are solved as independent blocks when their coupling is zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from rotorlab.elements.bearing import Bearing
from rotorlab.elements.disk import Disk
from rotorlab.elements.shaft import ElementMatrices, tube_element
from rotorlab.materials import Material

if TYPE_CHECKING:
    from rotorlab.cracks.models import CrackModel

__all__ = [
    "CrackSpec",
    "FERotor",
    "FESystem",
    "FluidSpan",
    "ShaftSegment",
    "Unbalance",
    "assemble",
    "cracked_element_stiffness",
    "LATERAL_LOCAL",
]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

LATERAL_LOCAL = (0, 1, 3, 4)
"""Local node DOFs that belong to the lateral (bending) family: ux, uy, rx, ry."""


def _check(owner: str, name: str, value: float, unit: str, *, low: float = 0.0, strict: bool = True) -> None:
    ok = math.isfinite(value) and (value > low if strict else value >= low)
    if not ok:
        bound = f"> {low}" if strict else f">= {low}"
        raise ValueError(f"{owner}.{name} must be finite and {bound} [{unit}], got {value!r}")


@dataclass(frozen=True, slots=True, kw_only=True)
class ShaftSegment:
    """Geometry and material of one shaft element.

    Parameters
    ----------
    length : float
        Element length [m], > 0.
    outer_diameter : float
        Outer diameter [m], > 0.
    inner_diameter : float
        Bore diameter [m], 0 <= inner < outer.
    material : Material
        Element material.
    """

    length: float
    outer_diameter: float
    inner_diameter: float = 0.0
    material: Material

    def __post_init__(self) -> None:
        _check("ShaftSegment", "length", self.length, "m")
        _check("ShaftSegment", "outer_diameter", self.outer_diameter, "m")
        if not (math.isfinite(self.inner_diameter) and 0.0 <= self.inner_diameter < self.outer_diameter):
            raise ValueError(
                f"ShaftSegment.inner_diameter must be in [0, outer_diameter = {self.outer_diameter!r}) [m], "
                f"got {self.inner_diameter!r}"
            )


@dataclass(frozen=True, slots=True, kw_only=True)
class FluidSpan:
    """Fluid added mass and damping distributed over whole elements.

    Parameters
    ----------
    elements : tuple of int
        Indices of the submerged elements.
    added_mass_per_length : float
        Added mass per unit length [kg/m], >= 0 (both lateral directions).
    damping_per_length : float
        Viscous damping per unit length [N s/m^2], >= 0.
    laminar : bool
        False flags a Reynolds number outside the laminar range of the Stokes solution.
    """

    elements: tuple[int, ...]
    added_mass_per_length: float
    damping_per_length: float
    laminar: bool = True

    def __post_init__(self) -> None:
        _check("FluidSpan", "added_mass_per_length", self.added_mass_per_length, "kg/m", strict=False)
        _check("FluidSpan", "damping_per_length", self.damping_per_length, "N s/m^2", strict=False)
        if not self.elements:
            raise ValueError("FluidSpan.elements must name at least one element")


@dataclass(frozen=True, slots=True, kw_only=True)
class Unbalance:
    """Point unbalance at a node (data for response analyses).

    Parameters
    ----------
    node : int
        Node index.
    mass : float
        Unbalance mass [kg], >= 0.
    radius : float
        Radius of the unbalance mass [m], >= 0.
    phase : float
        Angle from the shaft reference (xi axis) to the unbalance [rad].
    """

    node: int
    mass: float
    radius: float
    phase: float = 0.0

    def __post_init__(self) -> None:
        _check("Unbalance", "mass", self.mass, "kg", strict=False)
        _check("Unbalance", "radius", self.radius, "m", strict=False)
        if not math.isfinite(self.phase):
            raise ValueError(f"Unbalance.phase must be finite [rad], got {self.phase!r}")


@dataclass(frozen=True, slots=True, kw_only=True)
class CrackSpec:
    """A transverse crack in one shaft element (the element comes from ``rotorlab.elements.cracked_shaft``).

    Parameters
    ----------
    element : int
        Index of the cracked element (a solid element: ``inner_diameter == 0``).
    crack_position : float
        Axial position of the crack from the element's left node [m], in [0, element length].
    depth_ratio : float
        Crack depth a / D [-] (the crack module enforces its own limit per element kind).
    model : str
        Breathing model name of ``rotorlab.cracks.models`` (open, mayes, gasch, weight_dominated,
        response_dependent).
    kind : str
        ``"flexibility"`` (paper 000 compliance) or ``"area_moment"`` (paper 001 section moments).
    """

    element: int
    crack_position: float
    depth_ratio: float
    model: str = "open"
    kind: str = "flexibility"

    def __post_init__(self) -> None:
        _check("CrackSpec", "crack_position", self.crack_position, "m", strict=False)
        _check("CrackSpec", "depth_ratio", self.depth_ratio, "-", strict=False)
        if self.kind not in ("flexibility", "area_moment"):
            raise ValueError(f"CrackSpec.kind must be 'flexibility' or 'area_moment', got {self.kind!r}")


@dataclass(frozen=True, slots=True, kw_only=True)
class FERotor:
    """Finite-element rotor-bearing model.

    Parameters
    ----------
    shaft : tuple of ShaftSegment
        Elements from the left end to the right end (n_elements >= 1; nodes = n_elements + 1).
    disks : tuple of (int, Disk)
        Rigid disks and the node index each is attached to.
    bearings : tuple of (int, Bearing)
        Supports and their node indices.
    timoshenko : bool
        Timoshenko (True) or Euler-Bernoulli (False) shaft elements.
    rayleigh_alpha : float
        Mass-proportional structural damping coefficient [1/s], >= 0.
    rayleigh_beta : float
        Stiffness-proportional structural damping coefficient [s], >= 0.
    element_overrides : tuple of (int, ElementMatrices)
        Replacement matrices for given elements (e.g. the cracked element), in element DOF order.
    fluid : tuple of FluidSpan
        Fluid added mass and damping.
    unbalances : tuple of Unbalance
        Point unbalances (not used by the free-vibration analyses).
    bow : tuple of float
        Residual bow: lateral (ux, uy) offset of every node [m], flattened (2 * n_nodes) or empty.
    constraints : tuple of int
        Global DOF indices held at zero (rigid supports, e.g. ``6 * node + 0`` and ``+ 1`` for a pinned
        node); they are removed from every analysis.
    crack : CrackSpec or None
        Transverse crack. Its stiffness depends on the shaft angle; ``assemble`` freezes it at
        ``crack_angle`` (default 0: crack at +X, fully open under gravity sag).
    """

    shaft: tuple[ShaftSegment, ...]
    disks: tuple[tuple[int, Disk], ...] = ()
    bearings: tuple[tuple[int, Bearing], ...] = ()
    timoshenko: bool = True
    rayleigh_alpha: float = 0.0
    rayleigh_beta: float = 0.0
    element_overrides: tuple[tuple[int, ElementMatrices], ...] = field(default=(), compare=False)
    fluid: tuple[FluidSpan, ...] = ()
    unbalances: tuple[Unbalance, ...] = ()
    bow: tuple[float, ...] = ()
    constraints: tuple[int, ...] = ()
    crack: CrackSpec | None = None

    def __post_init__(self) -> None:
        if not self.shaft:
            raise ValueError("FERotor.shaft must contain at least one element")
        _check("FERotor", "rayleigh_alpha", self.rayleigh_alpha, "1/s", strict=False)
        _check("FERotor", "rayleigh_beta", self.rayleigh_beta, "s", strict=False)
        n_nodes = len(self.shaft) + 1
        for what, items in (("disks", self.disks), ("bearings", self.bearings)):
            for node, _ in items:
                if not 0 <= node < n_nodes:
                    raise ValueError(f"FERotor.{what}: node {node} outside [0, {n_nodes - 1}]")
        for node in (u.node for u in self.unbalances):
            if not 0 <= node < n_nodes:
                raise ValueError(f"FERotor.unbalances: node {node} outside [0, {n_nodes - 1}]")
        n_el = len(self.shaft)
        for idx in [i for i, _ in self.element_overrides] + [i for f in self.fluid for i in f.elements]:
            if not 0 <= idx < n_el:
                raise ValueError(f"FERotor: element index {idx} outside [0, {n_el - 1}]")
        if any(not 0 <= d < self.n_dof for d in self.constraints):
            raise ValueError(f"FERotor.constraints: DOF indices must be in [0, {self.n_dof - 1}]")
        if self.crack is not None:
            self._check_crack(self.crack)
        if self.bow and len(self.bow) != 2 * n_nodes:
            raise ValueError(f"FERotor.bow must have 2 * n_nodes = {2 * n_nodes} entries [m], got {len(self.bow)}")

    def _check_crack(self, crack: CrackSpec) -> None:
        n_el = len(self.shaft)
        if not 0 <= crack.element < n_el:
            raise ValueError(f"FERotor.crack.element {crack.element} outside [0, {n_el - 1}]")
        seg = self.shaft[crack.element]
        if seg.inner_diameter != 0.0:
            raise ValueError("FERotor.crack: the cracked element must be solid (inner_diameter = 0 [m])")
        if crack.crack_position > seg.length:
            raise ValueError(
                f"FERotor.crack.crack_position must be <= element length {seg.length} [m], got {crack.crack_position}"
            )

    @property
    def n_nodes(self) -> int:
        """Number of shaft nodes."""
        return len(self.shaft) + 1

    @property
    def n_dof(self) -> int:
        """Number of DOFs: 6 per node plus 2 per pedestal."""
        return 6 * self.n_nodes + 2 * sum(b.has_pedestal for _, b in self.bearings)

    @property
    def node_positions(self) -> FloatArray:
        """Axial node coordinates from the left end [m]."""
        return np.concatenate([[0.0], np.cumsum([s.length for s in self.shaft])])


@dataclass(frozen=True, slots=True, kw_only=True)
class FESystem:
    """Assembled global matrices of an :class:`FERotor` (dense, global DOF order).

    Attributes
    ----------
    mass, stiffness, damping, gyroscopic : ndarray, shape (n_dof, n_dof)
        M [kg, kg m, kg m^2], K [N/m, N, N m], C [N s/m, ...], G per unit speed [kg m^2].
    node_positions : ndarray, shape (n_nodes,)
        Axial node coordinates [m].
    families : dict of str to ndarray of int
        Global DOF indices of the ``"lateral"`` (ux, uy, rx, ry and pedestals), ``"axial"`` (uz) and
        ``"torsional"`` (rz) families, without the constrained DOFs.
    constrained : ndarray of int
        DOFs held at zero (``FERotor.constraints``).
    """

    mass: FloatArray
    stiffness: FloatArray
    damping: FloatArray
    gyroscopic: FloatArray
    node_positions: FloatArray
    families: dict[str, IntArray]
    constrained: IntArray

    @property
    def n_nodes(self) -> int:
        """Number of shaft nodes."""
        return int(self.node_positions.size)


def crack_model(rotor: FERotor) -> CrackModel:
    """The breathing model of the rotor's crack, on its cracked element (``rotorlab.cracks.models``).

    Raises
    ------
    ValueError
        If the rotor has no crack.
    """
    from rotorlab.cracks.models import make_crack_model
    from rotorlab.elements.cracked_shaft import CrackedShaft, ElementKind

    spec = rotor.crack
    if spec is None:
        raise ValueError("rotor has no crack")
    seg = rotor.shaft[spec.element]
    shaft = CrackedShaft(
        length=seg.length,
        radius=seg.outer_diameter / 2.0,
        material=seg.material,
        depth_ratio=spec.depth_ratio,
        crack_position=spec.crack_position,
        kind=ElementKind(spec.kind),
        timoshenko=rotor.timoshenko,
    )
    return make_crack_model(spec.model, shaft)


def cracked_element_stiffness(rotor: FERotor, crack_angle: float) -> FloatArray:
    """Stiffness (12 x 12) of the cracked element at shaft angle ``crack_angle`` [rad] (stationary frame).

    Response-dependent models are evaluated for the static sag alone.
    """
    return np.asarray(crack_model(rotor).stiffness(crack_angle, None), dtype=np.float64)


def gravity_load(rotor: FERotor, gravity: float) -> FloatArray:
    """Global weight vector [N, N m] of the shaft, disks and pedestals for ``gravity`` [m/s^2] along +X."""
    n = rotor.n_dof
    m_weight, _, _ = _structure(rotor, n)
    for k, (_, b) in enumerate(b for b in rotor.bearings if b[1].has_pedestal):
        dof = 6 * rotor.n_nodes + 2 * k
        m_weight[dof, dof] = b.pedestal_mass
    accel = np.zeros(n)
    accel[0 : 6 * rotor.n_nodes : 6] = gravity
    accel[6 * rotor.n_nodes :: 2] = gravity
    return np.asarray(m_weight @ accel, dtype=np.float64)


def _element_matrices(rotor: FERotor) -> list[ElementMatrices]:
    overrides = dict(rotor.element_overrides)
    cache: dict[tuple[float, float, float, Material], ElementMatrices] = {}
    out = []
    for i, seg in enumerate(rotor.shaft):
        if i in overrides:
            out.append(overrides[i])
            continue
        key = (seg.length, seg.outer_diameter, seg.inner_diameter, seg.material)
        if key not in cache:
            cache[key] = tube_element(
                length=seg.length,
                outer_diameter=seg.outer_diameter,
                inner_diameter=seg.inner_diameter,
                material=seg.material,
                timoshenko=rotor.timoshenko,
            )
        out.append(cache[key])
    return out


def _fluid_matrix(length: float) -> FloatArray:
    """Consistent lateral 'mass' pattern integral N^T N dz (12 x 12) of a unit distributed load per length."""
    ell = length
    plane = (ell / 420.0) * np.array(
        [
            [156, 22 * ell, 54, -13 * ell],
            [22 * ell, 4 * ell**2, 13 * ell, -3 * ell**2],
            [54, 13 * ell, 156, -22 * ell],
            [-13 * ell, -3 * ell**2, -22 * ell, 4 * ell**2],
        ]
    )
    out = np.zeros((12, 12))
    out[np.ix_((0, 4, 6, 10), (0, 4, 6, 10))] = plane
    sign = np.array([1.0, -1.0, 1.0, -1.0])
    out[np.ix_((1, 3, 7, 9), (1, 3, 7, 9))] = plane * np.outer(sign, sign)
    return out


def _structure(rotor: FERotor, n: int, crack_angle: float = 0.0) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Shaft + disk mass, stiffness and gyroscopic matrices (n x n); a crack is frozen at ``crack_angle``."""
    m = np.zeros((n, n))
    k = np.zeros((n, n))
    g = np.zeros((n, n))
    for i, el in enumerate(_element_matrices(rotor)):
        sl = slice(6 * i, 6 * i + 12)
        m[sl, sl] += el.mass
        k[sl, sl] += el.stiffness
        g[sl, sl] += el.gyroscopic
    if rotor.crack is not None:
        i = rotor.crack.element
        sl = slice(6 * i, 6 * i + 12)
        k[sl, sl] += cracked_element_stiffness(rotor, crack_angle) - _element_matrices(rotor)[i].stiffness
    for node, disk in rotor.disks:
        sl = slice(6 * node, 6 * node + 6)
        m[sl, sl] += disk.mass_matrix()
        g[sl, sl] += disk.gyroscopic_matrix()
    return m, k, g


def _add_bearings(rotor: FERotor, m: FloatArray, k: FloatArray, c: FloatArray) -> list[int]:
    """Add bearings (and pedestals) in place; returns the pedestal DOF indices."""
    pedestal_dofs: list[int] = []
    next_dof = 6 * rotor.n_nodes
    for node, b in rotor.bearings:
        shaft = np.array([6 * node, 6 * node + 1])
        kb, cb = b.lateral_stiffness(), b.lateral_damping()
        k[np.ix_(shaft, shaft)] += kb
        c[np.ix_(shaft, shaft)] += cb
        k[6 * node + 2, 6 * node + 2] += b.kzz
        c[6 * node + 2, 6 * node + 2] += b.czz
        if b.has_pedestal:
            ped = np.array([next_dof, next_dof + 1])
            next_dof += 2
            pedestal_dofs.extend(int(d) for d in ped)
            for mat, coeff, ground in ((k, kb, b.pedestal_stiffness), (c, cb, b.pedestal_damping)):
                mat[np.ix_(shaft, ped)] -= coeff
                mat[np.ix_(ped, shaft)] -= coeff
                mat[np.ix_(ped, ped)] += coeff + ground * np.eye(2)
            m[ped, ped] += b.pedestal_mass
    return pedestal_dofs


def assemble(rotor: FERotor, *, crack_angle: float = 0.0) -> FESystem:
    """Assemble the global M, K, C, G of a rotor.

    Parameters
    ----------
    rotor : FERotor
        The model.
    crack_angle : float
        Shaft angle Phi at which a crack's stiffness is frozen [rad] (0: crack normal along +X, open under
        gravity). The cracked element keeps the intact mass (flexibility kind).

    Returns
    -------
    FESystem
        Dense matrices in global DOF order (6 per node, then 2 per pedestal).
    """
    n = rotor.n_dof
    m, k, g = _structure(rotor, n, crack_angle)
    c = rotor.rayleigh_alpha * m + rotor.rayleigh_beta * k
    lengths = [s.length for s in rotor.shaft]
    for span in rotor.fluid:
        for i in span.elements:
            pattern = _fluid_matrix(lengths[i])
            sl = slice(6 * i, 6 * i + 12)
            m[sl, sl] += span.added_mass_per_length * pattern
            c[sl, sl] += span.damping_per_length * pattern
    pedestal = _add_bearings(rotor, m, k, c)
    nodes = np.arange(rotor.n_nodes)
    lateral = np.sort(np.concatenate([(6 * nodes[:, None] + np.array(LATERAL_LOCAL)).ravel(), pedestal]))
    fixed = np.array(sorted(set(rotor.constraints)), dtype=np.int64)
    families = {
        name: np.setdiff1d(idx, fixed).astype(np.int64)
        for name, idx in (("lateral", lateral), ("axial", 6 * nodes + 2), ("torsional", 6 * nodes + 5))
    }
    return FESystem(
        mass=m,
        stiffness=k,
        damping=c,
        gyroscopic=g,
        node_positions=rotor.node_positions,
        families=families,
        constrained=fixed,
    )
