"""Validation of the confined (annulus) added mass and damping.

Source: S. S. Chen, M. W. Wambsganss, J. A. Jendrzejczyk, "Added mass and damping of a vibrating rod in
confined viscous fluids", J. Appl. Mech. 43 (1976) 325-329. Checks: the inviscid limit
H -> (b^2 + a^2)/(b^2 - a^2) (potential flow between concentric cylinders); the narrow-gap limit H ~ a/delta;
b -> infinity recovers the unconfined Stokes function, with an error that decays as (a/b)^2.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotorlab.elements.fluid import annulus_h, stokes_h

pytestmark = pytest.mark.validation

# At s = 1e6 the boundary-layer correction is O(1/(s * gap/a)); for b/a >= 1.05 it is < 1e-4 relative.
INVISCID_RTOL = 1e-4
# Narrow gap: (b^2 + a^2)/(b^2 - a^2) = a/delta * (1 + O(delta/a)); delta/a = 1e-3 gives ~1e-3.
NARROW_GAP_RTOL = 2e-3
# The confinement correction is ~2.65 (a/b)^2 at s = 10; the observed order must be 2 within 2 %.
CONVERGENCE_ORDER_TOL = 0.04
REFERENCE_ABS = 5e-7  # physics reference prints 6 decimals


@pytest.mark.parametrize("ratio", [1.05, 1.5, 2.0, 5.0, 20.0], ids=lambda r: f"b/a={r:g}")
def test_inviscid_limit(ratio: float) -> None:
    h = annulus_h(1e6, ratio)
    assert h.real == pytest.approx((ratio**2 + 1.0) / (ratio**2 - 1.0), rel=INVISCID_RTOL)
    assert abs(h.imag) < INVISCID_RTOL * h.real


def test_narrow_gap_limit() -> None:
    gap = 1e-3  # delta / a
    assert annulus_h(1e7, 1.0 + gap).real == pytest.approx(1.0 / gap, rel=NARROW_GAP_RTOL)


@pytest.mark.parametrize("s", [1.0, 10.0, 100.0], ids=lambda s: f"s={s:g}")
def test_large_annulus_recovers_stokes_at_second_order(s: float) -> None:
    ratios = np.array([100.0, 200.0, 400.0])
    errors = np.array([abs(annulus_h(s, b) - stokes_h(s)) for b in ratios])
    orders = np.log(errors[:-1] / errors[1:]) / math.log(2.0)
    assert np.all(np.abs(orders - 2.0) < CONVERGENCE_ORDER_TOL)


def test_reference_value_at_b_over_a_200() -> None:
    h = annulus_h(10.0, 200.0)
    assert h.real == pytest.approx(1.283216, abs=REFERENCE_ABS)
    assert h.imag == pytest.approx(-0.302511, abs=REFERENCE_ABS)
