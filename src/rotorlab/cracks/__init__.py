"""Crack mechanics: open-crack local flexibility, cracked cross-sections and breathing models.

Names are imported on first use; import from the defining modules for static typing.
"""

from rotorlab._lazy import attach

_EXPORTS = {
    **dict.fromkeys(
        ["MAX_DEPTH_RATIO", "compliance_integrals", "open_crack_compliance", "strip_integrals"],
        "rotorlab.cracks.compliance",
    ),
    **dict.fromkeys(["CrackedSection", "SectionMoments", "cracked_section"], "rotorlab.cracks.section"),
    "partial_compliance": "rotorlab.cracks.closure",
    **dict.fromkeys(
        [
            "CRACK_MODELS",
            "CrackModel",
            "CrackModelName",
            "GaschCrack",
            "MayesCrack",
            "OpenCrack",
            "ResponseDependentCrack",
            "WeightDominatedCrack",
            "make_crack_model",
            "station_stiffness",
            "weight_dominated_section",
        ],
        "rotorlab.cracks.models",
    ),
}
__getattr__, __dir__, __all__ = attach(__name__, _EXPORTS)
