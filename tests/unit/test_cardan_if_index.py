"""The IF-oscillation index of rotorlab.analyses.cardan against the closed form of two phase-locked tones.

For ``z = e^{i theta} + r e^{2 i theta}`` (theta = 2 pi f t) the phase derivative is
``theta' (1 + (r cos theta + r^2) / (1 + 2 r cos theta + r^2))``, whose range over a revolution is
``f 2 r / (1 - r^2)`` (extremes at cos theta = +-1). A real signal ``cos theta + r cos 2 theta`` has this analytic
signal, so the index of :func:`cardan_if_index` must equal that range.
"""

import numpy as np
import pytest

from rotorlab.analyses.cardan import cardan_if_index

FS = 1000.0  # [Hz], the page's RK4 output rate
SHAFT = 25.0  # [Hz], 1500 rpm
#: Index vs closed form [-]: the ideal band-pass passes 1X and 2X unchanged (the record holds whole
#: revolutions), and the per-revolution extremes are sampled at 1 kHz (40 samples per revolution: a relative
#: error of order (pi/40)^2 / 2 = 3e-3, low side); measured -4e-3 to -8e-3.
CLOSED_FORM_RTOL = 1e-2


@pytest.mark.parametrize("ratio", [0.02, 0.1, 0.3])
def test_index_of_two_locked_tones_is_the_closed_form(ratio: float) -> None:
    t = np.arange(0, 2.0, 1.0 / FS)
    theta = 2 * np.pi * SHAFT * t
    x = np.cos(theta) + ratio * np.cos(2 * theta) + 1e-3 * t  # a drift, which the index detrends
    index = cardan_if_index(t, x, SHAFT)
    expected = SHAFT * 2 * ratio / (1 - ratio**2)
    assert index.mean_range == pytest.approx(expected, rel=CLOSED_FORM_RTOL)
    assert index.oscillation.n_cycles >= 30


def test_a_pure_tone_has_no_index_and_a_deeper_modulation_a_larger_one() -> None:
    t = np.arange(0, 2.0, 1.0 / FS)
    theta = 2 * np.pi * SHAFT * t
    pure = cardan_if_index(t, np.cos(theta), SHAFT).mean_range
    assert pure < 1e-3 * SHAFT
    ranges = [cardan_if_index(t, np.cos(theta) + r * np.cos(3 * theta), SHAFT).mean_range for r in (0.01, 0.05)]
    assert pure < ranges[0] < ranges[1]


def test_bad_inputs_are_rejected() -> None:
    t = np.arange(0, 1.0, 1.0 / FS)
    with pytest.raises(ValueError, match="shaft_frequency"):
        cardan_if_index(t, np.cos(t), 0.0)
    with pytest.raises(ValueError, match="band"):
        cardan_if_index(t, np.cos(t), 200.0)  # 3.5X = 700 Hz above the 500 Hz Nyquist frequency
