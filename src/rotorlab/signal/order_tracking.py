"""Computed order tracking: angle-domain resampling, order amplitude and phase vs speed, orbit filtering.

The record is resampled at ``samples_per_revolution`` equal steps of the unwrapped shaft angle ``Phi`` (the
sample times from linear inverse interpolation of ``Phi(t)``, the signal from a cubic spline of ``x(t)``). In the
angle domain an order ``k`` is a fixed "frequency", so a block of an integer number of revolutions holds every
integer order (and every multiple of ``1 / revolutions_per_block``) exactly on a bin, without leakage, however
the speed varies. The order phasor of a block is

    P_k = (2 / sum(w)) sum_j w_j x(Phi_j) exp(-i k Phi_j)     (1 / sum(w) for k = 0)

with the absolute angle ``Phi_j``, so that ``x ~ sum_k |P_k| cos(k Phi + arg P_k)``: the phase is referenced to
``Phi = 0`` (the keyphasor), as in a Bode or polar (Nyquist) plot of a run-up.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from numpy.lib.stride_tricks import sliding_window_view
from scipy.interpolate import CubicSpline

from rotorlab.signal._common import (
    ComplexArray,
    FloatArray,
    WindowName,
    as_signal,
    check_fs,
    check_increasing_angle,
    check_same_length,
    freeze,
    window_samples,
)

__all__ = ["AngleDomainSignal", "FilteredOrbit", "OrderTrack", "filter_orbit", "order_track", "resample_to_angle"]


@dataclass(frozen=True, slots=True, kw_only=True)
class AngleDomainSignal:
    """A signal resampled at equal steps of shaft angle.

    Attributes
    ----------
    angle : ndarray, shape (m,)
        Unwrapped shaft angle of each sample [rad], step ``2 pi / samples_per_revolution``.
    time : ndarray, shape (m,)
        Time of each sample [s].
    values : ndarray, shape (n_signals, m)
        The resampled signals, each in its own unit.
    samples_per_revolution : int
        Angular sampling [-].
    """

    angle: FloatArray
    time: FloatArray
    values: FloatArray
    samples_per_revolution: int

    def __post_init__(self) -> None:
        freeze(self.angle, self.time, self.values)


@dataclass(frozen=True, slots=True, kw_only=True)
class OrderTrack:
    """Order amplitude and phase vs shaft speed (Bode and polar data).

    Attributes
    ----------
    orders : ndarray, shape (n_orders,)
        Tracked orders [-].
    speed : ndarray, shape (n_blocks,)
        Mean shaft speed of each block [rad/s].
    time : ndarray, shape (n_blocks,)
        Block centre time [s].
    angle : ndarray, shape (n_blocks,)
        Block centre angle [rad].
    phasor : ndarray of complex, shape (n_blocks, n_orders)
        Order phasors ``|P| exp(i phase)``, in the signal's unit (the polar plot).
    revolutions_per_block : int
        Block length in revolutions [-].
    samples_per_revolution : int
        Angular sampling [-].
    method : str
        ``"lsq"`` or ``"dft-<window>"`` (see :func:`order_track`).
    """

    orders: FloatArray
    speed: FloatArray
    time: FloatArray
    angle: FloatArray
    phasor: ComplexArray
    revolutions_per_block: int
    samples_per_revolution: int
    method: str

    def __post_init__(self) -> None:
        freeze(self.orders, self.speed, self.time, self.angle, self.phasor)

    @property
    def amplitude(self) -> FloatArray:
        """Order amplitudes (peak), shape (n_blocks, n_orders), in the signal's unit."""
        return np.abs(self.phasor)

    @property
    def phase(self) -> FloatArray:
        """Order phases in (-pi, pi], shape (n_blocks, n_orders) [rad] (``x ~ A cos(k Phi + phase)``)."""
        return np.angle(self.phasor)

    @property
    def phase_unwrapped(self) -> FloatArray:
        """Order phases unwrapped along the speed axis [rad], for a Bode phase plot."""
        return np.unwrap(np.angle(self.phasor), axis=0)


