"""Unit tests of rotorlab.signal.spectrum: amplitude-correct spectrum, peak interpolation, full spectrum."""

import numpy as np
import pytest

from rotorlab.signal.spectrum import amplitude_spectrum, find_peaks, full_spectrum

FS = 1000.0  # [Hz]
N = 4096  # [-]; bin spacing FS / N = 0.244 Hz
T = np.arange(N) / FS
WINDOWS = ["rectangular", "hann", "hamming", "blackman", "flattop"]

# The requirement: a tone's amplitude exact to 1e-6 after the coherent-gain correction.
TONE_RTOL = 1e-6
# Two bin-centred quantities computed in float64 from N = 4096 terms: rounding is ~N * eps = 1e-12.
ROUND_TOL = 1e-10
# Interpolated (off-bin) tones: the two-bin estimate is exact for an isolated tone; what is left is the
# leakage of the other tone and of the -f image into the two bins. With Hann/Blackman side lobes falling as
# 1/m^3 (m bins away) and every other line >= 200 bins away, that leakage is < 1/(pi m^3) ~ 4e-8 relative;
# 1e-6 leaves a factor 25 of margin and is the amplitude bound.
PEAK_RTOL = 1e-6
PEAK_FREQ_TOL_BINS = 1e-5  # the offset solve is to 1e-12 bins; leakage as above, with margin
PEAK_PHASE_TOL = 1e-5  # [rad]; phase correction uses the same offset (error ~ pi * N * df_err / N)


def _bin_tone(k: int, amp: float, phase: float) -> np.ndarray:
    return amp * np.cos(2 * np.pi * (k * FS / N) * T + phase)


@pytest.mark.parametrize("window", WINDOWS)
def test_bin_centred_tone_amplitude_and_phase(window: str) -> None:
    s = amplitude_spectrum(_bin_tone(400, 2.5e-5, 0.7), FS, window=window)
    assert s.frequency[400] == pytest.approx(400 * FS / N, rel=1e-15)
    assert s.amplitude[400] == pytest.approx(2.5e-5, rel=TONE_RTOL)
    assert s.phase[400] == pytest.approx(0.7, abs=1e-9)


def test_dc_is_not_doubled() -> None:
    s = amplitude_spectrum(np.full(N, 3.0) + _bin_tone(100, 1.0, 0.0), FS, window="hann")
    assert s.amplitude[0] == pytest.approx(3.0, rel=TONE_RTOL)
    assert s.amplitude[100] == pytest.approx(1.0, rel=TONE_RTOL)


@pytest.mark.parametrize("window", WINDOWS)
@pytest.mark.parametrize("n_fft", [N, N + 1000])
def test_parseval(window: str, n_fft: int) -> None:
    rng = np.random.default_rng(7)
    x = rng.standard_normal(N)
    s = amplitude_spectrum(x, FS, window=window, n_fft=n_fft)
    from rotorlab.signal._common import window_samples

    w = window_samples(window, N)
    expected = np.sum((w * x) ** 2) / np.sum(w**2)  # window-weighted mean square
    assert np.sum(s.psd) * s.resolution == pytest.approx(expected, rel=ROUND_TOL)


def test_parseval_rectangular_is_mean_square() -> None:
    x = np.random.default_rng(3).standard_normal(1001)  # odd length: no Nyquist bin
    s = amplitude_spectrum(x, FS, window="rectangular")
    assert np.sum(s.psd) * s.resolution == pytest.approx(np.mean(x**2), rel=ROUND_TOL)
    # and in amplitude form: mean square = A0^2 + sum A_k^2 / 2
    assert s.amplitude[0] ** 2 + np.sum(s.amplitude[1:] ** 2) / 2 == pytest.approx(np.mean(x**2), rel=ROUND_TOL)


@pytest.mark.parametrize("window", ["hann", "blackman"])
def test_two_tone_peaks(window: str) -> None:
    x = 1.0 * np.cos(2 * np.pi * 50.3 * T + 0.4) + 0.25 * np.cos(2 * np.pi * 123.7 * T - 1.0)
    peaks = find_peaks(amplitude_spectrum(x, FS, window=window), n_peaks=2)
    df = FS / N
    np.testing.assert_allclose(peaks.frequency, [50.3, 123.7], atol=PEAK_FREQ_TOL_BINS * df, rtol=0)
    np.testing.assert_allclose(peaks.amplitude, [1.0, 0.25], rtol=PEAK_RTOL)
    np.testing.assert_allclose(peaks.phase, [0.4, -1.0], atol=PEAK_PHASE_TOL)


