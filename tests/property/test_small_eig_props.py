"""The compiled small-matrix eigenvalue solver (rotorlab.analyses._small_eig) against closed forms, LAPACK
(numpy.linalg.eigvals) and its own backward error.

The backward-error check holds for any matrix, however ill-conditioned its eigenvalues: a computed ``lam`` is an
exact eigenvalue of ``A + E`` with ``||E||_2 = sigma_min(A - lam I)``. The comparison with LAPACK is made where
the eigenvalues are well conditioned (Gaussian matrices of fixed seeds, the de Laval state matrices).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.optimize import linear_sum_assignment

from rotorlab.analyses import _small_eig
from rotorlab.analyses._small_eig import eigvals_stack, polynomial_extremes, polynomial_extremes_at
from rotorlab.analyses.delaval import UNSTABLE_RELATIVE_GROWTH, _state_matrices, _state_polynomial
from rotorlab.models.delaval import DeLavalRotor

#: Backward error allowed, relative to ||A||_2, per unit round-off and matrix size [-]: QR iterations are backward
#: stable with a constant of order n (Golub & Van Loan, section 7.5.6); measured at most 1.6 n eps on the Gaussian
#: stacks and 0.93 n eps over 3000 random stacks of the property test.
BACKWARD_PER_N = 50.0
#: Distance to LAPACK's eigenvalues on Gaussian matrices, relative to ||A||_2 [-]: both solvers are backward
#: stable to ~n eps, times condition numbers that for these seeds stay below ~1e3 (measured: at most 9e-14).
LAPACK_RTOL = 1e-11


def _matched_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance between two multisets of eigenvalues, paired to minimise it."""
    cost = np.abs(a[:, None] - b[None, :])
    rows, cols = linear_sum_assignment(cost)
    return float(cost[rows, cols].max(initial=0.0))


def _backward_errors(a: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """sigma_min(A - lam I) / ||A||_2 per eigenvalue."""
    eye = np.eye(a.shape[0])
    norm = max(float(np.linalg.norm(a, 2)), 1e-300)
    return np.array([np.linalg.svd(a - x * eye, compute_uv=False)[-1] for x in lam]) / norm


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 6, 8, 12])
def test_gaussian_stacks_match_lapack_and_are_backward_stable(n: int) -> None:
    stack = np.random.default_rng(n).standard_normal((300, n, n))
    got = eigvals_stack(stack)
    assert got.shape == (300, n)
    want = np.linalg.eigvals(stack)
    eps = np.finfo(float).eps
    for a, g, w in zip(stack, got, want, strict=True):
        scale = np.linalg.norm(a, 2)
        assert _matched_distance(g, w) <= LAPACK_RTOL * scale
        assert _backward_errors(a, g).max() <= BACKWARD_PER_N * n * eps
        assert abs(g.sum() - np.trace(a)) <= BACKWARD_PER_N * n * eps * scale


def test_closed_forms() -> None:
    cases = {
        "zero": (np.zeros((6, 6)), np.zeros(6)),
        "identity": (np.eye(5), np.ones(5)),
        "diagonal": (np.diag([3.0, -1.0, 0.5, 7.0]), np.array([3.0, -1.0, 0.5, 7.0])),
        # the cyclic shift, on which the standard shifts stall and only the exceptional ones make progress
        "cyclic shift": (np.roll(np.eye(3), 1, axis=0), np.exp(2j * np.pi * np.arange(3) / 3)),
        "rotation": (np.array([[0.0, -2.0], [2.0, 0.0]]), np.array([2j, -2j])),
    }
    roots = np.array([-3.0, -1.0 + 2.0j, -1.0 - 2.0j, 0.5, 4.0, 2.0j, -2.0j])  # a companion matrix of known roots
    companion = np.diag(np.ones(roots.size - 1), -1)
    companion[:, -1] = -np.poly(roots).real[::-1][:-1]
    cases["companion"] = (companion, roots)
    for name, (a, lam) in cases.items():
        got = eigvals_stack(a[None])[0]
        assert _matched_distance(got, lam) <= 1e-12 * max(1.0, np.abs(lam).max()), name


def test_a_defective_matrix_is_backward_stable() -> None:
    # A Jordan block's eigenvalue moves by eps^(1/n) under round-off: only the backward error is small.
    jordan = 2.0 * np.eye(6) + np.diag(np.ones(5), 1)
    got = eigvals_stack(jordan[None])[0]
    assert _backward_errors(jordan, got).max() <= BACKWARD_PER_N * 6 * np.finfo(float).eps
    assert abs(got.sum() - 12.0) <= 1e-12


