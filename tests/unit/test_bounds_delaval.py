"""Bounds of the de Laval model and its analyses (issue 9): absurd finite inputs are refused by name."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotorlab.analyses.delaval import (
    longitudinal_frequency,
    run_delaval_eigen,
    run_delaval_forced,
    run_delaval_time,
    steady_state,
)
from rotorlab.models.delaval import MAX_SPEED_FACTOR, DeLavalRotor

PAPER = DeLavalRotor(crack_depth=0.5, damping_ratio=0.01, eccentricities=(1e-3, 1e-3), gravity=True)


def test_speed_limit_is_the_stated_multiple_of_the_axial_frequency() -> None:
    # independent: EA/L of the uncracked shaft, the axial stiffness the paper prints (6.47e7 N/m)
    rotor = DeLavalRotor()
    axial = math.sqrt(rotor.youngs_modulus * math.pi * rotor.radius**2 / rotor.length / rotor.mass)
    assert rotor.speed_limit == pytest.approx(MAX_SPEED_FACTOR * axial, rel=1e-12)  # same formula, round-off
    assert PAPER.speed_limit == pytest.approx(MAX_SPEED_FACTOR * longitudinal_frequency(PAPER), rel=1e-12)
    assert PAPER.speed_limit > 50.0 * 5236.0  # far above the app's sweep (50 000 rpm)


@pytest.mark.parametrize("factor", [1.0001, 10.0, 1e6])
def test_speeds_above_the_limit_are_refused_by_every_analysis(factor: float) -> None:
    speed = factor * PAPER.speed_limit
    with pytest.raises(ValueError, match=r"speed must be .*\[rad/s\]"):
        run_delaval_time(PAPER, speed, 0.01, n_samples=3)
    with pytest.raises(ValueError, match=r"speed must be"):
        steady_state(PAPER, speed)
    for run in (run_delaval_eigen, run_delaval_forced):
        with pytest.raises(ValueError, match=r"speeds must be .*\[rad/s\]"):
            run(PAPER, [0.0, speed])


def test_results_at_the_speed_limit_are_finite() -> None:
    """The bound is not too generous: at it, every analysis still returns finite numbers."""
    w = PAPER.speed_limit
    time = run_delaval_time(PAPER, w, 0.05, n_samples=2001)
    assert all(np.isfinite(a).all() for a in (time.x, time.y, time.z))
    eigen = run_delaval_eigen(PAPER, [0.0, 0.5 * w, w])
    assert np.isfinite(eigen.rotating).all()
    forced = run_delaval_forced(PAPER, [0.0, 0.5 * w, w])
    assert np.isfinite(forced.unbalance).all() and np.isfinite(forced.gravity).all()
    # far above every resonance the disc whirls about its mass centre: |unbalance| -> eps (Jeffcott, 1X)
    assert forced.unbalance[-1, 0] == pytest.approx(1e-3, rel=1e-3)  # next term (w_n / w)^2 ~ 1e-4 / 100^2


@pytest.mark.parametrize("eccentricities", [(0.0, 1.5e237), (1.0001, 0.0), (0.0, -2.0)])
def test_eccentricity_beyond_the_span_is_refused(eccentricities: tuple[float, float]) -> None:
    with pytest.raises(ValueError, match=r"eccentricities .*length.*\[m\]"):
        DeLavalRotor(eccentricities=eccentricities)


def test_eccentricity_of_the_span_itself_is_accepted() -> None:
    assert DeLavalRotor(eccentricities=(-1.0, 1.0)).eccentricities == (-1.0, 1.0)


@pytest.mark.parametrize("sizes", [{"length": 1e120}, {"radius": 1e-90}, {"youngs_modulus": 1e-320}, {"mass": 1e-320}])
def test_sizes_that_overflow_the_stiffness_are_refused(sizes: dict[str, float]) -> None:
    with pytest.raises(ValueError, match=r"not finite"):
        DeLavalRotor(**sizes)
