"""Floquet stability of the cracked FE rotor vs the classical asymmetric-shaft instability.

Source: an undamped rotor whose shaft has two different bending stiffnesses (here an open crack: weak
direction xi, strong eta) on isotropic supports is unstable exactly for spin speeds between its two
non-rotating natural frequencies, w_xi < Omega < w_eta (Foote, Poritsky & Slade, "Critical speeds of a
rotor with unequal shaft flexibilities, mounted in bearings of unequal flexibility", J. Appl. Mech. 10 (1943)
A77-A84; Genta, *Dynamics of Rotating Systems*, Springer 2005, sec. 6.4); paper 000 finds the same band
between its two bending eigenvalues. The boundaries are taken from run_modal of the same FE rotor with the
crack frozen at Phi = 0 and 90 deg, an independent (time-invariant) computation. For the open crack on
isotropic supports the rotating-frame formulation (run_rotating_frame) is time-invariant and exact; it is a
second, independent method for the Floquet growth rates.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from rotorlab.analyses.modal import run_modal
from rotorlab.analyses.stability import run_stability_map
from rotorlab.io import load_rotor

pytestmark = pytest.mark.validation

PRESETS = Path(__file__).resolve().parents[2] / "assets" / "presets"
# Speeds probed at a relative distance of 1e-3 from the band edges: the Ritz + static-condensation reduction
# reproduces the frozen frequencies to 1e-6 (checked below), far inside that margin.
EDGE_MARGIN = 1e-3
# Reduced frozen-crack frequencies vs run_modal of the full model (static corrections make the reduction
# exact for the quasi-static crack up to the near-massless shaft's inertia, O(1e-9)). The reference is the
# less precise side: run_modal's state-space eigenvalues of this rotor move by 8e-7 relative with the BLAS
# kernel and thread count (2026-12-17, an AMD EPYC: 148.930685 rad/s with one OpenBLAS thread, 148.930811 with
# two; the reduced value 148.930733 in both), so the bound is 2e-6 (it was 1e-7, met on the earlier machines).
FROZEN_RTOL = 2e-6
# Spectral radius of the step-converged monodromy: 24 vs 96 midpoint-exponential intervals.
STEP_CONVERGENCE_RTOL = 1e-6


def _delaval(depth: float, model: str = "open") -> Any:
    data = tomllib.loads((PRESETS / "paper000_delaval_fe.toml").read_text(encoding="utf-8"))
    data["crack"] = {"position": 0.5, "depth_ratio": depth, "model": model}
    return load_rotor(data)


def _band(rotor: Any) -> tuple[float, float]:
    w = run_modal(rotor, 0.0, n_modes=2, crack_angle=0.0).natural_frequencies
    return float(w[0]), float(w[1])


@pytest.mark.parametrize("depth", [0.3, 0.5])
def test_unstable_exactly_between_the_frozen_frequencies(depth: float) -> None:
    rotor = _delaval(depth)
    low, high = _band(rotor)
    probes = np.array(
        [low * (1 - EDGE_MARGIN), low * (1 + EDGE_MARGIN), 0.5 * (low + high), high * (1 - EDGE_MARGIN),
         high * (1 + EDGE_MARGIN), 0.5 * low, 2.0 * high]
    )  # fmt: skip
    res = run_stability_map(rotor, probes, [depth], n_modes=2)
    np.testing.assert_array_equal(res.unstable[0], [False, True, True, True, False, False, False])
    assert np.all(res.growth_rate[0, 1:4] > 0.0)


def test_intact_undamped_rotor_is_neutral() -> None:
    res = run_stability_map(_delaval(0.5), np.array([50.0, 150.0, 400.0]), [0.0], n_modes=2)
    np.testing.assert_allclose(res.spectral_radius, 1.0, atol=1e-9)
    assert not res.unstable.any()


def test_monodromy_converged_in_steps() -> None:
    rotor = load_rotor(
        tomllib.loads((PRESETS / "paper001_fe_rotor.toml").read_text(encoding="utf-8"))
        | {"crack": {"position": 0.6, "depth_ratio": 0.4, "model": "mayes"}}
    )
    speeds = np.array([60.0, 85.0, 170.0, 330.0])
    coarse = run_stability_map(rotor, speeds, [0.4], steps=24)
    fine = run_stability_map(rotor, speeds, [0.4], steps=96)
    np.testing.assert_allclose(coarse.spectral_radius, fine.spectral_radius, rtol=STEP_CONVERGENCE_RTOL)


def test_support_damping_stabilises_the_band() -> None:
    """Paper 001 rotor (supports 20 N s/m) with an open crack is stable in the same band once damped, unstable
    when its support damping is removed."""
    base = tomllib.loads((PRESETS / "paper001_fe_rotor.toml").read_text(encoding="utf-8"))
    base["crack"] = {"position": 0.6, "depth_ratio": 0.5, "model": "open"}
    damped = load_rotor(base)
    for b in base["bearing"]:
        b["cxx"] = b["cyy"] = 0.0
    undamped = load_rotor(base)
    low, high = _band(undamped)
    mid = np.array([0.5 * (low + high)])
    assert run_stability_map(undamped, mid, [0.5]).unstable.all()
    assert not run_stability_map(damped, mid, [0.5]).unstable.any()


def test_reduction_reproduces_frozen_frequencies() -> None:
    """The reduced, condensed stiffness at Phi = 0 has the frozen-crack frequencies of the full model."""
    from rotorlab.analyses import stability

    rotor = _delaval(0.5)
    block = stability._lateral_block(rotor, 2)
    flex = stability._axial_torsional_flexibility(rotor)
    change = stability._reduced_crack_change(rotor, block, flex, np.array([0.0]))
    s = stability._slow_stiffness(block, change, 2)[0]
    reduced = np.sort(np.sqrt(np.linalg.eigvals(s).real))
    np.testing.assert_allclose(reduced, _band(rotor), rtol=FROZEN_RTOL)


# Floquet (Ritz basis of 2-4 modes + static corrections, fast coordinates condensed) against the exact
# rotating-frame eigenvalues of the full model: growth rates measured within 0.3 % mid-band and 4 % at a
# band edge, where the rate itself goes to zero; 6 % bounds both.
GROWTH_RATE_RTOL = 0.06


@pytest.mark.parametrize("depth", [0.3, 0.5])
def test_rotating_frame_matches_floquet(depth: float) -> None:
    from rotorlab.analyses.stability import run_rotating_frame

    rotor = _delaval(depth)
    low, high = _band(rotor)
    speeds = np.linspace(low - 0.3 * (high - low), high + 0.3 * (high - low), 13)
    exact = run_rotating_frame(rotor, speeds)
    floquet = run_stability_map(rotor, speeds, [depth], n_modes=2)
    np.testing.assert_array_equal(exact.unstable, floquet.unstable[0])
    np.testing.assert_array_equal(exact.unstable, (speeds > low) & (speeds < high))
    inside = exact.unstable
    np.testing.assert_allclose(floquet.growth_rate[0, inside], exact.max_real_part[inside], rtol=GROWTH_RATE_RTOL)


def test_rotating_frame_refuses_anisotropic_supports() -> None:
    from rotorlab.analyses.stability import run_rotating_frame

    data = tomllib.loads((PRESETS / "paper001_fe_rotor.toml").read_text(encoding="utf-8"))
    data["bearing"][0]["kyy"] = 2.0e5
    with pytest.raises(ValueError, match="not isotropic"):
        run_rotating_frame(load_rotor(data), [100.0])
