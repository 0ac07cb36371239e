"""From the Study form to a :func:`rotorlab.sweep` call: base rotor, grid (SI), analysis spec and metrics.

No physics here: the rotor is a preset file (optionally with a crack or a fluid table added), the analysis one
of the specs of :mod:`rotorlab.study`, the metrics those of :mod:`rotorlab.metrics`. :func:`request` checks the
form and returns a :class:`StudyRequest`; :func:`run_study` runs it (in the calling thread; the page calls it
from a worker thread) with progress and cancel callbacks, and returns the labelled dataset.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import xarray as xr

from app.fe.compute import mid_span_node
from app.fe.forms import preset_data, shaft_length
from app.study.forms import FAMILIES, MAX_CASES, METRICS, PARAMETERS, StudyForm, check_axis
from app.units import RAD_S_PER_RPM
from rotorlab.analyses.drives import ConstantSpeed, LinearMotor, SpeedRamp, TorqueDrive
from rotorlab.io import load_rotor
from rotorlab.metrics import METRICS as METRIC_CLASSES
from rotorlab.metrics import Metric
from rotorlab.study import (
    Analysis,
    CampbellAnalysis,
    FloquetAnalysis,
    ModalAnalysis,
    TransientAnalysis,
    UnbalanceAnalysis,
    sweep,
)

FloatArray = npt.NDArray[np.float64]
#: Time step of the run-ups and start-ups [s]: on the paper 001 run-up (0 -> 471 rad/s at 157 rad/s^2) the
#: peak differs by 2e-3 from a 2e-4 s step (tests/validation/test_sweep_paper001.py).
TIME_STEP = 5.0e-4
#: Time step of the constant-speed records of the IF index [s] (1 kHz sampling, as paper 002).
IF_TIME_STEP = 1.0e-3
#: Modes kept by the transient runs [-] (as the validated sweep of paper 001).
TRANSIENT_MODES = 8
#: Simulated time of the torque-driven start-up [s] and of the constant-speed IF record [s].
TORQUE_DURATION = 3.0
IF_DURATION = 2.0
#: Speeds of the unbalance sweep [-] (0.5 rad/s step over 0-471 rad/s) and of the Campbell sweep (its
#: crossings are refined by secant iterations, so 24 speeds suffice: test_sweep_paper001 agrees to 2e-3).
N_STEADY_SPEEDS = 901
N_CAMPBELL_SPEEDS = 24
#: Lowest speed of the steady and Campbell sweeps as a share of the end speed [-].
SWEEP_START = 0.02
#: Fluid table added when the fluid viscosity is swept: water in a concentric annulus (outer radius 2 x the
#: shaft's) over the middle two thirds of the shaft (positions snapped to nodes in :func:`base_rotor`).
FLUID = {"density": 1000.0, "viscosity": 1.0e-3}
FLUID_GAP_RATIO = 2.0


@dataclass(frozen=True, slots=True, kw_only=True)
class StudyAxis:
    """One swept parameter.

    Parameters
    ----------
    name : str
        Key of :data:`app.study.forms.PARAMETERS`.
    key : str
        Grid key of :func:`rotorlab.sweep` (parameter path).
    values : tuple of float
        Values in SI units (the path's unit).
    log : bool
        Log-spaced (plotted on a log axis).
    """

    name: str
    key: str
    values: tuple[float, ...]
    log: bool

    def display(self) -> FloatArray:
        """The values in the display unit of the parameter."""
        return np.asarray(self.values) / PARAMETERS[self.name].scale


@dataclass(frozen=True, slots=True, kw_only=True)
class StudyRequest:
    """Everything one study runs from (hashable description and the sweep inputs).

    Parameters
    ----------
    preset : str
        Stem of the base rotor file.
    base : dict
        Base rotor description (rotor-file schema, SI).
    axes : tuple of StudyAxis
        One or two swept parameters.
    family : str
        Analysis family (key of :data:`app.study.forms.FAMILIES`).
    analysis : Analysis
        Spec of the analysis of every case.
    metrics : tuple of Metric
        The family's metrics.
    metric : str
        The metric shown first.
    workers : int
        0: serial in the calling thread; n: n spawned processes [-].
    """

    preset: str
    base: dict[str, Any]
    axes: tuple[StudyAxis, ...]
    family: str
    analysis: Analysis
    metrics: tuple[Metric, ...]
    metric: str
    workers: int = 0

    @property
    def n_cases(self) -> int:
        """Number of cases [-]."""
        return math.prod(len(a.values) for a in self.axes)

    @property
    def grid(self) -> dict[str, tuple[float, ...]]:
        """The grid of :func:`rotorlab.sweep` (SI values)."""
        return {a.key: a.values for a in self.axes}


@dataclass(frozen=True, slots=True, kw_only=True)
class StudyOutcome:
    """A finished (or cancelled) study.

    Parameters
    ----------
    request : StudyRequest
        What was run.
    dataset : xarray.Dataset
        The result of :func:`rotorlab.sweep`.
    elapsed : float
        Wall time [s].
    """

    request: StudyRequest
    dataset: xr.Dataset
    elapsed: float


def axis_values(name: str, low: float, high: float, points: int, log: bool) -> tuple[float, ...]:
    """``points`` values from ``low`` to ``high`` (display units), evenly or log-spaced, in SI units, rounded to
    12 significant digits (50 rather than 49.99999999999999 in a file or a link)."""
    spaced = np.geomspace(low, high, points) if log else np.linspace(low, high, points)
    return tuple(float(f"{v:.12g}") for v in spaced * PARAMETERS[name].scale)


def _nearest_node_position(data: Mapping[str, Any], position: float) -> float:
    rotor = load_rotor(dict(data))
    return float(rotor.node_positions[int(np.argmin(np.abs(rotor.node_positions - position)))])


def base_rotor(preset: str, *, crack_depth: float, crack_model: str, needs: set[str]) -> dict[str, Any]:
    """The preset's rotor-file dict, with a mid-span crack if ``crack_depth`` > 0 or ``"crack"`` in ``needs``
    (depth ``crack_depth``, or 0.3 when only the swept depth needs the table), and a water annulus
    (:data:`FLUID`) if ``"fluid"`` in ``needs`` and the preset has none."""
    data = preset_data(preset)
    length = shaft_length(data)
    if crack_depth > 0.0 or "crack" in needs:
        position = _nearest_node_position(data, 0.5 * length)
        depth = crack_depth if crack_depth > 0.0 else 0.3
        data["crack"] = {"position": position, "depth_ratio": depth, "model": crack_model}
    if "fluid" in needs and "fluid" not in data:
        radius = 0.5 * float(data["shaft"][0]["outer_diameter"])
        start, end = (_nearest_node_position(data, f * length) for f in (1.0 / 6.0, 5.0 / 6.0))
        data["fluid"] = {"start": start, "end": end, **FLUID, "outer_radius": FLUID_GAP_RATIO * radius}
    return data


def analysis_for(family: str, form: StudyForm, node: int) -> Analysis:
    """The analysis spec of ``family`` with the form's options (SI)."""
    end = form.study_end_speed * RAD_S_PER_RPM
    at = form.study_at_speed * RAD_S_PER_RPM
    speeds = np.linspace(SWEEP_START * end, end, N_STEADY_SPEEDS)
    ramp = SpeedRamp(start_speed=0.0, end_speed=end, acceleration=form.study_acceleration)
    transient = {"time_step": TIME_STEP, "n_modes": TRANSIENT_MODES, "nodes": (node,)}
    if family in ("runup", "orders"):
        return TransientAnalysis(drive=ramp, **transient)  # type: ignore[arg-type]
    if family == "steady":
        return UnbalanceAnalysis(speeds=tuple(speeds))
    if family == "campbell":
        return CampbellAnalysis(speeds=tuple(np.linspace(SWEEP_START * end, end, N_CAMPBELL_SPEEDS)), n_modes=4)
    if family == "torque":
        motor = LinearMotor(stall_torque=form.study_stall_torque, no_load_speed=end)
        return TransientAnalysis(drive=TorqueDrive(motor=motor), duration=TORQUE_DURATION, **transient)  # type: ignore[arg-type]
    if family == "modal":
        return ModalAnalysis(speed=at)
    if family == "floquet":
        return FloquetAnalysis(speed=at)
    if family == "if_index":
        return TransientAnalysis(drive=ConstantSpeed(speed=at), duration=IF_DURATION, time_step=IF_TIME_STEP,
                                 n_modes=TRANSIENT_MODES, nodes=(node,))  # fmt: skip
    raise ValueError(f"unknown analysis family {family!r}")


def metrics_for(family: str, form: StudyForm, node: int) -> tuple[Metric, ...]:
    """Every metric of ``family``, named by its key of :data:`app.study.forms.METRICS`."""
    at = form.study_at_speed * RAD_S_PER_RPM
    out = []
    for name, choice in METRICS.items():
        if choice.family != family:
            continue
        options = {k: node if v == "mid" else at if v == "at" else v for k, v in choice.options.items()}
        out.append(METRIC_CLASSES[choice.kind](name=name, **options))
    return tuple(out)


def request(form: StudyForm) -> StudyRequest:
    """Check the form and build the study; ``ValueError`` with a sentence for the user if it is not valid."""
    family = METRICS[form.study_metric].family
    axes = form.axes()
    if len(axes) == 2 and axes[0][0] == axes[1][0]:
        raise ValueError("choose two different parameters (or 'none' for parameter 2)")
    for name, low, high, _, log in axes:
        check_axis(name, low, high, log, family)
    if form.n_cases() > MAX_CASES:
        raise ValueError(f"{form.n_cases()} cases is more than the {MAX_CASES} a study may have here: "
                         "use fewer points (or the command line `rotorlab sweep` for large studies)")  # fmt: skip
    needs = {PARAMETERS[name].needs for name, *_ in axes} - {None}
    if FAMILIES[family].needs_crack:
        needs.add("crack")
    base = base_rotor(form.study_preset, crack_depth=form.study_crack_depth, crack_model=form.study_crack_model,
                      needs=needs)  # type: ignore[arg-type]  # fmt: skip
    node = mid_span_node(load_rotor(base))
    study_axes = tuple(
        StudyAxis(name=name, key=str(PARAMETERS[name].path(family)), values=axis_values(name, low, high, n, log),
                  log=log)
        for name, low, high, n, log in axes
    )  # fmt: skip
    return StudyRequest(
        preset=form.study_preset, base=base, axes=study_axes, family=family,
        analysis=analysis_for(family, form, node), metrics=metrics_for(family, form, node),
        metric=form.study_metric, workers=int(form.study_workers),
    )  # fmt: skip


def run_study(
    study: StudyRequest,
    *,
    progress: Callable[[int, int], None] | None = None,
    cancel: Callable[[], bool] | None = None,
) -> StudyOutcome:
    """Run ``study`` with :func:`rotorlab.sweep` (serially here, or on ``study.workers`` processes)."""
    start = time.perf_counter()
    executor: Any = study.workers if study.workers > 0 else "serial"
    ds = sweep(study.base, study.grid, study.analysis, list(study.metrics), executor=executor, progress=progress,
               cancel=cancel)  # fmt: skip
    return StudyOutcome(request=study, dataset=ds, elapsed=time.perf_counter() - start)


def case_values(study: StudyRequest, index: tuple[int, ...]) -> dict[str, float]:
    """The swept values of the case at ``index`` (one index per axis), by parameter name, SI units."""
    return {axis.name: axis.values[i] for axis, i in zip(study.axes, index, strict=True)}
