"""Unit tests of rotorlab.signal.stft: ShortTimeFFT spectrogram conventions, order lines, waterfall."""

import numpy as np
import pytest
from scipy.signal import spectrogram as legacy_spectrogram

from rotorlab.signal.stft import spectrogram, waterfall

FS = 1000.0  # [Hz]
N = 5000
T = np.arange(N) / FS
TONE_RTOL = 1e-6  # bin-centred tone, coherent gain divided out: exact up to rounding (~1e-13)


def test_tone_amplitude_on_every_slice() -> None:
    x = 2.0 * np.cos(2 * np.pi * 125.0 * T)  # 125 Hz = bin 32 of a 256-point window at 1 kHz
    sg = spectrogram(x, FS, nperseg=256, hop=64)
    k = int(np.argmin(np.abs(sg.frequency - 125.0)))
    np.testing.assert_allclose(sg.magnitude[k], 2.0, rtol=TONE_RTOL)
    assert sg.scaling == "linear"


def test_time_axis_matches_legacy_segment_centres() -> None:
    # Independent check of the centred-slice convention (physics.md section 6): the unpadded ShortTimeFFT
    # slices are exactly the legacy function's segments, whose times are the segment centres.
    x = np.random.default_rng(0).standard_normal(N)
    sg = spectrogram(x, FS, nperseg=256, hop=64)
    _, t_legacy, _ = legacy_spectrogram(x, FS, nperseg=256, noverlap=192)
    np.testing.assert_allclose(sg.time, t_legacy, rtol=0, atol=1e-12)


def test_burst_appears_at_its_time() -> None:
    x = np.zeros(N)
    burst = slice(2000, 2256)  # centre at sample 2128 -> 2.128 s
    x[burst] = np.cos(2 * np.pi * 125.0 * T[burst])
    sg = spectrogram(x, FS, nperseg=256, hop=16, window="rectangular")
    k = int(np.argmin(np.abs(sg.frequency - 125.0)))
    assert sg.time[int(np.argmax(sg.magnitude[k]))] == pytest.approx(2.128, abs=0.5 / FS)


def test_decibel_scaling() -> None:
    x = 2.0 * np.cos(2 * np.pi * 125.0 * T)
    lin = spectrogram(x, FS)
    db = spectrogram(x, FS, db_reference=1e-3)
    k = int(np.argmin(np.abs(lin.frequency - 125.0)))
    np.testing.assert_allclose(db.magnitude[k], 20 * np.log10(2.0 / 1e-3), rtol=1e-9)
    assert db.scaling == "db" and np.all(np.isfinite(db.magnitude))


def test_order_lines_follow_the_speed() -> None:
    speed = 2 * np.pi * (10.0 + 4.0 * T)  # [rad/s], 10 -> 30 Hz
    phi = 2 * np.pi * (10.0 * T + 2.0 * T**2)
    x = np.cos(phi) + 0.5 * np.cos(2 * phi)
    sg = spectrogram(x, FS, nperseg=512, hop=128, speed=speed)
    np.testing.assert_allclose(sg.order_lines[0], 10.0 + 4.0 * sg.time, rtol=1e-12)
    np.testing.assert_allclose(sg.order_lines, np.outer([1, 2, 3], sg.order_lines[0]), rtol=1e-12)
    # per slice, the strongest bin between 1.5X and 2.5X lies on the 2X line to within one bin (1.95 Hz;
    # the 2X sweeps 8 Hz/s * 0.512 s = 4 Hz over a window, symmetric about the centre, so no bias)
    for j in range(sg.time.size):
        f1 = sg.order_lines[0, j]
        band = (sg.frequency > 1.5 * f1) & (sg.frequency < 2.5 * f1)
        peak = sg.frequency[band][np.argmax(sg.magnitude[band, j])]
        assert abs(peak - sg.order_lines[1, j]) <= FS / 512


def test_spectrogram_without_speed_has_no_order_lines() -> None:
    sg = spectrogram(np.ones(N), FS)
    assert sg.order_lines.shape == (0, sg.time.size) and sg.orders.size == 0


def test_waterfall_spectra_at_speeds() -> None:
    fs = 2000.0
    t = np.arange(20000) / fs
    f_rot = 5.0 + 2.0 * t  # [Hz], 5 -> 25 Hz over 10 s
    phi = 2 * np.pi * (5.0 * t + t**2)
    x = 1e-3 * np.cos(phi) + 4e-4 * np.cos(3 * phi)
    targets = 2 * np.pi * np.array([8.0, 12.0, 20.0])
    wf = waterfall(x, fs, 2 * np.pi * f_rot, speeds=targets, nperseg=4096)
    np.testing.assert_allclose(wf.speed, targets, rtol=0.01)
    for i, w in enumerate(wf.speed):
        f1 = w / (2 * np.pi)
        near = np.abs(wf.frequency - f1) < 3.0
        # in 2 s of block the 1X sweeps 4 Hz (8 bins): the smeared line keeps only part of its amplitude,
        # but it is the largest line and sits at 1X
        assert wf.frequency[near][np.argmax(wf.amplitude[i][near])] == pytest.approx(f1, abs=2.5)
    assert wf.order.shape == wf.amplitude.shape


def test_waterfall_default_speeds_and_steady_tone() -> None:
    x = 0.3 * np.cos(2 * np.pi * 125.0 * T)
    wf = waterfall(x, FS, np.linspace(100.0, 200.0, N), n_spectra=5, nperseg=1000)
    assert wf.amplitude.shape == (5, 501)
    np.testing.assert_allclose(wf.amplitude[:, 125], 0.3, rtol=TONE_RTOL)
    np.testing.assert_allclose(wf.speed, np.linspace(100.0, 200.0, 5), atol=15.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"nperseg": 1}, "nperseg"),
        ({"nperseg": 256, "hop": 300}, "hop"),
        ({"db_reference": 0.0}, "db_reference"),
        ({"speed": np.ones(10)}, "speed"),
    ],
)
def test_invalid_spectrogram_inputs(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        spectrogram(np.ones(N), FS, **kwargs)