@dataclass(frozen=True, slots=True, kw_only=True)
class FilteredOrbit:
    """An orbit filtered to one order, sampled at equal steps of shaft angle.

    Attributes
    ----------
    order : float
        The order kept [-].
    time : ndarray, shape (m,)
        Sample times [s].
    angle : ndarray, shape (m,)
        Shaft angle of the samples [rad]; multiples of ``2 pi`` are the keyphasor marks.
    x, y : ndarray, shape (m,)
        Filtered displacements along X and Y, in the signals' unit.
    phasor_x, phasor_y : ndarray of complex, shape (m,)
        Slowly varying order phasors, ``x = Re(phasor_x exp(i order Phi))`` (twice the demodulated mean,
        once for order 0).
    revolutions_per_block : int
        Length of the moving average in revolutions [-].
    """

    order: float
    time: FloatArray
    angle: FloatArray
    x: FloatArray
    y: FloatArray
    phasor_x: ComplexArray
    phasor_y: ComplexArray
    revolutions_per_block: int

    def __post_init__(self) -> None:
        freeze(self.time, self.angle, self.x, self.y, self.phasor_x, self.phasor_y)


def _check_int(value: int, name: str, low: int) -> int:
    if int(value) != value or value < low:
        raise ValueError(f"{name} [-] must be an integer >= {low}, got {value!r}")
    return int(value)


def resample_to_angle(
    signals: npt.ArrayLike, fs: float, angle: npt.ArrayLike, *, samples_per_revolution: int = 64
) -> AngleDomainSignal:
    """Resample one or more signals at equal steps of the unwrapped shaft angle.

    Parameters
    ----------
    signals : array_like, shape (n,) or (n_signals, n)
        Signals sampled uniformly in time, each in its own unit.
    fs : float
        Sampling rate [Hz].
    angle : array_like, shape (n,)
        Unwrapped shaft angle at every sample [rad], strictly increasing.
    samples_per_revolution : int
        Number of angle-domain samples per revolution [-].

    Returns
    -------
    AngleDomainSignal
        Angle [rad], time [s] and resampled values, starting at the first multiple of the angle step.
    """
    fs = check_fs(fs)
    phi = as_signal(angle, "angle")
    check_increasing_angle(phi)
    sig = np.atleast_2d(np.asarray(signals, dtype=np.float64))
    if sig.ndim != 2 or sig.shape[1] != phi.size:
        raise ValueError(f"signals must have shape (n,) or (n_signals, n) with n = {phi.size}, got {sig.shape}")
    if not np.all(np.isfinite(sig)):
        raise ValueError("signals must be finite (no NaN or inf)")
    m = _check_int(samples_per_revolution, "samples_per_revolution", 4)
    step = 2.0 * np.pi / m
    j = np.arange(np.ceil(phi[0] / step), np.floor(phi[-1] / step) + 1.0)
    theta = j * step
    t = np.arange(phi.size) / fs
    t_theta = np.interp(theta, phi, t)
    values = CubicSpline(t, sig, axis=1)(t_theta)
    return AngleDomainSignal(angle=theta, time=t_theta, values=values, samples_per_revolution=m)


def _check_orders(orders: tuple[float, ...], m: int) -> FloatArray:
    arr = np.asarray(orders, dtype=np.float64)
    if arr.ndim != 1 or arr.size == 0 or np.any(arr < 0.0) or np.any(arr >= m / 2):
        raise ValueError(
            f"orders [-] must be a non-empty sequence in [0, samples_per_revolution/2 = {m / 2}), got {orders!r}"
        )
    return arr


def _dft_phasors(
    values: FloatArray, angle: FloatArray, orders: FloatArray, block: int, hop: int, window: str
) -> ComplexArray:
    """Windowed DFT of each block at each order, referenced to the absolute angle."""
    w = window_samples(window, block)
    carrier = np.exp(-1j * orders[:, None] * angle[None, :])
    demod = sliding_window_view(values[None, :] * carrier, block, axis=1)[:, ::hop, :]
    gain = np.where(orders == 0.0, 1.0, 2.0) / w.sum()
    return np.asarray((demod @ w).T * gain[None, :], dtype=np.complex128)


