"""The Study page's form: which parameters to sweep (display units), which metric, and the analysis options.

The catalogues say what can be studied. :data:`PARAMETERS` maps a parameter name (the name the FE page's
settings use where one exists: ``support_stiffness``, ``support_damping``, ``crack_depth``, ``acceleration``)
to its path in the rotor-file schema of :func:`rotorlab.sweep`, its display unit and a sensible default range.
:data:`METRICS` maps a metric name to the scalar extractor of :mod:`rotorlab.metrics` and the analysis
family (:data:`FAMILIES`) that produces it. All metrics of one family are computed together, so switching
between them (peak amplitude / speed at the peak) needs no new run.

:class:`StudyForm` holds the choices in display units (rpm, mm, g) with bounds; ``to_request()`` checks them
and returns a :class:`~app.study.compute.StudyRequest` (SI units) or raises ``ValueError`` with a sentence
for the user. A study is bounded to :data:`MAX_CASES` cases.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import param

from app.fe.forms import PRESETS
from app.units import MM_PER_M, RAD_S_PER_RPM
from rotorlab.cracks.compliance import MAX_DEPTH_RATIO
from rotorlab.io import CRACK_MODELS

#: Largest number of cases of one study [-]: 400 run-ups take ~2 min on 2 processes of this 2-core machine.
MAX_CASES = 400
#: Radians per cycle, for natural frequencies shown in Hz [rad].
RAD_PER_CYCLE = 2.0 * math.pi
NONE = "none"


@dataclass(frozen=True, slots=True, kw_only=True)
class Family:
    """An analysis whose metrics are computed together.

    Parameters
    ----------
    label : str
        What it runs, for the user.
    cost : float
        Measured compute time of one case on this machine, paper 001 rotor, one process [s].
    needs_crack : bool
        The analysis needs a cracked rotor (Floquet).
    """

    label: str
    cost: float
    needs_crack: bool = False


#: Analysis families, by name. Costs measured with ``rotorlab.sweep`` (warm, serial) on the paper 001 rotor.
FAMILIES: dict[str, Family] = {
    "runup": Family(label="run-up from rest at a constant acceleration (HHT-α, 8 modes)", cost=0.3),
    "orders": Family(label="run-up from rest, order tracking of the mid-span X displacement", cost=0.35),
    "steady": Family(label="steady unbalance response over the speed range (uncracked, linear)", cost=0.15),
    "campbell": Family(label="Campbell diagram over the speed range (crack frozen open at angle 0)", cost=0.15),
    "torque": Family(label="torque-driven start-up (linear motor, 4 s; the speed is a state)", cost=2.0),
    "modal": Family(label="modes at one speed", cost=0.1),
    "floquet": Family(label="Floquet multipliers of the breathing crack at one speed", cost=0.1, needs_crack=True),
    "if_index": Family(label="2 s at a constant speed, synchrosqueezed X displacement at mid-span", cost=0.15),
}


@dataclass(frozen=True, slots=True, kw_only=True)
class MetricChoice:
    """A metric the page offers.

    Parameters
    ----------
    label : str
        Menu label (with the display unit).
    family : str
        Key of :data:`FAMILIES`.
    kind : str
        Key of :data:`rotorlab.metrics.METRICS`.
    options : mapping
        Keyword options of the metric (``mid`` stands for the mid-span node, ``at`` for the study speed).
    unit : str
        Display unit.
    scale : float
        Display value = SI value x ``scale`` [display unit / SI unit].
    """

    label: str
    family: str
    kind: str
    unit: str
    scale: float = 1.0
    options: Mapping[str, Any] = field(default_factory=dict)


_MM, _RPM, _HZ = MM_PER_M, 1.0 / RAD_S_PER_RPM, 1.0 / RAD_PER_CYCLE
#: Metrics, by the name of their variable in the study dataset.
METRICS: dict[str, MetricChoice] = {
    "peak_amplitude": MetricChoice(label="run-up: peak amplitude at mid-span [mm]", family="runup",
                                   kind="peak_amplitude", unit="mm", scale=_MM, options={"node": "mid"}),
    "peak_speed": MetricChoice(label="run-up: speed at the peak (passage) [rpm]", family="runup",
                               kind="peak_speed", unit="rpm", scale=_RPM, options={"node": "mid"}),
    "amplitude_1x": MetricChoice(label="run-up: 1X amplitude at the study speed [mm]", family="orders",
                                 kind="order_amplitude", unit="mm", scale=_MM,
                                 options={"order": 1, "node": "mid", "speed": "at"}),
    "amplitude_2x": MetricChoice(label="run-up: 2X amplitude at the study speed [mm]", family="orders",
                                 kind="order_amplitude", unit="mm", scale=_MM,
                                 options={"order": 2, "node": "mid", "speed": "at"}),
    "steady_peak": MetricChoice(label="steady unbalance response: peak at mid-span [mm]", family="steady",
                                kind="peak_amplitude", unit="mm", scale=_MM, options={"node": "mid"}),
    "resonance_speed": MetricChoice(label="steady unbalance response: resonance speed [rpm]", family="steady",
                                    kind="peak_speed", unit="rpm", scale=_RPM, options={"node": "mid"}),
    "critical_speed": MetricChoice(label="Campbell: first forward 1X critical speed [rpm]", family="campbell",
                                   kind="critical_speed", unit="rpm", scale=_RPM),
    "critical_speed_2x": MetricChoice(label="Campbell: first forward 2X critical speed [rpm]", family="campbell",
                                      kind="critical_speed", unit="rpm", scale=_RPM, options={"harmonic": 2}),
    "passed": MetricChoice(label="torque start-up: passed the study speed (1) or captured (0) [-]",
                           family="torque", kind="passed", unit="-", options={"speed": "at"}),
    "final_speed": MetricChoice(label="torque start-up: final speed [rpm]", family="torque", kind="final_speed",
                                unit="rpm", scale=_RPM),
    "torque_peak": MetricChoice(label="torque start-up: peak amplitude at mid-span [mm]", family="torque",
                                kind="peak_amplitude", unit="mm", scale=_MM, options={"node": "mid"}),
    "natural_frequency": MetricChoice(label="modes: first natural frequency at the study speed [Hz]",
                                      family="modal", kind="natural_frequency", unit="Hz", scale=_HZ),
    "min_damping_ratio": MetricChoice(label="modes: smallest damping ratio at the study speed [-]",
                                      family="modal", kind="min_damping_ratio", unit="-"),
    "spectral_radius": MetricChoice(label="Floquet: spectral radius at the study speed (> 1 unstable) [-]",
                                    family="floquet", kind="spectral_radius", unit="-"),
    "stable": MetricChoice(label="Floquet: stable (1) or unstable (0) at the study speed [-]", family="floquet",
                           kind="stable", unit="-"),
    "if_oscillation": MetricChoice(label="IF-oscillation index at the study speed (paper 002) [Hz]",
                                   family="if_index", kind="if_oscillation", unit="Hz",
                                   options={"node": "mid"}),
}  # fmt: skip


@dataclass(frozen=True, slots=True, kw_only=True)
class ParameterChoice:
    """A parameter the page can sweep.

    Parameters
    ----------
    label : str
        Name for the user (without unit).
    paths : mapping
        Analysis family (or ``"*"`` for all) -> grid key of :func:`rotorlab.sweep`.
    unit : str
        Display unit.
    scale : float
        SI value = display value x ``scale`` [SI unit / display unit].
    default : tuple of float
        Default (low, high) range in the display unit.
    bounds : tuple of float
        Allowed (low, high) in the display unit (inclusive).
    log : bool
        Log-spaced by default.
    needs : str, optional
        ``"crack"`` or ``"fluid"``: the base rotor gets that table (see :mod:`app.study.compute`).
    """

    label: str
    paths: Mapping[str, str]
    unit: str
    default: tuple[float, float]
    bounds: tuple[float, float]
    scale: float = 1.0
    log: bool = False
    needs: str | None = None

    def path(self, family: str) -> str | None:
        """The grid key for ``family``, or None if the parameter does not apply to it."""
        return self.paths.get(family, self.paths.get("*"))

    def axis_label(self) -> str:
        """Axis label with the unit, e.g. ``support stiffness k [N/m]``."""
        return f"{self.label} [{self.unit}]"


_RAMPS = ("runup", "orders")
#: Parameters, by name (the FE page's settings names where it has them). SI value = display value x scale.
PARAMETERS: dict[str, ParameterChoice] = {
    "support_stiffness": ParameterChoice(label="support stiffness k", paths={"*": "bearing.*.kxx,bearing.*.kyy"},
                                         unit="N/m", default=(5e4, 1e6), bounds=(1e3, 1e10), log=True),
    "support_damping": ParameterChoice(label="support damping c", paths={"*": "bearing.*.cxx,bearing.*.cyy"},
                                       unit="N s/m", default=(5.0, 500.0), bounds=(0.0, 1e5), log=True),
    "crack_depth": ParameterChoice(label="crack depth a/D", paths={"*": "crack.depth_ratio"}, unit="-",
                                   default=(0.05, 0.5), bounds=(1e-3, MAX_DEPTH_RATIO), needs="crack"),
    "acceleration": ParameterChoice(label="run-up acceleration α", paths=dict.fromkeys(_RAMPS, "drive.acceleration"),
                                    unit="rad/s²", default=(50.0, 500.0), bounds=(1.0, 1e4), log=True),
    "stall_torque": ParameterChoice(label="motor stall torque", paths={"torque": "drive.motor.stall_torque"},
                                    unit="N m", default=(0.05, 0.5), bounds=(1e-4, 1e3), log=True),
    "spin_speed": ParameterChoice(label="study speed Ω", paths={"modal": "analysis.speed", "floquet": "analysis.speed",
                                                                "if_index": "drive.speed"},
                                  unit="rpm", scale=RAD_S_PER_RPM, default=(500.0, 4000.0), bounds=(10.0, 2e4)),
    "fluid_viscosity": ParameterChoice(label="fluid viscosity μ", paths={"*": "fluid.viscosity"}, unit="Pa s",
                                       default=(1e-3, 1.0), bounds=(1e-6, 1e2), log=True, needs="fluid"),
    "unbalance_mass": ParameterChoice(label="unbalance mass", paths={"*": "unbalance.*.mass"}, unit="g",
                                      scale=1e-3, default=(1.0, 10.0), bounds=(0.0, 1e3)),
}  # fmt: skip


def _labels(catalogue: Mapping[str, Any]) -> dict[str, str]:
    return {choice.label: name for name, choice in catalogue.items()}


class StudyForm(param.Parameterized):
    """What to study, in display units (field names prefixed ``study_``: they share the URL with other pages)."""

    study_preset: param.Selector[str] = param.Selector(
        default="paper001_fe_rotor", objects={label: stem for stem, label in PRESETS.items()}, label="base rotor",
        doc="Rotor file the study varies (assets/presets).",
    )  # fmt: skip
    study_metric: param.Selector[str] = param.Selector(
        default="peak_amplitude", objects=_labels(METRICS), label="metric", doc="Scalar result per case."
    )
    study_x: param.Selector[str] = param.Selector(
        default="support_stiffness", objects=_labels(PARAMETERS), label="parameter 1 (x axis)"
    )
    study_x_low = param.Number(default=5e4, label="parameter 1 from", doc="First value, in the parameter's unit.")
    study_x_high = param.Number(default=1e6, label="parameter 1 to", doc="Last value, in the parameter's unit.")
    study_x_points = param.Integer(default=12, bounds=(2, MAX_CASES), label="parameter 1 points")
    study_x_log = param.Boolean(default=True, label="parameter 1 log-spaced")
    study_y: param.Selector[str] = param.Selector(
        default="support_damping", objects={"none (a line plot)": NONE, **_labels(PARAMETERS)},
        label="parameter 2 (y axis)",
    )  # fmt: skip
    study_y_low = param.Number(default=5.0, label="parameter 2 from")
    study_y_high = param.Number(default=500.0, label="parameter 2 to")
    study_y_points = param.Integer(default=12, bounds=(2, MAX_CASES), label="parameter 2 points")
    study_y_log = param.Boolean(default=True, label="parameter 2 log-spaced")
    study_end_speed = param.Number(
        default=4500.0, bounds=(100.0, 20000.0), label="end speed [rpm]",
        doc="Top of the run-up, of the unbalance and Campbell sweeps; no-load speed of the torque motor.",
    )  # fmt: skip
    study_acceleration = param.Number(
        default=157.08, bounds=(1.0, 1e4), label="run-up acceleration α [rad/s²]",
        doc="Constant angular acceleration of the run-ups (157.08 rad/s² = 1500 rpm/s).",
    )  # fmt: skip
    study_at_speed = param.Number(
        default=2000.0, bounds=(10.0, 20000.0), label="study speed Ω [rpm]",
        doc="Speed of the at-speed metrics (modes, Floquet, IF index, 1X/2X) and the passage threshold of the "
        "torque start-up.",
    )  # fmt: skip
    study_stall_torque = param.Number(
        default=0.2, bounds=(1e-4, 1e3), label="motor stall torque [N m]",
        doc="Torque-driven start-up: linear motor T = T_s (1 - Ω / Ω_end).",
    )  # fmt: skip
    study_crack_depth = param.Number(
        default=0.0, bounds=(0.0, MAX_DEPTH_RATIO), step=0.01, label="crack depth a/D [-] (0: none)",
        doc="Breathing crack at mid-span of the base rotor (0 = healthy); Floquet metrics need a crack.",
    )  # fmt: skip
    study_crack_model: param.Selector[str] = param.Selector(
        default="mayes", objects=list(CRACK_MODELS), label="crack model", doc="Breathing law of the crack."
    )
    study_workers: param.Selector[int] = param.Selector(
        default=0, objects={"a background thread": 0, "2 worker processes": 2}, label="run on",
        doc="Worker processes start in ~5 s but run two cases at a time.",
    )  # fmt: skip

    @param.depends("study_x", watch=True)
    def _x_defaults(self) -> None:
        choice = PARAMETERS[self.study_x]
        self.param.update(study_x_low=choice.default[0], study_x_high=choice.default[1], study_x_log=choice.log)

    @param.depends("study_y", watch=True)
    def _y_defaults(self) -> None:
        if self.study_y != NONE:
            choice = PARAMETERS[self.study_y]
            self.param.update(study_y_low=choice.default[0], study_y_high=choice.default[1], study_y_log=choice.log)

    def axes(self) -> list[tuple[str, float, float, int, bool]]:
        """(parameter name, low, high, points, log) per swept axis, display units."""
        out = [(self.study_x, self.study_x_low, self.study_x_high, self.study_x_points, self.study_x_log)]
        if self.study_y != NONE:
            out.append((self.study_y, self.study_y_low, self.study_y_high, self.study_y_points, self.study_y_log))
        return out

    def n_cases(self) -> int:
        """Number of cases of the study [-]."""
        return math.prod(axis[3] for axis in self.axes())

    def family(self) -> Family:
        """The analysis family of the chosen metric."""
        return FAMILIES[METRICS[self.study_metric].family]


def check_axis(name: str, low: float, high: float, log: bool, family: str) -> None:
    """Raise ``ValueError`` (a sentence for the user) if an axis is not valid for ``family``."""
    choice = PARAMETERS[name]
    if choice.path(family) is None:
        users = sorted({f for f in FAMILIES if choice.path(f) is not None})
        raise ValueError(f"{choice.label} does not apply to {FAMILIES[family].label}; it applies to: "
                         + "; ".join(FAMILIES[f].label for f in users))  # fmt: skip
    lo, hi = choice.bounds
    for value in (low, high):
        if not (math.isfinite(value) and lo <= value <= hi):
            raise ValueError(f"{choice.label}: {value:g} {choice.unit} is outside [{lo:g}, {hi:g}] {choice.unit}")
    if not low < high:
        raise ValueError(f"{choice.label}: the range needs from < to, got {low:g} to {high:g} {choice.unit}")
    if log and low <= 0.0:
        raise ValueError(f"{choice.label}: a log-spaced range needs from > 0 {choice.unit}")
