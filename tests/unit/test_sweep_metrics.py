"""rotorlab.metrics on results with known answers: synthetic transient records and hand-built Campbell data."""

from __future__ import annotations

import numpy as np
import pytest

from rotorlab.analyses.campbell import CampbellResult
from rotorlab.analyses.campbell import CriticalSpeed as Crossing
from rotorlab.analyses.modal import ModalResult
from rotorlab.analyses.transient import TransientResult
from rotorlab.metrics import (
    CriticalSpeed,
    FinalSpeed,
    IFOscillationIndex,
    MinDampingRatio,
    NaturalFrequency,
    OrderAmplitude,
    Passed,
    PeakAmplitude,
    PeakSpeed,
    Stable,
    metric_from_string,
)

FS = 1000.0  # [Hz]
T = np.arange(5000) / FS
NODE = 6
# order tracking fits orders 1-3 by least squares on 2-revolution blocks: a record made only of those orders
# is recovered up to the error of the angle-domain resampling (interpolation at 64 samples/rev), observed
# 4e-9, 4e-6 and 2e-5 for orders 1, 2, 3 (it grows with the order); 1e-4 leaves a factor 5
ORDER_RTOL = 1e-4


def _transient(x: np.ndarray, y: np.ndarray, angle: np.ndarray, speed: np.ndarray) -> TransientResult:
    cols = np.stack([np.zeros_like(x), x], axis=1)  # nodes 0 and NODE
    ycols = np.stack([np.zeros_like(y), y], axis=1)
    zero = np.zeros_like(cols)
    return TransientResult(
        t=T, angle=angle, speed=speed, nodes=np.array([0, NODE]), node_positions=np.array([0.0, 0.6]),
        x=cols, y=ycols, z=zero, rx=zero, ry=zero, time_step=1.0 / FS, n_steps=T.size, n_iterations=0,
        n_factorizations=0, status=0, message="",
    )  # fmt: skip


def test_peak_amplitude_and_speed_of_a_run_up_record() -> None:
    """Whirl radius r(t) = R sin(pi t / 5)^8 about a static sag x0: peak R at t = 2.5 s, speed 10 t there."""
    radius, sag = 2e-4, 1e-3
    speed = 10.0 * T
    angle = 5.0 * T**2
    r = radius * np.sin(np.pi * T / 5.0) ** 8
    res = _transient(sag + r * np.cos(angle), r * np.sin(angle), angle, speed)
    assert PeakAmplitude(node=NODE)(res) == pytest.approx(radius, rel=1e-12)
    assert PeakSpeed(node=NODE)(res) == pytest.approx(25.0, rel=1e-12)
    assert PeakAmplitude()(res) == PeakAmplitude(node=NODE)(res)  # node 0 is still: the largest is NODE
    assert FinalSpeed()(res) == speed[-1]
    assert Passed(speed=40.0)(res) == 1.0 and Passed(speed=60.0)(res) == 0.0
    with pytest.raises(ValueError, match="not among the transient outputs"):
        PeakAmplitude(node=3)(res)


@pytest.mark.parametrize("order", [1, 2, 3])
def test_order_amplitude_of_a_three_order_record(order: int) -> None:
    amps = {1: 3e-5, 2: 1e-5, 3: 4e-6}
    speed = np.full_like(T, 120.0)
    angle = 120.0 * T
    x = sum(a * np.cos(k * angle + 0.3 * k) for k, a in amps.items())
    res = _transient(x, np.zeros_like(x), angle, speed)
    assert OrderAmplitude(order=order, node=NODE, speed=120.0)(res) == pytest.approx(amps[order], rel=ORDER_RTOL)
    with pytest.raises(ValueError, match="no block near"):
        OrderAmplitude(order=order, node=NODE, speed=300.0)(res)


def test_if_oscillation_index_of_a_frequency_modulated_record() -> None:
    """IF = 50 + a cos(2 pi fm t) [Hz] with the modulation once per revolution (speed 2 pi fm): index 2a."""
    a, fm = 5.0, 1.0
    x = np.cos(2 * np.pi * 50.0 * T + (a / fm) * np.sin(2 * np.pi * fm * T))
    speed = np.full_like(T, 2 * np.pi * fm)
    res = _transient(x, np.zeros_like(x), speed * T, speed)
    from rotorlab.signal.synchrosqueeze import synchrosqueeze

    f = synchrosqueeze(x, FS).frequency
    spacing = np.diff(f)[np.searchsorted(f, [50 - a, 50 + a]) - 1]
    # the ridge is quantised to the CWT's log grid: each extreme errs by <= half its local spacing
    # (the same bound as tests/unit/test_signal_synchrosqueeze.py)
    assert abs(IFOscillationIndex(node=NODE)(res) - 2 * a) <= 0.5 * spacing.sum()


def _campbell() -> CampbellResult:
    crossings = (
        Crossing(speed=90.0, frequency=90.0, harmonic=1, mode=0, whirl=-1, kind="lateral"),
        Crossing(speed=100.0, frequency=100.0, harmonic=1, mode=1, whirl=1, kind="lateral"),
        Crossing(speed=50.0, frequency=100.0, harmonic=2, mode=1, whirl=1, kind="lateral"),
        Crossing(speed=400.0, frequency=400.0, harmonic=1, mode=3, whirl=1, kind="lateral"),
    )
    z = np.array([[0.01, 0.02], [0.005, -0.001]])
    return CampbellResult(
        speeds=np.array([0.0, 500.0]), frequencies=np.array([[95.0, 97.0], [80.0, 120.0]]), damping_ratios=z,
        log_decrements=z, whirl=np.zeros((2, 2), dtype=np.int64), kinds=("lateral", "lateral"),
        harmonics=(1, 2), critical_speeds=crossings, unstable=z < 0,
    )  # fmt: skip


@pytest.mark.parametrize(
    ("metric", "expected"),
    [
        (CriticalSpeed(), 100.0),
        (CriticalSpeed(index=1), 400.0),
        (CriticalSpeed(whirl=-1), 90.0),
        (CriticalSpeed(whirl=0), 90.0),
        (CriticalSpeed(harmonic=2), 50.0),
        (NaturalFrequency(mode=1), 97.0),
        (MinDampingRatio(), -0.001),
        (Stable(), 0.0),
    ],
    ids=lambda v: repr(v) if not isinstance(v, float) else str(v),
)
def test_campbell_metrics_select_the_right_crossing(metric: object, expected: float) -> None:
    assert metric(_campbell()) == expected  # type: ignore[operator]


def test_missing_crossing_is_nan() -> None:
    assert np.isnan(CriticalSpeed(index=5)(_campbell()))


def test_metric_on_the_wrong_result_is_a_type_error() -> None:
    modal = ModalResult.__new__(ModalResult)
    with pytest.raises(TypeError, match="CriticalSpeed does not apply to ModalResult"):
        CriticalSpeed()(modal)


def test_metric_from_string() -> None:
    assert metric_from_string("peak_amplitude:node=6") == PeakAmplitude(node=6)
    assert metric_from_string("critical_speed:index=1,whirl=-1") == CriticalSpeed(index=1, whirl=-1)
    assert metric_from_string("order_amplitude:order=2,node=6,speed=100.5").name == "amplitude_2x"
    with pytest.raises(ValueError, match="unknown metric 'peak'"):
        metric_from_string("peak")
    with pytest.raises(ValueError, match="key=value"):
        metric_from_string("peak_amplitude:6")
    with pytest.raises(ValueError, match="peak_amplitude"):
        metric_from_string("peak_amplitude:nod=6")
