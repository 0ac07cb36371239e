"""Analyses: pure ``run_*`` functions returning frozen result dataclasses. Names are imported on first use."""

from rotorlab._lazy import attach

_EXPORTS = {
    **dict.fromkeys(
        ["DeLavalEigenResult", "DeLavalForcedResult", "DeLavalTimeResult"]
        + ["run_delaval_eigen", "run_delaval_forced", "run_delaval_stability", "run_delaval_time"],
        "rotorlab.analyses.delaval",
    ),
    **dict.fromkeys(["ModalResult", "run_modal"], "rotorlab.analyses.modal"),
    **dict.fromkeys(["CampbellResult", "CriticalSpeed", "run_campbell"], "rotorlab.analyses.campbell"),
    **dict.fromkeys(["StaticResult", "run_static"], "rotorlab.analyses.static"),
    **dict.fromkeys(
        ["RotatingFrameResult", "StabilityMapResult", "run_rotating_frame", "run_stability_map"],
        "rotorlab.analyses.stability",
    ),
    **dict.fromkeys(
        ["ConstantSpeed", "ConstantTorque", "LinearMotor", "SpeedRamp", "SpeedSchedule", "TorqueDrive"],
        "rotorlab.analyses.drives",
    ),
    **dict.fromkeys(
        ["ElementCrack", "TransientOptions", "TransientOutputs", "TransientResult", "run_transient"],
        "rotorlab.analyses.transient",
    ),
    **dict.fromkeys(
        [
            "HarmonicBalanceResult",
            "HarmonicResult",
            "UnbalanceResponseResult",
            "harmonic_response",
            "run_harmonic_balance",
            "run_unbalance_response",
        ],
        "rotorlab.analyses.harmonic",
    ),
    **dict.fromkeys(["CardanResult", "run_cardan"], "rotorlab.analyses.cardan"),
}
__getattr__, __dir__, __all__ = attach(__name__, _EXPORTS)
