"""Property tests of the de Laval rotor stiffness (paper 000): SPD for every depth, softening with depth."""

import dataclasses

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from rotorlab.analyses.delaval import principal_critical_speeds, run_delaval_forced
from rotorlab.models.delaval import MAX_DEPTH_RATIO, DeLavalRotor

depths = st.floats(min_value=0.0, max_value=MAX_DEPTH_RATIO, allow_nan=False)
radii = st.floats(min_value=0.005, max_value=0.1)
poisson = st.floats(min_value=0.0, max_value=0.45)


@settings(max_examples=60, deadline=None)
@given(depth=depths, radius=radii, nu=poisson)
def test_stiffness_is_symmetric_positive_definite(depth, radius, nu):
    k = DeLavalRotor(crack_depth=depth, radius=radius, poisson_ratio=nu).stiffness_matrix()
    assert np.array_equal(k, k.T)
    assert np.linalg.eigvalsh(k).min() > 0.0


@settings(max_examples=60, deadline=None)
@given(a=depths, b=depths)
def test_stiffness_decreases_monotonically_with_depth(a, b):
    """A deeper crack adds compliance: C(b) - C(a) is positive semi-definite for b >= a, so K(a) - K(b) is too."""
    shallow, deep = sorted((a, b))
    c_shallow = DeLavalRotor(crack_depth=shallow).compliance_matrix()
    c_deep = DeLavalRotor(crack_depth=deep).compliance_matrix()
    # round-off of the 3x3 compliances is ~1e-16 of their largest entry
    tol = 1e-12 * np.abs(c_deep).max()
    assert np.linalg.eigvalsh(c_deep - c_shallow).min() >= -tol
    k_shallow = DeLavalRotor(crack_depth=shallow).stiffness_matrix()
    k_deep = DeLavalRotor(crack_depth=deep).stiffness_matrix()
    assert np.all(np.diag(k_deep) <= np.diag(k_shallow) * (1 + 1e-12))


@settings(max_examples=40, deadline=None)
@given(depth=depths)
def test_critical_speeds_fall_with_depth(depth):
    rotor = DeLavalRotor(crack_depth=depth)
    w = principal_critical_speeds(rotor)
    w0 = principal_critical_speeds(dataclasses.replace(rotor, crack_depth=0.0))
    assert np.all(w <= w0 * (1 + 1e-12))


@settings(max_examples=30, deadline=None)
@given(depth=depths, speed=st.floats(min_value=1.0, max_value=1000.0))
def test_forced_response_is_finite_with_damping(depth, speed):
    rotor = DeLavalRotor(crack_depth=depth, damping_ratio=0.05, gravity=True, eccentricities=(1e-3, 4e-3))
    res = run_delaval_forced(rotor, [speed, speed * 1.01])
    assert np.all(np.isfinite(res.unbalance)) and np.all(np.isfinite(res.gravity))
