"""Cached simulation and signal analysis of the Cardan page, keyed by plain tuples of SI values.

``pn.cache`` is process-global and hashes its arguments; the public functions take a
:class:`~app.cardan.forms.CardanSettings` and pass its values as a tuple, the cached functions rebuild it.
Everything here is SI (m, rad, s, Hz); :mod:`app.cardan.plots` converts for display.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import panel as pn
from scipy.signal import decimate

from app.cardan.forms import CardanSettings, build_rotor
from rotorlab.analyses.cardan import CardanIFIndex, CardanResult, cardan_if_index, run_cardan
from rotorlab.signal.keyphasor import KeyphasorMarks, keyphasor_marks
from rotorlab.signal.spectrum import FullSpectrum, Spectrum, amplitude_spectrum, full_spectrum
from rotorlab.signal.stft import Spectrogram, spectrogram
from rotorlab.signal.synchrosqueeze import IFOscillation, Ridge, if_mean_range, ssq_ridge, synchrosqueeze

FloatArray = npt.NDArray[np.float64]

#: Results kept per cached function [-]: a few slider sweeps' worth (a 5 s result is about 1 MB).
CACHE_ITEMS = 64
#: RK4 step and output interval [s]: paper 002's 1 ms.
TIME_STEP = 1.0e-3
#: Share of the record skipped before the analyses [-]: the start-up transient decays in about
#: 1 / (zeta omega_n) = 0.37 s (zeta = 0.02, omega_n = 134 rad/s), under half of the shortest (1 s) record.
SETTLE_FRACTION = 0.5
#: Orders read out of the spectrum [-].
ORDERS = (1, 2, 3)
#: Half-width of the search for an order's peak around k * f_shaft [bins]: the flat-top window spreads a tone
#: over about +-2 bins and the mean shaft speed of the window is known to well under a bin.
ORDER_SEARCH_BINS = 3
#: STFT window [samples] at 1 kHz: 0.256 s, a 3.9 Hz bin, resolving 1X (5-25 Hz) from 2X.
STFT_SEGMENT = 256
#: Synchrosqueezing: voices per octave [-] and ridge jump penalty [-] (rotorlab.signal defaults).
SSQ_VOICES = 32
RIDGE_PENALTY = 2.0
#: Decimation of the analysed window before the synchrosqueezing [-]: 1 kHz -> 500 Hz keeps everything up to
#: 4X = 100 Hz (the views' band) well below the new Nyquist frequency (250 Hz) and halves its cost.
SSQ_DECIMATION = 2
#: Wall-clock budget of one simulation [s]: a 5 s record takes milliseconds, so hitting it means a stuck or
#: overloaded server; the page then shows the partial run's status instead of waiting.
SIM_WALL_BUDGET = 10.0
#: Most RK4 steps of one simulation [-]: twice the longest record the form allows (5 s at 1 ms).
SIM_MAX_STEPS = 10_000


def _settings(key: tuple[Any, ...], signal: str = "x1") -> CardanSettings:
    names = [n for n in CardanSettings.__dataclass_fields__ if n != "signal"]
    return CardanSettings(**dict(zip(names, key, strict=True)), signal=signal)


@pn.cache(max_items=CACHE_ITEMS)
def _simulate(key: tuple[Any, ...]) -> CardanResult:
    settings = _settings(key)
    return run_cardan(
        build_rotor(settings),
        duration=settings.duration,
        time_step=TIME_STEP,
        max_wall_time=SIM_WALL_BUDGET,
        max_steps=SIM_MAX_STEPS,
    )


def simulate(settings: CardanSettings) -> CardanResult:
    """RK4 response of the twin-rotor for ``settings`` (cached); see ``rotorlab.analyses.cardan.run_cardan``."""
    return _simulate(settings.simulation_key())


@dataclass(frozen=True, slots=True, kw_only=True)
class SignalAnalysis:
    """One signal of a simulation, its steady window and its spectra (SI).

    Attributes
    ----------
    signal : str
        Key of :data:`app.cardan.forms.SIGNALS`.
    t, values : ndarray
        Steady window: times [s] and the signal [m or rad] (mean removed for the transforms only).
    shaft_frequency : float
        Mean drive-disc speed over the window / 2 pi [Hz].
    spectrum : Spectrum
        Flat-top amplitude spectrum of the window [m or rad].
    order_amplitudes : ndarray, shape (3,)
        Peak amplitude at 1X, 2X, 3X [m or rad].
    stft : Spectrogram
        Spectrogram of the window with 1X/2X/3X order lines [m or rad].
    if_index : CardanIFIndex or None
        Instantaneous frequency of the window and its oscillation index (paper 002 section 4.1) [Hz]; None if
        the window is too short for it.
    """

    signal: str
    t: FloatArray
    values: FloatArray
    shaft_frequency: float
    spectrum: Spectrum
    order_amplitudes: FloatArray
    stft: Spectrogram
    if_index: CardanIFIndex | None


def steady_window(result: CardanResult) -> slice:
    """Samples after SETTLE_FRACTION of the record."""
    return slice(int(math.floor(SETTLE_FRACTION * result.t.size)), None)


def order_amplitudes(spectrum: Spectrum, shaft_frequency: float) -> FloatArray:
    """Largest spectrum amplitude within ORDER_SEARCH_BINS of each order k * shaft_frequency [signal unit]."""
    out = np.zeros(len(ORDERS))
    for i, k in enumerate(ORDERS):
        centre = int(round(k * shaft_frequency / spectrum.resolution))
        lo, hi = max(centre - ORDER_SEARCH_BINS, 0), min(centre + ORDER_SEARCH_BINS + 1, spectrum.amplitude.size)
        out[i] = float(spectrum.amplitude[lo:hi].max()) if hi > lo else 0.0
    return out


@pn.cache(max_items=CACHE_ITEMS)
def _analyse(key: tuple[Any, ...], signal: str) -> SignalAnalysis:
    result = _simulate(key)
    window = steady_window(result)
    t = np.asarray(result.t[window])
    values = np.asarray(getattr(result, signal)[window], dtype=np.float64)
    fs = 1.0 / TIME_STEP
    shaft = float(np.mean(result.drive_speed[window])) / (2.0 * math.pi)
    spectrum = amplitude_spectrum(values, fs, window="flattop", detrend="constant")
    stft = spectrogram(
        values - values.mean(), fs, nperseg=min(STFT_SEGMENT, values.size), speed=result.drive_speed[window]
    )
    try:
        if_index: CardanIFIndex | None = cardan_if_index(t, values, shaft)
    except ValueError:  # fewer than one revolution after the filter's edges
        if_index = None
    return SignalAnalysis(
        signal=signal,
        t=t,
        values=values,
        shaft_frequency=shaft,
        spectrum=spectrum,
        order_amplitudes=order_amplitudes(spectrum, shaft),
        stft=stft,
        if_index=if_index,
    )


def analyse(settings: CardanSettings) -> SignalAnalysis:
    """Spectrum, 1X/2X/3X amplitudes and spectrogram of the selected signal (cached)."""
    return _analyse(settings.simulation_key(), settings.signal)


@dataclass(frozen=True, slots=True, kw_only=True)
class SqueezeAnalysis:
    """Synchrosqueezed CWT of the selected signal's steady window, its ridge and the IF-oscillation index.

    Attributes
    ----------
    time : ndarray, shape (n_time,)
        Sample times [s] (of the simulation).
    frequency : ndarray, shape (n_freq,)
        Row frequencies, ascending [Hz].
    magnitude : ndarray, shape (n_freq, n_time)
        |Tx| [signal unit].
    ridge : Ridge
        Instantaneous-frequency ridge [Hz] (times of the simulation).
    oscillation : IFOscillation
        Mean range of the (grid-quantised) ridge over one-revolution cycles [Hz]; kept for comparison: the
        ridge moves in 2.2 % steps, so this number cannot resolve the crack (``if_index`` does).
    shaft_frequency : float
        Mean shaft frequency of the window [Hz].
    if_index : CardanIFIndex or None
        The band-passed instantaneous frequency and its index (the page's crack index) [Hz].
    """

    time: FloatArray
    frequency: FloatArray
    magnitude: FloatArray
    ridge: Ridge
    oscillation: IFOscillation
    shaft_frequency: float
    if_index: CardanIFIndex | None


@pn.cache(max_items=CACHE_ITEMS)
def _squeeze(key: tuple[Any, ...], signal: str) -> SqueezeAnalysis:
    base = _analyse(key, signal)
    fs = 1.0 / TIME_STEP / SSQ_DECIMATION
    reduced = decimate(base.values - base.values.mean(), SSQ_DECIMATION, ftype="fir", zero_phase=True)
    ssq = synchrosqueeze(reduced, fs, nv=SSQ_VOICES)
    ridge = ssq_ridge(ssq, penalty=RIDGE_PENALTY)
    t0 = float(base.t[0])
    ridge_t = np.asarray(ridge.time) + t0
    oscillation = if_mean_range(ridge_t, ridge.frequency, period=1.0 / base.shaft_frequency)
    shifted = Ridge(
        time=ridge_t, frequency=ridge.frequency, index=ridge.index, method=ridge.method, penalty=ridge.penalty
    )
    return SqueezeAnalysis(
        time=np.asarray(ssq.time) + t0,
        frequency=np.asarray(ssq.frequency),
        magnitude=np.abs(ssq.tx),
        ridge=shifted,
        oscillation=oscillation,
        shaft_frequency=base.shaft_frequency,
        if_index=base.if_index,
    )


def squeeze(settings: CardanSettings) -> SqueezeAnalysis:
    """Synchrosqueezing and ridge of the selected signal (cached; tens of ms on the decimated window)."""
    return _squeeze(settings.simulation_key(), settings.signal)


@dataclass(frozen=True, slots=True, kw_only=True)
class OrbitAnalysis:
    """Drive-disc orbit of the steady window: keyphasor marks and the full (forward/backward) spectrum (SI).

    Attributes
    ----------
    marks : KeyphasorMarks or None
        Once-per-revolution marks of the drive disc (theta1 = 0 mod 2 pi) with the orbit point there [m].
    full : FullSpectrum
        Forward / backward whirl radii of x1 + i y1 [m] (Hann window, mean removed).
    shaft_frequency : float
        Mean drive-disc speed / 2 pi [Hz].
    """

    marks: KeyphasorMarks | None
    full: FullSpectrum
    shaft_frequency: float


@pn.cache(max_items=CACHE_ITEMS)
def _orbit(key: tuple[Any, ...]) -> OrbitAnalysis:
    result = _simulate(key)
    window = steady_window(result)
    fs = 1.0 / TIME_STEP
    x, y = np.asarray(result.x1[window]), np.asarray(result.y1[window])
    angle = np.asarray(result.drive_angle[window])
    try:
        marks: KeyphasorMarks | None = keyphasor_marks(angle, fs, x=x, y=y)
    except ValueError:  # the drive disc did not turn monotonically (a stopped or unstable run)
        marks = None
    full = full_spectrum(x, y, fs, window="hann", detrend="constant")
    shaft = float(np.mean(result.drive_speed[window])) / (2.0 * math.pi)
    return OrbitAnalysis(marks=marks, full=full, shaft_frequency=shaft)


def orbit(settings: CardanSettings) -> OrbitAnalysis:
    """Keyphasor marks and full spectrum of the drive-disc orbit (cached)."""
    return _orbit(settings.simulation_key())


@dataclass(frozen=True, slots=True, kw_only=True)
class LiveViews:
    """Everything the live views draw for one settings value (computed off the event loop).

    Attributes
    ----------
    settings : CardanSettings
        What was computed.
    result, healthy_result, other_fluid_result : CardanResult
        This rotor, the same without crack, the same with the fluid switched.
    analysis, healthy, other_fluid : SignalAnalysis
        The selected signal of each.
    orbit : OrbitAnalysis
        Keyphasor marks and full spectrum of this rotor.
    finite : bool
        Every array to plot is finite (False: the page shows a message, not the plots).
    """

    settings: CardanSettings
    result: CardanResult
    healthy_result: CardanResult
    other_fluid_result: CardanResult
    analysis: SignalAnalysis
    healthy: SignalAnalysis
    other_fluid: SignalAnalysis
    orbit: OrbitAnalysis
    finite: bool


def live(settings: CardanSettings) -> LiveViews:
    """All live views' data for ``settings`` (three cached simulations and their analyses)."""
    results = [simulate(s) for s in (settings, settings.healthy(), settings.other_fluid())]
    finite = all(np.all(np.isfinite(r.states)) for r in results)
    return LiveViews(
        settings=settings,
        result=results[0],
        healthy_result=results[1],
        other_fluid_result=results[2],
        analysis=analyse(settings),
        healthy=analyse(settings.healthy()),
        other_fluid=analyse(settings.other_fluid()),
        orbit=orbit(settings),
        finite=finite,
    )
