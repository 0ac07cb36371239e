"""Rotor models: the open-crack de Laval rotor (paper 000), the finite-element rotor-bearing model (paper 001)
and the Cardan twin-rotor in a viscous fluid (paper 002). Names are imported on first use.
"""

from rotorlab._lazy import attach

_EXPORTS = {
    "DeLavalRotor": "rotorlab.models.delaval",
    **dict.fromkeys(
        ["CrackSpec", "FERotor", "FESystem", "FluidSpan", "ShaftSegment", "Unbalance", "assemble"],
        "rotorlab.models.fe_rotor",
    ),
    **dict.fromkeys(
        ["CardanCrack", "CardanRotor", "CardanShaft", "MotorDrive", "load_cardan_preset", "make_cardan_crack"],
        "rotorlab.models.cardan",
    ),
}
__getattr__, __dir__, __all__ = attach(__name__, _EXPORTS)
