"""The drive-shaft crack of the Cardan model: tables built from the crack models of rotorlab.cracks.models.

Independent references: the strip-method open-crack losses (rotorlab.models._cardan_crack.open_crack_losses,
the load-to-crack mapping of paper 000) and the limiting states of each breathing law.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from rotorlab.analyses.cardan import run_cardan
from rotorlab.models._cardan_crack import (
    MODEL_TABLE_SIZE,
    CardanCrack,
    make_cardan_crack,
    open_crack_losses,
)
from rotorlab.models.cardan import load_cardan_preset

PRESET = Path(__file__).resolve().parents[2] / "assets" / "presets" / "paper002_cardan.toml"

GEOMETRY = {"depth_ratio": 0.3, "radius": 0.0146, "span": 1.0, "youngs_modulus": 2.1e11, "poisson_ratio": 0.3}
MODELS = ["open", "mayes", "gasch", "weight_dominated", "response_dependent"]
# The flexibility element condensed to the disc reproduces the strip-method loss up to the crack's shear
# compliance (c22, neglected by the pure-bending mapping; zero under the pure end moment used) and round-off:
# observed 1e-14 relative.
OPEN_LOSS_RTOL = 1e-6
# The area-moment element has the equivalent length of the strip crack for the xi direction by construction.
EQUIVALENT_LENGTH_RTOL = 1e-6
CLOSED_ATOL = 1e-6  # [N/m] closed crack: intact element to round-off (k0 = 3.6e5 N/m)


@pytest.fixture(scope="module")
def tables() -> dict[str, CardanCrack]:
    return {name: make_cardan_crack(name, **GEOMETRY) for name in MODELS}


def strip_losses() -> tuple[float, float]:
    g = GEOMETRY
    return open_crack_losses(
        depth_ratio=g["depth_ratio"],
        radius=g["radius"],
        length=g["span"],
        youngs_modulus=g["youngs_modulus"],
        poisson_ratio=g["poisson_ratio"],
    )


@pytest.mark.parametrize("name", MODELS)
def test_fully_open_state_matches_strip_method(tables: dict[str, CardanCrack], name: str) -> None:
    loss_xi, loss_eta = strip_losses()
    table = tables[name].table
    assert table.shape == (3, MODEL_TABLE_SIZE)
    rtol = EQUIVALENT_LENGTH_RTOL if name == "weight_dominated" else OPEN_LOSS_RTOL
    assert table[0, 0] == pytest.approx(loss_xi, rel=rtol)
    if name != "weight_dominated":  # the reduced section is not the strip crack across the edge direction
        assert table[1, 0] == pytest.approx(loss_eta, rel=OPEN_LOSS_RTOL)
    assert abs(table[2, 0]) < CLOSED_ATOL


@pytest.mark.parametrize("name", ["mayes", "gasch", "weight_dominated", "response_dependent"])
def test_breathing_models_close_when_the_crack_is_on_the_compressed_side(
    tables: dict[str, CardanCrack], name: str
) -> None:
    table = tables[name].table
    closed = table[:, MODEL_TABLE_SIZE // 2]  # alpha = pi: crack at the top, in compression under sag
    assert np.all(np.abs(closed) < CLOSED_ATOL)
    assert np.all(table[0] <= table[0, 0] * (1 + OPEN_LOSS_RTOL))  # never more open than fully open


def test_open_crack_does_not_breathe(tables: dict[str, CardanCrack]) -> None:
    table = tables["open"].table
    assert np.ptp(table[0]) < OPEN_LOSS_RTOL * table[0, 0]


def test_response_dependent_flags(tables: dict[str, CardanCrack]) -> None:
    assert {n for n, t in tables.items() if t.response_dependent} == {"gasch", "response_dependent"}


def test_truncated_fourier_series_approximates_the_exact_section(tables: dict[str, CardanCrack]) -> None:
    series = make_cardan_crack("weight_dominated", n_harmonics=4, **GEOMETRY).table
    exact = tables["weight_dominated"].table
    rms = np.sqrt(np.mean((series - exact) ** 2))
    # physics reference 1c: harmonics beyond the 4th carry ~1 % of the loss (observed rms 0.9 % at a/D = 0.3)
    assert 0.0 < rms < 0.03 * exact[0, 0]


def test_table_validation() -> None:
    with pytest.raises(ValueError, match="shape"):
        CardanCrack(table=np.zeros((2, 16)))
    with pytest.raises(ValueError, match="finite"):
        CardanCrack(table=np.full((3, 16), math.nan))
    with pytest.raises(ValueError, match="breathing"):
        CardanCrack.from_breathing(lambda a: 2.0 + 0 * a, loss_xi=1.0, loss_eta=1.0)
    with pytest.raises(ValueError, match="unknown crack model|not a valid"):
        make_cardan_crack("hinge", **GEOMETRY)


@pytest.mark.parametrize("name", MODELS)
def test_every_model_runs_in_the_cardan_rotor(tables: dict[str, CardanCrack], name: str) -> None:
    rotor = load_cardan_preset(PRESET, crack=tables[name])
    result = run_cardan(rotor, duration=0.5)
    assert result.success
    assert np.all(np.isfinite(result.states))
    intact = run_cardan(load_cardan_preset(PRESET), duration=0.5)
    # the crack softens the shaft: the mean sag grows (open loss 5.6 % of k0 at Phi = 0)
    assert np.mean(result.x1) > np.mean(intact.x1)
