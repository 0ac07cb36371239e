r"""Two-node, 12-DOF rotating beam element (Timoshenko, optionally Euler-Bernoulli).

Node DOF order (CONTRIBUTING.md): ``(ux, uy, uz, rx, ry, rz)``; element DOFs are node 1 then node 2, so the
element vector is ``q = [ux1, uy1, uz1, rx1, ry1, rz1, ux2, ..., rz2]``. Z is the shaft axis, X vertical.

Kinematics (right-handed rotations about the stationary axes):

* bending in the X-Z plane: deflection ``ux(z)``, section rotation ``ry ~ dux/dz`` (equal in Euler-Bernoulli);
* bending in the Y-Z plane: deflection ``uy(z)``, section rotation ``rx ~ -duy/dz``;
* axial ``uz`` (linear shape functions), torsion ``rz`` (linear shape functions).

Cross-section moments (centroidal, stationary frame; area element dA at (X, Y)):

* ``second_moment_x`` :math:`I_X = \int Y^2 dA` (about the X axis; resists bending in the **Y-Z** plane),
* ``second_moment_y`` :math:`I_Y = \int X^2 dA` (about the Y axis; resists bending in the **X-Z** plane),
* ``product_moment_xy`` :math:`I_{XY} = \int X Y dA`.

How :math:`I_{XY}` enters. The axial strain of a fibre is
:math:`\varepsilon = -(X \kappa_X + Y \kappa_Y)` with the curvatures :math:`\kappa_X = \psi_X'`,
:math:`\kappa_Y = \psi_Y'` of the two bending planes (``psi_X = ry``, ``psi_Y = -rx``), so the bending energy
density per length is

.. math:: \tfrac12 E\,[\kappa_X\ \kappa_Y]\,\mathbf{J}\,[\kappa_X\ \kappa_Y]^T,\qquad
          \mathbf{J} = \begin{bmatrix} I_Y & I_{XY}\\ I_{XY} & I_X \end{bmatrix}.

A non-zero :math:`I_{XY}` therefore couples ux/ry with uy/rx in the stiffness matrix (and, through the rotary
inertia :math:`\rho\mathbf{J}`, in the mass matrix). The element is built in the principal axes of
:math:`\mathbf{J}` (eigenvectors :math:`n_1, n_2`, eigenvalues :math:`I_1, I_2`): each principal plane gets
the exact Timoshenko interpolation with its own shear parameter
:math:`\Phi_k = 12 E I_k / (\kappa G A L^2)`, and the plane matrices are rotated back with
:math:`n_k n_k^T`. For an isotropic section (:math:`I_X = I_Y`, :math:`I_{XY} = 0`) this reduces to the
classical element (Nelson 1980). The gyroscopic matrix uses the polar moment :math:`I_p = I_X + I_Y` and the
mean shear parameter of the two planes (exact for isotropic sections).

Note: some texts (e.g. the breathing tables of the project's physics reference) label the moment by the
direction of the deflection it resists; here the label is the axis the moment is taken *about*, so the moment
that resists gravity sag (deflection along X) is ``second_moment_y``.

Shape functions are the exact static Timoshenko interpolation (Friedman & Kosmatka, Comput. Struct. 47 (1993)
663-670; Nelson, J. Mech. Des. 102 (1980) 793-803); matrices are integrated with 6-point Gauss-Legendre
quadrature, which is exact for the polynomial integrands (degree <= 6). The gyroscopic term enters the
equations of motion as ``M qdd + (C + speed * G) qd + K q = F`` with ``G`` skew-symmetric; for a rigid slice
the row of ``rx`` reads ``+ rho Ip speed * d(ry)/dt`` (spin about +Z).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from rotorlab.materials import Material

__all__ = [
    "ElementMatrices",
    "SectionProperties",
    "circular_section",
    "cowper_shear_coefficient",
    "section_element",
    "tube_element",
]

FloatArray = npt.NDArray[np.float64]

N_ELEMENT_DOF: Final = 12
_GAUSS_POINTS, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(6)
_XI: Final = 0.5 * (_GAUSS_POINTS + 1.0)
_W: Final = 0.5 * _GAUSS_WEIGHTS

# Element DOF indices of the two bending planes, ordered (w1, psi1, w2, psi2); psi_X = +ry, psi_Y = -rx.
_PLANE_X_DOF: Final = (0, 4, 6, 10)
_PLANE_Y_DOF: Final = (1, 3, 7, 9)
_PLANE_Y_SIGN: Final = np.array([1.0, -1.0, 1.0, -1.0])


@dataclass(frozen=True, slots=True, kw_only=True)
class SectionProperties:
    """Cross-section properties of a beam element (centroidal, stationary frame).

    Parameters
    ----------
    area : float
        Load-bearing area A [m^2], > 0.
    second_moment_x : float
        I_X = integral of Y^2 dA [m^4], > 0; resists bending in the Y-Z plane (uy, rx).
    second_moment_y : float
        I_Y = integral of X^2 dA [m^4], > 0; resists bending in the X-Z plane (ux, ry).
    product_moment_xy : float
        I_XY = integral of X Y dA [m^4]; must satisfy I_XY^2 < I_X I_Y (positive-definite tensor).
    torsion_constant : float
        Saint-Venant torsion constant J [m^4], > 0 (J = I_X + I_Y for a circular tube).
    shear_coefficient : float
        Timoshenko shear coefficient kappa [-], in (0, 1].
    """

    area: float
    second_moment_x: float
    second_moment_y: float
    product_moment_xy: float = 0.0
    torsion_constant: float
    shear_coefficient: float

    def __post_init__(self) -> None:
        for field in ("area", "second_moment_x", "second_moment_y", "torsion_constant"):
            value = getattr(self, field)
            unit = "m^2" if field == "area" else "m^4"
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"SectionProperties.{field} must be finite and > 0 [{unit}], got {value!r}")
        if not (0.0 < self.shear_coefficient <= 1.0):
            raise ValueError(
                f"SectionProperties.shear_coefficient must be in (0, 1] [-], got {self.shear_coefficient!r}"
            )
        ixy = self.product_moment_xy
        if not (math.isfinite(ixy) and ixy * ixy < self.second_moment_x * self.second_moment_y):
            raise ValueError(
                "SectionProperties.product_moment_xy must satisfy I_XY^2 < I_X I_Y [m^8], "
                f"got I_XY = {ixy!r} with I_X = {self.second_moment_x!r}, I_Y = {self.second_moment_y!r}"
            )

    @property
    def polar_moment(self) -> float:
        """Polar second moment I_p = I_X + I_Y [m^4] (rotary and torsional inertia per unit density)."""
        return self.second_moment_x + self.second_moment_y


@dataclass(frozen=True, slots=True, kw_only=True)
class ElementMatrices:
    """Element matrices in element DOF order (12 x 12).

    Attributes
    ----------
    mass : ndarray, shape (12, 12)
        Consistent mass incl. rotary inertia [kg, kg m, kg m^2].
    stiffness : ndarray, shape (12, 12)
        Stiffness [N/m, N, N m].
    gyroscopic : ndarray, shape (12, 12)
        Gyroscopic matrix G per unit spin speed [kg m^2] (skew-symmetric); the damping-like term is
        ``speed * G @ qdot``.
    """

    mass: FloatArray
    stiffness: FloatArray
    gyroscopic: FloatArray


def cowper_shear_coefficient(outer_diameter: float, inner_diameter: float, poisson_ratio: float) -> float:
    """Shear coefficient of a hollow circular section, Cowper (J. Appl. Mech. 33 (1966) 335-340), Table 1.

    Parameters
    ----------
    outer_diameter, inner_diameter : float
        Diameters [m]; ``0 <= inner_diameter < outer_diameter``.
    poisson_ratio : float
        Poisson ratio nu [-].

    Returns
    -------
    float
        kappa = 6 (1 + nu)(1 + m^2)^2 / ((7 + 6 nu)(1 + m^2)^2 + (20 + 12 nu) m^2), m = d_i / d_o [-];
        6 (1 + nu) / (7 + 6 nu) for a solid section.
    """
    m2 = (inner_diameter / outer_diameter) ** 2
    nu = poisson_ratio
    return 6.0 * (1.0 + nu) * (1.0 + m2) ** 2 / ((7.0 + 6.0 * nu) * (1.0 + m2) ** 2 + (20.0 + 12.0 * nu) * m2)


def circular_section(
    outer_diameter: float, inner_diameter: float = 0.0, *, poisson_ratio: float = 0.3
) -> SectionProperties:
    """Section properties of a solid or hollow circular tube.

    Parameters
    ----------
    outer_diameter : float
        Outer diameter [m], > 0.
    inner_diameter : float
        Inner diameter [m], 0 <= inner_diameter < outer_diameter.
    poisson_ratio : float
        Poisson ratio [-] used by the Cowper shear coefficient.
    """
    if not (math.isfinite(outer_diameter) and outer_diameter > 0.0):
        raise ValueError(f"outer_diameter must be finite and > 0 [m], got {outer_diameter!r}")
    if not (math.isfinite(inner_diameter) and 0.0 <= inner_diameter < outer_diameter):
        raise ValueError(
            f"inner_diameter must be in [0, outer_diameter = {outer_diameter!r}) [m], got {inner_diameter!r}"
        )
    area = math.pi / 4.0 * (outer_diameter**2 - inner_diameter**2)
    inertia = math.pi / 64.0 * (outer_diameter**4 - inner_diameter**4)
    return SectionProperties(
        area=area,
        second_moment_x=inertia,
        second_moment_y=inertia,
        torsion_constant=2.0 * inertia,
        shear_coefficient=cowper_shear_coefficient(outer_diameter, inner_diameter, poisson_ratio),
    )


def _plane_shape_functions(length: float, phi: float) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Exact Timoshenko interpolation of one bending plane at the Gauss points.

    DOFs ``(w1, psi1, w2, psi2)``; returns ``N`` (deflection), ``dN/dz``, ``P`` (rotation), ``dP/dz``, each of
    shape (n_gauss, 4). ``phi = 0`` gives the Hermite cubics with ``P = dN/dz`` (Euler-Bernoulli).
    """
    x = _XI
    ell = length
    c = 1.0 / (1.0 + phi)
    n = c * np.stack(
        [
            2 * x**3 - 3 * x**2 - phi * x + 1 + phi,
            ell * (x**3 - (2 + phi / 2) * x**2 + (1 + phi / 2) * x),
            -2 * x**3 + 3 * x**2 + phi * x,
            ell * (x**3 - (1 - phi / 2) * x**2 - (phi / 2) * x),
        ],
        axis=1,
    )
    dn = (c / ell) * np.stack(
        [
            6 * x**2 - 6 * x - phi + 0 * x,
            ell * (3 * x**2 - (4 + phi) * x + (1 + phi / 2)),
            -6 * x**2 + 6 * x + phi,
            ell * (3 * x**2 - (2 - phi) * x - phi / 2),
        ],
        axis=1,
    )
    p = c * np.stack(
        [
            (6 / ell) * (x**2 - x),
            3 * x**2 - (4 + phi) * x + 1 + phi,
            -(6 / ell) * (x**2 - x),
            3 * x**2 - (2 - phi) * x,
        ],
        axis=1,
    )
    dp = (c / ell) * np.stack(
        [
            (6 / ell) * (2 * x - 1),
            6 * x - (4 + phi),
            -(6 / ell) * (2 * x - 1),
            6 * x - (2 - phi),
        ],
        axis=1,
    )
    return n, dn, p, dp


