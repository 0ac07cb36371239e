"""Unit tests of rotorlab.cracks.compliance (open-crack strip compliance, paper 000 section 2)."""

from __future__ import annotations

import numpy as np
import pytest

from rotorlab.cracks import compliance as cc

#: The brief's accuracy requirement for the interpolant against the integrator (off-grid depths).
TABLE_RTOL = 1e-6
#: Symmetry of a matrix assembled entry by entry: must be exact.
SYM_ATOL = 0.0

R, E, NU = 0.01, 2.06e11, 0.3


def _off_grid_depths() -> np.ndarray:
    # irrational offsets so that no depth coincides with a Chebyshev node or a panel boundary
    return np.concatenate([np.geomspace(1e-5, 0.02, 7) * np.sqrt(2), np.linspace(0.02, 0.5, 23) - 1e-3 / np.pi])


@pytest.mark.parametrize("depth", _off_grid_depths(), ids=lambda d: f"a/D={d:.5f}")
def test_table_matches_integrator_off_grid(depth: float) -> None:
    exact = cc.strip_integrals(depth)
    table = cc.tabulated_strip_integrals(depth)
    even = list(cc._EVEN)
    np.testing.assert_allclose(table[even], exact[even], rtol=TABLE_RTOL, atol=0.0)


def test_symmetry_zeros_are_exact() -> None:
    c = cc.open_crack_compliance(0.37, R, E, NU)
    assert c[0, 3] == 0.0 and c[3, 0] == 0.0  # c14
    assert c[3, 4] == 0.0 and c[4, 3] == 0.0  # c45
    assert c[1, 5] == 0.0 and c[5, 1] == 0.0  # c26
    np.testing.assert_array_equal(c, c.T)


def test_sparsity_pattern() -> None:
    c = cc.open_crack_compliance(0.3, R, E, NU)
    nonzero = {(0, 0), (0, 4), (4, 0), (1, 1), (2, 2), (2, 5), (5, 2), (3, 3), (4, 4), (5, 5)}
    for i in range(6):
        for j in range(6):
            assert (c[i, j] != 0.0) == ((i, j) in nonzero), (i, j)


def test_depth_zero_is_exact_zero() -> None:
    c = cc.open_crack_compliance(0.0, R, E, NU)
    assert c.shape == (6, 6)
    assert np.all(c == 0.0)
    assert np.all(cc.compliance_integrals(0.0, NU) == 0.0)


def test_positive_definite_and_growing() -> None:
    depths = np.linspace(0.01, 0.5, 50)
    diag = []
    for d in depths:
        c = cc.open_crack_compliance(float(d), R, E, NU)
        assert np.all(np.linalg.eigvalsh(c) > 0.0)
        diag.append(np.diag(c))
    assert np.all(np.diff(np.array(diag), axis=0) > 0.0)


def test_dimensional_scaling() -> None:
    """C = S Cbar S / (E R): doubling E halves C; entries scale with R^-1, R^-2, R^-3."""
    c1 = cc.open_crack_compliance(0.3, R, E, NU)
    c2 = cc.open_crack_compliance(0.3, 2 * R, 2 * E, NU)
    power = np.array([0, 0, 0, 1, 1, 1])
    expected = c1 / 2.0 / 2.0 ** (1 + power[:, None] + power[None, :])
    np.testing.assert_allclose(c2, expected, rtol=1e-14)


def test_interpolant_consistent_with_compliance_integrals() -> None:
    cbar = cc.compliance_integrals(0.2345, NU)
    c = cc.open_crack_compliance(0.2345, R, E, NU)
    np.testing.assert_allclose(cc.scale_compliance(cbar, R, E), c, rtol=TABLE_RTOL, atol=0.0)


def test_partial_front_integrals_add_up() -> None:
    whole = cc.strip_integrals(0.4)
    left = cc.strip_integrals(0.4, x_hi=0.1234)
    right = cc.strip_integrals(0.4, x_lo=0.1234)
    total = left + right
    even = list(cc._EVEN)
    np.testing.assert_allclose(total[even], whole[even], rtol=1e-13)
    odd = list(cc.ODD_INTEGRALS)
    assert np.all(np.abs(total[odd]) < 1e-13 * np.max(np.abs(whole)))


@pytest.mark.parametrize("bad", [-1e-9, 0.5000001, 0.8, float("nan"), float("inf")])
def test_depth_out_of_range_raises(bad: float) -> None:
    with pytest.raises(ValueError, match=r"depth_ratio \(a/D\) must be in \[0, 0.5\]"):
        cc.open_crack_compliance(bad, R, E, NU)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"radius": 0.0}, "radius"),
        ({"youngs_modulus": -1.0}, "youngs_modulus"),
        ({"poisson_ratio": 0.5}, "poisson_ratio"),
        ({"poisson_ratio": -1.0}, "poisson_ratio"),
    ],
)
def test_bad_material_raises(kwargs: dict[str, float], match: str) -> None:
    args = {"depth_ratio": 0.2, "radius": R, "youngs_modulus": E, "poisson_ratio": NU} | kwargs
    with pytest.raises(ValueError, match=match):
        cc.open_crack_compliance(**args)


def test_tpi_functions_at_zero_depth() -> None:
    """F1(0) = 0.752 + 0.37 = 1.122 = F2(0) = 0.923 + 0.199 = FII(0); FIII(0) = 1 (paper 000 eq. 2.5)."""
    assert cc.tpi_f1(0.0) == pytest.approx(1.122, abs=1e-15)
    assert cc.tpi_f2(0.0) == pytest.approx(1.122, abs=1e-15)
    assert cc.tpi_f_ii(0.0) == pytest.approx(1.122, abs=1e-15)
    assert cc.tpi_f_iii(0.0) == 1.0
