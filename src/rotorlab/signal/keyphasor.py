"""Keyphasor (once-per-revolution) marks: from a shaft angle, from a pulse train, and back to an angle.

A keyphasor fires once per revolution when the shaft passes a reference angle. Placed on an orbit the marks
show the phase of the response and the whirl direction (the blank-then-bright dot of a proximity-probe orbit).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.interpolate import CubicSpline

from rotorlab.signal._common import (
    FloatArray,
    as_signal,
    check_fs,
    check_increasing_angle,
    check_same_length,
    freeze,
)

__all__ = ["KeyphasorMarks", "angle_from_marks", "keyphasor_from_pulses", "keyphasor_marks"]


@dataclass(frozen=True, slots=True, kw_only=True)
class KeyphasorMarks:
    """Once-per-revolution marks, with the orbit position at each mark when one was given.

    Attributes
    ----------
    time : ndarray, shape (n_marks,)
        Mark times [s] (interpolated between samples).
    revolution : ndarray of int, shape (n_marks,)
        Revolution number of each mark [-].
    x, y : ndarray, shape (n_marks,)
        Orbit position at the marks, in the signals' unit (empty when no orbit was given).
    speed : ndarray, shape (n_marks - 1,)
        Mean speed between consecutive marks [rad/s].
    """

    time: FloatArray
    revolution: npt.NDArray[np.int64]
    x: FloatArray
    y: FloatArray
    speed: FloatArray

    def __post_init__(self) -> None:
        freeze(self.time, self.revolution, self.x, self.y, self.speed)


def _orbit_at(
    times: FloatArray, t: FloatArray, x: npt.ArrayLike | None, y: npt.ArrayLike | None
) -> tuple[FloatArray, FloatArray]:
    if x is None and y is None:
        return np.zeros(0), np.zeros(0)
    if x is None or y is None:
        raise ValueError("give both x and y (the orbit) or neither")
    xs, ys = as_signal(x, "x"), as_signal(y, "y")
    check_same_length(xs, ys, "x", "y")
    if xs.size != t.size:
        raise ValueError(f"x and y must have one value per sample ({t.size}), got {xs.size}")
    return np.interp(times, t, xs), np.interp(times, t, ys)


def _marks(
    times: FloatArray,
    revolution: npt.NDArray[np.int64],
    t: FloatArray,
    x: npt.ArrayLike | None,
    y: npt.ArrayLike | None,
) -> KeyphasorMarks:
    mx, my = _orbit_at(times, t, x, y)
    return KeyphasorMarks(
        time=times,
        revolution=revolution,
        x=mx,
        y=my,
        speed=2.0 * np.pi * np.diff(revolution) / np.diff(times),
    )


def keyphasor_marks(
    angle: npt.ArrayLike,
    fs: float,
    *,
    reference_angle: float = 0.0,
    x: npt.ArrayLike | None = None,
    y: npt.ArrayLike | None = None,
) -> KeyphasorMarks:
    """Keyphasor marks where the unwrapped shaft angle passes ``reference_angle + 2 pi m``.

    Parameters
    ----------
    angle : array_like, shape (n,)
        Unwrapped shaft angle at every sample [rad], strictly increasing.
    fs : float
        Sampling rate [Hz].
    reference_angle : float
        Shaft angle at which the keyphasor fires [rad].
    x, y : array_like, shape (n,), optional
        Orbit displacements, interpolated linearly at the marks (same unit).

    Returns
    -------
    KeyphasorMarks
        Mark times [s] (linear interpolation of the angle between samples), revolution numbers, orbit points.
    """
    phi = as_signal(angle, "angle")
    check_increasing_angle(phi)
    fs = check_fs(fs)
    if not np.isfinite(reference_angle):
        raise ValueError(f"reference_angle [rad] must be finite, got {reference_angle!r}")
    two_pi = 2.0 * np.pi
    first = int(np.ceil((phi[0] - reference_angle) / two_pi))
    last = int(np.floor((phi[-1] - reference_angle) / two_pi))
    revolution = np.arange(first, last + 1, dtype=np.int64)
    t = np.arange(phi.size) / fs
    times = np.interp(reference_angle + two_pi * revolution, phi, t)
    return _marks(times, revolution, t, x, y)


def keyphasor_from_pulses(
    pulse: npt.ArrayLike,
    fs: float,
    *,
    threshold: float,
    x: npt.ArrayLike | None = None,
    y: npt.ArrayLike | None = None,
) -> KeyphasorMarks:
    """Keyphasor marks from a measured once-per-revolution pulse train (rising crossings of ``threshold``).

    Parameters
    ----------
    pulse : array_like, shape (n,)
        Keyphasor probe signal, in any unit.
    fs : float
        Sampling rate [Hz].
    threshold : float
        Crossing level, in the pulse's unit; each upward crossing is one mark (time interpolated linearly).
    x, y : array_like, shape (n,), optional
        Orbit displacements, interpolated linearly at the marks.

    Returns
    -------
    KeyphasorMarks
        Mark times [s], revolutions numbered from 0, orbit points.
    """
    p = as_signal(pulse, "pulse")
    fs = check_fs(fs)
    if not np.isfinite(threshold):
        raise ValueError(f"threshold [pulse unit] must be finite, got {threshold!r}")
    above = p >= threshold
    k = np.flatnonzero(~above[:-1] & above[1:])
    frac = (threshold - p[k]) / (p[k + 1] - p[k])
    times = (k + frac) / fs
    t = np.arange(p.size) / fs
    return _marks(times, np.arange(k.size, dtype=np.int64), t, x, y)


def angle_from_marks(marks: KeyphasorMarks, fs: float, n: int, *, reference_angle: float = 0.0) -> FloatArray:
    """Unwrapped shaft angle at every sample, reconstructed from keyphasor marks.

    The angle is ``reference_angle + 2 pi revolution`` at each mark and a not-a-knot cubic spline in time in
    between (and for the part revolution before the first and after the last mark), which is exact for a
    constant angular acceleration. Feed it to :func:`rotorlab.signal.order_tracking.order_track` when only a
    keyphasor was measured.

    Parameters
    ----------
    marks : KeyphasorMarks
        At least four marks.
    fs : float
        Sampling rate [Hz].
    n : int
        Number of samples of the record [-].
    reference_angle : float
        Shaft angle at which the keyphasor fires [rad].

    Returns
    -------
    ndarray, shape (n,)
        Unwrapped shaft angle [rad].
    """
    fs = check_fs(fs)
    if int(n) != n or n < 1:
        raise ValueError(f"n [-] must be an integer >= 1, got {n!r}")
    t = np.arange(int(n)) / fs
    phi_marks = reference_angle + 2.0 * np.pi * marks.revolution.astype(np.float64)
    if marks.time.size < 4:
        raise ValueError("marks must hold at least four keyphasor marks (cubic spline)")
    phi = np.asarray(CubicSpline(marks.time, phi_marks)(t), dtype=np.float64)
    if not np.all(np.diff(phi) > 0.0):
        raise ValueError("the keyphasor marks do not give a strictly increasing angle (irregular marks?)")
    return phi
