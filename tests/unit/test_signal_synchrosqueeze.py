"""Unit tests of rotorlab.signal.synchrosqueeze: the fast ridge's optimality, ssqueezepy wrapping, IF index."""

import numpy as np
import pytest

from rotorlab.signal.synchrosqueeze import (
    fast_ridge,
    if_mean_range,
    ssq_ridge,
    synchrosqueeze,
)

FS = 1000.0  # [Hz]
T = np.arange(5000) / FS
INNER = (T >= 0.5) & (T <= 4.5)  # away from the transforms' boundary effects (a few wavelet lengths)


def _brute_force_path_cost(energy: np.ndarray, pos: np.ndarray, lam: float) -> float:
    """Optimal objective by the O(n_freq^2 n_time) dynamic programme (the readable reference)."""
    cost = -np.log(energy / energy.max(axis=0) + np.finfo(np.float64).eps)
    acc = cost[:, 0].copy()
    jump = lam * (pos[:, None] - pos[None, :]) ** 2
    for t in range(1, cost.shape[1]):
        acc = (acc[None, :] + jump).min(axis=1) + cost[:, t]
    return float(acc.min())


def _path_cost(energy: np.ndarray, pos: np.ndarray, lam: float, index: np.ndarray) -> float:
    cost = -np.log(energy / energy.max(axis=0) + np.finfo(np.float64).eps)
    cols = np.arange(energy.shape[1])
    return float(cost[index, cols].sum() + lam * np.sum(np.diff(pos[index]) ** 2))


@pytest.mark.parametrize("lam", [0.05, 1.0, 30.0])
@pytest.mark.parametrize("log_frequency", [True, False])
def test_fast_ridge_is_the_optimal_path(lam: float, log_frequency: bool) -> None:
    rng = np.random.default_rng(11)
    freq = np.sort(rng.uniform(1.0, 20.0, 40))  # non-uniform grid
    energy = rng.random((40, 60)) ** 4
    ridge = fast_ridge(np.sqrt(energy), freq, np.arange(60.0), penalty=lam, log_frequency=log_frequency)
    pos = np.log(freq) if log_frequency else freq
    # same optimum as the brute-force programme, to rounding of sums of ~60 terms
    assert _path_cost(energy, pos, lam, ridge.index) == pytest.approx(
        _brute_force_path_cost(energy, pos, lam), rel=1e-12
    )


def test_zero_penalty_is_the_column_maximum() -> None:
    rng = np.random.default_rng(2)
    tfr = rng.standard_normal((30, 50)) + 1j * rng.standard_normal((30, 50))
    freq = np.linspace(1.0, 30.0, 30)
    ridge = fast_ridge(tfr, freq, np.arange(50.0), penalty=0.0)
    np.testing.assert_array_equal(ridge.index, np.argmax(np.abs(tfr), axis=0))
    assert ridge.method == "argmax"


def test_descending_frequency_grid() -> None:
    rng = np.random.default_rng(5)
    energy = rng.random((25, 40))
    freq = np.linspace(1.0, 25.0, 25)
    up = fast_ridge(energy, freq, np.arange(40.0), penalty=3.0)
    down = fast_ridge(energy[::-1], freq[::-1], np.arange(40.0), penalty=3.0)
    np.testing.assert_array_equal(up.frequency, down.frequency)


def test_synchrosqueeze_axes() -> None:
    x = np.cos(2 * np.pi * 60.0 * T)
    for transform in ("cwt", "stft"):
        ssq = synchrosqueeze(x, FS, transform=transform)
        assert ssq.tx.shape == (ssq.frequency.size, T.size)
        assert np.all(np.diff(ssq.frequency) > 0)
        assert ssq.wx.shape[0] == ssq.wx_frequency.size
        assert np.all(np.diff(ssq.wx_frequency) >= 0)  # rows of the unsqueezed transform ascend too
        # a steady tone's ridge sits on the grid point nearest 60 Hz
        ridge = ssq_ridge(ssq)
        nearest = ssq.frequency[np.argmin(np.abs(ssq.frequency - 60.0))]
        assert np.all(ridge.frequency[INNER] == nearest)


