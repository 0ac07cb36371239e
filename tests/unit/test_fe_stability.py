"""Unit tests of run_stability_map inputs and result layout (physics in tests/validation/test_fe_floquet.py)."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from rotorlab.analyses.stability import _ordered_product, run_stability_map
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


def test_ordered_product_respects_time_order() -> None:
    rng = np.random.default_rng(3)
    mats = rng.normal(size=(2, 7, 3, 3))
    expected = np.stack([np.linalg.multi_dot(list(m[::-1])) for m in mats])
    np.testing.assert_allclose(_ordered_product(mats), expected, rtol=1e-12, atol=1e-12)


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
