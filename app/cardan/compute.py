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

from app.cardan.forms import CardanSettings, build_rotor
from rotorlab.analyses.cardan import CardanResult, run_cardan
from rotorlab.signal.spectrum import Spectrum, amplitude_spectrum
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


def _settings(key: tuple[Any, ...], signal: str = "x1") -> CardanSettings:
    names = [n for n in CardanSettings.__dataclass_fields__ if n != "signal"]
    return CardanSettings(**dict(zip(names, key, strict=True)), signal=signal)


@pn.cache(max_items=CACHE_ITEMS)
def _simulate(key: tuple[Any, ...]) -> CardanResult:
    settings = _settings(key)
    return run_cardan(build_rotor(settings), duration=settings.duration, time_step=TIME_STEP)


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
    """

    signal: str
    t: FloatArray
    values: FloatArray
    shaft_frequency: float
    spectrum: Spectrum
    order_amplitudes: FloatArray
    stft: Spectrogram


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
    return SignalAnalysis(
        signal=signal,
        t=t,
        values=values,
        shaft_frequency=shaft,
        spectrum=spectrum,
        order_amplitudes=order_amplitudes(spectrum, shaft),
        stft=stft,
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
        Mean range of the ridge over one-revolution cycles [Hz] (paper 002 section 4.1 crack index).
    shaft_frequency : float
        Mean shaft frequency of the window [Hz].
    """

    time: FloatArray
    frequency: FloatArray
    magnitude: FloatArray
    ridge: Ridge
    oscillation: IFOscillation
    shaft_frequency: float


@pn.cache(max_items=CACHE_ITEMS)
def _squeeze(key: tuple[Any, ...], signal: str) -> SqueezeAnalysis:
    base = _analyse(key, signal)
    fs = 1.0 / TIME_STEP
    ssq = synchrosqueeze(base.values - base.values.mean(), fs, nv=SSQ_VOICES)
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
    )


def squeeze(settings: CardanSettings) -> SqueezeAnalysis:
    """Synchrosqueezing, ridge and IF-oscillation index of the selected signal (cached; hundreds of ms)."""
    return _squeeze(settings.simulation_key(), settings.signal)