def _gram(a: FloatArray, b: FloatArray, length: float) -> FloatArray:
    """Quadrature of ``integral a^T b dz`` for shape-function tables of shape (n_gauss, 4)."""
    return np.asarray(length * np.einsum("g,gi,gj->ij", _W, a, b), dtype=np.float64)


def _plane_matrices(
    length: float, inertia: float, section: SectionProperties, material: Material, timoshenko: bool
) -> tuple[FloatArray, FloatArray]:
    """Stiffness and mass (translational + rotary) of one principal plane, DOFs (w1, psi1, w2, psi2)."""
    shear_stiffness = section.shear_coefficient * material.shear_modulus * section.area
    phi = 12.0 * material.youngs_modulus * inertia / (shear_stiffness * length**2) if timoshenko else 0.0
    n, dn, p, dp = _plane_shape_functions(length, phi)
    stiffness = material.youngs_modulus * inertia * _gram(dp, dp, length)
    if timoshenko:
        gamma = dn - p
        stiffness = stiffness + shear_stiffness * _gram(gamma, gamma, length)
    mass = material.density * (section.area * _gram(n, n, length) + inertia * _gram(p, p, length))
    return stiffness, mass


def _bending_selectors() -> tuple[FloatArray, FloatArray]:
    """Signed selection matrices (4 x 12) from element DOFs to the plane DOFs (w1, psi1, w2, psi2)."""
    sel_x = np.zeros((4, N_ELEMENT_DOF))
    sel_y = np.zeros((4, N_ELEMENT_DOF))
    sel_x[np.arange(4), _PLANE_X_DOF] = 1.0
    sel_y[np.arange(4), _PLANE_Y_DOF] = _PLANE_Y_SIGN
    return sel_x, sel_y