def test_fast_and_ssqueezepy_ridges_agree_on_a_chirp() -> None:
    t = T[:2000]  # 2 s, 10 -> 46 Hz: extract_ridges is O(n_freq^2) per column, keep the unit test short
    x = np.cos(2 * np.pi * (10 * t + 9 * t**2))
    ssq = synchrosqueeze(x, FS, transform="stft")
    fast = ssq_ridge(ssq, method="fast")
    reference = ssq_ridge(ssq, method="ssqueezepy", parallel=False)
    # both solve the same objective; ssqueezepy's backtracking matches costs to eps, so ties could differ,
    # but a clean chirp has a unique optimum
    np.testing.assert_array_equal(fast.index, reference.index)


def test_if_mean_range_of_a_known_oscillation() -> None:
    a, fm = 3.0, 5.0  # [Hz], [Hz]
    inst = 40.0 + a * np.sin(2 * np.pi * fm * T)
    out = if_mean_range(T, inst, period=1 / fm)
    # 200 samples per cycle: the sampled extremes miss the true ones by <= a (1 - cos(pi fm / FS)) = 3.7e-4 Hz
    assert out.mean_range == pytest.approx(2 * a, abs=1e-3)
    assert out.n_cycles == 24  # complete cycles in 4.9998 s
    marks = np.arange(0.0, 5.0, 0.2) + 0.05  # e.g. keyphasor times
    by_marks = if_mean_range(T, inst, boundaries=marks)
    assert by_marks.mean_range == pytest.approx(2 * a, abs=1e-3)


@pytest.mark.parametrize("transform", ["cwt", "stft"])
def test_if_mean_range_of_a_frequency_modulated_tone(transform: str) -> None:
    a, fm = 5.0, 1.0  # IF = 50 + a cos(2 pi fm t) [Hz]
    x = np.cos(2 * np.pi * 50.0 * T + (a / fm) * np.sin(2 * np.pi * fm * T))
    ssq = synchrosqueeze(x, FS, transform=transform)
    ridge = ssq_ridge(ssq)
    out = if_mean_range(ridge.time[INNER], ridge.frequency[INNER], period=1 / fm)
    f = ssq.frequency
    spacing_hi = np.diff(f)[np.searchsorted(f, 50 + a) - 1]
    spacing_lo = np.diff(f)[np.searchsorted(f, 50 - a) - 1]
    # the ridge is quantised to the grid: the max and the min each err by <= half their local spacing; the
    # transforms' time spread (0.04 s for the GMW at 50 Hz, 4 % of a cycle) adds a second-order smoothing
    assert abs(out.mean_range - 2 * a) <= 0.5 * (spacing_hi + spacing_lo)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: synchrosqueeze(np.ones(100), FS, transform="wigner"), "transform"),
        (lambda: synchrosqueeze(np.ones(100), FS, nv=2), "nv"),
        (lambda: fast_ridge(np.ones((3, 4)), [1.0, 2.0, 3.0], np.arange(4.0), penalty=-1.0), "penalty"),
        (lambda: fast_ridge(np.ones((3, 4)), [1.0, 2.0], np.arange(4.0)), "shape"),
        (lambda: fast_ridge(np.ones((3, 4)), [1.0, 1.0, 3.0], np.arange(4.0)), "monotonic"),
        (lambda: fast_ridge(np.ones((3, 4)), [0.0, 1.0, 3.0], np.arange(4.0)), "> 0"),
        (lambda: if_mean_range(T, T, period=1.0, boundaries=[0.0, 1.0]), "exactly one"),
        (lambda: if_mean_range(T, T, period=10.0), "no complete cycle"),
    ],
)
def test_invalid_inputs(call, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        call()
