"""Property tests (hypothesis) for the crack mechanics: SPD, monotone in depth, periodic, bounded."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from rotorlab.cracks import models as cm
from rotorlab.cracks.closure import partial_compliance
from rotorlab.cracks.compliance import MAX_DEPTH_RATIO, open_crack_compliance
from rotorlab.cracks.section import cracked_section
from rotorlab.elements.cracked_shaft import CrackedShaft
from rotorlab.materials import Material

STEEL = Material.from_poisson(density=7850.0, youngs_modulus=2.06e11, poisson_ratio=0.3)
#: Eigenvalue round-off of 6x6/12x12 SI matrices relative to their largest entry (~1e-16 * cond ~ 1e-10).
EIG_RTOL = 1e-9

depths = st.floats(min_value=0.0, max_value=MAX_DEPTH_RATIO)
angles = st.floats(min_value=-10.0, max_value=10.0)
FAST = settings(max_examples=40, deadline=None)


def _min_eig(a: np.ndarray) -> float:
    return float(np.linalg.eigvalsh(0.5 * (a + a.T)).min())


def _shaft(depth: float) -> CrackedShaft:
    return CrackedShaft(length=0.04, radius=0.01, material=STEEL, depth_ratio=depth)


@FAST
@given(depth=depths, angle=angles)
def test_cracked_element_spd_on_deformations(depth: float, angle: float) -> None:
    """The node-2 block (node 1 clamped) of the open-crack element is symmetric positive definite."""
    s = _shaft(depth)
    k = s.flexibility_stiffness(s.crack_compliance(), angle)
    k22 = k[6:, 6:]
    assert np.array_equal(k, k.T)
    assert _min_eig(k22) > 0.0


@FAST
@given(d1=depths, d2=depths)
def test_compliance_grows_and_stiffness_drops_with_depth(d1: float, d2: float) -> None:
    lo, hi = sorted((d1, d2))
    c_lo = open_crack_compliance(lo, 0.01, 2.06e11, 0.3)
    c_hi = open_crack_compliance(hi, 0.01, 2.06e11, 0.3)
    assert _min_eig(c_hi - c_lo) >= -EIG_RTOL * max(np.abs(c_hi).max(), 1e-300)
    k_lo = _shaft(lo).flexibility_stiffness(c_lo, 0.0)[6:, 6:]
    k_hi = _shaft(hi).flexibility_stiffness(c_hi, 0.0)[6:, 6:]
    assert _min_eig(k_lo - k_hi) >= -EIG_RTOL * np.abs(k_lo).max()


@FAST
@given(depth=depths, angle=angles, name=st.sampled_from(["open", "mayes", "gasch"]))
def test_angle_models_periodic_and_bounded(depth: float, angle: float, name: str) -> None:
    model = cm.make_crack_model(name, _shaft(depth))
    opened = cm.OpenCrack(shaft=_shaft(depth))
    k = model.stiffness(angle)
    scale = np.abs(k).max()
    np.testing.assert_allclose(model.stiffness(angle + 2 * math.pi), k, rtol=0, atol=1e-11 * scale)
    assert _min_eig(model.intact_stiffness - k) >= -EIG_RTOL * scale
    assert _min_eig(k - opened.stiffness(angle)) >= -EIG_RTOL * scale


@FAST
@given(depth=st.floats(min_value=1e-3, max_value=MAX_DEPTH_RATIO), p4=st.floats(-1, 1), p5=st.floats(-1, 1))
def test_partial_compliance_between_closed_and_open(depth: float, p4: float, p5: float) -> None:
    """The open part's compliance is PSD and never exceeds the fully open crack's (Loewner order)."""
    full = open_crack_compliance(depth, 0.01, 2.06e11, 0.3)
    part = partial_compliance(depth, 0.01, 2.06e11, 0.3, p4, p5)
    scale = np.abs(full).max()
    # Both bounds are the Hermite-table interpolation error (~1e-8 of the open crack's largest entry), not
    # round-off: an almost closed crack (depth 0.5, p4 = 0.0039, p5 = -1) gave a smallest eigenvalue of -8.3e-9.
    assert _min_eig(part) >= -1e-7 * scale
    assert _min_eig(full - part) >= -1e-7 * scale


@FAST
@given(mu1=st.floats(0.0, 1.99), mu2=st.floats(0.0, 1.99))
def test_section_monotone_in_depth(mu1: float, mu2: float) -> None:
    lo, hi = sorted((mu1, mu2))
    a, b = cracked_section(lo, 1.0), cracked_section(hi, 1.0)
    assert b.area <= a.area
    assert b.second_moment_parallel <= a.second_moment_parallel * (1 + 1e-14)
    assert b.second_moment_normal <= a.second_moment_normal * (1 + 1e-14)
    assert 0.0 < b.second_moment_parallel <= b.second_moment_normal * (1 + 1e-14) <= math.pi / 4 * (1 + 1e-14)


@settings(max_examples=25, deadline=None)
@given(mu=st.floats(0.0, 1.6), angle=angles)
@example(mu=1e-8, angle=0.0)  # the shallow crack of the round-off comment below
def test_weight_dominated_section_bounded_and_periodic(mu: float, angle: float) -> None:
    """Open section (rotated) <= breathing section <= intact circle, as area-moment tensors."""
    m = cm.weight_dominated_section(angle, mu, 1.0)
    tensor = np.array([[m.i_xx, m.i_xy], [m.i_xy, m.i_yy]])
    sec = cracked_section(mu, 1.0)
    c, s = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -s], [s, c]])
    opened = rot @ np.diag([sec.second_moment_parallel, sec.second_moment_normal]) @ rot.T
    assert _min_eig(np.eye(2) * math.pi / 4 - tensor) >= -1e-12
    assert _min_eig(tensor - opened) >= -1e-12
    # Two routes to the area (the open section's closed form; the breathing section's summed moments): for a
    # shallow crack the removed segment is below round-off, and the summed route is up to ~160 ulp of pi off
    # (1.2e-14 relative at mu = 1e-8, found by hypothesis; at most 7e-14 on a scan of mu = 1e-14..0.1 and 13
    # angles), so 1e-12: still a millionth of the area a crack of mu = 1e-4 removes.
    assert sec.area * (1 - 1e-12) <= m.area <= math.pi * (1 + 1e-12)
    again = cm.weight_dominated_section(angle + 2 * math.pi, mu, 1.0)
    assert abs(again.i_xx - m.i_xx) < 1e-12 and abs(again.i_xy - m.i_xy) < 1e-12