def test_badly_scaled_matrices_are_balanced() -> None:
    # A state matrix's blocks differ by ~1e7 (1/s against 1/s^2): a similarity by powers of ten far more so.
    rng = np.random.default_rng(7)
    a = rng.standard_normal((6, 6))
    d = 10.0 ** np.array([-6, -3, 0, 2, 5, 8])
    scaled = d[:, None] * a / d[None, :]
    want = np.linalg.eigvals(a)  # the same eigenvalues
    got = eigvals_stack(scaled[None])[0]
    assert _matched_distance(got, want) <= LAPACK_RTOL * np.linalg.norm(a, 2)


@pytest.mark.parametrize("damping", [0.0, 0.02])
def test_the_de_laval_growth_and_modulus_match_lapack(damping: float) -> None:
    # Two backward-stable solvers on the same 6 x 6: at a band edge the two eigenvalues that split are
    # sensitive (~sqrt(eps) relative at a double eigenvalue), so the growth is compared to 1e-9 of |lambda|max,
    # 1e-2 of the instability threshold (UNSTABLE_RELATIVE_GROWTH = 1e-7; measured: at most 4e-16).
    speeds = np.linspace(0.0, 400.0, 2000)
    for depth in np.linspace(0.0, 0.5, 11):
        rotor = DeLavalRotor(crack_depth=float(depth), damping_ratio=damping)
        real, modulus = polynomial_extremes(_state_polynomial(rotor), speeds)
        lam = np.linalg.eigvals(_state_matrices(rotor, speeds))
        np.testing.assert_allclose(modulus, np.abs(lam).max(axis=1), rtol=1e-12)
        assert np.abs(real - lam.real.max(axis=1)).max() <= 1e-2 * UNSTABLE_RELATIVE_GROWTH * modulus.max()


def test_one_value_at_a_time_is_the_stack_value() -> None:
    poly = _state_polynomial(DeLavalRotor(crack_depth=0.3, damping_ratio=0.01))
    speeds = np.linspace(0.0, 400.0, 37)
    real, modulus = polynomial_extremes(poly, speeds)
    at = polynomial_extremes_at(poly)
    assert [at(float(w)) for w in speeds] == list(zip(real.tolist(), modulus.tolist(), strict=True))


def test_unconverged_or_non_finite_matrices_go_to_lapack(monkeypatch: pytest.MonkeyPatch) -> None:
    stack = np.random.default_rng(1).standard_normal((5, 4, 4))
    poly = np.random.default_rng(2).standard_normal((3, 4, 4))
    x = np.array([0.0, 0.5, 2.0])
    want_eig = np.linalg.eigvals(stack)
    want_real, want_mod = polynomial_extremes(poly, x)

    def not_converged(*args: np.ndarray) -> None:
        args[-1][:] = False  # the kernels' last argument: converged, per matrix

    monkeypatch.setattr(_small_eig, "_eigvals_kernel", not_converged)
    monkeypatch.setattr(_small_eig, "_polynomial_kernel", not_converged)
    np.testing.assert_array_equal(eigvals_stack(stack), want_eig)
    real, modulus = polynomial_extremes(poly, x)
    np.testing.assert_allclose(real, want_real, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(modulus, want_mod, rtol=1e-12)
    assert polynomial_extremes_at(poly)(0.5) == pytest.approx((want_real[1], want_mod[1]), rel=1e-12)
    bad = stack.copy()
    bad[2, 1, 1] = np.inf
    with pytest.raises(np.linalg.LinAlgError):
        eigvals_stack(bad)
    with pytest.raises(np.linalg.LinAlgError):
        polynomial_extremes(poly, [np.nan])
    with pytest.raises(ValueError, match="square matrices"):
        eigvals_stack(np.zeros((2, 3, 4)))


@settings(max_examples=200, deadline=None)
@given(
    arrays(np.float64, st.tuples(st.integers(1, 9), st.integers(1, 9)).map(lambda s: (s[0], s[1], s[1])),
           elements=st.floats(-1e3, 1e3, allow_subnormal=False)),
    st.integers(-8, 8),
)  # fmt: skip
def test_random_stacks_are_backward_stable(stack: np.ndarray, exponent: int) -> None:
    # Entries of any sign and size (zeros, repeats, nilpotent and triangular blocks are all drawn), scaled by
    # 10^exponent and by a diagonal similarity that spreads rows and columns over 1e6. Measured over 3000 such
    # stacks: backward error at most 0.9 n eps, trace error at most 0.9 n eps sum|a_ij|.
    n = stack.shape[-1]
    d = 10.0 ** np.linspace(-3.0, 3.0, n)
    stack = stack * 10.0**exponent * d[:, None] / d[None, :]
    got = eigvals_stack(stack)
    eps = np.finfo(float).eps
    for a, g in zip(stack, got, strict=True):
        assert _backward_errors(a, g).max() <= BACKWARD_PER_N * n * eps
        assert abs(g.sum() - np.trace(a)) <= BACKWARD_PER_N * n * eps * np.abs(a).sum()
