"""Behaviour of the cracked Cardan twin-rotor in a viscous fluid asserted from paper 002.

Source: paper 002 of this project, "Cardan shaft with a breathing crack in a viscous fluid (twin-rotor,
Hooke's joint)", sections 4.3 and 5: (i) the hydrodynamic forces attenuate the drive-shaft vibration
amplitude, and more viscosity means less vibration; (ii) the breathing crack adds the 2X and 3X harmonics;
(iii) the Hooke's joint under misalignment adds a 2X torsional fluctuation; (iv) section 4.1, the mean range of
the oscillating instantaneous frequency grows with the crack (asserted with the joint aligned). The paper gives
no numbers that survived extraction (its figures are lost), so these are qualitative claims, each asserted with a ratio
against the same model with the one cause removed. Model numbers: assets/presets/paper002_cardan.toml (crack:
the weight-dominated breathing of rotorlab.cracks.models as a 4-harmonic truncated Fourier series, a/D = 0.3).
Spectra: plain numpy FFT with a Hann window over the settled part (t >= 2 s) of a 4 s RK4 (1 ms) run.
"""

from __future__ import annotations

import dataclasses
from functools import cache
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest

from rotorlab.analyses.cardan import CardanResult, cardan_if_index, run_cardan
from rotorlab.elements.fluid import FluidProperties
from rotorlab.models.cardan import CardanRotor, load_cardan_preset, make_cardan_crack

pytestmark = pytest.mark.validation

PRESET = Path(__file__).resolve().parents[2] / "assets" / "presets" / "paper002_cardan.toml"
DURATION = 4.0  # [s]; lateral transients decay as exp(-zeta omega_n t) = exp(-2.7 t): < 0.5 % after 2 s
SETTLED = 2.0  # [s]
# The Hann window leaks about 1e-4 of a line into bins two away; "adds a harmonic" is asserted as a growth of
# at least 20x, far above leakage and numerical noise (the uncracked/aligned harmonics sit at round-off).
ADDS_HARMONIC = 20.0
# Fluid attenuation: the chosen oil adds 31 % lateral damping and 3 % mass; the 1X amplitude drops by ~10 %.
# Asserting at least 5 % keeps the claim while allowing for a different time step or platform.
FLUID_ATTENUATION = 0.95


def rotor(*, fluid: bool, crack: bool, misalignment: float | None = None) -> CardanRotor:
    out = load_cardan_preset(PRESET, with_fluid=fluid, with_crack=crack)
    return out if misalignment is None else dataclasses.replace(out, misalignment=misalignment)


@cache
def response(fluid: bool, crack: bool, misalignment: float | None = None) -> CardanResult:
    result = run_cardan(rotor(fluid=fluid, crack=crack, misalignment=misalignment), duration=DURATION)
    assert result.success
    return result


def order_amplitude(result: CardanResult, signal: npt.NDArray[np.float64], order: int) -> float:
    """One-sided amplitude of the ``order``-th shaft harmonic over the settled window (Hann)."""
    keep = result.t >= SETTLED
    x = signal[keep] - np.mean(signal[keep])
    window = np.hanning(x.size)
    spectrum = np.abs(np.fft.rfft(x * window)) * 2.0 / window.sum()
    freqs = np.fft.rfftfreq(x.size, result.t[1] - result.t[0])
    shaft_hz = np.mean(result.drive_speed[keep]) / (2.0 * np.pi)
    return float(spectrum[np.argmin(np.abs(freqs - order * shaft_hz))])


def lateral_amplitude(result: CardanResult) -> float:
    return max(order_amplitude(result, result.x1, 1), order_amplitude(result, result.y1, 1))


@pytest.mark.parametrize("crack", [False, True], ids=["uncracked", "cracked"])
def test_fluid_lowers_drive_shaft_amplitude(crack: bool) -> None:
    wet, dry = response(True, crack), response(False, crack)
    assert wet.laminar  # the Stokes forces are only valid below Re = 2000
    assert lateral_amplitude(wet) < FLUID_ATTENUATION * lateral_amplitude(dry)
    keep = wet.t >= SETTLED
    assert np.ptp(wet.y1[keep]) < np.ptp(dry.y1[keep])  # peak-to-peak orbit as well


