"""Finite elements: shaft (Timoshenko / Euler-Bernoulli), disk, bearing, cracked shaft element, fluid forces.

Names are imported on first use; import from the defining modules for static typing.
"""

from rotorlab._lazy import attach

_EXPORTS = {
    **dict.fromkeys(
        [
            "ElementMatrices",
            "SectionProperties",
            "circular_section",
            "cowper_shear_coefficient",
            "section_element",
            "tube_element",
        ],
        "rotorlab.elements.shaft",
    ),
    **dict.fromkeys(["Disk", "disk_from_geometry"], "rotorlab.elements.disk"),
    "Bearing": "rotorlab.elements.bearing",
    **dict.fromkeys(["CrackedShaft", "ElementKind"], "rotorlab.elements.cracked_shaft"),
    **dict.fromkeys(["FluidCoefficients", "FluidProperties", "fluid_coefficients"], "rotorlab.elements.fluid"),
}
__getattr__, __dir__, __all__ = attach(__name__, _EXPORTS)