_SEL_X, _SEL_Y = _bending_selectors()


def _axial_torsion(length: float, section: SectionProperties, material: Material) -> tuple[FloatArray, FloatArray]:
    """Axial (uz) and torsional (rz) stiffness and consistent mass, linear shape functions."""
    k = np.zeros((N_ELEMENT_DOF, N_ELEMENT_DOF))
    m = np.zeros((N_ELEMENT_DOF, N_ELEMENT_DOF))
    bar_k = np.array([[1.0, -1.0], [-1.0, 1.0]])
    bar_m = np.array([[2.0, 1.0], [1.0, 2.0]]) * (length / 6.0)
    for dof, stiff, inertia in (
        ((2, 8), material.youngs_modulus * section.area, material.density * section.area),
        ((5, 11), material.shear_modulus * section.torsion_constant, material.density * section.polar_moment),
    ):
        idx = np.ix_(dof, dof)
        k[idx] = stiff / length * bar_k
        m[idx] = inertia * bar_m
    return k, m


def section_element(
    *, length: float, section: SectionProperties, material: Material, timoshenko: bool = True
) -> ElementMatrices:
    """Mass, stiffness and gyroscopic matrices of a shaft element from explicit section properties.

    Parameters
    ----------
    length : float
        Element length L [m], > 0.
    section : SectionProperties
        Area [m^2], I_X, I_Y, I_XY, torsion constant [m^4], shear coefficient [-]. A non-zero I_XY couples the
        two bending planes (see the module docstring).
    material : Material
        Density [kg/m^3], Young's and shear moduli [Pa].
    timoshenko : bool
        True: Timoshenko beam (shear deformation); False: Euler-Bernoulli (Phi = 0). Rotary inertia is
        included in both cases (Rayleigh beam when False).

    Returns
    -------
    ElementMatrices
        12 x 12 matrices in element DOF order.
    """
    if not (math.isfinite(length) and length > 0.0):
        raise ValueError(f"length must be finite and > 0 [m], got {length!r}")
    tensor = np.array(
        [
            [section.second_moment_y, section.product_moment_xy],
            [section.product_moment_xy, section.second_moment_x],
        ]
    )
    principal, directions = np.linalg.eigh(tensor)
    stiffness, mass = _axial_torsion(length, section, material)
    for inertia, direction in zip(principal, directions.T, strict=True):
        # Deflection/rotation along the principal direction n: w_n = n_X w_X + n_Y w_Y in each slot.
        sel = direction[0] * _SEL_X + direction[1] * _SEL_Y
        k_plane, m_plane = _plane_matrices(length, float(inertia), section, material, timoshenko)
        stiffness += sel.T @ k_plane @ sel
        mass += sel.T @ m_plane @ sel
    gyroscopic = _gyroscopic(length, section, material, timoshenko)
    return ElementMatrices(mass=0.5 * (mass + mass.T), stiffness=0.5 * (stiffness + stiffness.T), gyroscopic=gyroscopic)


