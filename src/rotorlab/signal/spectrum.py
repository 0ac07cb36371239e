"""Amplitude-correct spectra, peak picking with window-exact interpolation, and the full spectrum.

Conventions
-----------
A record ``x[n] = x(n / fs)``, ``n = 0 .. N-1``, is multiplied by a periodic window ``w`` and transformed with
``X[k] = sum_n w[n] x[n] exp(-2j pi k n / n_fft)``. The **one-sided amplitude** is ``2 |X[k]| / sum(w)`` (``|X| /
sum(w)`` at DC and at the Nyquist bin), so a tone ``A cos(2 pi f t + phi)`` whose frequency falls on a bin reads
exactly ``A`` in the signal's own unit for every window (the coherent-gain correction). The phase is that of
``X[k]``, referenced to the first sample, so the same tone reads ``phi``. The one-sided PSD ``|X|^2 / (fs sum(w^2))``
(doubled off DC/Nyquist) integrates to the window-weighted mean square ``sum((w x)^2) / sum(w^2)`` exactly
(Parseval), which is ``mean(x^2)`` for the rectangular window.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.optimize import brentq
from scipy.signal import find_peaks as _scipy_find_peaks

from rotorlab.signal._common import (
    ComplexArray,
    FloatArray,
    IntArray,
    WindowName,
    as_signal,
    check_fs,
    check_same_length,
    detrend_signal,
    freeze,
    window_samples,
)

__all__ = [
    "FullSpectrum",
    "SpectralPeaks",
    "Spectrum",
    "amplitude_spectrum",
    "find_peaks",
    "full_spectrum",
]


@dataclass(frozen=True, slots=True, kw_only=True)
class Spectrum:
    """One-sided amplitude spectrum of a record.

    Attributes
    ----------
    frequency : ndarray, shape (n_fft // 2 + 1,)
        Bin frequencies [Hz].
    amplitude : ndarray, shape like ``frequency``
        One-sided amplitude in the signal's unit (peak, not RMS).
    phase : ndarray, shape like ``frequency``
        Phase of each bin [rad], referenced to the first sample (cosine convention).
    psd : ndarray, shape like ``frequency``
        One-sided power spectral density [unit^2/Hz].
    fs : float
        Sampling rate [Hz].
    n_samples : int
        Record length [-].
    n_fft : int
        FFT length (>= n_samples; zero padding when larger) [-].
    window : str
        Window name.
    enbw : float
        Equivalent noise bandwidth of the window [Hz].
    """

    frequency: FloatArray
    amplitude: FloatArray
    phase: FloatArray
    psd: FloatArray
    fs: float
    n_samples: int
    n_fft: int
    window: str
    enbw: float

    def __post_init__(self) -> None:
        freeze(self.frequency, self.amplitude, self.phase, self.psd)

    @property
    def resolution(self) -> float:
        """Bin spacing ``fs / n_fft`` [Hz]."""
        return self.fs / self.n_fft


@dataclass(frozen=True, slots=True, kw_only=True)
class SpectralPeaks:
    """Peaks picked from a :class:`Spectrum`, strongest first.

    Attributes
    ----------
    frequency : ndarray, shape (n_peaks,)
        Interpolated peak frequencies [Hz].
    amplitude : ndarray, shape (n_peaks,)
        Interpolated peak amplitudes in the signal's unit.
    phase : ndarray, shape (n_peaks,)
        Phase of each tone at the first sample [rad] (cosine convention), corrected for the bin offset.
    bin_index : ndarray of int, shape (n_peaks,)
        Index of the local-maximum bin each peak was refined from [-].
    """

    frequency: FloatArray
    amplitude: FloatArray
    phase: FloatArray
    bin_index: IntArray

    def __post_init__(self) -> None:
        freeze(self.frequency, self.amplitude, self.phase, self.bin_index)


@dataclass(frozen=True, slots=True, kw_only=True)
class FullSpectrum:
    """Full (two-sided, whirl-direction) spectrum of an orbit ``z = x + i y``.

    Each line is a circular whirl component: ``x + i y = sum r_k exp(i (2 pi f_k t + phi_k))``. A forward
    component (``f_k > 0``) whirls in the sense X -> Y, a backward one (``f_k < 0``) the other way.

    Attributes
    ----------
    frequency : ndarray, shape (n_fft // 2 + 1,)
        Whirl frequency magnitudes [Hz], from 0 to the Nyquist frequency.
    forward : ndarray, shape like ``frequency``
        Radius of the forward whirl component at ``+frequency``, in the signals' unit. At 0 Hz it holds the
        magnitude of the static offset ``|mean(x + i y)|`` (window-weighted).
    backward : ndarray, shape like ``frequency``
        Radius of the backward whirl component at ``-frequency``, in the signals' unit; 0 at 0 Hz and at the
        Nyquist bin (counted once, as forward).
    forward_phase, backward_phase : ndarray, shape like ``frequency``
        Phase ``phi_k`` of each component at the first sample [rad].
    fs : float
        Sampling rate [Hz].
    window : str
        Window name.
    """

    frequency: FloatArray
    forward: FloatArray
    backward: FloatArray
    forward_phase: FloatArray
    backward_phase: FloatArray
    fs: float
    window: str

    def __post_init__(self) -> None:
        freeze(self.frequency, self.forward, self.backward, self.forward_phase, self.backward_phase)

    @property
    def signed_frequency(self) -> FloatArray:
        """Signed whirl frequencies, backward (negative) then forward, ascending [Hz]."""
        return np.concatenate([-self.frequency[:0:-1], self.frequency])

    @property
    def signed_amplitude(self) -> FloatArray:
        """Whirl radii on :attr:`signed_frequency`, in the signals' unit."""
        return np.concatenate([self.backward[:0:-1], self.forward])


def _check_n_fft(n_fft: int | None, n: int) -> int:
    if n_fft is None:
        return n
    if int(n_fft) != n_fft or n_fft < n:
        raise ValueError(f"n_fft [-] must be an integer >= the record length {n}, got {n_fft!r}")
    return int(n_fft)


def amplitude_spectrum(
    x: npt.ArrayLike,
    fs: float,
    *,
    window: WindowName = "hann",
    detrend: str = "none",
    n_fft: int | None = None,
) -> Spectrum:
    """One-sided, amplitude-correct spectrum of a record.

    Parameters
    ----------
    x : array_like, shape (n,)
        Signal, in any unit (the amplitude comes out in the same unit).
    fs : float
        Sampling rate [Hz].
    window : {"rectangular", "hann", "hamming", "blackman", "flattop"}
        Periodic window; its coherent gain ``sum(w)`` is divided out.
    detrend : {"none", "constant", "linear"}
        Removed before windowing.
    n_fft : int, optional
        FFT length [-] (zero padding); default the record length.

    Returns
    -------
    Spectrum
        Frequencies [Hz], amplitude [unit], phase [rad] and PSD [unit^2/Hz].

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(1000) / 1000.0
    >>> s = amplitude_spectrum(3.0 * np.cos(2 * np.pi * 50.0 * t), 1000.0)
    >>> round(float(s.amplitude[50]), 12), float(s.frequency[50])
    (3.0, 50.0)
    """
    xs = detrend_signal(as_signal(x, "x"), detrend)
    fs = check_fs(fs)
    n = xs.size
    nfft = _check_n_fft(n_fft, n)
    w = window_samples(window, n)
    spec = np.fft.rfft(xs * w, nfft)
    scale = np.full(spec.size, 2.0)
    scale[0] = 1.0
    if nfft % 2 == 0:
        scale[-1] = 1.0
    mag = np.abs(spec)
    return Spectrum(
        frequency=np.asarray(np.fft.rfftfreq(nfft, 1.0 / fs), dtype=np.float64),
        amplitude=scale * mag / w.sum(),
        phase=np.angle(spec),
        psd=scale * mag**2 / (fs * np.sum(w**2)),
        fs=fs,
        n_samples=n,
        n_fft=nfft,
        window=window,
        enbw=fs * float(np.sum(w**2)) / float(w.sum()) ** 2,
    )


def _window_response(w: FloatArray, offset: float, n_fft: int) -> complex:
    """DTFT of the window at ``offset`` bins of an ``n_fft``-point grid, divided by ``sum(w)`` [-]."""
    n = np.arange(w.size, dtype=np.float64)
    return complex(np.sum(w * np.exp(-2j * np.pi * offset * n / n_fft)) / w.sum())


def _bin_offset(amp: FloatArray, k: int, w: FloatArray, n_fft: int) -> float:
    """Offset ``delta`` in bins of a tone from bin ``k``, from the ratio of bin ``k`` to its larger neighbour.

    Solves ``|W(1 - d)| / |W(d)| = A[k +- 1] / A[k]`` for ``d`` in [0, 1/2] with the window's own DTFT ``W``,
    which holds exactly for an isolated tone (leakage from other tones and from the negative-frequency image
    neglected).
    """
    if k == 0 or k == amp.size - 1:
        return 0.0
    side = 1 if amp[k + 1] >= amp[k - 1] else -1
    ratio = amp[k + side] / amp[k]

    def mismatch(d: float) -> float:
        return float(abs(_window_response(w, 1.0 - d, n_fft)) / abs(_window_response(w, d, n_fft)) - ratio)

    low, high = mismatch(0.0), mismatch(0.5)
    if low >= 0.0:
        return 0.0
    if high <= 0.0:
        return 0.5 * side
    return side * float(brentq(mismatch, 0.0, 0.5, xtol=1e-12))


def find_peaks(
    spectrum: Spectrum,
    *,
    n_peaks: int = 5,
    min_amplitude: float = 0.0,
    interpolate: bool = True,
) -> SpectralPeaks:
    """Strongest local maxima of an amplitude spectrum, interpolated between bins.

    Parameters
    ----------
    spectrum : Spectrum
        From :func:`amplitude_spectrum`.
    n_peaks : int
        Maximum number of peaks returned [-].
    min_amplitude : float
        Peaks below this amplitude are ignored, in the signal's unit.
    interpolate : bool
        If True, the tone frequency, amplitude and phase are recovered from the peak bin and its larger
        neighbour with the window's exact DTFT (exact for an isolated tone; for the Hann window this is the
        classical two-bin ratio method, Grandke 1983). If False, the bin values are returned.

    Returns
    -------
    SpectralPeaks
        Frequencies [Hz], amplitudes [unit] and phases [rad], strongest first.

    Notes
    -----
    The residual error is the leakage of everything else into the two bins used: other tones and the mirror
    image at ``-f``, which fall off as the window's side lobes (``1/m^3`` bins for Hann).
    """
    if int(n_peaks) != n_peaks or n_peaks < 1:
        raise ValueError(f"n_peaks [-] must be an integer >= 1, got {n_peaks!r}")
    if not (np.isfinite(min_amplitude) and min_amplitude >= 0.0):
        raise ValueError(f"min_amplitude [signal unit] must be finite and >= 0, got {min_amplitude!r}")
    amp = np.asarray(spectrum.amplitude)
    padded = np.concatenate([[-np.inf], amp, [-np.inf]])
    idx, _ = _scipy_find_peaks(padded, height=min_amplitude if min_amplitude > 0 else None)
    idx = idx - 1
    idx = idx[np.argsort(amp[idx])[::-1]][: int(n_peaks)]
    w = window_samples(spectrum.window, spectrum.n_samples)
    freqs, amps, phases = [], [], []
    for k in idx:
        delta = _bin_offset(amp, int(k), w, spectrum.n_fft) if interpolate else 0.0
        response = _window_response(w, -delta, spectrum.n_fft)
        freqs.append((k + delta) * spectrum.resolution)
        amps.append(amp[k] / abs(response))
        phases.append(float(np.angle(np.exp(1j * (spectrum.phase[k] - np.angle(response))))))
    return SpectralPeaks(
        frequency=np.asarray(freqs, dtype=np.float64),
        amplitude=np.asarray(amps, dtype=np.float64),
        phase=np.asarray(phases, dtype=np.float64),
        bin_index=np.asarray(idx, dtype=np.int64),
    )


def full_spectrum(
    x: npt.ArrayLike,
    y: npt.ArrayLike,
    fs: float,
    *,
    window: WindowName = "hann",
    detrend: str = "none",
) -> FullSpectrum:
    """Full spectrum of an orbit: forward and backward whirl components from the X and Y signals.

    The FFT of the complex signal ``z = x + i y`` separates the whirl directions: ``Z(+f)`` is the forward
    circle, ``Z(-f)`` the backward one. An elliptical orbit of semi-axes ``a >= b`` traced forward has radii
    ``(a + b) / 2`` forward and ``(a - b) / 2`` backward.

    Parameters
    ----------
    x, y : array_like, shape (n,)
        Displacements along X and Y, in the same unit.
    fs : float
        Sampling rate [Hz].
    window : {"rectangular", "hann", "hamming", "blackman", "flattop"}
        Periodic window, coherent gain divided out.
    detrend : {"none", "constant", "linear"}
        Applied to x and y before windowing.

    Returns
    -------
    FullSpectrum
        Whirl frequency [Hz], forward and backward radii [unit] and phases [rad].
    """
    xs = detrend_signal(as_signal(x, "x"), detrend)
    ys = detrend_signal(as_signal(y, "y"), detrend)
    check_same_length(xs, ys, "x", "y")
    fs = check_fs(fs)
    n = xs.size
    w = window_samples(window, n)
    spec: ComplexArray = np.fft.fft((xs + 1j * ys) * w) / w.sum()
    half = n // 2
    fwd = spec[: half + 1]
    bwd = np.zeros(half + 1, dtype=np.complex128)
    n_back = half if n % 2 == 1 else half - 1
    bwd[1 : n_back + 1] = spec[::-1][:n_back]
    return FullSpectrum(
        frequency=np.arange(half + 1, dtype=np.float64) * fs / n,
        forward=np.abs(fwd),
        backward=np.abs(bwd),
        forward_phase=np.angle(fwd),
        backward_phase=np.angle(bwd),
        fs=fs,
        window=window,
    )
