"""The stacked matrix exponential of the Floquet map (rotorlab.analyses._expm) against scipy.linalg.expm, one
matrix at a time, and against closed forms."""

import numpy as np
import pytest
import scipy.linalg
from hypothesis import example, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from rotorlab.analyses._expm import THETA_13, THETAS, expm_stack

#: Relative difference to scipy's expm, and to the extended-precision series of the random stacks [-]: both are
#: backward stable to ~1e-16 (Padé 13 with scaling and squaring); the forward difference is that times the
#: exponential's condition number, which for norms up to ~50 and s squarings stays below ~1e-12 on these
#: matrices (measured: at most 3e-14 on the stacks below, 1.9e-14 against the series over 3000 random ones).
SCIPY_RTOL = 1e-11


def _relative(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-300))


@pytest.mark.parametrize("scale", [0.0, 1e-6, 0.3, THETA_13, 7.0, 40.0])
def test_a_stack_matches_scipy_matrix_by_matrix(scale: float) -> None:
    rng = np.random.default_rng(3)
    stack = rng.standard_normal((4, 5, 8, 8)) * scale / 8.0
    got = expm_stack(stack)
    assert got.shape == stack.shape
    for idx in np.ndindex(stack.shape[:2]):
        assert _relative(got[idx], scipy.linalg.expm(stack[idx])) <= SCIPY_RTOL


@pytest.mark.parametrize("theta", THETAS)
@pytest.mark.parametrize("side", [0.999, 1.001])
def test_every_pade_order_is_accurate_at_the_ends_of_its_norm_range(theta: float, side: float) -> None:
    # just below theta_m the order m is used, just above it the next one (or one more squaring): both within
    # 1e-14 of the extended-precision series (measured: at most 6e-16 at these norms, 8 x 8 Gaussian matrices)
    rng = np.random.default_rng(11)
    for _ in range(20):
        a = rng.standard_normal((8, 8))
        a *= side * theta / np.abs(a).sum(axis=0).max()
        assert _relative(expm_stack(a[None])[0], _series_expm(a)) <= 1e-14


def test_closed_forms_rotation_nilpotent_and_diagonal() -> None:
    theta = np.array([0.0, 0.1, 2.0, 30.0])  # a rotation generator exp([[0, -t], [t, 0]]) = R(t)
    gen = np.zeros((theta.size, 2, 2))
    gen[:, 0, 1], gen[:, 1, 0] = -theta, theta
    rot = np.stack([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]]).transpose(2, 0, 1)
    np.testing.assert_allclose(expm_stack(gen), rot, atol=1e-13)  # |entries| <= 1: an absolute bound
    nil = np.array([[[0.0, 3.0], [0.0, 0.0]]])  # exp(N) = I + N exactly
    np.testing.assert_allclose(expm_stack(nil), np.eye(2) + nil, rtol=1e-15, atol=1e-15)
    diag = np.diag([-20.0, 0.5, 3.0])[None]
    np.testing.assert_allclose(expm_stack(diag)[0], np.diag(np.exp([-20.0, 0.5, 3.0])), rtol=1e-13)


def test_a_stack_with_a_non_finite_entry_is_left_to_scipy_and_a_bad_shape_is_refused() -> None:
    stack = np.zeros((2, 3, 3))
    stack[1, 0, 0] = np.nan
    with np.errstate(invalid="ignore"):
        expected = scipy.linalg.expm(stack)
    np.testing.assert_array_equal(np.isnan(expm_stack(stack)), np.isnan(expected))
    with pytest.raises(ValueError, match="square matrices"):
        expm_stack(np.zeros((2, 3, 4)))


def _series_expm(a: np.ndarray) -> np.ndarray:
    """exp(a) by its Taylor series in extended precision (x87 long double, ~1e-19), scaled to a 1-norm of at most
    1/4 and squared back: 30 terms leave a remainder below 1e-60, so the reference is limited by the squarings'
    rounding (at most ~7 here: < 1e-16 relative), independently of scipy's algorithm."""
    x = a.astype(np.longdouble)
    norm = float(np.abs(x).sum(axis=0).max())
    squarings = max(0, int(np.ceil(np.log2(norm / 0.25)))) if norm > 0.0 else 0
    x = x / np.longdouble(2.0) ** squarings
    term = np.eye(a.shape[0], dtype=np.longdouble)
    total = term.copy()
    for k in range(1, 30):
        term = term @ x / k
        total = total + term
    for _ in range(squarings):
        total = total @ total
    return total.astype(np.float64)


#: A stack on which scipy.linalg.expm (1.17) is wrong and expm_stack right: exp of the lower-triangular block
#: [[0, 0], [1, 4.4e-92]] has 1 below its diagonal, scipy returned 0 (found by hypothesis in `make test`).
SCIPY_WRONG = np.zeros((3, 4, 4))
SCIPY_WRONG[2, 0, 0], SCIPY_WRONG[2, 2, 1], SCIPY_WRONG[2, 2, 2] = 5.0, 1.0, 4.41453291e-92


@settings(max_examples=40, deadline=None)
@given(arrays(np.float64, (3, 4, 4), elements=st.floats(-6.0, 6.0, allow_nan=False, width=64)))
@example(SCIPY_WRONG)
def test_random_stacks_match_an_extended_precision_series(stack: np.ndarray) -> None:
    # the reference is the series, not scipy.linalg.expm: hypothesis found a stack scipy gets wrong (above)
    got = expm_stack(stack)
    for i in range(stack.shape[0]):
        assert _relative(got[i], _series_expm(stack[i])) <= SCIPY_RTOL