def _gyroscopic(length: float, section: SectionProperties, material: Material, timoshenko: bool) -> FloatArray:
    """G = rho Ip integral (N_rx^T N_ry - N_ry^T N_rx) dz, rotation fields from the mean-Phi interpolation."""
    mean_inertia = 0.5 * (section.second_moment_x + section.second_moment_y)
    shear_stiffness = section.shear_coefficient * material.shear_modulus * section.area
    phi = 12.0 * material.youngs_modulus * mean_inertia / (shear_stiffness * length**2) if timoshenko else 0.0
    _, _, p, _ = _plane_shape_functions(length, phi)
    rot_y = p @ _SEL_X  # ry(z) = psi_X(z)
    rot_x = -(p @ _SEL_Y)  # rx(z) = -psi_Y(z)
    half = _gram(rot_x, rot_y, length)
    return np.asarray(material.density * section.polar_moment * (half - half.T), dtype=np.float64)


def tube_element(
    *,
    length: float,
    outer_diameter: float,
    inner_diameter: float = 0.0,
    material: Material,
    timoshenko: bool = True,
) -> ElementMatrices:
    """Matrices of a uniform hollow or solid circular shaft element.

    Parameters
    ----------
    length : float
        Element length [m].
    outer_diameter, inner_diameter : float
        Diameters [m]; inner 0 for a solid shaft.
    material : Material
        Element material; its Poisson ratio sets the Cowper shear coefficient.
    timoshenko : bool
        Timoshenko (True) or Euler-Bernoulli (False) bending.
    """
    section = circular_section(outer_diameter, inner_diameter, poisson_ratio=material.poisson_ratio)
    return section_element(length=length, section=section, material=material, timoshenko=timoshenko)
