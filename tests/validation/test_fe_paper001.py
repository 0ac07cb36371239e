"""Paper 001 rotor (Mehralian, Firouz-Abadi & Yousefi, Table 1) in the rigid-support limit vs closed form.

Source: Mehralian, Firouz-Abadi & Yousefi, "Effect of support parameters on the vibrations of a cracked rotor
passing through critical speed", Table 1 (L = 1.2 m, r = 25 mm, rho = 2700 kg/m^3, E = 70 GPa, supports
1e5 N/m and 20 N s/m, 12 Euler-Bernoulli elements). Closed form: pinned-pinned Rayleigh beam at rest,
w_n = sqrt(E I k^4 / (rho A + rho I k^2)), k = n pi / L (see tests/validation/test_fe_simply_supported.py).

The preset is loaded from assets/presets/paper001_fe_rotor.toml; its supports are stiffened towards rigid.
The flexible-support rotor is compared with ROSS in benchmarks/bench_fe.py (same rotor, same mesh).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from rotorlab.analyses.modal import run_modal
from rotorlab.elements.bearing import Bearing
from rotorlab.io import load_rotor

pytestmark = pytest.mark.validation

PRESET = Path(__file__).resolve().parents[2] / "assets" / "presets" / "paper001_fe_rotor.toml"
E, RHO, R, L = 70e9, 2700.0, 0.025, 1.2
AREA, INERTIA = math.pi * R**2, math.pi * R**4 / 4

# 12 cubic elements: the h^4 discretisation error of mode 2 is 1.64e-5 at 16 elements
# (test_fe_simply_supported), i.e. 5.2e-5 at 12; mode 1 has 1/16 of it (3.3e-6). Bounds 2x those.
TWELVE_ELEMENT_RTOL = np.array([7e-6, 7e-6, 1e-4, 1e-4])
# Support compliance: the frequency shift from pinned scales as k_shaft / k_support; 1e10 N/m against
# 48 E I / L^3 = 6e5 N/m leaves ~1e-5 on mode 1.
STIFF_SUPPORT_RTOL = 3e-5


def _rayleigh(n: int) -> float:
    k = n * math.pi / L
    return math.sqrt(E * INERTIA * k**4 / (RHO * AREA + RHO * INERTIA * k**2))


def _with_supports(stiffness: float | None) -> object:
    rotor = load_rotor(PRESET)
    if stiffness is None:
        n = rotor.n_nodes - 1
        return dataclasses.replace(rotor, bearings=(), constraints=(0, 1, 6 * n, 6 * n + 1))
    bearings = tuple((node, Bearing(kxx=stiffness, kyy=stiffness)) for node, _ in rotor.bearings)
    return dataclasses.replace(rotor, bearings=bearings)


def _first_lateral(rotor: object) -> np.ndarray:
    modal = run_modal(rotor, 0.0, n_modes=8)  # type: ignore[arg-type]
    return np.array([w for w, k in zip(modal.natural_frequencies, modal.kinds, strict=True) if k == "lateral"])


def test_preset_matches_table_1() -> None:
    rotor = load_rotor(PRESET)
    assert rotor.n_nodes == 13
    assert rotor.node_positions[6] == pytest.approx(L / 2)
    assert {b.kxx for _, b in rotor.bearings} == {1e5}
    assert {b.cxx for _, b in rotor.bearings} == {20.0}
    mat = rotor.shaft[0].material
    assert (mat.density, mat.youngs_modulus) == (RHO, E)


def test_pinned_limit_matches_closed_form() -> None:
    lateral = _first_lateral(_with_supports(None))
    expected = np.repeat([_rayleigh(1), _rayleigh(2)], 2)
    assert np.all(np.abs(lateral[:4] / expected - 1.0) < TWELVE_ELEMENT_RTOL), lateral[:4] / expected - 1.0


def test_stiff_supports_converge_to_pinned() -> None:
    """Shift from the pinned value falls as 1 / k_support and is within the bound at 1e10 N/m."""
    pinned = _first_lateral(_with_supports(None))[0]
    shifts = [abs(_first_lateral(_with_supports(k))[0] / pinned - 1.0) for k in (1e8, 1e9, 1e10)]
    ratios = np.array(shifts[:-1]) / np.array(shifts[1:])
    np.testing.assert_allclose(ratios, 10.0, rtol=0.05)  # 1/k: factor 10 per decade, 5 % for O(1/k^2)
    assert shifts[-1] < STIFF_SUPPORT_RTOL


def test_flexible_supports_lower_the_first_mode() -> None:
    """Table 1 supports (1e5 N/m) are soft: the first mode falls far below the pinned value (rigid-body bounce
    w = sqrt(2 k / m_shaft) = 177 rad/s is an upper bound; sec. 3.2 of paper 001 discusses this regime)."""
    flexible = _first_lateral(load_rotor(PRESET))[0]
    bounce = math.sqrt(2 * 1e5 / (RHO * AREA * L))
    assert flexible < bounce < _rayleigh(1)
