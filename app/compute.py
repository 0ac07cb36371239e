"""Cached calls into the numerics, keyed by hashable SI parameters.

``pn.cache`` is process-global (shared by every session of one server process) and hashes its arguments;
a frozen dataclass would be hashed by identity, so each public function here flattens its parameters into a
tuple of plain values, and the cached function rebuilds them. Identical requests from any session are then
computed once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np
import numpy.typing as npt
import panel as pn

from app.forms import RunSettings
from app.plots import StabilityMap
from rotorlab.analyses.delaval import (
    DeLavalEigenResult,
    DeLavalForcedResult,
    DeLavalTimeResult,
    run_delaval_eigen,
    run_delaval_forced,
    run_delaval_stability,
    run_delaval_time,
)
from rotorlab.models.delaval import DeLavalRotor
from rotorlab.signal.keyphasor import KeyphasorMarks, keyphasor_marks
from rotorlab.signal.order_tracking import FilteredOrbit, filter_orbit
from rotorlab.signal.spectrum import Spectrum, amplitude_spectrum
from rotorlab.signal.stft import Spectrogram, spectrogram

FloatArray = npt.NDArray[np.float64]

RotorKey = tuple[tuple[str, Any], ...]
#: Results kept per cached function [-]: a few slider sweeps' worth, each result well under 1 MB.
CACHE_ITEMS = 128
#: Output samples per revolution of the time response [-]: a smooth orbit with its 2X loop.
SAMPLES_PER_REVOLUTION = 200
#: Fewest and most output samples of a time response [-] (the most: about 1 MB of results).
MIN_SAMPLES, MAX_SAMPLES = 2001, 20_001
#: Crack depths of the stability map [-]: 0 to 0.5 in steps of 0.025 (the strip model's range).
MAP_DEPTHS = np.linspace(0.0, 0.5, 21)
#: Speeds of the stability map [-]: 25 rpm steps over the default range (one eigen-analysis per depth, ~40 ms).
MAP_SPEEDS = 120
#: Window of the spectrogram [-] (about 0.25 s at the default sampling: 4 Hz bins) and of the spectrum: the
#: second half of the record, once the start-up transient has mostly decayed.
SPECTROGRAM_NPERSEG = 512
#: Orders of the filtered orbits and of the spectrum's marks [-].
ORDERS = (1.0, 2.0, 3.0)


def rotor_key(rotor: DeLavalRotor) -> RotorKey:
    """The rotor's constructor arguments as a tuple of ``(field name, value)`` pairs (hashable by value)."""
    return tuple((f.name, getattr(rotor, f.name)) for f in fields(rotor) if f.init)


def _rotor(key: RotorKey) -> DeLavalRotor:
    return DeLavalRotor(**dict(key))


def _sweep(key: tuple[float, float, int]) -> RunSettings:
    return RunSettings(speed_min=key[0], speed_max=key[1], n_speeds=key[2], operating_speed=1.0, duration=1.0)


@pn.cache(max_items=CACHE_ITEMS)
def _eigen(key: RotorKey, sweep: tuple[float, float, int]) -> DeLavalEigenResult:
    return run_delaval_eigen(_rotor(key), _sweep(sweep).speeds())


@pn.cache(max_items=CACHE_ITEMS)
def _forced(key: RotorKey, sweep: tuple[float, float, int]) -> DeLavalForcedResult:
    return run_delaval_forced(_rotor(key), _sweep(sweep).speeds())


@pn.cache(max_items=CACHE_ITEMS)
def _time(key: RotorKey, speed: float, duration: float) -> DeLavalTimeResult:
    return run_delaval_time(_rotor(key), speed, duration, n_samples=time_samples(speed, duration))


def time_samples(speed: float, duration: float) -> int:
    """Output samples for ``duration`` [s] at ``speed`` [rad/s]: SAMPLES_PER_REVOLUTION, within bounds [-]."""
    revolutions = speed * duration / (2.0 * math.pi)
    return int(min(MAX_SAMPLES, max(MIN_SAMPLES, math.ceil(revolutions * SAMPLES_PER_REVOLUTION) + 1)))


def eigen(rotor: DeLavalRotor, run: RunSettings) -> DeLavalEigenResult:
    """Eigenvalues over the sweep of ``run`` (cached); see ``rotorlab.analyses.delaval.run_delaval_eigen``."""
    return _eigen(rotor_key(rotor), (run.speed_min, run.speed_max, run.n_speeds))


def forced(rotor: DeLavalRotor, run: RunSettings) -> DeLavalForcedResult:
    """Unbalance and weight response over the sweep of ``run`` (cached); see ``run_delaval_forced``."""
    return _forced(rotor_key(rotor), (run.speed_min, run.speed_max, run.n_speeds))


def time_response(rotor: DeLavalRotor, run: RunSettings) -> DeLavalTimeResult:
    """Time response at the operating speed of ``run`` (cached); see ``run_delaval_time``."""
    return _time(rotor_key(rotor), run.operating_speed, run.duration)


