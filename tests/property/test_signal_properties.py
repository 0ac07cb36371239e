"""Property tests (hypothesis) of rotorlab.signal: Parseval, linearity, shift and reversal invariances."""

import numpy as np
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from rotorlab.signal._common import window_samples
from rotorlab.signal.order_tracking import order_track
from rotorlab.signal.spectrum import amplitude_spectrum, full_spectrum
from rotorlab.signal.synchrosqueeze import fast_ridge

WINDOWS = st.sampled_from(["rectangular", "hann", "hamming", "blackman", "flattop"])
FINITE = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False, allow_infinity=False)
SIGNALS = arrays(np.float64, st.integers(8, 600), elements=FINITE)
# Sums of up to 600 squares of numbers up to 1e3 in float64: rounding well under 1e-9 relative, but a signal
# of (almost) zeros makes relative errors meaningless, hence the absolute floor scaled by the signal energy.
RTOL = 1e-9


@settings(max_examples=60, deadline=None)
@given(x=SIGNALS, window=WINDOWS, fs=st.floats(1.0, 1e5), pad=st.integers(0, 300))
def test_parseval_for_random_signals(x: np.ndarray, window: str, fs: float, pad: int) -> None:
    s = amplitude_spectrum(x, fs, window=window, n_fft=x.size + pad)
    w = window_samples(window, x.size)
    expected = np.sum((w * x) ** 2) / np.sum(w**2)
    assert np.isclose(np.sum(s.psd) * s.resolution, expected, rtol=RTOL, atol=1e-12 * (1 + np.sum(x**2)))


@settings(max_examples=60, deadline=None)
@given(x=SIGNALS, c=st.floats(-1e3, 1e3), window=WINDOWS)
def test_amplitude_scales_linearly(x: np.ndarray, c: float, window: str) -> None:
    a = amplitude_spectrum(x, 100.0, window=window).amplitude
    b = amplitude_spectrum(c * x, 100.0, window=window).amplitude
    np.testing.assert_allclose(b, abs(c) * a, rtol=1e-9, atol=1e-12 * (1 + abs(c)) * (1 + np.abs(x).max()))


@settings(max_examples=40, deadline=None)
@given(n=st.integers(16, 400), k=st.integers(2, 7), r=st.floats(1e-6, 1e3), phase=st.floats(-3.0, 3.0))
def test_forward_circle_has_no_backward_whirl(n: int, k: int, r: float, phase: float) -> None:
    # bin-centred forward circle of any radius and phase: Hann leaks only to k +- 1, so the backward side is
    # empty to rounding
    assume(k + 2 <= n // 2)
    arg = 2 * np.pi * k * np.arange(n) / n + phase
    fs_ = full_spectrum(r * np.cos(arg), r * np.sin(arg), 1.0)
    assert fs_.backward.max() <= 1e-12 * r
    assert np.isclose(fs_.forward[k], r, rtol=1e-9)


@settings(max_examples=40, deadline=None)
@given(x=SIGNALS, y=SIGNALS)
def test_swapping_x_and_y_mirrors_the_whirl(x: np.ndarray, y: np.ndarray) -> None:
    # y + i x = i conj(x + i y): a mirror image of the orbit whirls the other way with the same radii
    n = min(x.size, y.size)
    a = full_spectrum(x[:n], y[:n], 1.0, window="rectangular")
    b = full_spectrum(y[:n], x[:n], 1.0, window="rectangular")
    scale = 1e-9 * (1 + np.abs(x[:n]).max() + np.abs(y[:n]).max())
    np.testing.assert_allclose(a.forward[1:-1], b.backward[1:-1], atol=scale)


@settings(max_examples=25, deadline=None)
@given(
    a1=st.floats(1e-6, 1e-2),
    a2=st.floats(1e-6, 1e-2),
    c=st.floats(-5.0, 5.0),
    speed_hz=st.floats(5.0, 60.0),
)
def test_order_tracking_is_linear(a1: float, a2: float, c: float, speed_hz: float) -> None:
    fs = 5000.0
    t = np.arange(6000) / fs
    phi = 2 * np.pi * speed_hz * t
    x1, x2 = a1 * np.cos(phi + 0.3), a2 * np.cos(2 * phi - 0.4)
    p = order_track(x1 + c * x2, fs, phi, orders=(1, 2)).phasor
    q1 = order_track(x1, fs, phi, orders=(1, 2)).phasor
    q2 = order_track(x2, fs, phi, orders=(1, 2)).phasor
    np.testing.assert_allclose(p, q1 + c * q2, atol=1e-12 * (a1 + abs(c) * a2 + 1e-9))


@settings(max_examples=30, deadline=None)
@given(
    energy=arrays(np.float64, st.tuples(st.integers(2, 25), st.integers(1, 30)), elements=st.floats(1e-6, 1.0)),
    lam=st.floats(0.0, 50.0),
)
@example(energy=np.ones((5, 2)), lam=5e-324)  # the smallest penalty: once a division by zero in the kernel
def test_fast_ridge_is_time_reversal_consistent(energy: np.ndarray, lam: float) -> None:
    # the objective is symmetric in time, so the optimal cost of the reversed problem is the same
    freq = np.arange(1.0, energy.shape[0] + 1.0)
    t = np.arange(float(energy.shape[1]))
    fwd = fast_ridge(np.sqrt(energy), freq, t, penalty=lam)
    bwd = fast_ridge(np.sqrt(energy[:, ::-1]), freq, t, penalty=lam)

    def cost(e: np.ndarray, idx: np.ndarray) -> float:
        c = -np.log(e / e.max(axis=0) + np.finfo(np.float64).eps)
        return float(c[idx, np.arange(e.shape[1])].sum() + lam * np.sum(np.diff(np.log(freq)[idx]) ** 2))

    assert np.isclose(cost(energy, fwd.index), cost(energy[:, ::-1], bwd.index), rtol=1e-9, atol=1e-9)
