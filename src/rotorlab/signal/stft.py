"""Spectrogram (STFT through :class:`scipy.signal.ShortTimeFFT`) and waterfall (cascade) of a run-up.

ShortTimeFFT centres slice ``p`` on sample ``p * hop`` (time ``p * hop / fs``), so by default its first and last
slices hang over the ends of the record and see zero padding. :func:`spectrogram` keeps by default only the
slices that lie wholly inside the record, and its time axis is the slice centres. Magnitudes
are amplitude-correct (``scale_to='magnitude'`` with ``fft_mode='onesided2X'``): a steady tone of amplitude ``A``
on a bin reads ``A`` in the signal's unit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.signal import ShortTimeFFT

from rotorlab.signal._common import (
    FloatArray,
    WindowName,
    as_signal,
    check_fs,
    check_same_length,
    freeze,
    window_samples,
)

__all__ = ["Spectrogram", "Waterfall", "spectrogram", "waterfall"]


@dataclass(frozen=True, slots=True, kw_only=True)
class Spectrogram:
    """Magnitude STFT of a record, with optional order lines.

    Attributes
    ----------
    time : ndarray, shape (n_time,)
        Slice centres [s].
    frequency : ndarray, shape (n_freq,)
        Bin frequencies [Hz].
    magnitude : ndarray, shape (n_freq, n_time)
        Amplitude in the signal's unit (``scaling='linear'``) or in dB re ``db_reference``
        (``scaling='db'``, ``20 log10(|S| / db_reference)``).
    scaling : str
        ``"linear"`` or ``"db"``.
    db_reference : float
        Reference amplitude of the dB scale, in the signal's unit (1.0 when linear).
    orders : ndarray, shape (n_orders,)
        Orders of the order lines [-] (empty without a shaft speed).
    order_lines : ndarray, shape (n_orders, n_time)
        Frequency of each order ``order * speed / (2 pi)`` at the slice centres [Hz].
    speed : ndarray, shape (n_time,)
        Shaft speed at the slice centres [rad/s] (empty without a shaft speed).
    fs : float
        Sampling rate [Hz].
    nperseg : int
        Window length [-].
    hop : int
        Slice increment [-].
    window : str
        Window name.
    """

    time: FloatArray
    frequency: FloatArray
    magnitude: FloatArray
    scaling: str
    db_reference: float
    orders: FloatArray
    order_lines: FloatArray
    speed: FloatArray
    fs: float
    nperseg: int
    hop: int
    window: str

    def __post_init__(self) -> None:
        freeze(self.time, self.frequency, self.magnitude, self.orders, self.order_lines, self.speed)


@dataclass(frozen=True, slots=True, kw_only=True)
class Waterfall:
    """Cascade of amplitude spectra taken at a series of shaft speeds of a run-up (or run-down).

    Attributes
    ----------
    speed : ndarray, shape (n_spectra,)
        Mean shaft speed over each block [rad/s].
    time : ndarray, shape (n_spectra,)
        Block centres [s].
    frequency : ndarray, shape (n_freq,)
        Bin frequencies [Hz].
    amplitude : ndarray, shape (n_spectra, n_freq)
        One-sided amplitude in the signal's unit.
    fs : float
        Sampling rate [Hz].
    nperseg : int
        Block length [-].
    window : str
        Window name.
    """

    speed: FloatArray
    time: FloatArray
    frequency: FloatArray
    amplitude: FloatArray
    fs: float
    nperseg: int
    window: str

    def __post_init__(self) -> None:
        freeze(self.speed, self.time, self.frequency, self.amplitude)

    @property
    def order(self) -> FloatArray:
        """Order of every bin at each block's speed, ``2 pi f / speed``, shape (n_spectra, n_freq) [-]."""
        return 2.0 * np.pi * self.frequency[None, :] / self.speed[:, None]