def healthy(rotor: DeLavalRotor) -> DeLavalRotor:
    """The same rotor without its crack (a/D = 0): the reference of every "compare with the healthy rotor"."""
    return replace(rotor, crack_depth=0.0)


@dataclass(frozen=True, slots=True, kw_only=True)
class TimeAnalysis:
    """Signal analysis of a time response, as a vibration engineer would do it on the measured signals.

    Attributes
    ----------
    fs : float
        Sampling rate of the response [Hz].
    rotation : float
        Rotation frequency [Hz].
    spectra : tuple of Spectrum
        Amplitude spectra of x, y, z [m] over the second half of the record (Hann window).
    spectrogram : Spectrogram
        Spectrogram of x over the whole record [dB re the largest displacement |x|].
    marks : KeyphasorMarks
        Once-per-revolution marks (shaft angle 0: the crack normal along +X, down) with the orbit at them [m],
        over the second half of the record; times from the start of the record [s].
    filtered : tuple of FilteredOrbit
        The orbit filtered to 1X and 2X over the second half of the record [m]; times from the start [s].
    """

    fs: float
    rotation: float
    spectra: tuple[Spectrum, Spectrum, Spectrum]
    spectrogram: Spectrogram
    marks: KeyphasorMarks
    filtered: tuple[FilteredOrbit, FilteredOrbit]


def analyse(tr: DeLavalTimeResult) -> TimeAnalysis:
    """Spectra, spectrogram, keyphasor marks and 1X/2X filtered orbits of a time response (rotorlab.signal)."""
    t = np.asarray(tr.t, dtype=float)
    fs = float((t.size - 1) / (t[-1] - t[0]))
    half = t >= 0.5 * (t[0] + t[-1])
    angle = tr.speed * (t - t[0])
    spectra = tuple(amplitude_spectrum(np.asarray(s)[half], fs, window="hann") for s in (tr.x, tr.y, tr.z))
    x = np.asarray(tr.x, dtype=float)
    reference = float(np.max(np.abs(x))) or 1.0
    spec = spectrogram(x - x.mean(), fs, nperseg=min(SPECTROGRAM_NPERSEG, t.size // 4), db_reference=reference,
                       speed=np.full(t.size, tr.speed), orders=ORDERS)  # fmt: skip
    y = np.asarray(tr.y, dtype=float)
    t0 = float(t[half][0])  # rotorlab.signal counts time from the first sample it is given: shift back
    marks = keyphasor_marks(angle[half], fs, x=x[half], y=y[half])
    marks = replace(marks, time=marks.time + t0)
    filtered = tuple(
        replace(f, time=f.time + t0)
        for f in (
            filter_orbit(x[half], y[half], fs, angle[half], order=k, samples_per_revolution=64) for k in ORDERS[:2]
        )
    )
    return TimeAnalysis(
        fs=fs,
        rotation=tr.speed / (2.0 * math.pi),
        spectra=spectra,  # type: ignore[arg-type]
        spectrogram=spec,
        marks=marks,
        filtered=filtered,  # type: ignore[arg-type]
    )


@pn.cache(max_items=CACHE_ITEMS)
def _analysis(key: RotorKey, speed: float, duration: float) -> TimeAnalysis:
    return analyse(_time(key, speed, duration))


def time_analysis(rotor: DeLavalRotor, run: RunSettings) -> TimeAnalysis:
    """Signal analysis of :func:`time_response` (cached)."""
    return _analysis(rotor_key(rotor), run.operating_speed, run.duration)


#: Stability maps kept [-]: each is ~20 kB (21 depths x 120 speeds) and depends only on the damping and the speed
#: range, so this holds every step of the damping slider (41) for one range and a few others.
MAP_CACHE_ITEMS = 64


@pn.cache(max_items=MAP_CACHE_ITEMS)
def _stability(key: RotorKey, sweep: tuple[float, float, int]) -> StabilityMap:
    rotor = _rotor(key)
    speeds = _sweep(sweep).speeds()
    rows, bands = [], []
    for depth in MAP_DEPTHS:
        growth, edges = run_delaval_stability(replace(rotor, crack_depth=float(depth)), speeds)
        rows.append(growth)
        bands += [(float(depth), lo, hi) for lo, hi in edges]
    return StabilityMap(
        speeds=speeds, depths=MAP_DEPTHS.copy(), growth=np.stack(rows), bands=np.asarray(bands).reshape(-1, 3)
    )


def stability_map(rotor: DeLavalRotor, run: RunSettings) -> StabilityMap:
    """Largest eigenvalue real part over the sweep of ``run`` x MAP_DEPTHS (cached; depends on the damping only).

    One stability row per depth (``run_delaval_stability``) on MAP_SPEEDS speeds: the open crack's unstable bands
    between the two bending critical speeds widen with the depth (paper 000, section 3).
    """
    base = replace(rotor, crack_depth=0.0, eccentricities=(0.0, 0.0), gravity=False)  # no effect on eigenvalues
    return _stability(rotor_key(base), (run.speed_min, run.speed_max, MAP_SPEEDS))