def test_more_viscosity_means_less_vibration() -> None:
    base = rotor(fluid=True, crack=True)
    assert base.fluid is not None
    amplitudes = []
    for viscosity in (0.25, 0.5, 1.0):
        fluid = FluidProperties(density=base.fluid.density, viscosity=viscosity, outer_radius=base.fluid.outer_radius)
        result = run_cardan(dataclasses.replace(base, fluid=fluid), duration=DURATION)
        assert result.laminar
        amplitudes.append(lateral_amplitude(result))
    assert amplitudes[0] > amplitudes[1] > amplitudes[2]


@pytest.mark.parametrize("order", [2, 3], ids=["2X", "3X"])
@pytest.mark.parametrize("fluid", [False, True], ids=["air", "fluid"])
def test_crack_adds_2x_and_3x(order: int, fluid: bool) -> None:
    # Aligned shafts: the joint's own 2X (secondary moments) would otherwise mask the crack's 2X.
    cracked, intact = response(fluid, True, 0.0), response(fluid, False, 0.0)
    for name in ("x1", "y1"):
        assert order_amplitude(cracked, getattr(cracked, name), order) > ADDS_HARMONIC * order_amplitude(
            intact, getattr(intact, name), order
        ), name


# With the joint misaligned the intact rotor already has a physical 3X (1X unbalance times the joint's 2X);
# the crack must still raise it tenfold (observed: 18x with the weight-dominated crack at a/D = 0.3).
ADDS_OVER_JOINT = 10.0


def test_crack_3x_visible_with_misaligned_joint() -> None:
    cracked, intact = response(False, True), response(False, False)
    assert order_amplitude(cracked, cracked.x1, 3) > ADDS_OVER_JOINT * order_amplitude(intact, intact.x1, 3)


@pytest.mark.parametrize("signal", ["torsion_drive", "torsion_driven"])
def test_misalignment_adds_2x_torsional_fluctuation(signal: str) -> None:
    misaligned, aligned = response(False, False), response(False, False, 0.0)
    amp_mis = order_amplitude(misaligned, getattr(misaligned, signal), 2)
    amp_al = order_amplitude(aligned, getattr(aligned, signal), 2)
    assert amp_mis > ADDS_HARMONIC * amp_al
    # and it is the dominant torsional harmonic of the misaligned shaft (above 1X and 3X)
    for order in (1, 3):
        assert amp_mis > order_amplitude(misaligned, getattr(misaligned, signal), order)


# (iv) Section 4.1: the mean range of the oscillating instantaneous frequency indicates the crack ("the
# periodically oscillated feature of the IF taken as an index ... to extract the crack's symptoms"). With the
# joint aligned only the crack makes 2X/3X, so the index must grow with depth; the healthy rotor's index is the
# leakage of a nearly pure 1X (measured 0.03-0.06 Hz) and a/D = 0.1 already doubles it (measured 0.17-0.19 Hz).
INDEX_DEPTHS = (0.1, 0.3, 0.5)
#: Least growth of the index from one depth to the next and from healthy to a/D = 0.1 [-] (measured >= 1.1).
INDEX_STEP_GROWTH = 1.05
#: Least index at a/D = 0.5 against the healthy rotor [-] (measured 30-50x).
INDEX_DEEP_GROWTH = 10.0


def if_index(depth: float | None, signal: str) -> float:
    base = load_cardan_preset(PRESET, with_fluid=True, with_crack=False)
    crack = None
    if depth is not None:
        d = base.drive
        crack = make_cardan_crack(
            "weight_dominated",
            depth_ratio=depth,
            radius=d.radius,
            span=d.length,
            youngs_modulus=d.youngs_modulus,
            poisson_ratio=d.poisson_ratio,
            n_harmonics=4,
        )
    model = dataclasses.replace(base, misalignment=0.0, crack=crack)
    result = run_cardan(model, duration=2.0)
    steady = result.t >= 1.0
    shaft = float(np.mean(result.drive_speed[steady])) / (2.0 * np.pi)
    return cardan_if_index(result.t[steady], getattr(result, signal)[steady], shaft).mean_range


@pytest.mark.parametrize("signal", ["x1", "y1"])
def test_deeper_crack_raises_the_if_oscillation_index(signal: str) -> None:
    healthy = if_index(None, signal)
    indices = [if_index(depth, signal) for depth in INDEX_DEPTHS]
    ladder = [healthy, *indices]
    assert all(b > INDEX_STEP_GROWTH * a for a, b in zip(ladder, ladder[1:], strict=False)), ladder
    assert indices[-1] > INDEX_DEEP_GROWTH * healthy
