"""Analysis specs of a parameter study: one ``run_*`` function of :mod:`rotorlab.analyses` and its options.

Each spec is a frozen dataclass (hence picklable, comparable and part of the cache key) with
``run(rotor) -> result`` and ``divergence(result) -> str | None`` (a reason when the case diverged). Options
are fields, so a study can sweep them too (``analysis.speed``, ``drive.acceleration``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from rotorlab.analyses.campbell import CampbellResult, run_campbell
from rotorlab.analyses.drives import Drive, SpeedRamp
from rotorlab.analyses.harmonic import UnbalanceResponseResult, run_unbalance_response
from rotorlab.analyses.modal import ModalResult, run_modal
from rotorlab.analyses.stability import StabilityMapResult, run_stability_map
from rotorlab.analyses.static import STANDARD_GRAVITY, StaticResult, run_static
from rotorlab.analyses.transient import (
    ElementCrack,
    TransientOptions,
    TransientOutputs,
    TransientResult,
    run_transient,
)
from rotorlab.models.fe_rotor import FERotor, crack_model

__all__ = [
    "Analysis",
    "CampbellAnalysis",
    "FloquetAnalysis",
    "ModalAnalysis",
    "StaticAnalysis",
    "TransientAnalysis",
    "UnbalanceAnalysis",
    "as_analysis",
]


def _speed_tuple(owner: str, speeds: Any) -> tuple[float, ...]:
    values = tuple(float(s) for s in np.asarray(speeds, dtype=np.float64).ravel())
    if len(values) < 2 or not all(math.isfinite(v) for v in values):
        raise ValueError(f"{owner}.speeds must hold >= 2 finite speeds [rad/s], got {len(values)}")
    return values


def _non_finite(*arrays: npt.NDArray[Any]) -> str | None:
    bad = [a for a in arrays if not np.all(np.isfinite(a))]
    return "non-finite response" if bad else None


@dataclass(frozen=True, slots=True, kw_only=True)
class ModalAnalysis:
    """:func:`~rotorlab.analyses.modal.run_modal` at one speed.

    Parameters
    ----------
    speed : float
        Spin speed [rad/s].
    n_modes : int
        Number of modes [-], >= 1.
    """

    speed: float = 0.0
    n_modes: int = 12

    def __post_init__(self) -> None:
        if not math.isfinite(self.speed):
            raise ValueError(f"ModalAnalysis.speed must be finite [rad/s], got {self.speed!r}")
        if self.n_modes < 1:
            raise ValueError(f"ModalAnalysis.n_modes must be >= 1 [-], got {self.n_modes!r}")

    def run(self, rotor: FERotor) -> ModalResult:
        """Modes of ``rotor`` at ``speed``."""
        return run_modal(rotor, self.speed, n_modes=self.n_modes)

    def divergence(self, result: ModalResult) -> str | None:
        """Reason the case diverged, or None."""
        return _non_finite(result.eigenvalues)


@dataclass(frozen=True, slots=True, kw_only=True)
class CampbellAnalysis:
    """:func:`~rotorlab.analyses.campbell.run_campbell` over a speed grid.

    Parameters
    ----------
    speeds : tuple of float
        Increasing spin speeds [rad/s].
    harmonics : tuple of int
        Harmonic lines [-].
    n_modes : int
        Tracked modes [-].
    """

    speeds: tuple[float, ...]
    harmonics: tuple[int, ...] = (1, 2, 3)
    n_modes: int = 12

    def __post_init__(self) -> None:
        object.__setattr__(self, "speeds", _speed_tuple("CampbellAnalysis", self.speeds))
        object.__setattr__(self, "harmonics", tuple(int(h) for h in self.harmonics))

    def run(self, rotor: FERotor) -> CampbellResult:
        """Campbell diagram of ``rotor``."""
        return run_campbell(rotor, self.speeds, self.harmonics, n_modes=self.n_modes)

    def divergence(self, result: CampbellResult) -> str | None:
        """Reason the case diverged, or None."""
        return _non_finite(result.frequencies, result.damping_ratios)


@dataclass(frozen=True, slots=True, kw_only=True)
class UnbalanceAnalysis:
    """:func:`~rotorlab.analyses.harmonic.run_unbalance_response` over a speed grid.

    Parameters
    ----------
    speeds : tuple of float
        Spin speeds [rad/s].
    """

    speeds: tuple[float, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "speeds", _speed_tuple("UnbalanceAnalysis", self.speeds))

    def run(self, rotor: FERotor) -> UnbalanceResponseResult:
        """Steady unbalance response of ``rotor``."""
        return run_unbalance_response(rotor, self.speeds)

    def divergence(self, result: UnbalanceResponseResult) -> str | None:
        """Reason the case diverged, or None."""
        return _non_finite(result.x, result.y)


@dataclass(frozen=True, slots=True, kw_only=True)
class StaticAnalysis:
    """:func:`~rotorlab.analyses.static.run_static` (gravity sag).

    Parameters
    ----------
    gravity : float
        Acceleration of gravity along +X [m/s^2].
    """

    gravity: float = STANDARD_GRAVITY

    def run(self, rotor: FERotor) -> StaticResult:
        """Gravity sag of ``rotor``."""
        return run_static(rotor, gravity=self.gravity)

    def divergence(self, result: StaticResult) -> str | None:
        """Reason the case diverged, or None."""
        return _non_finite(result.displacements)


@dataclass(frozen=True, slots=True, kw_only=True)
class TransientAnalysis:
    """:func:`~rotorlab.analyses.transient.run_transient` with a drive (run-up, constant speed, torque).

    Parameters
    ----------
    drive : ConstantSpeed, SpeedRamp, SpeedSchedule or TorqueDrive
        The drive (:mod:`rotorlab.analyses.drives`); its fields are swept as ``drive.<field>``.
    duration : float, optional
        Simulated time [s]; omitted: the ramp duration of a ``SpeedRamp`` (follows a swept acceleration).
    time_step : float, optional
        Time step [s] (chosen by ``run_transient`` if omitted).
    n_modes : int, optional
        Modal reduction [-] (None: full model).
    nodes : tuple of int, optional
        Output nodes (None: all).
    save_every : int
        Output decimation [-].
    gravity : float
        Acceleration of gravity along +X [m/s^2].
    max_displacement : float
        A run beyond this displacement is reported as diverged [m].
    """

    drive: Drive
    duration: float | None = None
    time_step: float | None = None
    n_modes: int | None = 8
    nodes: tuple[int, ...] | None = None
    save_every: int = 1
    gravity: float = STANDARD_GRAVITY
    max_displacement: float = 1.0

    def __post_init__(self) -> None:
        if self.duration is None and not isinstance(self.drive, SpeedRamp):
            raise ValueError("TransientAnalysis.duration [s] is required unless the drive is a SpeedRamp")
        if self.duration is not None and not (math.isfinite(self.duration) and self.duration > 0.0):
            raise ValueError(f"TransientAnalysis.duration must be a finite number > 0 [s], got {self.duration!r}")

    def run(self, rotor: FERotor) -> TransientResult:
        """Time response of ``rotor`` (with its ``[crack]`` as a breathing element crack, if it has one)."""
        crack = None
        if rotor.crack is not None:  # ``assemble`` would freeze the crack at angle 0: pass it as the breathing
            crack = ElementCrack(element=rotor.crack.element, model=crack_model(rotor))  # element crack instead
            rotor = dataclasses.replace(rotor, crack=None)
        duration = self.duration
        if duration is None:
            assert isinstance(self.drive, SpeedRamp)
            duration = self.drive.start_time + self.drive.ramp_duration
        return run_transient(
            rotor,
            self.drive,
            duration,
            outputs=TransientOutputs(nodes=self.nodes, save_every=self.save_every),
            options=TransientOptions(
                time_step=self.time_step,
                n_modes=self.n_modes,
                gravity=self.gravity,
                max_displacement=self.max_displacement,
            ),
            crack=crack,
        )

    def divergence(self, result: TransientResult) -> str | None:
        """Reason the case diverged (integrator status 1 or 3), or None; status 2 raises."""
        if result.status in (1, 3):
            return result.message
        if result.status != 0:
            raise RuntimeError(f"run_transient status {result.status}: {result.message}")
        return None


@dataclass(frozen=True, slots=True, kw_only=True)
class FloquetAnalysis:
    """:func:`~rotorlab.analyses.stability.run_stability_map` of the rotor's crack at one speed (Floquet).

    The crack (``[crack]`` of the rotor file, with its depth) must be present; sweep ``crack.depth_ratio`` and
    ``analysis.speed`` for a depth x speed stability map.

    Parameters
    ----------
    speed : float
        Spin speed [rad/s], > 0.
    n_modes : int
        Undamped intact modes in the Ritz basis [-], >= 2.
    steps : int
        Exponential-midpoint intervals per revolution [-], >= 4.
    """

    speed: float
    n_modes: int = 4
    steps: int = 48

    def __post_init__(self) -> None:
        if not (math.isfinite(self.speed) and self.speed > 0.0):
            raise ValueError(f"FloquetAnalysis.speed must be a finite number > 0 [rad/s], got {self.speed!r}")

    def run(self, rotor: FERotor) -> StabilityMapResult:
        """Floquet multipliers of ``rotor`` at ``speed`` and its crack depth."""
        if rotor.crack is None:
            raise ValueError("FloquetAnalysis needs a rotor with a [crack] table")
        depth = [rotor.crack.depth_ratio]
        return run_stability_map(rotor, [self.speed], depth, n_modes=self.n_modes, steps=self.steps)

    def divergence(self, result: StabilityMapResult) -> str | None:
        """Reason the case diverged, or None."""
        return _non_finite(result.spectral_radius)


Analysis = ModalAnalysis | CampbellAnalysis | UnbalanceAnalysis | StaticAnalysis | TransientAnalysis | FloquetAnalysis

_BY_FUNCTION: dict[Callable[..., Any], type] = {
    run_modal: ModalAnalysis,
    run_campbell: CampbellAnalysis,
    run_unbalance_response: UnbalanceAnalysis,
    run_static: StaticAnalysis,
    run_transient: TransientAnalysis,
    run_stability_map: FloquetAnalysis,
}


def as_analysis(function: Callable[..., Any], **options: Any) -> Analysis:
    """The spec of an analysis function with its options, e.g. ``as_analysis(run_modal, speed=100.0)``.

    Parameters
    ----------
    function : callable
        One of ``run_modal``, ``run_campbell``, ``run_unbalance_response``, ``run_static``, ``run_transient``,
        ``run_stability_map`` (one speed: ``speed=...``).
    **options
        Fields of the matching spec (:class:`ModalAnalysis`, ...).

    Returns
    -------
    Analysis
    """
    if function not in _BY_FUNCTION:
        names = sorted(f.__name__ for f in _BY_FUNCTION)
        raise ValueError(f"analysis must be one of {names}, got {getattr(function, '__name__', function)!r}")
    return _BY_FUNCTION[function](**options)  # type: ignore[no-any-return]
