"""Where the de Laval analyses look for bands and line crossings: checked against closed forms and brute force.

The band search uses the analysis's own speeds plus a window across the gap between the principal critical
speeds (whose local maxima of the growth it refines, so a band narrower than the window's spacing is still found),
and the line crossings a coarse grid plus windows around the roots of the crossing cubic (rotorlab.analyses.delaval,
_band_windows and _crossing_grid). These tests check them against independent references: the exact undamped band
edges (the principal critical speeds, Tondl), and a brute-force scan of the eigenvalue signs on a grid ten to a
hundred times denser than the search's.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from rotorlab.analyses.delaval import (
    BAND_GAP_POINTS,
    UNSTABLE_RELATIVE_GROWTH,
    _dynamic_stack,
    _growth,
    _line_matrices,
    _state_matrices,
    line_crossings,
    principal_critical_speeds,
    run_delaval_eigen,
)
from rotorlab.models.delaval import DeLavalRotor


@pytest.mark.parametrize("depth", [0.02, 0.06, 0.12, 0.2, 0.35, 0.5])
def test_undamped_band_edges_are_the_principal_critical_speeds(depth: float) -> None:
    # Shallow cracks have a gap of ~1e-4 relative at a/D = 0.02, far narrower than a uniform grid over 0-1000 rad/s
    # resolves (the 2001-point grid used before missed it below a/D ~ 0.12).
    rotor = DeLavalRotor(crack_depth=depth, damping_ratio=0.0)
    w1, w2 = principal_critical_speeds(rotor)
    ((lo, hi),) = run_delaval_eigen(rotor, np.linspace(0.0, 1000.0, 50)).bands
    # Inside the gap the divergence root is sigma ~ sqrt((omega - w1)(w2 - omega)) (Jeffcott rotor with unequal
    # stiffnesses, rotating frame), and a growth counts as unstable above thr = UNSTABLE_RELATIVE_GROWTH |lambda|_max,
    # so each edge moves inwards by thr^2 / (w2 - w1): 4e-5 rad/s at a/D = 0.02, 6e-8 rad/s at a/D = 0.5. The
    # bisection adds 1e-10 relative; 2 % covers the higher-order terms of the expansion.
    lam = np.abs(np.linalg.eigvals(_state_matrices(rotor, np.array([w1]))[0])).max()
    shift = (UNSTABLE_RELATIVE_GROWTH * lam) ** 2 / (w2 - w1)
    np.testing.assert_allclose([lo - w1, w2 - hi], [shift, shift], rtol=0.02, atol=2e-10 * w2)


@pytest.mark.parametrize(("depth", "damping"), [(0.12, 0.001), (0.2, 0.001), (0.3, 0.003), (0.5, 0.01)])
def test_damped_band_matches_a_brute_force_scan(depth: float, damping: float) -> None:
    rotor = DeLavalRotor(crack_depth=depth, damping_ratio=damping)
    w1, w2 = principal_critical_speeds(rotor)
    dense = np.linspace(w1 * 0.9, w2 * 1.1, 20_001)
    unstable = dense[_growth(rotor, dense) > 0.0]
    ((lo, hi),) = run_delaval_eigen(rotor, np.linspace(0.0, 400.0, 50)).bands
    assert unstable.size > 0
    spacing = dense[1] - dense[0]  # the scan knows each edge to one of its steps
    assert abs(lo - unstable[0]) <= spacing and abs(hi - unstable[-1]) <= spacing
    assert w1 <= lo < hi <= w2  # external damping narrows the band from inside


@pytest.mark.parametrize("depth", [0.1, 0.3, 0.5])
def test_a_band_about_to_close_is_found_though_narrower_than_the_search_grid(depth: float) -> None:
    # The damping that just suppresses the band (its growth's maximum over the gap is zero), from a brute-force
    # scan of the gap; a millionth below it, the band is ~1e-3 of the gap wide, ten times narrower than the
    # spacing of the search's gap window (BAND_GAP_POINTS), and a hundred times wider than the scan's.
    w1, w2 = principal_critical_speeds(DeLavalRotor(crack_depth=depth))
    dense = np.linspace(w1, w2, 20_001)

    def top(zeta: float) -> float:
        return float(_growth(DeLavalRotor(crack_depth=depth, damping_ratio=zeta), dense).max())

    closing = brentq(top, 1e-8, 0.05, xtol=1e-15)
    rotor = DeLavalRotor(crack_depth=depth, damping_ratio=closing * (1.0 - 1e-6))
    unstable = dense[_growth(rotor, dense) > 0.0]
    spacing = dense[1] - dense[0]
    assert unstable.size >= 2 and unstable[-1] - unstable[0] < (w2 - w1) / (10 * (BAND_GAP_POINTS - 1))
    ((lo, hi),) = run_delaval_eigen(rotor, np.linspace(0.0, 400.0, 50)).bands
    assert abs(lo - unstable[0]) <= spacing and abs(hi - unstable[-1]) <= spacing
    # just above that damping there is none
    suppressed = DeLavalRotor(crack_depth=depth, damping_ratio=closing * (1.0 + 1e-6))
    assert run_delaval_eigen(suppressed, np.linspace(0.0, 400.0, 50)).bands == ()


def _sign_change_cells(rotor: DeLavalRotor, order: float, grid: np.ndarray) -> list[tuple[int, int]]:
    """(column, cell) pairs where an eigenvalue of the undamped Hermitian line matrix changes sign on ``grid``."""
    vals = np.linalg.eigvalsh(_line_matrices(rotor, grid, order))
    return [(col, int(k)) for col in range(3) for k in np.flatnonzero(vals[:-1, col] * vals[1:, col] < 0)]


@pytest.mark.parametrize("depth", [0.0, 0.01, 0.1, 0.3, 0.5])
@pytest.mark.parametrize(("order", "hi"), [(1.0, 400.0), (-1.0, 400.0), (2.0, 400.0), (0.0, 5500.0)])
def test_line_crossings_match_a_brute_force_scan(depth: float, order: float, hi: float) -> None:
    rotor = DeLavalRotor(crack_depth=depth, damping_ratio=0.0)
    grid = np.linspace(1e-3, hi, 200_001)  # 100 times the search's coarse grid
    found = np.array(line_crossings(rotor, order, float(grid[0]), hi, bending_only=False))
    changes = _sign_change_cells(rotor, order, grid)
    cells = sorted({k for _, k in changes})
    assert cells, "every line crosses the eigenvalue curves somewhere in these ranges"
    # each crossing found lies in a cell where the scan sees a sign change, and each such cell holds one; cells
    # are 2e-3 (5e-2) rad/s wide, so two crossings may share one (a/D = 0.01: the critical speeds are 9e-4 apart),
    # and two columns change sign in the same cell at the isotropic rotor's double root, which is one crossing
    held = np.searchsorted(grid, found) - 1
    assert set(held.tolist()) == set(cells)
    assert len(cells) <= found.size <= len(changes)


@pytest.mark.parametrize("depth", [0.0, 0.01, 0.2, 0.5])
def test_forward_critical_speeds_are_the_principal_critical_speeds(depth: float) -> None:
    # At a forward critical speed the rotating-frame eigenvalue is zero, so the axial DOF condenses statically.
    rotor = DeLavalRotor(crack_depth=depth, damping_ratio=0.0)
    expected = np.unique(np.round(principal_critical_speeds(rotor), 9))  # the isotropic rotor's double root: one
    found = line_crossings(rotor, 1.0, 0.0, 400.0)
    np.testing.assert_allclose(found, expected, rtol=1e-9)


@pytest.mark.parametrize(("depth", "damping"), [(0.0, 0.0), (0.3, 0.01), (0.5, 0.05)])
def test_the_state_matrices_are_the_first_order_form_of_the_rotating_equations(depth: float, damping: float) -> None:
    # the analyses evaluate D, S and A(omega) as polynomials in the speed; the model assembles M, D, S at each
    rotor = DeLavalRotor(crack_depth=depth, damping_ratio=damping)
    speeds = np.array([0.0, 37.5, 150.0, 400.0, 4500.0])
    velocity, displacement = _dynamic_stack(rotor, speeds)  # the forced response's and line crossings' form
    for speed, a, d_k, s_k in zip(speeds, _state_matrices(rotor, speeds), velocity, displacement, strict=True):
        m, d, s = rotor.rotating_frame_matrices(float(speed))
        np.testing.assert_allclose(d_k, d, rtol=0.0, atol=1e-13 * np.abs(d).max())
        np.testing.assert_allclose(s_k, s, rtol=0.0, atol=1e-13 * np.abs(s).max())
        expected = np.block([[np.zeros((3, 3)), np.eye(3)], [-np.linalg.solve(m, s), -np.linalg.solve(m, d)]])
        # rounding of the two ways of summing ~1e-16 of the largest entry (k/m ~ 2e7 1/s^2)
        np.testing.assert_allclose(a, expected, rtol=0.0, atol=1e-13 * np.abs(expected).max())
