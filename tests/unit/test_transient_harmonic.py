"""Unit tests for rotorlab.analyses.harmonic: direct vs modal solve, closed forms, FE unbalance response."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tests.unit.test_transient import MID, paper001_rotor

from rotorlab.analyses.harmonic import harmonic_response, run_unbalance_response, unbalance_force
from rotorlab.integrate.system import SecondOrderSystem

# Modal (eigendecomposition) vs direct (LU per speed): measured 2e-9 on the paper 001 rotor, whose pencil has
# eigenvector condition ~1e6; 1e-7 leaves a margin for other BLAS builds.
METHODS_RTOL = 1e-7
# Closed forms vs a dense solve: rounding only.
CLOSED_RTOL = 1e-10


def test_jeffcott_bode_closed_form_and_phase() -> None:
    zeta = 0.05
    system = SecondOrderSystem(mass=np.eye(2), stiffness=np.eye(2), damping=2 * zeta * np.eye(2))
    w = np.linspace(0.1, 3.0, 59)
    for method in ("direct", "modal"):
        res = harmonic_response(system, w, unbalance_force(2, 0, 1, 1.0), method=method)
        amp = w**2 / np.sqrt((1 - w**2) ** 2 + (2 * zeta * w) ** 2)
        np.testing.assert_allclose(res.amplitude[:, 0], amp, rtol=CLOSED_RTOL)
        np.testing.assert_allclose(res.whirl_radius(0, 1), amp, rtol=CLOSED_RTOL)
        lag = np.arctan2(2 * zeta * w, 1 - w**2)
        np.testing.assert_allclose(res.phase[:, 0], -lag, atol=1e-10)
        assert res.phase[np.argmin(np.abs(w - 1.0)), 0] == pytest.approx(-math.pi / 2, abs=1e-9)


def test_fe_modal_and_direct_agree() -> None:
    rotor = paper001_rotor()
    w = np.linspace(1.0, 314.0, 200)
    a = run_unbalance_response(rotor, w, method="modal")
    b = run_unbalance_response(rotor, w, method="direct")
    scale = np.abs(b.x).max()
    np.testing.assert_allclose(a.x, b.x, rtol=0, atol=METHODS_RTOL * scale)
    np.testing.assert_allclose(a.y, b.y, rtol=0, atol=METHODS_RTOL * scale)
    # forward circular whirl of an isotropic rotor: y = -i x
    np.testing.assert_allclose(b.y, -1j * b.x, rtol=0, atol=1e-9 * scale)
    assert 150.0 < w[np.argmax(np.abs(b.x[:, MID]))] < 180.0  # first critical ~166 rad/s


def test_method_validation() -> None:
    system = SecondOrderSystem(mass=np.eye(1), stiffness=np.eye(1))
    with pytest.raises(ValueError, match="method"):
        harmonic_response(system, [1.0], np.ones(1), method="spectral")


def test_unbalance_sweep_memory_is_bounded() -> None:
    """500 speeds in well under 1 MB traced (measured 0.45-0.48 MB; 2.5 MB before the sweep kept only the
    nodes' X, Y and no per-speed temporaries). The output alone is 2 x 500 x 13 complex = 0.2 MB, so the
    1 MB bound fails on any ``(s, 2n)`` temporary (0.8 MB) or stacked ``(batch, n, n)`` matrices."""
    import tracemalloc

    rotor = paper001_rotor()
    w = np.linspace(1.0, 314.0, 500)
    for method in ("modal", "direct"):
        run_unbalance_response(rotor, w[:3], method=method)  # imports and caches outside the trace
        tracemalloc.start()
        try:
            res = run_unbalance_response(rotor, w, method=method)
            peak = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
        assert res.x.shape == (500, 13) and np.all(np.isfinite(res.x))
        assert peak < 2**20, f"{method}: traced peak {peak / 2**20:.2f} MB"
