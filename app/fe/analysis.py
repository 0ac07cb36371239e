"""Run-up analysis for the FE page: the signal-processing views of :mod:`rotorlab.signal` on one node's response.

:func:`analyse` takes a run-up (:class:`app.fe.compute.RunUp`, SI) and the node to read, and returns every
derived result the run-up views draw, computed once per run-up (about 20 ms, so it runs in the same worker
thread as the run-up): a spectrogram with 1X/2X/3X order lines, the order-tracked 1X/2X/3X phasors vs speed
(Bode and polar data), a waterfall of spectra at a series of speeds, the full spectrum of the orbit at the
held end speed and that orbit raw and filtered to 1X and 2X with its keyphasor marks. No physics here: only
calls into :mod:`rotorlab.signal` and the choice of their resolution.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from app.fe.compute import RunUp
from app.fe.forms import ORBIT_FILTERS
from rotorlab.signal.order_tracking import OrderTrack, filter_orbit, order_track
from rotorlab.signal.spectrum import FullSpectrum, full_spectrum
from rotorlab.signal.stft import Spectrogram, Waterfall, spectrogram, waterfall

FloatArray = npt.NDArray[np.float64]
#: Orders drawn as lines and tracked [-]: 1X from unbalance, 2X and 3X from the breathing crack and gravity.
ORDERS = (1.0, 2.0, 3.0)
#: STFT window length [s]: 0.2 s resolves 5 Hz (the 1X and 2X lines of the paper 001 rotor near its 26 Hz
#: critical speed are 13 Hz apart at half the critical) and gives ~50 slices over a 3 s run-up.
STFT_WINDOW = 0.2
#: STFT slices overlap by this share of the window [-] (hop = window / 8).
STFT_HOPS_PER_WINDOW = 8
#: Reference amplitude of the spectrogram's dB scale [m]: 0 dB = 1 um.
DB_REFERENCE = 1.0e-6
#: Revolutions per order-tracking block [-]: 2 is the shortest block that separates the integer orders exactly
#: (rotorlab.signal.order_tracking), so the Bode curve follows the fast passage of the critical speed.
TRACK_REVOLUTIONS = 2
#: Spectra in the waterfall [-] and each block's length [s] (5 Hz resolution, as the spectrogram).
WATERFALL_SPECTRA = 24
WATERFALL_BLOCK = 0.2
#: Revolutions at the end of the record drawn as the orbit and analysed by the full spectrum [-] (of the
#: compute.HOLD_REVOLUTIONS held at the end speed).
ORBIT_REVOLUTIONS = 5
#: Moving average of the order filter [rev]: it rejects orders k/5 away exactly and the free vibration left by
#: the passage (paper 001 rotor: 26 Hz at a 41.7 Hz 1X, order 0.63) to ~8 % (|sinc(5 x 0.37)|); the centred
#: average of the last orbit revolutions then stays within the compute.HOLD_REVOLUTIONS at the end speed.
FILTER_REVOLUTIONS = 5


@dataclass(frozen=True, slots=True, kw_only=True)
class Orbit:
    """One orbit of the last revolutions: X, Y [m] over time [s], and the keyphasor marks on it.

    Attributes
    ----------
    t : ndarray
        Sample times [s].
    x, y : ndarray
        Displacements along X (vertical) and Y (horizontal) [m]; the raw orbit keeps its static sag.
    mark_x, mark_y : ndarray
        Orbit position where the shaft angle passes a multiple of 2 pi (keyphasor at Phi = 0) [m].
    """

    t: FloatArray
    x: FloatArray
    y: FloatArray
    mark_x: FloatArray
    mark_y: FloatArray


@dataclass(frozen=True, slots=True, kw_only=True)
class RunUpAnalysis:
    """Everything the run-up analysis views draw, for one node.

    Attributes
    ----------
    node : int
        The FE node analysed.
    position : float
        Its axial position [m].
    spectrogram : Spectrogram
        STFT of the X displacement [dB re ``DB_REFERENCE``] with the order lines [Hz].
    orders : OrderTrack
        Order phasors of the X displacement [m] vs speed [rad/s].
    waterfall : Waterfall
        Spectra [m] of the X displacement at ``WATERFALL_SPECTRA`` speeds.
    full : FullSpectrum
        Full spectrum of the orbit over the last ``ORBIT_REVOLUTIONS`` [m].
    orbits : dict
        Orbit per entry of ``ORBIT_FILTERS``.
    """

    node: int
    position: float
    spectrogram: Spectrogram
    orders: OrderTrack
    waterfall: Waterfall
    full: FullSpectrum
    orbits: dict[str, Orbit]


def _block(fs: float, seconds: float, n: int) -> int:
    """An even block length near ``seconds`` that fits the record (at least 16 samples)."""
    return int(max(16, min(2 * round(0.5 * seconds * fs), n - n % 2)))


def _marks(t: FloatArray, angle: FloatArray, x: FloatArray, y: FloatArray) -> tuple[FloatArray, FloatArray]:
    two_pi = 2.0 * math.pi
    marks = two_pi * np.arange(math.ceil(angle[0] / two_pi), math.floor(angle[-1] / two_pi) + 1)
    return np.interp(marks, angle, x), np.interp(marks, angle, y)


def _orbits(run: RunUp, fs: float) -> dict[str, Orbit]:
    tr, j = run.result, run.node
    x, y, angle = np.asarray(tr.x[:, j]), np.asarray(tr.y[:, j]), np.asarray(tr.angle)
    orbits = {}
    for label, order in ORBIT_FILTERS.items():
        if order == 0.0:
            t, ox, oy, phi = np.asarray(tr.t), x, y, angle
        else:
            fo = filter_orbit(x, y, fs, angle, order=order, revolutions_per_block=FILTER_REVOLUTIONS)
            t, ox, oy, phi = fo.time, fo.x, fo.y, fo.angle
        keep = phi >= phi[-1] - ORBIT_REVOLUTIONS * 2.0 * math.pi
        mx, my = _marks(t[keep], phi[keep], ox[keep], oy[keep])
        orbits[label] = Orbit(t=t[keep], x=ox[keep], y=oy[keep], mark_x=mx, mark_y=my)
    return orbits


def analyse(run: RunUp) -> RunUpAnalysis:
    """The signal-processing results of ``run`` at its node ``run.node`` (see the module docstring)."""
    tr, j = run.result, run.node
    fs = 1.0 / tr.time_step
    x = np.asarray(tr.x[:, j])
    n = x.size
    window = _block(fs, STFT_WINDOW, n)
    spec = spectrogram(
        x - x.mean(), fs, nperseg=window, hop=max(1, window // STFT_HOPS_PER_WINDOW), db_reference=DB_REFERENCE,
        speed=tr.speed, orders=ORDERS,
    )  # fmt: skip
    # order 0 is fitted with the others so that the static sag does not leak into them (least squares)
    track = order_track(x, fs, tr.angle, orders=(0.0, *ORDERS), revolutions_per_block=TRACK_REVOLUTIONS)
    cascade = waterfall(x - x.mean(), fs, tr.speed, n_spectra=WATERFALL_SPECTRA, nperseg=_block(fs, WATERFALL_BLOCK, n))
    orbits = _orbits(run, fs)
    raw = orbits["raw"]
    full = full_spectrum(raw.x, raw.y, fs, detrend="constant")
    return RunUpAnalysis(
        node=int(tr.nodes[j]), position=float(tr.node_positions[j]), spectrogram=spec, orders=track,
        waterfall=cascade, full=full, orbits=orbits,
    )  # fmt: skip


def order_columns(track: OrderTrack) -> dict[float, int]:
    """Column of each of ``ORDERS`` in ``track.phasor``."""
    return {order: int(np.flatnonzero(track.orders == order)[0]) for order in ORDERS}


__all__ = ["ORBIT_FILTERS", "ORDERS", "Orbit", "RunUpAnalysis", "analyse", "order_columns"]
