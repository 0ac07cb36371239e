"""Rigid disk attached to one shaft node (6 DOF: ux, uy, uz, rx, ry, rz).

Kinetic energy of a rigid axisymmetric disk spinning at ``speed`` about +Z with small tilts rx, ry
(e.g. Lalanne & Ferraris, *Rotordynamics Prediction in Engineering*, 2nd ed. 1998, eq. 1.3):
the equations of motion contain ``Id rx'' + Ip speed ry' `` and ``Id ry'' - Ip speed rx'``, so the disk's
gyroscopic matrix has ``G[rx, ry] = +Ip`` and ``G[ry, rx] = -Ip`` (same convention as the shaft element).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from rotorlab.materials import Material

__all__ = ["Disk", "disk_from_geometry"]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True, kw_only=True)
class Disk:
    """Rigid disk.

    Parameters
    ----------
    mass : float
        Disk mass [kg], >= 0.
    polar_inertia : float
        Polar moment of inertia Ip about the shaft axis [kg m^2], >= 0.
    diametral_inertia : float
        Diametral (transverse) moment of inertia Id about a diameter through the centre [kg m^2], >= 0.
        A rigid body requires Ip <= 2 Id (perpendicular-axis theorem; equality for a thin disk).
    """

    mass: float
    polar_inertia: float
    diametral_inertia: float

    def __post_init__(self) -> None:
        for field, unit in (("mass", "kg"), ("polar_inertia", "kg m^2"), ("diametral_inertia", "kg m^2")):
            value = getattr(self, field)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"Disk.{field} must be finite and >= 0 [{unit}], got {value!r}")
        if self.polar_inertia > 2.0 * self.diametral_inertia * (1.0 + 1e-12):
            raise ValueError(
                "Disk.polar_inertia must be <= 2 * diametral_inertia [kg m^2] for a rigid body, "
                f"got {self.polar_inertia!r} with diametral_inertia {self.diametral_inertia!r}"
            )

    def mass_matrix(self) -> FloatArray:
        """Node mass matrix (6 x 6) [kg, kg m^2]: diag(m, m, m, Id, Id, Ip)."""
        m, ip, idia = self.mass, self.polar_inertia, self.diametral_inertia
        return np.diag([m, m, m, idia, idia, ip])

    def gyroscopic_matrix(self) -> FloatArray:
        """Node gyroscopic matrix per unit spin speed (6 x 6) [kg m^2], skew-symmetric."""
        g = np.zeros((6, 6))
        g[3, 4] = self.polar_inertia
        g[4, 3] = -self.polar_inertia
        return g


def disk_from_geometry(*, outer_diameter: float, inner_diameter: float, thickness: float, material: Material) -> Disk:
    """Uniform annular disk from its geometry.

    Parameters
    ----------
    outer_diameter, inner_diameter : float
        Diameters [m], 0 <= inner < outer (inner is usually the shaft diameter).
    thickness : float
        Axial width [m], > 0.
    material : Material
        Disk material (only the density [kg/m^3] is used).

    Returns
    -------
    Disk
        m = rho pi (Ro^2 - Ri^2) t, Ip = m (Ro^2 + Ri^2) / 2, Id = Ip / 2 + m t^2 / 12.
    """
    if not (math.isfinite(outer_diameter) and outer_diameter > 0.0):
        raise ValueError(f"disk outer_diameter must be finite and > 0 [m], got {outer_diameter!r}")
    if not (math.isfinite(inner_diameter) and 0.0 <= inner_diameter < outer_diameter):
        raise ValueError(f"disk inner_diameter must be in [0, outer_diameter) [m], got {inner_diameter!r}")
    if not (math.isfinite(thickness) and thickness > 0.0):
        raise ValueError(f"disk thickness must be finite and > 0 [m], got {thickness!r}")
    ro, ri = outer_diameter / 2.0, inner_diameter / 2.0
    mass = material.density * math.pi * (ro**2 - ri**2) * thickness
    polar = 0.5 * mass * (ro**2 + ri**2)
    return Disk(mass=mass, polar_inertia=polar, diametral_inertia=0.5 * polar + mass * thickness**2 / 12.0)
