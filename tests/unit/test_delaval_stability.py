"""run_delaval_stability: the stability map's row equals the full eigen-analysis (a second method)."""

from __future__ import annotations

import numpy as np
import pytest

from rotorlab.analyses.delaval import run_delaval_eigen, run_delaval_stability
from rotorlab.models.delaval import DeLavalRotor


@pytest.mark.parametrize(("depth", "damping"), [(0.0, 0.01), (0.3, 0.0), (0.5, 0.01), (0.5, 0.05)])
def test_growth_and_bands_equal_the_eigen_analysis(depth: float, damping: float) -> None:
    rotor = DeLavalRotor(crack_depth=depth, damping_ratio=damping)
    speeds = np.linspace(0.0, 330.0, 120)
    growth, bands = run_delaval_stability(rotor, speeds)
    eig = run_delaval_eigen(rotor, speeds)
    # eigvals and eig run the same LAPACK Hessenberg-QR; eigenvectors change only the rounding (|lambda| ~ 1e2 1/s)
    np.testing.assert_allclose(growth, eig.growth_rates.max(axis=1), rtol=0.0, atol=1e-9)
    assert bands == eig.bands  # the same bisection
    if depth == 0.5 and damping == 0.0:
        assert bands  # the open crack's band between the critical speeds (paper 000, Figure 4)


def test_undamped_deep_crack_has_a_band_between_the_critical_speeds() -> None:
    rotor = DeLavalRotor(crack_depth=0.5, damping_ratio=0.0)
    _, bands = run_delaval_stability(rotor, np.linspace(100.0, 200.0, 50))
    ((lo, hi),) = bands
    assert 140.0 < lo < hi < 160.0  # between the two bending critical speeds (148.9-152.5 rad/s, test_papadopoulos)


@pytest.mark.parametrize("damping", [0.0, 0.002, 0.01, 0.03])
def test_a_map_row_finds_the_bands_a_dense_analysis_finds(damping: float) -> None:
    # The band search looks at the caller's speeds and at the windows where this model's bands open: the map's
    # 120 speeds find the same bands, to the bisection's tolerance, as a 2000-speed eigen-analysis, at every
    # depth of the map (app.compute.MAP_DEPTHS; the narrow bands of shallow cracks are in the windows).
    coarse, dense = np.linspace(0.0, 330.0, 120), np.linspace(0.0, 330.0, 2000)
    for depth in np.linspace(0.0, 0.5, 21):
        rotor = DeLavalRotor(crack_depth=float(depth), damping_ratio=damping)
        _, bands = run_delaval_stability(rotor, coarse)
        reference = run_delaval_eigen(rotor, dense).bands
        assert len(bands) == len(reference), (depth, bands, reference)
        # brentq to rtol 1e-10 from other brackets: the edges agree to a few of that
        np.testing.assert_allclose(np.ravel(bands), np.ravel(reference), rtol=1e-9)
