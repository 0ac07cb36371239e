"""Time integrators: Newmark-beta with the HHT-alpha option, for rotors with angle- and response-dependent
local stiffness treated implicitly within the step. Names are imported on first use.
"""

from rotorlab._lazy import attach

_EXPORTS = {
    **dict.fromkeys(
        [
            "STATUS_DIVERGED",
            "STATUS_NON_FINITE",
            "STATUS_NOT_CONVERGED",
            "STATUS_SUCCESS",
            "STATUS_TIME_BUDGET",
            "NewmarkOptions",
            "NewmarkResult",
            "integrate_newmark",
            "suggest_time_step",
        ],
        "rotorlab.integrate.newmark",
    ),
    **dict.fromkeys(["DirectionTable", "FreeSpin", "SecondOrderSystem", "selection_map"], "rotorlab.integrate.system"),
}
__getattr__, __dir__, __all__ = attach(__name__, _EXPORTS)
