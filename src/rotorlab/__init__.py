"""rotorlab: numerics for the dynamics of cracked rotors.

Everything in this package is SI (m, kg, s, N, rad, rad/s) and imports only numpy, scipy, xarray, ssqueezepy and
numba; the Panel dashboard lives in ``app/`` and depends on this package, never the other way round. The most used
names are re-exported here and imported on first use, so ``import rotorlab`` is cheap and has no side effects::

    import rotorlab
    rotor = rotorlab.load_rotor("assets/presets/paper001_fe_rotor.toml")
    campbell = rotorlab.run_campbell(rotor, speeds)
    runup = rotorlab.run_transient(rotor, rotorlab.SpeedRamp(0.0, 314.0, 157.0), duration=2.0)
"""

from rotorlab._lazy import attach

__version__ = "0.1.0"

_EXPORTS = {
    "load_rotor": "rotorlab.io",
    "RotorFileError": "rotorlab.io",
    "FERotor": "rotorlab.models.fe_rotor",
    "DeLavalRotor": "rotorlab.models.delaval",
    **dict.fromkeys(["CardanRotor", "load_cardan_preset"], "rotorlab.models.cardan"),
    **dict.fromkeys(
        ["run_delaval_eigen", "run_delaval_forced", "run_delaval_stability", "run_delaval_time"],
        "rotorlab.analyses.delaval",
    ),
    "run_modal": "rotorlab.analyses.modal",
    "run_campbell": "rotorlab.analyses.campbell",
    "run_static": "rotorlab.analyses.static",
    **dict.fromkeys(["run_rotating_frame", "run_stability_map"], "rotorlab.analyses.stability"),
    **dict.fromkeys(
        ["ConstantSpeed", "ConstantTorque", "LinearMotor", "SpeedRamp", "SpeedSchedule", "TorqueDrive"],
        "rotorlab.analyses.drives",
    ),
    **dict.fromkeys(
        ["ElementCrack", "TransientOptions", "TransientOutputs", "run_transient"], "rotorlab.analyses.transient"
    ),
    **dict.fromkeys(["run_harmonic_balance", "run_unbalance_response"], "rotorlab.analyses.harmonic"),
    "run_cardan": "rotorlab.analyses.cardan",
    "open_crack_compliance": "rotorlab.cracks.compliance",
    "cracked_section": "rotorlab.cracks.section",
    "make_crack_model": "rotorlab.cracks.models",
    "sweep": "rotorlab.study",
}
__getattr__, __dir__, _names = attach(__name__, _EXPORTS)
__all__ = ["__version__", *_names]
