"""Unit tests of rotorlab.signal.order_tracking at constant speed, where the answers are exact."""

import numpy as np
import pytest

from rotorlab.signal.order_tracking import filter_orbit, order_track, resample_to_angle

FS = 5000.0  # [Hz]
T = np.arange(10000) / FS
OMEGA = 2 * np.pi * 25.0  # [rad/s]
PHI = OMEGA * T + 0.2  # shaft angle [rad]
# Cubic-spline resampling of a 75 Hz (3X) component sampled at 5 kHz: error ~ (w h)^4 / 384 relative with
# w h = 2 pi 75 / 5000 = 0.094, i.e. 2e-7; 1e-5 leaves margin for the end effects of the spline.
RESAMPLE_RTOL = 1e-5


def _signal() -> np.ndarray:
    return 1e-4 * np.cos(PHI + 0.5) + 3e-5 * np.cos(2 * PHI - 1.2) + 1e-5 * np.cos(3 * PHI + 2.0) + 2e-5


@pytest.mark.parametrize("window", [None, "rectangular", "hann"])
def test_constant_speed_orders_are_exact(window: str | None) -> None:
    ot = order_track(_signal(), FS, PHI, orders=(0, 1, 2, 3), window=window)
    amp, ph = ot.amplitude, ot.phase
    np.testing.assert_allclose(amp[:, 0], 2e-5, rtol=RESAMPLE_RTOL * 5)
    np.testing.assert_allclose(amp[:, 1], 1e-4, rtol=RESAMPLE_RTOL)
    np.testing.assert_allclose(amp[:, 2], 3e-5, rtol=RESAMPLE_RTOL)
    np.testing.assert_allclose(amp[:, 3], 1e-5, rtol=RESAMPLE_RTOL * 5)
    np.testing.assert_allclose(ph[:, 1], 0.5, atol=RESAMPLE_RTOL)
    np.testing.assert_allclose(ph[:, 2], -1.2, atol=RESAMPLE_RTOL)
    np.testing.assert_allclose(ot.speed, OMEGA, rtol=1e-9)
    assert ot.method == ("lsq" if window is None else f"dft-{window}")


def test_phase_is_referenced_to_the_shaft_angle() -> None:
    # the same response read with the keyphasor moved by d: the 1X phase moves by -d, the 2X by -2d
    d = 0.3
    base = order_track(_signal(), FS, PHI)
    moved = order_track(_signal(), FS, PHI + d)
    np.testing.assert_allclose(np.angle(moved.phasor[:, 0] / base.phasor[:, 0]), -d, atol=1e-6)
    np.testing.assert_allclose(np.angle(moved.phasor[:, 1] / base.phasor[:, 1]), -2 * d, atol=1e-6)


def test_block_geometry() -> None:
    ot = order_track(_signal(), FS, PHI, revolutions_per_block=4, step_revolutions=1)
    np.testing.assert_allclose(np.diff(ot.angle), 2 * np.pi, rtol=1e-12)
    np.testing.assert_allclose(np.diff(ot.time), 1 / 25.0, rtol=1e-6)
    assert ot.phase_unwrapped.shape == ot.phasor.shape


def test_resample_to_angle_grid() -> None:
    ad = resample_to_angle(np.sin(PHI), FS, PHI, samples_per_revolution=32)
    np.testing.assert_allclose(np.diff(ad.angle), 2 * np.pi / 32, rtol=1e-12)
    np.testing.assert_allclose(ad.values[0], np.sin(ad.angle), atol=1e-5)
    np.testing.assert_allclose(ad.time, (ad.angle - 0.2) / OMEGA, atol=1e-12)


def test_filter_orbit_keeps_one_order() -> None:
    x1 = 1e-4 * np.cos(PHI + 0.5)
    y1 = 1e-4 * np.sin(PHI + 0.5)  # forward 1X circle
    x = x1 + 3e-5 * np.cos(2 * PHI) + 5e-6
    y = y1 - 2e-5 * np.sin(3 * PHI)
    fo = filter_orbit(x, y, FS, PHI, order=1)
    np.testing.assert_allclose(fo.x, 1e-4 * np.cos(fo.angle + 0.5), atol=1e-4 * RESAMPLE_RTOL)
    np.testing.assert_allclose(fo.y, 1e-4 * np.sin(fo.angle + 0.5), atol=1e-4 * RESAMPLE_RTOL)
    np.testing.assert_allclose(np.abs(fo.phasor_x), 1e-4, rtol=RESAMPLE_RTOL)
    fo2 = filter_orbit(x, y, FS, PHI, order=2)
    np.testing.assert_allclose(fo2.x, 3e-5 * np.cos(2 * fo2.angle), atol=1e-4 * RESAMPLE_RTOL)
    np.testing.assert_allclose(fo2.y, 0.0, atol=1e-4 * RESAMPLE_RTOL)
    fo0 = filter_orbit(x, y, FS, PHI, order=0)
    np.testing.assert_allclose(fo0.x, 5e-6, atol=1e-4 * RESAMPLE_RTOL)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"orders": (40.0,)}, "orders"),
        ({"orders": (-1.0,)}, "orders"),
        ({"revolutions_per_block": 0}, "revolutions_per_block"),
        ({"samples_per_revolution": 2}, "samples_per_revolution"),
        ({"revolutions_per_block": 10000}, "fewer than"),
        ({"window": "kaiser"}, "window"),
    ],
)
def test_invalid_order_track_inputs(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        order_track(_signal(), FS, PHI, **kwargs)


def test_angle_must_increase() -> None:
    with pytest.raises(ValueError, match="increase strictly"):
        order_track(_signal(), FS, -PHI)
