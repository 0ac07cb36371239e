"""Speed bound of run_campbell (issue 9): the shaft surface below its bar-wave speed."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from rotorlab.analyses.campbell import material_speed_limit, run_campbell
from rotorlab.io import load_rotor

PRESET = Path(__file__).resolve().parents[2] / "assets" / "presets" / "two_disk_rotor.toml"


@pytest.fixture(scope="module")
def rotor():  # type: ignore[no-untyped-def]
    return load_rotor(PRESET)


def test_limit_is_the_bar_wave_speed_over_the_shaft_radius(rotor) -> None:  # type: ignore[no-untyped-def]
    # preset: steel 2.11e11 Pa, 7810 kg/m^3, 50 mm diameter (numbers read from the TOML file, not the model)
    expected = math.sqrt(2.11e11 / 7810.0) / 0.025
    assert material_speed_limit(rotor) == pytest.approx(expected, rel=1e-12)  # same formula: round-off only


@pytest.mark.parametrize("top", [1.0001, 10.0, 1.34e154 / 2.08e5])
def test_speeds_above_the_limit_are_refused(rotor, top: float) -> None:  # type: ignore[no-untyped-def]
    limit = material_speed_limit(rotor)
    with pytest.raises(ValueError, match=r"speeds must be finite and within .*\[rad/s\]"):
        run_campbell(rotor, np.array([0.0, top * limit]), n_modes=4)
    with pytest.raises(ValueError, match=r"speeds must be finite"):
        run_campbell(rotor, np.array([-top * limit, 0.0]), n_modes=4)


def test_campbell_at_the_limit_is_finite(rotor) -> None:  # type: ignore[no-untyped-def]
    camp = run_campbell(rotor, np.array([0.0, 0.5, 1.0]) * material_speed_limit(rotor), n_modes=4)
    for values in (camp.frequencies, camp.damping_ratios, camp.log_decrements):
        assert np.isfinite(values).all()
