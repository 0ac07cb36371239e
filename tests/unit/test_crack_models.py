"""Breathing-crack models behind the CrackModel protocol (rotorlab.cracks.models)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotorlab.cracks import models as cm
from rotorlab.elements.cracked_shaft import CrackedShaft
from rotorlab.materials import Material

STEEL = Material.from_poisson(density=7850.0, youngs_modulus=2.06e11, poisson_ratio=0.3)
#: Loewner-order and PSD checks: eigenvalues of 12x12 stiffness differences, relative to the largest entry
#: (~1e10), carry round-off of order 1e-16 * cond; 1e-9 leaves a wide margin and still catches any real loss.
EIG_RTOL = 1e-9
#: Linear interpolation of the weight-dominated table (720 intervals): h^2/8 |K''| ~ 1e-5 K.
TABLE_RTOL = 2e-4

SAG = np.zeros(12)
SAG[4], SAG[10] = 1e-3, -1e-3  # ry1 = -ry2 > 0: curvature ry' < 0, deflection towards +X


def _shaft(depth: float, kind: str = "flexibility") -> CrackedShaft:
    return CrackedShaft(length=0.04, radius=0.01, material=STEEL, depth_ratio=depth, kind=kind)


def _model(name: str, depth: float = 0.3) -> cm.CrackModel:
    kind = "area_moment" if name == "weight_dominated" else "flexibility"
    return cm.make_crack_model(name, _shaft(depth, kind))


NAMES = [m.value for m in cm.CrackModelName]


def _k(model: cm.CrackModel, phi: float) -> np.ndarray:
    q = SAG if model.response_dependent else None
    return model.stiffness(phi, q)


def test_registry_and_protocol() -> None:
    assert set(cm.CRACK_MODELS) == set(cm.CrackModelName)
    for name in NAMES:
        model = _model(name)
        assert isinstance(model, cm.CrackModel)
        assert model.name == name
    with pytest.raises(ValueError, match="unknown crack model 'flex'"):
        cm.make_crack_model("flex", _shaft(0.2))


@pytest.mark.parametrize("name", NAMES)
def test_periodic_symmetric_psd(name: str) -> None:
    model = _model(name)
    for phi in (0.3, 2.0, 4.4):
        k = _k(model, phi)
        np.testing.assert_allclose(_k(model, phi + 2 * math.pi), k, rtol=0, atol=1e-12 * np.abs(k).max())
        np.testing.assert_array_equal(k, k.T)
        assert np.linalg.eigvalsh(k).min() >= -EIG_RTOL * np.abs(k).max()


@pytest.mark.parametrize("name", NAMES)
def test_between_open_and_closed(name: str) -> None:
    """K_open(Phi) <= K(Phi) <= K_intact in the Loewner order (the crack only removes stiffness)."""
    model = _model(name)
    kind = "area_moment" if name == "weight_dominated" else "flexibility"
    opened = cm.OpenCrack(shaft=_shaft(0.3, kind))
    for phi in np.linspace(0, 2 * math.pi, 13):
        k = _k(model, float(phi))
        scale = np.abs(k).max()
        assert np.linalg.eigvalsh(model.intact_stiffness - k).min() >= -EIG_RTOL * scale
        assert np.linalg.eigvalsh(k - opened.stiffness(float(phi))).min() >= -EIG_RTOL * scale


@pytest.mark.parametrize("name", NAMES)
def test_depth_zero_is_intact_exactly(name: str) -> None:
    model = _model(name, depth=0.0)
    for phi in (0.0, 1.3):
        assert np.array_equal(_k(model, phi), model.intact_stiffness)
    assert np.array_equal(model.stiffness_change(0.7, SAG), np.zeros((12, 12)))


@pytest.mark.parametrize("name", ["open", "mayes", "gasch", "weight_dominated"])
def test_vectorised_over_angles(name: str) -> None:
    model = _model(name)
    phi = np.linspace(-1.0, 7.0, 11)
    k = model.stiffness(phi)
    assert k.shape == (11, 12, 12)
    for i, p in enumerate(phi):
        np.testing.assert_allclose(k[i], model.stiffness(float(p)), rtol=1e-14, atol=0)


@pytest.mark.parametrize("name", NAMES)
def test_stiffness_change_is_difference(name: str) -> None:
    model = _model(name)
    dk = model.stiffness_change(0.9, SAG)
    np.testing.assert_allclose(dk, model.stiffness(0.9, SAG) - model.intact_stiffness, rtol=0, atol=1e-6)


def test_open_model_is_the_rotated_open_element() -> None:
    shaft = _shaft(0.3)
    model = cm.OpenCrack(shaft=shaft)
    c = shaft.crack_compliance()
    for phi in (0.0, 0.6, 2.5):
        np.testing.assert_allclose(model.stiffness(phi), shaft.flexibility_stiffness(c, phi), atol=1e-9 * 1e10)


def test_gasch_follows_the_opening_moment() -> None:
    model = cm.GaschCrack(shaft=_shaft(0.3))
    assert float(model.breathing(0.0, SAG)) == 1.0
    assert float(model.breathing(math.pi, SAG)) == 0.0
    assert float(model.breathing(1.4, SAG)) == 1.0 and float(model.breathing(1.8, SAG)) == 0.0
    np.testing.assert_array_equal(model.stiffness(2.0, SAG), model.intact_stiffness)


def test_response_dependent_sag_displacement_matches_unit_sag() -> None:
    """The moments from an actual sag displacement point the same way as the unit sag assumed with q=None."""
    model = cm.ResponseDependentCrack(shaft=_shaft(0.3))
    for phi in (0.0, 0.7, 1.9, 3.0):
        p4, p5 = model.moments(phi, SAG)
        u4, u5 = cm.sag_moments(phi)
        assert math.hypot(p4, p5) > 0
        assert p4 * u5 - p5 * u4 == pytest.approx(0.0, abs=1e-12 * math.hypot(p4, p5))
        assert p4 * u4 + p5 * u5 > 0
        np.testing.assert_allclose(model.stiffness(phi, SAG), model.stiffness(phi), rtol=0, atol=1e-9 * 1e10)


def test_response_dependent_is_scale_invariant() -> None:
    model = cm.ResponseDependentCrack(shaft=_shaft(0.3))
    np.testing.assert_array_equal(model.stiffness(1.2, SAG), model.stiffness(1.2, 7.5 * SAG))


def test_weight_dominated_table_matches_exact_section() -> None:
    shaft = _shaft(0.3, "area_moment")
    model = cm.WeightDominatedCrack(shaft=shaft)
    for phi in (0.123, 1.0001, 2.345):
        m = cm.weight_dominated_section(phi, 0.6, shaft.radius)
        exact = shaft.area_moment_element(area=m.area, i_xx=m.i_xx, i_yy=m.i_yy, i_xy=m.i_xy).stiffness
        np.testing.assert_allclose(model.stiffness(phi), exact, rtol=0, atol=TABLE_RTOL * np.abs(exact).max())


def test_weight_dominated_fourier_form() -> None:
    shaft = _shaft(0.3, "area_moment")
    exact = cm.WeightDominatedCrack(shaft=shaft)
    series = cm.WeightDominatedCrack(shaft=shaft, n_harmonics=4)
    phi = np.linspace(0, 2 * math.pi, 50)
    full, trunc = exact.section_moments(phi), series.section_moments(phi)
    # the truncation error is bounded by the sum of the dropped Fourier amplitudes (exact inequality)
    spectrum = np.abs(np.fft.rfft(exact._sections[:-1, 1:], axis=0)) * 2 / cm.N_WEIGHT_GRID
    bound = spectrum[5:].sum(axis=0)
    err = np.abs(full[:, 1:] - trunc[:, 1:]).max(axis=0)
    assert np.all(err <= bound * (1 + 1e-9))
    assert np.all(err >= spectrum[5:].max(axis=0) * 0.5)  # and it is a different (truncated) model
    mean = cm.WeightDominatedCrack(shaft=shaft, n_harmonics=0).section_moments(0.0)
    assert mean[1] == pytest.approx(full[:-1, 1].mean(), rel=1e-3)


@pytest.mark.parametrize(("name", "limit"), [("open", 0.5), ("mayes", 0.5), ("gasch", 0.5),
                                              ("weight_dominated", 0.8), ("response_dependent", 0.5)])  # fmt: skip
def test_depth_limits_are_stated(name: str, limit: float) -> None:
    assert _model(name).max_depth_ratio == limit
    assert cm.MayesCrack(shaft=_shaft(0.7, "area_moment")).max_depth_ratio == 0.8


def test_model_specific_validation() -> None:
    with pytest.raises(ValueError, match="area_moment"):
        cm.WeightDominatedCrack(shaft=_shaft(0.3))
    with pytest.raises(ValueError, match="flexibility"):
        cm.ResponseDependentCrack(shaft=_shaft(0.3, "area_moment"))
    with pytest.raises(ValueError, match="n_harmonics"):
        cm.WeightDominatedCrack(shaft=_shaft(0.3, "area_moment"), n_harmonics=-1)
    with pytest.raises(ValueError, match="n_terms"):
        cm.gasch_breathing_series(0.0, 0)


def test_station_stiffness_limits() -> None:
    k = cm.station_stiffness(1.0, 0.0, 10.0, 4.0, 1.0)
    np.testing.assert_array_equal(k, [[6.0, 0.0], [0.0, 9.0]])
    k90 = cm.station_stiffness(1.0, math.pi / 2, 10.0, 4.0, 1.0)
    np.testing.assert_allclose(k90, [[9.0, 0.0], [0.0, 6.0]], atol=1e-15)


#: Linear interpolation of the response-dependent direction table (1024 intervals): measured 1.2e-5 of
#: max |dK| at a/D = 0.3 (O(h^2), largest at the onset of closure); 5e-5 leaves margin, and a table off by
#: one grid cell (an error of h |dD/dpsi| ~ 1e-2) would fail it.
DIRECTION_RTOL = 5e-5


@pytest.mark.parametrize("depth", [0.1, 0.3, 0.5])
def test_response_dependent_table_matches_exact(depth: float) -> None:
    """The tabulated stiffness change agrees with the exact open-front evaluation at random angles and loads."""
    model = cm.ResponseDependentCrack(shaft=_shaft(depth))
    exact_model = cm.ResponseDependentCrack(shaft=_shaft(depth), tabulated=False)
    rng = np.random.default_rng(5)
    scale = np.abs(exact_model.stiffness_change(0.0, SAG)).max()  # fully open: the largest change
    for _ in range(40):
        phi = float(rng.uniform(-4.0, 10.0))
        q = rng.normal(size=12) * 1e-3
        exact = exact_model.stiffness_change(phi, q)
        np.testing.assert_allclose(model.stiffness_change(phi, q), exact, rtol=0, atol=DIRECTION_RTOL * scale)
        np.testing.assert_array_equal(exact_model.stiffness(phi, q), model.exact_stiffness(phi, q))


def test_response_dependent_table_depends_on_direction_only() -> None:
    """Scaling the displacement leaves the change unchanged; zero moments give the closed (intact) element."""
    model = cm.ResponseDependentCrack(shaft=_shaft(0.3))
    q = np.random.default_rng(1).normal(size=12)
    np.testing.assert_allclose(model.stiffness_change(0.4, 1e-6 * q), model.stiffness_change(0.4, 3.0 * q),
                               rtol=0, atol=1e-12 * np.abs(model.stiffness_change(0.4, q)).max())  # fmt: skip
    np.testing.assert_array_equal(model.stiffness_change(0.4, np.zeros(12)), np.zeros((12, 12)))
    np.testing.assert_array_equal(model.stiffness(0.4, np.zeros(12)), model.intact_stiffness)
    exact_closed = model.exact_stiffness(0.4, np.zeros(12))  # no open front: the intact element to rounding
    np.testing.assert_allclose(exact_closed, model.intact_stiffness, rtol=0, atol=EIG_RTOL * np.abs(exact_closed).max())
    # the table is continuous across its periodic seam psi = +-pi (fully closed there: P5 < 0, P4 = 0)
    tab = model.direction_table
    np.testing.assert_array_equal(tab[0], tab[-1])
    assert np.abs(tab[0]).max() < 1e-9 * np.abs(tab[tab.shape[0] // 2]).max()