def _lsq_phasors(
    values: FloatArray, angle: FloatArray, orders: FloatArray, block: int, hop: int, m: int
) -> ComplexArray:
    """Least-squares fit per block of ``Re sum_k (a_k + b_k s) exp(i k psi)`` plus a drifting offset.

    ``psi`` is the angle from the block start, ``s`` the angle from the block centre in block lengths; the
    phasor at the centre is ``a_k``. The drift terms absorb the amplitude and phase change of every order
    across the block, which a plain DFT leaks into the neighbouring orders.
    """
    psi = np.arange(block) * (2.0 * np.pi / m)
    s = (psi - psi.mean()) / (psi[-1] + psi[1])
    columns = [np.ones(block), s]
    positive = orders[orders > 0.0]
    for k in positive:
        c, sn = np.cos(k * psi), np.sin(k * psi)
        columns += [c, sn, s * c, s * sn]
    coef = sliding_window_view(values, block)[::hop] @ np.linalg.pinv(np.stack(columns, axis=1)).T
    start_angle = angle[np.arange(coef.shape[0]) * hop]
    out = np.empty((coef.shape[0], orders.size), dtype=np.complex128)
    j = 0
    for i, k in enumerate(orders):
        if k == 0.0:
            out[:, i] = coef[:, 0]
            continue
        out[:, i] = (coef[:, 2 + 4 * j] - 1j * coef[:, 3 + 4 * j]) * np.exp(-1j * k * start_angle)
        j += 1
    return out


