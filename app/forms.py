"""Parameter forms of the app, in display units, each turning its widgets' values into frozen SI parameters.

A form is a :class:`param.Parameterized` whose parameters carry the bounds, the unit (in the label) and a
``doc`` string that the widgets show as a tooltip. ``to_params()`` is the one door into the numerics: it
returns the frozen dataclass (SI units) that the ``run_*`` functions take. Each form also keeps that value in
a read-only-by-convention parameter (``rotor`` or ``settings``) that is refreshed whenever a field changes, so
views bind to a single reference.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import param

from app.units import rpm_to_rad_s
from rotorlab.cracks.compliance import MAX_DEPTH_RATIO
from rotorlab.models.delaval import DeLavalRotor

FloatArray = npt.NDArray[np.float64]

#: The rotor of paper 000 (Papadopoulos & Dimarogonas 1987, section 3): disc mass [kg], shaft length [m],
#: shaft radius [m], Young's modulus [Pa] (2.06e11 reproduces the stiffnesses the paper prints), Poisson [-].
PAPER_ROTOR: dict[str, float] = {
    "mass": 3.0,
    "length": 1.0,
    "radius": 0.01,
    "youngs_modulus": 2.06e11,
    "poisson_ratio": 0.3,
}
#: Unbalance eccentricities (eps1 along xi, eps2 along eta) of paper 000, Figure 5 [m].
PAPER_ECCENTRICITIES = (0.001, 0.004)
#: Number of speeds in a sweep [-]: 12 rpm steps over the default 0-3000 rpm range, below the half-power width
#: of the resonance peaks at the default damping (2 ζ ω = 29 rpm); fewer than 400 to keep a slider step cheap.
N_SPEEDS = 250
#: Highest speed the sweep slider offers [rpm]; above the longitudinal eigenvalue (4562 rad/s = 43 560 rpm).
MAX_SWEEP_RPM = 50_000.0


@dataclass(frozen=True, slots=True, kw_only=True)
class RunSettings:
    """What to compute, in SI units.

    Parameters
    ----------
    speed_min, speed_max : float
        Ends of the speed sweep of the eigenvalue and forced-response views [rad/s], 0 <= min < max.
    n_speeds : int
        Number of speeds in the sweep [-], >= 2.
    operating_speed : float
        Constant spin speed of the time response [rad/s], > 0.
    duration : float
        Simulated time of the time response [s], > 0.
    compare : bool
        Whether the views overlay the uncracked rotor's results and show the differences.
    """

    speed_min: float
    speed_max: float
    n_speeds: int = N_SPEEDS
    operating_speed: float
    duration: float
    compare: bool = True

    def __post_init__(self) -> None:
        if not 0.0 <= self.speed_min < self.speed_max:
            raise ValueError(
                f"speed_min and speed_max [rad/s] need 0 <= speed_min < speed_max, "
                f"got {self.speed_min!r}, {self.speed_max!r}"
            )
        if self.n_speeds < 2:
            raise ValueError(f"n_speeds [-] must be >= 2, got {self.n_speeds!r}")
        if not self.operating_speed > 0.0:
            raise ValueError(f"operating_speed [rad/s] must be > 0, got {self.operating_speed!r}")
        if not self.duration > 0.0:
            raise ValueError(f"duration [s] must be > 0, got {self.duration!r}")

    def speeds(self) -> FloatArray:
        """The sweep's spin speeds [rad/s], evenly spaced, ends included."""
        return np.linspace(self.speed_min, self.speed_max, self.n_speeds)


