"""Named scalar metrics of an analysis result, for parameter studies (:func:`rotorlab.study.sweep`).

A metric is a small frozen dataclass with a ``name``, a ``unit`` and ``__call__(result) -> float``; it is
evaluated where the case runs (a worker process or a Dask worker), so only scalars travel back. Every metric
is a module-level class, hence picklable under the ``spawn`` start method and by Dask.

Results understood (from :mod:`rotorlab.analyses`): ``ModalResult`` (``run_modal``), ``CampbellResult``
(``run_campbell``), ``UnbalanceResponseResult`` (``run_unbalance_response``), ``StaticResult``
(``run_static``) and ``TransientResult`` (``run_transient``). A metric applied to a result it does not
understand raises ``TypeError``; the sweep reports that case as failed with the message.

Amplitudes of a transient run are whirl radii about the starting position (the static sag under gravity):
``r(t) = hypot(x - x(0), y - y(0))`` at the node [m], as in paper 001 (Mehralian, Firouz-Abadi & Yousefi,
figures 5-6: peak amplitude and passage of the critical speed vs support stiffness and damping).

Stability: :class:`MinDampingRatio` and :class:`Stable` use the eigenvalues of the time-invariant model
(``run_modal`` / ``run_campbell``); :class:`SpectralRadius`, :class:`GrowthRate` and :class:`Stable` use the
Floquet multipliers of a cracked rotor (``run_stability_map``, one speed and depth per case).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np
import numpy.typing as npt

from rotorlab.analyses.campbell import UNSTABLE_ZETA_TOL, CampbellResult
from rotorlab.analyses.harmonic import UnbalanceResponseResult
from rotorlab.analyses.modal import ModalResult
from rotorlab.analyses.stability import StabilityMapResult
from rotorlab.analyses.static import StaticResult
from rotorlab.analyses.transient import TransientResult

__all__ = [
    "METRICS",
    "CriticalSpeed",
    "FinalSpeed",
    "GrowthRate",
    "IFOscillationIndex",
    "MaxDeflection",
    "Metric",
    "MinDampingRatio",
    "NaturalFrequency",
    "OrderAmplitude",
    "Passed",
    "PeakAmplitude",
    "PeakSpeed",
    "SpectralRadius",
    "Stable",
    "metric_from_string",
]

FloatArray = npt.NDArray[np.float64]


@runtime_checkable
class Metric(Protocol):
    """A named scalar extractor: ``metric(result) -> float`` in ``metric.unit``."""

    @property
    def name(self) -> str:
        """Variable name in the study dataset."""
        ...

    @property
    def unit(self) -> str:
        """Unit of the value."""
        ...

    def __call__(self, result: Any) -> float:
        """The metric of one analysis result."""
        ...


def _unsupported(metric: object, result: object) -> TypeError:
    return TypeError(f"metric {type(metric).__name__} does not apply to {type(result).__name__}")


def _node_column(result: TransientResult, node: int | None) -> int:
    if node is None:
        return -1
    hits = np.flatnonzero(result.nodes == node)
    if hits.size == 0:
        raise ValueError(f"node {node} is not among the transient outputs {result.nodes.tolist()}")
    return int(hits[0])


def _radius(result: Any, node: int | None) -> tuple[FloatArray, FloatArray]:
    """(abscissa speed [rad/s], whirl radius [m]) per sample; node None: the largest over the nodes."""
    if isinstance(result, UnbalanceResponseResult):
        r = result.whirl_radius
        return result.speeds, (r.max(axis=1) if node is None else r[:, node])
    if isinstance(result, TransientResult):
        r = np.hypot(result.x - result.x[0], result.y - result.y[0])
        col = _node_column(result, node)
        return result.speed, (r.max(axis=1) if col < 0 else r[:, col])
    raise TypeError(f"peak metrics need an unbalance or transient result, got {type(result).__name__}")


@dataclass(frozen=True, slots=True, kw_only=True)
class PeakAmplitude:
    """Largest whirl radius over the speeds (unbalance response) or over the run (transient) [m].

    Parameters
    ----------
    node : int, optional
        Node index [-]; omitted: the largest over all nodes (of the transient outputs).
    name : str
        Variable name.
    """

    node: int | None = None
    name: str = "peak_amplitude"
    unit: ClassVar[str] = "m"

    def __call__(self, result: Any) -> float:
        """Peak whirl radius [m]."""
        return float(np.max(_radius(result, self.node)[1]))


@dataclass(frozen=True, slots=True, kw_only=True)
class PeakSpeed:
    """Spin speed at the peak whirl radius (the resonance, or its run-up lag) [rad/s].

    Parameters
    ----------
    node : int, optional
        Node index [-]; omitted: the largest over all nodes.
    name : str
        Variable name.
    """

    node: int | None = None
    name: str = "peak_speed"
    unit: ClassVar[str] = "rad/s"

    def __call__(self, result: Any) -> float:
        """Speed at the peak [rad/s]."""
        speed, radius = _radius(result, self.node)
        return float(speed[int(np.argmax(radius))])


@dataclass(frozen=True, slots=True, kw_only=True)
class FinalSpeed:
    """Spin speed at the end of a transient run [rad/s] (with a torque drive: captured or passed).

    Parameters
    ----------
    name : str
        Variable name.
    """

    name: str = "final_speed"
    unit: ClassVar[str] = "rad/s"

    def __call__(self, result: Any) -> float:
        """Last speed [rad/s]."""
        if not isinstance(result, TransientResult):
            raise _unsupported(self, result)
        return float(result.speed[-1])


@dataclass(frozen=True, slots=True, kw_only=True)
class Passed:
    """1 if the run ended above ``speed`` (passed the critical speed), 0 if below (captured) [-].

    Parameters
    ----------
    speed : float
        Threshold speed, e.g. 1.2 x the first critical [rad/s].
    name : str
        Variable name.
    """

    speed: float
    name: str = "passed"
    unit: ClassVar[str] = "-"

    def __call__(self, result: Any) -> float:
        """1.0 passed, 0.0 captured [-]."""
        if not isinstance(result, TransientResult):
            raise _unsupported(self, result)
        return 1.0 if float(result.speed[-1]) > self.speed else 0.0


@dataclass(frozen=True, slots=True, kw_only=True)
class CriticalSpeed:
    """The ``index``-th critical speed of a Campbell diagram on one harmonic line and whirl [rad/s].

    NaN when the diagram has fewer such crossings in its speed range.

    Parameters
    ----------
    index : int
        0 for the lowest crossing [-].
    harmonic : int
        Harmonic line h of w = h * speed [-].
    whirl : int
        +1 forward, -1 backward, 0 any.
    name : str
        Variable name.
    """

    index: int = 0
    harmonic: int = 1
    whirl: int = 1
    name: str = "critical_speed"
    unit: ClassVar[str] = "rad/s"

    def __call__(self, result: Any) -> float:
        """Critical speed [rad/s]."""
        if not isinstance(result, CampbellResult):
            raise _unsupported(self, result)
        hits = [
            c.speed
            for c in result.critical_speeds
            if c.harmonic == self.harmonic and (self.whirl == 0 or c.whirl == self.whirl)
        ]
        return float(sorted(hits)[self.index]) if self.index < len(hits) else math.nan


@dataclass(frozen=True, slots=True, kw_only=True)
class NaturalFrequency:
    """Damped natural frequency of mode ``mode`` (ascending) of a modal result [rad/s].

    On a Campbell result: at the first speed of the grid.

    Parameters
    ----------
    mode : int
        Mode index, 0 the lowest [-].
    name : str
        Variable name.
    """

    mode: int = 0
    name: str = "natural_frequency"
    unit: ClassVar[str] = "rad/s"

    def __call__(self, result: Any) -> float:
        """Natural frequency [rad/s]."""
        if isinstance(result, ModalResult):
            return float(result.natural_frequencies[self.mode])
        if isinstance(result, CampbellResult):
            return float(np.sort(result.frequencies[0])[self.mode])
        raise _unsupported(self, result)


def _damping_ratios(metric: object, result: Any) -> FloatArray:
    if isinstance(result, ModalResult | CampbellResult):
        return np.asarray(result.damping_ratios, dtype=np.float64)
    raise _unsupported(metric, result)


@dataclass(frozen=True, slots=True, kw_only=True)
class MinDampingRatio:
    """Smallest damping ratio over the modes (and speeds of a Campbell diagram) [-]; < 0 is unstable.

    Parameters
    ----------
    name : str
        Variable name.
    """

    name: str = "min_damping_ratio"
    unit: ClassVar[str] = "-"

    def __call__(self, result: Any) -> float:
        """Minimum damping ratio [-]."""
        return float(np.min(_damping_ratios(self, result)))


@dataclass(frozen=True, slots=True, kw_only=True)
class Stable:
    """1 if every mode has damping ratio >= -UNSTABLE_ZETA_TOL (or no Floquet multiplier is unstable), else 0 [-].

    Parameters
    ----------
    name : str
        Variable name.
    """

    name: str = "stable"
    unit: ClassVar[str] = "-"

    def __call__(self, result: Any) -> float:
        """1.0 stable, 0.0 unstable [-]."""
        if isinstance(result, StabilityMapResult):
            return 0.0 if bool(np.any(result.unstable)) else 1.0
        return 1.0 if float(np.min(_damping_ratios(self, result))) >= -UNSTABLE_ZETA_TOL else 0.0


def _floquet(metric: object, result: Any) -> StabilityMapResult:
    if not isinstance(result, StabilityMapResult):
        raise _unsupported(metric, result)
    return result


@dataclass(frozen=True, slots=True, kw_only=True)
class SpectralRadius:
    """Largest Floquet multiplier modulus of a cracked rotor [-]; > 1 unstable (``run_stability_map``).

    Parameters
    ----------
    name : str
        Variable name.
    """

    name: str = "spectral_radius"
    unit: ClassVar[str] = "-"

    def __call__(self, result: Any) -> float:
        """Spectral radius of the monodromy matrix [-]."""
        return float(np.max(_floquet(self, result).spectral_radius))


@dataclass(frozen=True, slots=True, kw_only=True)
class GrowthRate:
    """Floquet growth rate ``log(spectral radius) / T`` of a cracked rotor [1/s]; > 0 unstable.

    Parameters
    ----------
    name : str
        Variable name.
    """

    name: str = "growth_rate"
    unit: ClassVar[str] = "1/s"

    def __call__(self, result: Any) -> float:
        """Largest growth rate [1/s]."""
        return float(np.max(_floquet(self, result).growth_rate))


@dataclass(frozen=True, slots=True, kw_only=True)
class MaxDeflection:
    """Largest lateral static deflection under gravity [m].

    Parameters
    ----------
    name : str
        Variable name.
    """

    name: str = "max_deflection"
    unit: ClassVar[str] = "m"

    def __call__(self, result: Any) -> float:
        """Maximum sag [m]."""
        if not isinstance(result, StaticResult):
            raise _unsupported(self, result)
        return result.max_deflection


#: Relative distance between the requested speed and the nearest order-tracking block beyond which the
#: amplitude "at that speed" is refused (the run did not reach it).
ORDER_SPEED_RTOL = 0.05


@dataclass(frozen=True, slots=True, kw_only=True)
class OrderAmplitude:
    """Amplitude of the ``order``-X component of the X displacement at a node, at a spin speed [m].

    Transient result: order tracking (:func:`rotorlab.signal.order_tracking.order_track`, least-squares fit of
    orders 1-3 per 2-revolution block) at the block nearest ``speed`` (the last block if omitted); refused if
    that block is more than ``ORDER_SPEED_RTOL`` away. Unbalance response: order 1 only, ``|x|`` interpolated
    at ``speed``.

    Parameters
    ----------
    order : int
        Order k of the component k X [-], 1 to 3.
    node : int
        Node index [-].
    speed : float, optional
        Spin speed [rad/s].
    name : str, optional
        Variable name (default ``amplitude_<order>x``).
    """

    order: int = 1
    node: int = 0
    speed: float | None = None
    name: str = ""
    unit: ClassVar[str] = "m"

    def __post_init__(self) -> None:
        if self.order not in (1, 2, 3):
            raise ValueError(f"OrderAmplitude.order must be 1, 2 or 3 [-], got {self.order!r}")
        if not self.name:
            object.__setattr__(self, "name", f"amplitude_{self.order}x")

    def __call__(self, result: Any) -> float:
        """Order amplitude [m]."""
        if isinstance(result, UnbalanceResponseResult):
            if self.order != 1 or self.speed is None:
                raise ValueError("on an unbalance response OrderAmplitude needs order 1 and a speed [rad/s]")
            return float(np.interp(self.speed, result.speeds, np.abs(result.x[:, self.node])))
        if not isinstance(result, TransientResult):
            raise _unsupported(self, result)
        from rotorlab.signal.order_tracking import order_track

        x = result.x[:, _node_column(result, self.node)]
        track = order_track(x, 1.0 / float(result.t[1] - result.t[0]), result.angle - result.angle[0])
        block = -1 if self.speed is None else int(np.argmin(np.abs(track.speed - self.speed)))
        if self.speed is not None and abs(track.speed[block] - self.speed) > ORDER_SPEED_RTOL * abs(self.speed):
            raise ValueError(f"the run has no block near {self.speed} rad/s (nearest {track.speed[block]:.4g})")
        return float(track.amplitude[block, self.order - 1])


@dataclass(frozen=True, slots=True, kw_only=True)
class IFOscillationIndex:
    """Mean range of the oscillating instantaneous frequency of the X displacement at a node [Hz].

    The crack index of paper 002 (section 4.1): synchrosqueezed CWT (:func:`rotorlab.signal.synchrosqueeze`),
    its ridge, and :func:`~rotorlab.signal.synchrosqueeze.if_mean_range` over cycles of one shaft revolution
    at the run's mean speed. The first and last ``trim`` fraction of the record are left out (CWT edges).

    Parameters
    ----------
    node : int
        Node index [-].
    trim : float
        Fraction of the record dropped at each end [-], in [0, 0.5).
    name : str
        Variable name.
    """

    node: int = 0
    trim: float = 0.1
    name: str = "if_oscillation"
    unit: ClassVar[str] = "Hz"

    def __post_init__(self) -> None:
        if not 0.0 <= self.trim < 0.5:
            raise ValueError(f"IFOscillationIndex.trim must be in [0, 0.5) [-], got {self.trim!r}")

    def __call__(self, result: Any) -> float:
        """Mean IF range [Hz]."""
        if not isinstance(result, TransientResult):
            raise _unsupported(self, result)
        from rotorlab.signal.synchrosqueeze import if_mean_range, ssq_ridge, synchrosqueeze

        x = result.x[:, _node_column(result, self.node)]
        ridge = ssq_ridge(synchrosqueeze(x - x.mean(), 1.0 / float(result.t[1] - result.t[0])))
        n = ridge.time.size
        keep = slice(int(self.trim * n), n - int(self.trim * n))
        period = 2.0 * math.pi / float(np.mean(np.abs(result.speed)))
        return if_mean_range(ridge.time[keep], ridge.frequency[keep], period=period).mean_range


#: Metric classes by the name used on the command line (``--metric NAME[:key=value,...]``).
METRICS: dict[str, type] = {
    "peak_amplitude": PeakAmplitude,
    "peak_speed": PeakSpeed,
    "final_speed": FinalSpeed,
    "passed": Passed,
    "critical_speed": CriticalSpeed,
    "natural_frequency": NaturalFrequency,
    "min_damping_ratio": MinDampingRatio,
    "stable": Stable,
    "spectral_radius": SpectralRadius,
    "growth_rate": GrowthRate,
    "max_deflection": MaxDeflection,
    "order_amplitude": OrderAmplitude,
    "if_oscillation": IFOscillationIndex,
}


def _literal(text: str) -> int | float | str:
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def metric_from_string(text: str) -> Metric:
    """A metric from ``NAME`` or ``NAME:key=value,key=value`` (e.g. ``peak_amplitude:node=6``).

    Parameters
    ----------
    text : str
        Metric name (a key of :data:`METRICS`) and keyword options.

    Returns
    -------
    Metric

    Raises
    ------
    ValueError
        Unknown name or option.
    """
    name, _, options = text.partition(":")
    if name not in METRICS:
        raise ValueError(f"unknown metric {name!r}; known: {sorted(METRICS)}")
    kwargs: dict[str, Any] = {}
    for item in filter(None, options.split(",")):
        key, sep, value = item.partition("=")
        if not sep:
            raise ValueError(f"metric option {item!r} must be key=value")
        kwargs[key.strip()] = _literal(value.strip())
    try:
        metric = METRICS[name](**kwargs)
    except TypeError as exc:
        raise ValueError(f"metric {name!r}: {exc}") from exc
    return metric  # type: ignore[no-any-return]
