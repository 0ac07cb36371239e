"""Shared validation and window helpers for :mod:`rotorlab.signal` (private)."""

from __future__ import annotations

from typing import Literal

import numpy as np
import numpy.typing as npt
from scipy.signal import get_window

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]
IntArray = npt.NDArray[np.int64]

WindowName = Literal["rectangular", "hann", "hamming", "blackman", "flattop"]
"""Windows offered by the spectral functions (periodic, i.e. DFT-even, forms)."""

_SCIPY_WINDOW: dict[str, str] = {
    "rectangular": "boxcar",
    "hann": "hann",
    "hamming": "hamming",
    "blackman": "blackman",
    "flattop": "flattop",
}


def window_samples(name: str, n: int) -> FloatArray:
    """Periodic (DFT-even) window of ``n`` samples [-].

    Raises
    ------
    ValueError
        If ``name`` is not one of :data:`WindowName`.
    """
    if name not in _SCIPY_WINDOW:
        raise ValueError(f"window must be one of {sorted(_SCIPY_WINDOW)}, got {name!r}")
    return np.asarray(get_window(_SCIPY_WINDOW[name], n, fftbins=True), dtype=np.float64)


def as_signal(x: npt.ArrayLike, name: str, *, min_length: int = 2) -> FloatArray:
    """Return ``x`` as a finite 1-D float64 array, or raise ``ValueError`` naming ``name``."""
    arr = np.asarray(x, dtype=np.float64)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array, got shape {arr.shape}")
    if arr.size < min_length:
        raise ValueError(f"{name} must have at least {min_length} samples, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite (no NaN or inf)")
    return arr


def check_fs(fs: float) -> float:
    """Validate a sampling rate [Hz] (finite, > 0)."""
    value = float(fs)
    if not (np.isfinite(value) and value > 0.0):
        raise ValueError(f"fs (sampling rate) [Hz] must be finite and > 0, got {fs!r}")
    return value


def check_same_length(a: FloatArray, b: FloatArray, name_a: str, name_b: str) -> None:
    """Raise ``ValueError`` unless the two signals have the same length."""
    if a.size != b.size:
        raise ValueError(f"{name_a} and {name_b} must have the same length, got {a.size} and {b.size}")


def check_increasing_angle(angle: FloatArray) -> None:
    """Raise ``ValueError`` unless the shaft angle [rad] increases strictly (forward rotation)."""
    if not np.all(np.diff(angle) > 0.0):
        raise ValueError(
            "angle (unwrapped shaft angle) [rad] must increase strictly; unwrap it with numpy.unwrap "
            "and negate it for a shaft turning the other way"
        )


def freeze(*arrays: npt.NDArray[np.generic]) -> None:
    """Mark result arrays read-only, so that a frozen result cannot be changed through them."""
    for arr in arrays:
        arr.setflags(write=False)


def detrend_signal(x: FloatArray, detrend: str) -> FloatArray:
    """Remove nothing, the mean or a least-squares line from ``x``.

    ``detrend`` is ``"none"``, ``"constant"`` or ``"linear"``; anything else is a ``ValueError``.
    """
    if detrend == "none":
        return x
    if detrend == "constant":
        return np.asarray(x - x.mean(), dtype=np.float64)
    if detrend == "linear":
        n = np.arange(x.size, dtype=np.float64)
        coef = np.polyfit(n, x, 1)
        return np.asarray(x - np.polyval(coef, n), dtype=np.float64)
    raise ValueError(f"detrend must be 'none', 'constant' or 'linear', got {detrend!r}")
