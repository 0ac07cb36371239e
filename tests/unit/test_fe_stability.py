"""Unit tests of run_stability_map inputs and result layout (physics in tests/validation/test_fe_floquet.py)."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

from rotorlab.analyses._expm import monodromy_stack
from rotorlab.analyses.stability import run_stability_map
from rotorlab.io import load_rotor

PRESET = Path(__file__).resolve().parents[2] / "assets" / "presets" / "paper001_fe_rotor.toml"


def _cracked() -> object:
    data = tomllib.loads(PRESET.read_text(encoding="utf-8"))
    return load_rotor(data | {"crack": {"position": 0.6, "depth_ratio": 0.2, "model": "gasch"}})


def test_map_shape_and_growth_rate_sign() -> None:
    speeds, depths = np.linspace(50.0, 400.0, 5), np.array([0.1, 0.3, 0.45])
    res = run_stability_map(_cracked(), speeds, depths)  # type: ignore[arg-type]
    assert res.spectral_radius.shape == res.growth_rate.shape == res.unstable.shape == (3, 5)
    np.testing.assert_array_equal(res.growth_rate > 0.0, res.spectral_radius > 1.0)
    np.testing.assert_allclose(res.growth_rate, np.log(res.spectral_radius) * speeds / (2 * np.pi))
    assert res.model == "gasch"


def test_the_monodromy_is_the_time_ordered_product_of_the_step_exponentials() -> None:
    # Reference: scipy's expm of each step matrix, multiplied E_{N-1} ... E_0 in Python (a reversed order, or a
    # step matrix with the damping's sign or the step's length wrong, fails it).
    rng = np.random.default_rng(3)
    n, steps = 3, 7
    stiffness = rng.normal(size=(steps, n, n)) * 50.0 + 400.0 * np.eye(n)
    damping, gyroscopic = 0.5 * np.eye(n) + 0.1 * rng.normal(size=(n, n)), rng.normal(size=(n, n))
    speeds = np.array([3.0, 40.0])
    got = monodromy_stack(stiffness, damping, gyroscopic, speeds)
    for speed, phi in zip(speeds, got, strict=True):
        h = 2 * np.pi / (speed * steps)
        want = np.eye(2 * n)
        for k in range(steps):
            a = np.block([[np.zeros((n, n)), np.eye(n)], [-stiffness[k], -(damping + speed * gyroscopic)]])
            want = scipy.linalg.expm(a * h) @ want
        # the product's condition is ~|Phi| |Phi^-1| (growth and decay over a revolution): 1e-11 of its size
        np.testing.assert_allclose(phi, want, rtol=0, atol=1e-11 * np.abs(want).max())
    bad = stiffness.copy()
    bad[2, 0, 0] = np.nan
    with np.errstate(invalid="ignore"):
        assert np.isnan(monodromy_stack(bad, damping, gyroscopic, speeds)).any()


@pytest.mark.parametrize(
    ("speeds", "depths", "kwargs", "match"),
    [
        ([0.0, 10.0], [0.1], {}, "speeds"),
        ([10.0], [], {}, "depth_ratios"),
        ([10.0], [0.1], {"steps": 2}, "steps"),
    ],
)
def test_bad_inputs(speeds: list[float], depths: list[float], kwargs: dict[str, int], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        run_stability_map(_cracked(), speeds, depths, **kwargs)  # type: ignore[arg-type]


def test_needs_a_crack() -> None:
    with pytest.raises(ValueError, match="crack"):
        run_stability_map(load_rotor(PRESET), [10.0], [0.1])
