"""Synchrosqueezed CWT/STFT (ssqueezepy), instantaneous-frequency ridges and the IF-oscillation crack index.

ssqueezepy is imported lazily (importing it costs about a second and its first transform compiles numba kernels,
which it caches on disk). It reads the environment variables ``SSQ_PARALLEL`` (default on) and ``SSQ_GPU``
(default off); rotorlab neither sets nor needs them.

Two ridge extractors solve the same problem: the path ``i_t`` through the time-frequency plane maximising energy
with a penalty on jumps,

    minimise  sum_t -log(E[i_t, t] / max_i E[i, t] + eps)  +  penalty sum_t (u[i_t] - u[i_{t-1}])^2,

with ``E = |T|^2`` and ``u = log f`` for the CWT (relative jumps), ``u = f`` [Hz] for the STFT. :func:`ssq_ridge`
with ``method="ssqueezepy"`` calls ``ssqueezepy.extract_ridges`` (Iatsenko, McClintock & Stefanovska, Signal
Process. 125 (2016) 290-303, arXiv:1310.7276), which is O(n_freq^2) per time step; ``method="fast"`` (and
:func:`fast_ridge`) is an exact Viterbi pass whose inner minimisation is a quadratic distance transform,
O(n_freq) per time step.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from rotorlab.signal._common import (
    ComplexArray,
    FloatArray,
    IntArray,
    as_signal,
    check_fs,
    freeze,
)
from rotorlab.signal._ridge_kernel import viterbi_quadratic

__all__ = [
    "IFOscillation",
    "Ridge",
    "Synchrosqueezed",
    "fast_ridge",
    "if_mean_range",
    "ssq_ridge",
    "synchrosqueeze",
]

Transform = Literal["cwt", "stft"]
RidgeMethod = Literal["fast", "ssqueezepy"]
_EPS = float(np.finfo(np.float64).eps)


@dataclass(frozen=True, slots=True, kw_only=True)
class Synchrosqueezed:
    """Synchrosqueezed time-frequency representation, frequency ascending.

    Attributes
    ----------
    transform : str
        ``"cwt"`` or ``"stft"``.
    time : ndarray, shape (n_time,)
        Sample times [s].
    frequency : ndarray, shape (n_freq,)
        Frequencies of the synchrosqueezed rows, ascending [Hz].
    tx : ndarray of complex, shape (n_freq, n_time)
        Synchrosqueezed transform (ssqueezepy's ``Tx``, rows flipped to ascending frequency) [unit].
    wx : ndarray of complex, shape (n_rows, n_time)
        The transform before squeezing (CWT ``Wx`` or STFT ``Sx``), rows in ascending frequency [unit].
    wx_axis : ndarray, shape (n_rows,)
        Row coordinate of ``wx``: the CWT scales [-] (descending, so that frequency ascends) or the STFT
        frequencies [Hz]; see :attr:`wx_frequency`.
    wavelet : str
        ssqueezepy wavelet name (CWT), empty for the STFT.
    fs : float
        Sampling rate [Hz].
    """

    transform: str
    time: FloatArray
    frequency: FloatArray
    tx: ComplexArray
    wx: ComplexArray
    wx_axis: FloatArray
    wavelet: str
    fs: float

    def __post_init__(self) -> None:
        freeze(self.time, self.frequency, self.tx, self.wx, self.wx_axis)

    @property
    def wx_frequency(self) -> FloatArray:
        """Frequency of each row of ``wx`` [Hz]; for the CWT the wavelet's peak frequency at that scale.

        Computed on demand with ``ssqueezepy.experimental.scale_to_freq`` for the CWT (tens of ms); it is
        quantised to the FFT grid of the padded record, so neighbouring low-frequency rows can repeat a value.
        """
        if self.transform != "cwt":
            return self.wx_axis
        from ssqueezepy.experimental import scale_to_freq

        freq = scale_to_freq(self.wx_axis, self.wavelet, self.time.size, fs=self.fs)
        return np.asarray(freq, dtype=np.float64).ravel()


@dataclass(frozen=True, slots=True, kw_only=True)
class Ridge:
    """An instantaneous-frequency ridge.

    Attributes
    ----------
    time : ndarray, shape (n_time,)
        Sample times [s].
    frequency : ndarray, shape (n_time,)
        Instantaneous frequency on the ridge [Hz] (a row frequency of the grid).
    index : ndarray of int, shape (n_time,)
        Row index of the ridge into the (ascending) frequency grid [-].
    method : str
        ``"fast"``, ``"ssqueezepy"`` or ``"argmax"`` (fast with zero penalty).
    penalty : float
        Jump penalty [-] (per unit squared of log-frequency for a CWT, per Hz^2 for an STFT).
    """

    time: FloatArray
    frequency: FloatArray
    index: IntArray
    method: str
    penalty: float

    def __post_init__(self) -> None:
        freeze(self.time, self.frequency, self.index)


@dataclass(frozen=True, slots=True, kw_only=True)
class IFOscillation:
    """Mean range of an oscillating instantaneous frequency (paper 002, section 4.1).

    Attributes
    ----------
    mean_range : float
        ``(1/n) sum_j (IF_max,j - IF_min,j)`` over the ``n`` complete cycles [Hz].
    cycle_range : ndarray, shape (n_cycles,)
        Peak-to-peak IF of each cycle [Hz].
    cycle_start, cycle_end : ndarray, shape (n_cycles,)
        Cycle boundaries [s].
    """

    mean_range: float
    cycle_range: FloatArray
    cycle_start: FloatArray
    cycle_end: FloatArray

    def __post_init__(self) -> None:
        freeze(self.cycle_range, self.cycle_start, self.cycle_end)

    @property
    def n_cycles(self) -> int:
        """Number of complete cycles used [-]."""
        return int(self.cycle_range.size)


def _scales_arg(scales: str, nv: int) -> tuple[str, int]:
    if scales not in ("log", "log-piecewise", "linear"):
        raise ValueError(f"scales must be 'log', 'log-piecewise' or 'linear', got {scales!r}")
    if int(nv) != nv or nv < 4:
        raise ValueError(f"nv (voices per octave) [-] must be an integer >= 4, got {nv!r}")
    return scales, int(nv)


def _cwt(x: FloatArray, fs: float, wavelet: str, scales: str, nv: int) -> tuple[Any, ...]:
    import ssqueezepy

    tx, wx, freqs, sc = ssqueezepy.ssq_cwt(x, wavelet=wavelet, scales=scales, nv=nv, fs=fs)
    return tx, wx, np.asarray(freqs), np.asarray(sc, dtype=np.float64).ravel()


def _stft(x: FloatArray, fs: float, n_fft: int | None, win_len: int | None) -> tuple[Any, ...]:
    import ssqueezepy

    tx, sx, freqs, sfs = ssqueezepy.ssq_stft(x, n_fft=n_fft, win_len=win_len, fs=fs)
    return tx, sx, np.asarray(freqs), np.asarray(sfs)


def _ascending(rows: Any, freq: npt.ArrayLike) -> tuple[ComplexArray, FloatArray]:
    f = np.asarray(freq, dtype=np.float64).ravel()
    arr = np.asarray(rows)
    if f.size > 1 and f[0] > f[-1]:
        arr, f = arr[::-1], f[::-1]
    return np.array(arr, dtype=np.complex128, order="C"), f.copy()  # one copy, contiguous


def synchrosqueeze(
    x: npt.ArrayLike,
    fs: float,
    *,
    transform: Transform = "cwt",
    wavelet: str = "gmw",
    scales: str = "log",
    nv: int = 32,
    n_fft: int | None = None,
    win_len: int | None = None,
) -> Synchrosqueezed:
    """Synchrosqueezed CWT (``ssqueezepy.ssq_cwt``) or STFT (``ssqueezepy.ssq_stft``) of a record.

    Parameters
    ----------
    x : array_like, shape (n,)
        Signal, in any unit.
    fs : float
        Sampling rate [Hz].
    transform : {"cwt", "stft"}
        Wavelet or short-time Fourier synchrosqueezing.
    wavelet : str
        ssqueezepy wavelet name (CWT only), default the generalised Morse wavelet ``"gmw"``.
    scales : {"log", "log-piecewise", "linear"}
        ssqueezepy scale distribution (CWT only). ``"log"`` gives a uniform relative frequency step
        ``2^(1/nv) - 1``.
    nv : int
        Voices per octave (CWT only) [-].
    n_fft, win_len : int, optional
        STFT length and window length [-] (STFT only); ssqueezepy's defaults (``n_fft = min(n // 2, 512)``).

    Returns
    -------
    Synchrosqueezed
        Time [s] and ascending frequency [Hz] axes with the squeezed and unsqueezed transforms.
    """
    xs = as_signal(x, "x", min_length=16)
    fs = check_fs(fs)
    if transform == "cwt":
        sc, nv_ = _scales_arg(scales, nv)
        tx, wx, freqs, axis = _cwt(xs, fs, wavelet, sc, nv_)
        # scales ascend where frequency descends: flip them with the rows, by the reciprocal
        wx_a, inv = _ascending(wx, -axis)
        axis_a = -inv
    elif transform == "stft":
        tx, wx, freqs, axis = _stft(xs, fs, n_fft, win_len)
        wx_a, axis_a = _ascending(wx, axis)
    else:
        raise ValueError(f"transform must be 'cwt' or 'stft', got {transform!r}")
    tx_a, f_a = _ascending(tx, freqs)
    return Synchrosqueezed(
        transform=transform,
        time=np.arange(xs.size) / fs,
        frequency=f_a,
        tx=tx_a,
        wx=wx_a,
        wx_axis=axis_a,
        wavelet=wavelet if transform == "cwt" else "",
        fs=fs,
    )


def _check_penalty(penalty: float) -> float:
    if not (np.isfinite(penalty) and penalty >= 0.0):
        raise ValueError(f"penalty [-] must be finite and >= 0, got {penalty!r}")
    return float(penalty)


def fast_ridge(
    tfr: npt.ArrayLike,
    frequency: npt.ArrayLike,
    time: npt.ArrayLike,
    *,
    penalty: float = 2.0,
    log_frequency: bool = True,
) -> Ridge:
    """Instantaneous-frequency ridge: per-column energy maximum with a quadratic continuity penalty.

    The globally optimal path of the objective in the module docstring, by a Viterbi pass in O(n_freq n_time)
    (numba, compiled once and cached). With ``penalty = 0`` it is the per-column maximum.

    Parameters
    ----------
    tfr : array_like, shape (n_freq, n_time)
        Time-frequency representation, complex or magnitude (any unit).
    frequency : array_like, shape (n_freq,)
        Row frequencies [Hz], strictly monotonic (ascending or descending); > 0 when ``log_frequency``.
    time : array_like, shape (n_time,)
        Column times [s].
    penalty : float
        Jump penalty [-], per unit squared of ``log f`` (``log_frequency``) or per Hz^2.
    log_frequency : bool
        Penalise relative (CWT-like) rather than absolute (STFT-like) frequency jumps.

    Returns
    -------
    Ridge
        Ridge frequency [Hz] and row index per column.
    """
    energy = np.abs(np.asarray(tfr)).astype(np.float64) ** 2
    f = np.asarray(frequency, dtype=np.float64).ravel()
    t = np.asarray(time, dtype=np.float64).ravel()
    if energy.ndim != 2 or energy.shape != (f.size, t.size):
        raise ValueError(f"tfr must have shape (n_freq, n_time) = ({f.size}, {t.size}), got {energy.shape}")
    lam = _check_penalty(penalty)
    d = np.diff(f)
    if not (np.all(d > 0) or np.all(d < 0)):
        raise ValueError("frequency [Hz] must be strictly monotonic")
    if log_frequency and np.any(f <= 0.0):
        raise ValueError("frequency [Hz] must be > 0 with log_frequency=True")
    cost = -np.log(energy / np.maximum(energy.max(axis=0), np.finfo(np.float64).tiny) + _EPS)
    if lam == 0.0:
        index = np.argmin(cost, axis=0).astype(np.int64)
    else:
        pos = np.log(f) if log_frequency else f
        order = np.argsort(pos)
        path = viterbi_quadratic(np.ascontiguousarray(cost[order]), np.ascontiguousarray(pos[order]), lam)
        index = order[path].astype(np.int64)
    return Ridge(time=t, frequency=f[index], index=index, method="fast" if lam > 0 else "argmax", penalty=lam)


def ssq_ridge(
    ssq: Synchrosqueezed, *, method: RidgeMethod = "fast", penalty: float = 2.0, parallel: bool = False
) -> Ridge:
    """Instantaneous-frequency ridge of a synchrosqueezed transform.

    Parameters
    ----------
    ssq : Synchrosqueezed
        From :func:`synchrosqueeze`.
    method : {"fast", "ssqueezepy"}
        :func:`fast_ridge`, or ``ssqueezepy.extract_ridges`` (same objective, O(n_freq^2) per column).
    penalty : float
        Jump penalty [-] (per unit squared of log-frequency for the CWT, per Hz^2 for the STFT).
    parallel : bool
        Passed to ``extract_ridges``: its threaded kernels (ssqueezepy's default) or, by default here, the
        serial ones, which give the same ridge and were 4-10x faster on a shared 2-core machine
        (benchmarks/bench_signal.py); ignored by ``"fast"``.

    Returns
    -------
    Ridge
        Ridge frequency [Hz] per sample.
    """
    lam = _check_penalty(penalty)
    log_f = ssq.transform == "cwt"
    if method == "fast":
        return fast_ridge(ssq.tx, ssq.frequency, ssq.time, penalty=lam, log_frequency=log_f)
    if method != "ssqueezepy":
        raise ValueError(f"method must be 'fast' or 'ssqueezepy', got {method!r}")
    from ssqueezepy import extract_ridges

    # extract_ridges penalises differences of log(scales) ('cwt') or of scales ('stft'); passing the row
    # frequencies gives the same objective as fast_ridge, since (log f_i - log f_j)^2 = (log s_i - log s_j)^2.
    idx = extract_ridges(ssq.tx, ssq.frequency, penalty=lam, n_ridges=1, transform=ssq.transform, parallel=parallel)
    index = np.asarray(idx, dtype=np.int64)[:, 0]
    return Ridge(time=ssq.time, frequency=ssq.frequency[index], index=index, method="ssqueezepy", penalty=lam)


def _cycle_bounds(
    t: FloatArray, period: float | None, boundaries: npt.ArrayLike | None
) -> tuple[FloatArray, FloatArray]:
    if (period is None) == (boundaries is None):
        raise ValueError("give exactly one of period [s] or boundaries [s]")
    if period is not None:
        if not (np.isfinite(period) and period > 0.0):
            raise ValueError(f"period [s] must be finite and > 0, got {period!r}")
        n = int(np.floor((t[-1] - t[0]) / period * (1.0 + 1e-12)))
        start = t[0] + period * np.arange(n)
        return start, start + period
    assert boundaries is not None
    b = as_signal(boundaries, "boundaries", min_length=2)
    if not np.all(np.diff(b) > 0.0):
        raise ValueError("boundaries [s] must increase strictly")
    b = b[(b >= t[0]) & (b <= t[-1])]
    return b[:-1], b[1:]


def if_mean_range(
    time: npt.ArrayLike,
    frequency: npt.ArrayLike,
    *,
    period: float | None = None,
    boundaries: npt.ArrayLike | None = None,
) -> IFOscillation:
    """Mean range of the oscillating instantaneous frequency over n cycles: the crack index of paper 002.

    ``R = (1/n) sum_{j=1}^{n} (IF_max,j - IF_min,j)``, with the extremes taken in each cycle ``j`` of the IF
    oscillation (paper 002, section 4.1, after its ref. [26]). The cycles are either consecutive windows of a
    known ``period`` (for a breathing crack the IF oscillates with the shaft speed or a multiple of it) or
    given ``boundaries``, e.g. keyphasor mark times; only complete cycles count.

    Parameters
    ----------
    time : array_like, shape (n,)
        Sample times [s], increasing.
    frequency : array_like, shape (n,)
        Instantaneous frequency [Hz], e.g. :attr:`Ridge.frequency`.
    period : float, optional
        Cycle length [s].
    boundaries : array_like, optional
        Cycle boundaries [s], increasing.

    Returns
    -------
    IFOscillation
        Mean range [Hz] and the per-cycle ranges [Hz].
    """
    t = as_signal(time, "time")
    f = as_signal(frequency, "frequency")
    if t.size != f.size:
        raise ValueError(f"time and frequency must have the same length, got {t.size} and {f.size}")
    start, end = _cycle_bounds(t, period, boundaries)
    if start.size == 0:
        raise ValueError("the record holds no complete cycle")
    i0 = np.searchsorted(t, start, side="left")
    i1 = np.searchsorted(t, end, side="left")
    ranges = np.array([np.ptp(f[a:b]) if b > a else 0.0 for a, b in zip(i0, i1, strict=True)])
    return IFOscillation(mean_range=float(ranges.mean()), cycle_range=ranges, cycle_start=start, cycle_end=end)
