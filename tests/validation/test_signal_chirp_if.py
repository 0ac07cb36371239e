"""Instantaneous frequency of a linear chirp by every method of rotorlab.signal, against the closed form.

Source: the closed form itself. ``x(t) = cos(2 pi (f0 t + c t^2 / 2))`` has the instantaneous frequency
``f(t) = f0 + c t`` exactly; here f0 = 10 Hz, c = 18 Hz/s, 5 s at 1 kHz (10 -> 100 Hz), as the issue asks.
Each method's bound is set by its frequency grid:

- STFT (ShortTimeFFT, 256-sample Hann window) and synchrosqueezed STFT (ssqueezepy, linear grid fs/n_fft):
  a symmetric window centred on t sees a linear chirp symmetric about f(t), so the magnitude (and, for the
  squeezed STFT, the phase-derivative reassignment, exact for a linear chirp) peaks at f(t); only the
  quantisation to the grid remains: |error| <= df / 2.
- Synchrosqueezed CWT (ssqueezepy, GMW wavelet, 'log' scales, 32 voices: relative step 2^(1/32) - 1 = 2.2 %):
  half the local grid step plus the frequency the chirp sweeps during the wavelet's duration. For the GMW
  (gamma = 3, beta = 60) the duration is P/(2 pi f) with P = sqrt(beta gamma) = 13.4 (Lilly & Olhede, IEEE
  Trans. Signal Process. 57 (2009) 146-160), so the bound is ``0.5 df(f) + c P / (2 pi f)``.

Both ridge extractors (ssqueezepy's ``extract_ridges`` and rotorlab's fast Viterbi ridge) are checked, and must
agree with each other. The first and last 0.5 s are left out: reflection padding and the wavelet's length
(2.5 durations at 10 Hz) distort the ends.
"""

import numpy as np
import pytest

from rotorlab.signal.stft import spectrogram
from rotorlab.signal.synchrosqueeze import fast_ridge, ssq_ridge, synchrosqueeze

pytestmark = pytest.mark.validation

FS = 1000.0  # [Hz]
F0, RATE = 10.0, 18.0  # [Hz], [Hz/s]
T = np.arange(5000) / FS
X = np.cos(2 * np.pi * (F0 * T + 0.5 * RATE * T**2))
EDGE = 0.5  # [s] left out at each end (see module docstring)
GMW_DURATION = np.sqrt(60.0 * 3.0)  # P_{beta, gamma} [-]
ROUNDING = 1e-9  # [Hz] floating-point slack on the grid bounds


def _inner(t: np.ndarray) -> np.ndarray:
    return (t >= EDGE) & (t <= t[-1] - EDGE)


@pytest.fixture(scope="module")
def ssq_cwt_result():
    return synchrosqueeze(X, FS, transform="cwt", scales="log", nv=32)


@pytest.fixture(scope="module")
def ssq_stft_result():
    return synchrosqueeze(X, FS, transform="stft")


@pytest.fixture(scope="module")
def cwt_ridges(ssq_cwt_result):
    # ssqueezepy's serial kernel: its threaded one is slower on a shared 2-core machine (benchmarks/)
    return {
        "fast": ssq_ridge(ssq_cwt_result, method="fast"),
        "ssqueezepy": ssq_ridge(ssq_cwt_result, method="ssqueezepy", parallel=False),
    }


@pytest.mark.parametrize("penalty", [0.0, 2.0])
def test_stft_ridge(penalty: float) -> None:
    sg = spectrogram(X, FS, nperseg=256, hop=16)
    ridge = fast_ridge(sg.magnitude, sg.frequency, sg.time, penalty=penalty, log_frequency=False)
    m = _inner(sg.time)
    err = np.abs(ridge.frequency - (F0 + RATE * sg.time))[m]
    assert err.max() <= 0.5 * (FS / 256) + ROUNDING


@pytest.mark.parametrize("method", ["fast", "ssqueezepy"])
def test_ssq_stft_ridge(ssq_stft_result, method: str) -> None:
    ridge = ssq_ridge(ssq_stft_result, method=method, parallel=False)
    df = ssq_stft_result.frequency[1] - ssq_stft_result.frequency[0]
    err = np.abs(ridge.frequency - (F0 + RATE * T))[_inner(T)]
    assert err.max() <= 0.5 * df + ROUNDING


@pytest.mark.parametrize("method", ["fast", "ssqueezepy"])
def test_ssq_cwt_ridge(ssq_cwt_result, cwt_ridges, method: str) -> None:
    ridge = cwt_ridges[method]
    f_true = F0 + RATE * T
    local_step = np.gradient(ssq_cwt_result.frequency)[ridge.index]
    bound = 0.5 * local_step + RATE * GMW_DURATION / (2 * np.pi * f_true)
    m = _inner(T)
    assert np.all(np.abs(ridge.frequency - f_true)[m] <= bound[m])
    # above 40 Hz the chirp is quasi-stationary over the wavelet and the grid alone bounds the error
    # (a little slack: the reassignment is to the nearest bin of an estimate, not of the true IF)
    fast_part = m & (f_true > 40.0)
    assert np.all(np.abs(ridge.frequency - f_true)[fast_part] <= 0.51 * local_step[fast_part])


def test_both_ridges_agree(cwt_ridges) -> None:
    np.testing.assert_array_equal(cwt_ridges["fast"].index, cwt_ridges["ssqueezepy"].index)