def order_track(
    x: npt.ArrayLike,
    fs: float,
    angle: npt.ArrayLike,
    *,
    orders: tuple[float, ...] = (1.0, 2.0, 3.0),
    revolutions_per_block: int = 2,
    step_revolutions: int | None = None,
    samples_per_revolution: int = 64,
    window: WindowName | None = None,
) -> OrderTrack:
    """Amplitude and phase of chosen orders vs shaft speed (Bode / polar data) by angle-domain resampling.

    Parameters
    ----------
    x : array_like, shape (n,)
        Signal, in any unit.
    fs : float
        Sampling rate [Hz].
    angle : array_like, shape (n,)
        Unwrapped shaft angle at every sample [rad], strictly increasing (0 at the keyphasor).
    orders : tuple of float
        Orders to track [-]; multiples of ``1 / revolutions_per_block`` fall exactly on a bin. With
        ``method="lsq"`` list every order that carries significant content, since they are fitted together.
    revolutions_per_block : int
        Block length [rev]; longer blocks average more and resolve orders more finely.
    step_revolutions : int, optional
        Block advance [rev]; default ``max(1, revolutions_per_block // 2)``.
    samples_per_revolution : int
        Angular sampling [-]; must exceed twice the highest order.
    window : {"rectangular", "hann", "hamming", "blackman", "flattop"}, optional
        None (default): least-squares fit per block of all ``orders`` together with a linear drift of each
        phasor across the block; its error is the curvature of the phasor over a block (about
        ``|P''| L^2 / 24`` for a block of ``L`` rad). A window name: windowed DFT at each order instead, exact
        at constant speed, but during a run-up the drift of strong orders leaks into weak ones.

    Returns
    -------
    OrderTrack
        Speed [rad/s], time [s], angle [rad] and complex order phasors [unit] per block.
    """
    m = _check_int(samples_per_revolution, "samples_per_revolution", 4)
    r = _check_int(revolutions_per_block, "revolutions_per_block", 1)
    step = max(1, r // 2) if step_revolutions is None else _check_int(step_revolutions, "step_revolutions", 1)
    order_arr = _check_orders(orders, m)
    xs = as_signal(x, "x")
    check_same_length(xs, as_signal(angle, "angle"), "x", "angle")
    ad = resample_to_angle(xs, fs, angle, samples_per_revolution=m)
    block = r * m
    if ad.angle.size < block:
        raise ValueError(f"the record spans fewer than revolutions_per_block = {r} revolutions")
    if window is None:
        phasor = _lsq_phasors(ad.values[0], ad.angle, order_arr, block, step * m, m)
    else:
        phasor = _dft_phasors(ad.values[0], ad.angle, order_arr, block, step * m, window)
    first = np.arange(phasor.shape[0]) * step * m
    last = first + block - 1
    speed = (ad.angle[last] - ad.angle[first]) / (ad.time[last] - ad.time[first])
    centre_angle = 0.5 * (ad.angle[first] + ad.angle[last])
    return OrderTrack(
        orders=order_arr,
        speed=speed,
        time=np.interp(centre_angle, ad.angle, ad.time),
        angle=centre_angle,
        phasor=phasor,
        revolutions_per_block=r,
        samples_per_revolution=m,
        method="lsq" if window is None else f"dft-{window}",
    )


def filter_orbit(
    x: npt.ArrayLike,
    y: npt.ArrayLike,
    fs: float,
    angle: npt.ArrayLike,
    *,
    order: float = 1.0,
    revolutions_per_block: int = 1,
    samples_per_revolution: int = 64,
) -> FilteredOrbit:
    """Filter an orbit to one order (1X, 2X, ... or 0.5X) by angle-domain demodulation.

    Each signal is resampled in the angle domain, multiplied by ``exp(-i order Phi)`` and averaged over a
    moving block of ``revolutions_per_block`` revolutions, which removes every order that differs from
    ``order`` by a non-zero multiple of ``1 / revolutions_per_block``. The phasor is then remodulated.
    The result covers the record minus half a block at each end.

    Parameters
    ----------
    x, y : array_like, shape (n,)
        Displacements along X and Y, in the same unit.
    fs : float
        Sampling rate [Hz].
    angle : array_like, shape (n,)
        Unwrapped shaft angle at every sample [rad], strictly increasing.
    order : float
        The order kept [-]; a multiple of ``1 / revolutions_per_block`` for exact rejection of the others.
    revolutions_per_block : int
        Length of the moving average [rev].
    samples_per_revolution : int
        Angular sampling [-]; must exceed twice the highest order present in the signal.

    Returns
    -------
    FilteredOrbit
        Time [s], angle [rad] and the filtered x, y [unit] at equal angle steps.
    """
    m = _check_int(samples_per_revolution, "samples_per_revolution", 4)
    r = _check_int(revolutions_per_block, "revolutions_per_block", 1)
    order_arr = _check_orders((order,), m)
    xs, ys = as_signal(x, "x"), as_signal(y, "y")
    check_same_length(xs, ys, "x", "y")
    ad = resample_to_angle(np.vstack([xs, ys]), fs, angle, samples_per_revolution=m)
    block = r * m
    if ad.angle.size < block:
        raise ValueError(f"the record spans fewer than revolutions_per_block = {r} revolutions")
    carrier = np.exp(-1j * order_arr[0] * ad.angle)
    cumulative = np.cumsum(np.pad(ad.values * carrier[None, :], ((0, 0), (1, 0))), axis=1)
    mean = (cumulative[:, block:] - cumulative[:, :-block]) / block
    gain = 1.0 if order_arr[0] == 0.0 else 2.0
    # the moving mean over samples j .. j + block - 1 is attributed to the sample nearest its centre
    centre = slice(block // 2, block // 2 + mean.shape[1])
    theta = ad.angle[centre]
    phasor = gain * mean
    filtered = np.real(phasor * np.exp(1j * order_arr[0] * theta)[None, :])
    return FilteredOrbit(
        order=float(order_arr[0]),
        time=np.interp(theta, ad.angle, ad.time),
        angle=theta,
        x=filtered[0],
        y=filtered[1],
        phasor_x=phasor[0],
        phasor_y=phasor[1],
        revolutions_per_block=r,
    )