class DeLavalForm(param.Parameterized):
    """The cracked de Laval rotor of paper 000: what the sidebar can change about it."""

    crack_depth = param.Number(
        0.5,
        bounds=(0.0, MAX_DEPTH_RATIO),
        step=0.01,
        label="crack depth a/D [-]",
        doc="Depth of the open transverse crack at mid-span as a fraction of the shaft diameter "
        f"(0 = uncracked; {MAX_DEPTH_RATIO} is the deepest crack the strip compliance model accepts).",
    )
    damping_ratio = param.Number(
        0.01,
        bounds=(0.0, 0.2),
        step=0.005,
        label="damping ratio ζ [-]",
        doc="Fraction of critical damping of each direction (paper eq. 4.1). "
        "With zero damping the resonance peaks are unbounded and transients never decay.",
    )
    unbalance = param.Boolean(
        True,
        label="unbalance (ε₁ = 1 mm, ε₂ = 4 mm)",
        doc="Mass-centre eccentricity of the disc along the crack normal ξ (1 mm) and along the crack "
        "edge η (4 mm), as in paper 000 Figure 5.",
    )
    gravity = param.Boolean(
        True,
        label="gravity (disc weight)",
        doc="The disc weight, acting along the stationary vertical X: it rotates in the shaft frame and "
        "excites the 2X sub-critical resonance and, through the crack, axial motion.",
    )
    rotor = param.ClassSelector(
        class_=DeLavalRotor,
        default=None,
        precedence=-1,
        doc="The frozen SI parameters for the current field values (refreshed on every change).",
    )

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        self._refresh()

    def to_params(self) -> DeLavalRotor:
        """The frozen :class:`~rotorlab.models.delaval.DeLavalRotor` (SI units) for the current values."""
        eccentricities = PAPER_ECCENTRICITIES if self.unbalance else (0.0, 0.0)
        return DeLavalRotor(
            **PAPER_ROTOR,
            crack_depth=self.crack_depth,
            damping_ratio=self.damping_ratio,
            eccentricities=eccentricities,
            gravity=self.gravity,
        )

    @param.depends("crack_depth", "damping_ratio", "unbalance", "gravity", watch=True)
    def _refresh(self) -> None:
        self.rotor = self.to_params()


class RunForm(param.Parameterized):
    """Speed sweep and operating point, in rpm; converted to rad/s only in :meth:`to_params`."""

    speed_range = param.Range(
        (0.0, 3000.0),
        bounds=(0.0, MAX_SWEEP_RPM),
        softbounds=(0.0, 6000.0),
        step=50.0,
        label="speed range Ω [rpm]",
        doc="Spin speeds of the eigenvalue (Campbell) and forced-response sweeps. The bending critical "
        "speeds are near 1300-1550 rpm; the longitudinal resonance is near 43 600 rpm.",
    )
    operating_speed = param.Number(
        600.0,
        bounds=(10.0, 6000.0),
        step=10.0,
        label="operating speed Ω [rpm]",
        doc="Constant spin speed of the time response (orbit and 3D trajectory). Near 720 rpm the disc "
        "weight excites the sub-critical (2X) resonance.",
    )
    duration = param.Number(
        3.0,
        bounds=(0.1, 5.0),
        step=0.1,
        label="simulated time [s]",
        doc="Length of the simulated time response, starting from rest. The spectrum uses its second half.",
    )
    compare = param.Boolean(
        True,
        label="compare with the healthy rotor",
        doc="Overlay the uncracked rotor (a/D = 0, dashed grey) in every view and show the differences: "
        "critical-speed shift, 2X growth, axial amplitude.",
    )
    settings = param.ClassSelector(
        class_=RunSettings,
        default=None,
        precedence=-1,
        doc="The frozen SI settings for the last valid field values (refreshed on every valid change).",
    )
    error = param.String(
        "",
        precedence=-1,
        doc="Why the current field values are not used (empty when they are): shown in the sidebar.",
    )

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        self._refresh()

    def to_params(self) -> RunSettings:
        """The frozen :class:`RunSettings` (SI units) for the current values."""
        low, high = self.speed_range
        return RunSettings(
            speed_min=rpm_to_rad_s(float(low)),
            speed_max=rpm_to_rad_s(float(high)),
            operating_speed=rpm_to_rad_s(float(self.operating_speed)),
            duration=float(self.duration),
            compare=bool(self.compare),
        )

    def current_settings(self) -> RunSettings:
        """The settings the views use: those of the last valid field values (see ``error``)."""
        settings = self.settings
        assert isinstance(settings, RunSettings)  # set in __init__, only ever replaced by a valid one
        return settings

    @param.depends("speed_range", "operating_speed", "duration", "compare", watch=True)
    def _refresh(self) -> None:
        # A range slider can close to one speed, which is no sweep: keep the last valid settings and say so.
        low, high = self.speed_range
        if high <= low and self.settings is not None:
            self.error = f"The speed range {low:,.0f}–{high:,.0f} rpm is empty: the plots keep the last valid range."
            return
        self.param.update(settings=self.to_params(), error="")


def bounds_text(parameter: param.Parameter) -> str:
    """The range of a numeric parameter as text, e.g. "range 0–0.5" (empty for other parameters)."""
    bounds = getattr(parameter, "bounds", None)
    if not isinstance(parameter, param.Number | param.Range) or bounds is None:
        return ""
    low, high = bounds
    return f"Range {low:g}–{high:g}."


def field_names(form: param.Parameterized) -> list[str]:
    """The user-facing fields of a form (everything but ``name`` and the derived, hidden parameters)."""
    return [
        name
        for name, p in form.param.objects("existing").items()
        if name != "name" and (p.precedence is None or p.precedence >= 0)
    ]
