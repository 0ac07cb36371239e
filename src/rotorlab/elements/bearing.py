"""Linear bearing / support connecting a shaft node to ground, optionally through a pedestal mass.

The bearing force on the shaft node is ``-(K_b (u - u_p) + C_b (u' - u_p'))`` on the lateral pair
(ux, uy) with

    K_b = [[kxx, kxy], [kyx, kyy]],   C_b = [[cxx, cxy], [cyx, cyy]],

(``kxy`` = force along X per unit displacement along Y), plus ``-(kzz uz + czz uz')`` axially. Without a
pedestal ``u_p = 0``. With a pedestal (mass ``m_p`` with two DOFs X, Y) the pedestal sits on ground through an
isotropic spring ``pedestal_stiffness`` and damper ``pedestal_damping``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

__all__ = ["Bearing"]

FloatArray = npt.NDArray[np.float64]

_STIFFNESS = ("kxx", "kyy", "kxy", "kyx", "kzz")
_DAMPING = ("cxx", "cyy", "cxy", "cyx", "czz")


@dataclass(frozen=True, slots=True, kw_only=True)
class Bearing:
    """Linear support with cross-coupled stiffness and damping.

    Parameters
    ----------
    kxx, kyy, kxy, kyx : float
        Lateral stiffness coefficients [N/m]; direct terms >= 0, cross terms any sign.
    cxx, cyy, cxy, cyx : float
        Lateral damping coefficients [N s/m]; direct terms >= 0, cross terms any sign.
    kzz : float
        Axial stiffness [N/m], >= 0.
    czz : float
        Axial damping [N s/m], >= 0.
    pedestal_mass : float
        Pedestal mass [kg], >= 0 (0: bearing on rigid ground).
    pedestal_stiffness : float
        Pedestal-to-ground stiffness [N/m], > 0 when ``pedestal_mass > 0``.
    pedestal_damping : float
        Pedestal-to-ground damping [N s/m], >= 0.
    """

    kxx: float = 0.0
    kyy: float = 0.0
    kxy: float = 0.0
    kyx: float = 0.0
    cxx: float = 0.0
    cyy: float = 0.0
    cxy: float = 0.0
    cyx: float = 0.0
    kzz: float = 0.0
    czz: float = 0.0
    pedestal_mass: float = 0.0
    pedestal_stiffness: float = 0.0
    pedestal_damping: float = 0.0

    def __post_init__(self) -> None:
        for field in (*_STIFFNESS, *_DAMPING, "pedestal_mass", "pedestal_stiffness", "pedestal_damping"):
            value = getattr(self, field)
            if not math.isfinite(value):
                raise ValueError(f"Bearing.{field} must be finite, got {value!r}")
        units = {"k": "N/m", "c": "N s/m"}
        for field in ("kxx", "kyy", "kzz", "cxx", "cyy", "czz"):
            if getattr(self, field) < 0.0:
                raise ValueError(f"Bearing.{field} must be >= 0 [{units[field[0]]}], got {getattr(self, field)!r}")
        for field, unit in (
            ("pedestal_mass", "kg"),
            ("pedestal_stiffness", "N/m"),
            ("pedestal_damping", "N s/m"),
        ):
            if getattr(self, field) < 0.0:
                raise ValueError(f"Bearing.{field} must be >= 0 [{unit}], got {getattr(self, field)!r}")
        if self.pedestal_mass > 0.0 and self.pedestal_stiffness <= 0.0:
            raise ValueError(
                f"Bearing.pedestal_stiffness must be > 0 [N/m] when pedestal_mass > 0, got {self.pedestal_stiffness!r}"
            )

    @property
    def has_pedestal(self) -> bool:
        """True when the bearing carries a pedestal mass (two extra DOFs: pedestal X, Y)."""
        return self.pedestal_mass > 0.0

    def lateral_stiffness(self) -> FloatArray:
        """2 x 2 lateral stiffness [[kxx, kxy], [kyx, kyy]] [N/m]."""
        return np.array([[self.kxx, self.kxy], [self.kyx, self.kyy]])

    def lateral_damping(self) -> FloatArray:
        """2 x 2 lateral damping [[cxx, cxy], [cyx, cyy]] [N s/m]."""
        return np.array([[self.cxx, self.cxy], [self.cyx, self.cyy]])