def _check_segment(nperseg: int, hop: int, n: int) -> None:
    if int(nperseg) != nperseg or not 2 <= nperseg <= n:
        raise ValueError(f"nperseg [-] must be an integer in [2, {n}] (the record length), got {nperseg!r}")
    if int(hop) != hop or not 1 <= hop <= nperseg:
        raise ValueError(f"hop [-] must be an integer in [1, nperseg={nperseg}], got {hop!r}")


def _to_db(mag: FloatArray, ref: float) -> FloatArray:
    tiny = np.finfo(np.float64).tiny
    return np.asarray(20.0 * np.log10(np.maximum(mag, tiny) / ref), dtype=np.float64)


def _order_lines(
    speed: npt.ArrayLike | None, n: int, fs: float, time: FloatArray, orders: tuple[float, ...]
) -> tuple[FloatArray, FloatArray, FloatArray]:
    if speed is None:
        empty = np.zeros(0)
        return empty, np.zeros((0, time.size)), empty
    sp = as_signal(speed, "speed")
    if sp.size != n:
        raise ValueError(f"speed [rad/s] must have one value per sample ({n}), got {sp.size}")
    order_arr = np.asarray(orders, dtype=np.float64)
    if order_arr.ndim != 1 or np.any(order_arr < 0.0):
        raise ValueError(f"orders [-] must be a sequence of numbers >= 0, got {orders!r}")
    at_slices = np.interp(time, np.arange(n) / fs, sp)
    return order_arr, order_arr[:, None] * at_slices[None, :] / (2.0 * np.pi), at_slices


def spectrogram(
    x: npt.ArrayLike,
    fs: float,
    *,
    nperseg: int = 256,
    hop: int | None = None,
    window: WindowName = "hann",
    db_reference: float | None = None,
    speed: npt.ArrayLike | None = None,
    orders: tuple[float, ...] = (1.0, 2.0, 3.0),
) -> Spectrogram:
    """Amplitude-correct spectrogram with :class:`scipy.signal.ShortTimeFFT`.

    Parameters
    ----------
    x : array_like, shape (n,)
        Signal, in any unit.
    fs : float
        Sampling rate [Hz].
    nperseg : int
        Window length [-].
    hop : int, optional
        Slice increment [-]; default ``nperseg // 4``.
    window : {"rectangular", "hann", "hamming", "blackman", "flattop"}
        Periodic window.
    db_reference : float, optional
        None (default): linear amplitude in the signal's unit. A value (> 0, in the signal's unit): magnitude
        in dB re that amplitude, ``20 log10(|S| / db_reference)``.
    speed : array_like, shape (n,), optional
        Shaft speed at every sample [rad/s]; gives the order lines.
    orders : tuple of float
        Orders of the order lines [-] (1X, 2X, 3X by default).

    Returns
    -------
    Spectrogram
        Time [s] and frequency [Hz] axes, magnitude [unit or dB], order lines [Hz].
    """
    xs = as_signal(x, "x")
    fs = check_fs(fs)
    n = xs.size
    hop_ = nperseg // 4 if hop is None else hop
    _check_segment(nperseg, max(hop_, 1), n)
    if db_reference is not None and not (np.isfinite(db_reference) and db_reference > 0.0):
        raise ValueError(f"db_reference [signal unit] must be finite and > 0, got {db_reference!r}")
    sft = ShortTimeFFT(window_samples(window, nperseg), max(hop_, 1), fs, fft_mode="onesided2X", scale_to="magnitude")
    # only the centred slices that lie wholly inside the record (no zero padding)
    p0, p1 = sft.lower_border_end[1], sft.upper_border_begin(n)[1]
    if p1 <= p0:
        raise ValueError(f"the record ({n} samples) is too short for one unpadded slice of nperseg={nperseg}")
    mag = np.abs(sft.stft(xs, p0=p0, p1=p1))
    time = np.asarray(sft.t(n, p0, p1), dtype=np.float64)
    order_arr, lines, sp = _order_lines(speed, n, fs, time, orders)
    return Spectrogram(
        time=time,
        frequency=np.asarray(sft.f, dtype=np.float64),
        magnitude=mag if db_reference is None else _to_db(mag, db_reference),
        scaling="linear" if db_reference is None else "db",
        db_reference=1.0 if db_reference is None else float(db_reference),
        orders=order_arr,
        order_lines=lines,
        speed=sp,
        fs=fs,
        nperseg=int(nperseg),
        hop=int(max(hop_, 1)),
        window=window,
    )