def test_peaks_without_interpolation_are_bin_values() -> None:
    x = np.cos(2 * np.pi * (205.5 * FS / N) * T)  # half a bin off: the worst case of scalloping
    s = amplitude_spectrum(x, FS, window="hann")
    peaks = find_peaks(s, n_peaks=1, interpolate=False)
    k = int(peaks.bin_index[0])
    assert peaks.amplitude[0] == s.amplitude[k]
    assert peaks.frequency[0] == s.frequency[k]
    # the raw bin under-reads an off-bin tone (scalloping): the interpolation is what makes it exact
    assert peaks.amplitude[0] == pytest.approx(8 / (3 * np.pi), rel=1e-3)  # Hann at 1/2 bin: 0.849 (-1.42 dB)
    assert find_peaks(s, n_peaks=1).amplitude[0] == pytest.approx(1.0, rel=PEAK_RTOL)


def test_peaks_with_zero_padding() -> None:
    x = 0.5 * np.cos(2 * np.pi * 77.77 * T)
    peaks = find_peaks(amplitude_spectrum(x, FS, window="hann", n_fft=3 * N), n_peaks=1)
    assert peaks.amplitude[0] == pytest.approx(0.5, rel=PEAK_RTOL)
    assert peaks.frequency[0] == pytest.approx(77.77, abs=PEAK_FREQ_TOL_BINS * FS / N)


def test_min_amplitude_filters_peaks() -> None:
    x = np.cos(2 * np.pi * 50.3 * T) + 1e-3 * np.cos(2 * np.pi * 200.1 * T)
    peaks = find_peaks(amplitude_spectrum(x, FS), n_peaks=10, min_amplitude=0.1)
    assert peaks.frequency.size == 1


def _circle(radius: float, f: float, direction: int, phase: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    arg = 2 * np.pi * f * T + phase
    return radius * np.cos(arg), direction * radius * np.sin(arg)


def test_full_spectrum_forward_circle_has_only_a_forward_line() -> None:
    f = 300 * FS / N
    x, y = _circle(2e-4, f, +1, 0.3)
    fs_ = full_spectrum(x, y, FS)
    k = int(np.argmax(fs_.forward))
    assert fs_.frequency[k] == pytest.approx(f)
    assert fs_.forward[k] == pytest.approx(2e-4, rel=TONE_RTOL)
    assert fs_.forward_phase[k] == pytest.approx(0.3, abs=1e-9)
    # z = r exp(+i w t) has no negative-frequency content; Hann leaks a bin-centred line only to k +- 1
    assert fs_.backward.max() < ROUND_TOL * 2e-4
    assert np.sum(fs_.forward > 1e-3 * 2e-4) == 3  # the line and its two Hann neighbours, all at +f


def test_full_spectrum_forward_circle_off_bin() -> None:
    x, y = _circle(1.0, 73.3, +1)
    fs_ = full_spectrum(x, y, FS, window="hann")
    # the backward side only sees the Hann side-lobe of the forward line >= 2 * 73.3 / 0.244 = 600 bins away:
    # |W(m)| <= 1 / (pi m (m^2 - 1)) ~ 1.5e-9 for m = 600.
    assert fs_.backward.max() < 1e-8


def test_full_spectrum_backward_circle_and_ellipse() -> None:
    f = 120 * FS / N
    x, y = _circle(1.5, f, -1)
    fs_ = full_spectrum(x, y, FS)
    assert fs_.backward[120] == pytest.approx(1.5, rel=TONE_RTOL)
    assert fs_.forward.max() < ROUND_TOL
    a, b = 3.0, 1.0  # forward ellipse, semi-axes a along X, b along Y
    arg = 2 * np.pi * f * T
    fs_ = full_spectrum(a * np.cos(arg), b * np.sin(arg), FS)
    assert fs_.forward[120] == pytest.approx((a + b) / 2, rel=TONE_RTOL)
    assert fs_.backward[120] == pytest.approx((a - b) / 2, rel=TONE_RTOL)
    signed = fs_.signed_frequency
    assert np.all(np.diff(signed) > 0) and signed.size == fs_.signed_amplitude.size


def test_results_are_read_only() -> None:
    s = amplitude_spectrum(np.ones(16), FS)
    with pytest.raises(ValueError, match="read-only"):
        s.amplitude[0] = 1.0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"x": np.ones((4, 4)), "fs": FS}, "1-D"),
        ({"x": np.array([1.0, np.nan, 2.0]), "fs": FS}, "finite"),
        ({"x": np.ones(16), "fs": 0.0}, r"fs .*\[Hz\]"),
        ({"x": np.ones(16), "fs": FS, "window": "kaiser"}, "window"),
        ({"x": np.ones(16), "fs": FS, "n_fft": 8}, "n_fft"),
        ({"x": np.ones(16), "fs": FS, "detrend": "cubic"}, "detrend"),
    ],
)
def test_invalid_inputs(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        amplitude_spectrum(**kwargs)


def test_full_spectrum_length_mismatch() -> None:
    with pytest.raises(ValueError, match="same length"):
        full_spectrum(np.ones(16), np.ones(15), FS)
