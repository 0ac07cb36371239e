"""Linear-elastic isotropic materials for the finite-element rotor.

All quantities are SI: density [kg/m^3], moduli [Pa], Poisson ratio [-].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Material", "STEEL", "ALUMINIUM_PAPER_001"]


@dataclass(frozen=True, slots=True, kw_only=True)
class Material:
    """Isotropic linear-elastic material.

    Parameters
    ----------
    density : float
        Mass density [kg/m^3], > 0.
    youngs_modulus : float
        Young's modulus E [Pa], > 0.
    shear_modulus : float
        Shear modulus G [Pa]; thermodynamic stability of an isotropic solid requires a Poisson ratio
        nu = E / (2 G) - 1 in (-1, 0.5], i.e. E / 3 <= G < infinity.
    name : str
        Free-form label (used by the TOML loader to report errors).
    """

    density: float
    youngs_modulus: float
    shear_modulus: float
    name: str = ""

    def __post_init__(self) -> None:
        for field, unit in (("density", "kg/m^3"), ("youngs_modulus", "Pa"), ("shear_modulus", "Pa")):
            value = getattr(self, field)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"Material.{field} must be finite and > 0 [{unit}], got {value!r}")
        if self.shear_modulus < self.youngs_modulus / 3.0:
            raise ValueError(
                "Material.shear_modulus must be >= youngs_modulus / 3 [Pa] (Poisson ratio <= 0.5), "
                f"got {self.shear_modulus!r} with youngs_modulus {self.youngs_modulus!r}"
            )

    @property
    def poisson_ratio(self) -> float:
        """Poisson ratio nu = E / (2 G) - 1 [-]."""
        return self.youngs_modulus / (2.0 * self.shear_modulus) - 1.0

    @classmethod
    def from_poisson(cls, *, density: float, youngs_modulus: float, poisson_ratio: float, name: str = "") -> Material:
        """Build a material from E [Pa] and the Poisson ratio nu [-] in (-1, 0.5]; G = E / (2 (1 + nu))."""
        if not (math.isfinite(poisson_ratio) and -1.0 < poisson_ratio <= 0.5):
            raise ValueError(f"Material.poisson_ratio must be in (-1, 0.5] [-], got {poisson_ratio!r}")
        return cls(
            density=density,
            youngs_modulus=youngs_modulus,
            shear_modulus=youngs_modulus / (2.0 * (1.0 + poisson_ratio)),
            name=name,
        )


STEEL = Material.from_poisson(density=7810.0, youngs_modulus=2.11e11, poisson_ratio=0.3, name="steel")
"""Structural steel (7810 kg/m^3, E = 211 GPa, nu = 0.3)."""

ALUMINIUM_PAPER_001 = Material.from_poisson(density=2700.0, youngs_modulus=70e9, poisson_ratio=0.33, name="aluminium")
"""Aluminium of paper 001 Table 1 (rho = 2700 kg/m^3, E = 70 GPa); the paper gives no Poisson ratio, the
value nu = 0.33 (typical of aluminium alloys) is our assumption."""