def _block_starts(sp: FloatArray, targets: FloatArray, nperseg: int) -> npt.NDArray[np.int64]:
    """First sample at which the speed reaches each target, as the start of a block centred on it."""
    n = sp.size
    starts = []
    for target in targets:
        reached = np.flatnonzero(
            (sp[:-1] - target) * (sp[1:] - target) <= 0.0
        )  # first sign change (or touch) of speed - target
        centre = int(reached[0]) if reached.size else int(np.argmin(np.abs(sp - target)))
        starts.append(min(max(centre - nperseg // 2, 0), n - nperseg))
    return np.asarray(starts, dtype=np.int64)


def waterfall(
    x: npt.ArrayLike,
    fs: float,
    speed: npt.ArrayLike,
    *,
    speeds: npt.ArrayLike | None = None,
    n_spectra: int = 20,
    nperseg: int = 1024,
    window: WindowName = "hann",
) -> Waterfall:
    """Waterfall (cascade) plot data: amplitude spectra at a series of shaft speeds.

    Parameters
    ----------
    x : array_like, shape (n,)
        Signal, in any unit.
    fs : float
        Sampling rate [Hz].
    speed : array_like, shape (n,)
        Shaft speed at every sample [rad/s].
    speeds : array_like, optional
        Speeds at which to take spectra [rad/s]; each block is centred where the run first reaches that speed.
        Default: ``n_spectra`` speeds evenly spaced between the smallest and largest speed of the record.
    n_spectra : int
        Number of spectra when ``speeds`` is not given [-].
    nperseg : int
        Block length [-]; the frequency resolution is ``fs / nperseg``.
    window : {"rectangular", "hann", "hamming", "blackman", "flattop"}
        Periodic window, coherent gain divided out.

    Returns
    -------
    Waterfall
        Mean speed [rad/s] and centre time [s] of each block, frequency [Hz], amplitude [unit].
    """
    xs = as_signal(x, "x")
    sp = as_signal(speed, "speed")
    check_same_length(xs, sp, "x", "speed")
    fs = check_fs(fs)
    _check_segment(nperseg, 1, xs.size)
    if speeds is None:
        if int(n_spectra) != n_spectra or n_spectra < 1:
            raise ValueError(f"n_spectra [-] must be an integer >= 1, got {n_spectra!r}")
        targets = np.linspace(sp.min(), sp.max(), int(n_spectra))
    else:
        targets = as_signal(speeds, "speeds", min_length=1)
    starts = _block_starts(sp, targets, nperseg)
    w = window_samples(window, nperseg)
    blocks = xs[starts[:, None] + np.arange(nperseg)[None, :]]
    amp = 2.0 * np.abs(np.fft.rfft(blocks * w, axis=-1)) / w.sum()
    amp[:, 0] *= 0.5
    if nperseg % 2 == 0:
        amp[:, -1] *= 0.5
    return Waterfall(
        speed=sp[starts[:, None] + np.arange(nperseg)[None, :]].mean(axis=1),
        time=np.asarray((starts + 0.5 * (nperseg - 1)) / fs, dtype=np.float64),
        frequency=np.asarray(np.fft.rfftfreq(nperseg, 1.0 / fs), dtype=np.float64),
        amplitude=amp,
        fs=fs,
        nperseg=int(nperseg),
        window=window,
    )
