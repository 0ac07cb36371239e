"""Open-crack FE rotor vs the de Laval model of paper 000 for the equivalent configuration.

Source: Papadopoulos & Dimarogonas, "Coupled longitudinal and bending vibrations of a rotating shaft with an
open crack", J. Sound Vib. 117(1) (1987) 81-93: disc of 3 kg at mid-span of a simply supported shaft
(L = 1 m, R = 0.01 m), crack at L/2; the de Laval stiffness is K = (C_shaft + T^T C_crack T)^-1
(rotorlab.models.delaval, validated against the paper in tests/validation/test_papadopoulos_1987.py).

The FE model is the preset assets/presets/paper000_delaval_fe.toml (near-massless shaft, stiff supports) with
a ``[crack]`` at 0.5 m, built with the flexibility-based cracked element of rotorlab.elements.cracked_shaft
(same open-crack compliance). At rest and with the crack frozen at Phi = 0 (crack normal along +X), the two
lowest FE modes are the bending eigenvalues of the de Laval rotor (xi = X weak, eta = Y).
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from rotorlab.analyses.modal import run_modal
from rotorlab.io import load_rotor
from rotorlab.models.delaval import DeLavalRotor

pytestmark = pytest.mark.validation

PRESET = Path(__file__).resolve().parents[2] / "assets" / "presets" / "paper000_delaval_fe.toml"
# Departures of the FE idealisation from the de Laval one, both evaluated: shaft mass 3.1e-4 kg with Rayleigh
# effective mass 17/35 lowers w by 2.5e-5; support springs 1e10 N/m vs 48EI/L^3 = 7.8e4 N/m lower it by
# 3.9e-6. Measured -2.7e-5 uncracked; 4e-5 bounds it.
IDEALISATION_RTOL = 4e-5
# The same idealisation error cancels in the cracked/uncracked ratio to O(1e-6); what is left is the shear
# (P2) load the FE crack element also transmits, absent from the de Laval load map.
RATIO_RTOL = 5e-6
# The crack module stores K(Phi) as a truncated harmonic series, so K(90 deg) equals the rotated K(0) to
# ~1e-7 (measured 7e-8 on the frequencies), not to round-off.
ROTATION_RTOL = 1e-6


def _preset_with_crack(depth: float | None) -> Any:
    data = tomllib.loads(PRESET.read_text(encoding="utf-8"))
    if depth is not None:
        data["crack"] = {"position": 0.5, "depth_ratio": depth, "model": "open", "kind": "flexibility"}
    return load_rotor(data)


def _delaval_bending(depth: float) -> np.ndarray:
    rotor = DeLavalRotor(crack_depth=depth)
    w = np.sqrt(np.linalg.eigvalsh(rotor.stiffness_matrix() / rotor.mass))
    return np.sort(w)[:2]  # the third is the longitudinal eigenvalue (~4.5e3 rad/s)


def _fe_bending(depth: float | None) -> np.ndarray:
    modal = run_modal(_preset_with_crack(depth), 0.0, n_modes=2, crack_angle=0.0)
    return modal.natural_frequencies


@pytest.mark.parametrize("depth", [0.2, 0.35, 0.5])
def test_open_crack_eigenvalues_match_delaval(depth: float) -> None:
    np.testing.assert_allclose(_fe_bending(depth), _delaval_bending(depth), rtol=IDEALISATION_RTOL)


@pytest.mark.parametrize("depth", [0.2, 0.35, 0.5])
def test_crack_frequency_drop_ratio(depth: float) -> None:
    fe = _fe_bending(depth) / _fe_bending(None)
    dl = _delaval_bending(depth) / _delaval_bending(0.0)
    np.testing.assert_allclose(fe, dl, rtol=RATIO_RTOL)
    assert fe[0] < fe[1] < 1.0  # the weak direction (xi, across the crack edge) drops most


def test_frozen_angle_rotates_the_weak_direction() -> None:
    """At Phi = 90 deg the crack normal is along +Y: same two frequencies, weak mode now in Y."""
    rotor = _preset_with_crack(0.5)
    at0 = run_modal(rotor, 0.0, n_modes=2, crack_angle=0.0)
    at90 = run_modal(rotor, 0.0, n_modes=2, crack_angle=np.pi / 2)
    np.testing.assert_allclose(at90.natural_frequencies, at0.natural_frequencies, rtol=ROTATION_RTOL)
    disc = 6 * 4
    weak0, weak90 = at0.mode_shapes[0], at90.mode_shapes[0]
    assert abs(weak0[disc]) > 1e3 * abs(weak0[disc + 1])  # along X
    assert abs(weak90[disc + 1]) > 1e3 * abs(weak90[disc])  # along Y


# Rotating-frame eigenvalues (paper 000 eqs. 3.2 and 4.1, here undamped, via DeLavalRotor): the
# idealisation error above (4e-5) shifts the bending eigenvalues; measured 4.1e-5, bound 1e-4. Inside the
# instability band the eigenvalue is real and is a small difference of large terms; measured 4.5e-4, 1e-3.
ROTATING_RTOL = 1e-4
GROWTH_RTOL = 1e-3


@pytest.mark.parametrize("speed", [50.0, 100.0, 151.0, 250.0])
def test_rotating_frame_eigenvalues_match_delaval(speed: float) -> None:
    import scipy.linalg

    from rotorlab.analyses.stability import run_rotating_frame

    delaval = DeLavalRotor(crack_depth=0.5)
    m, c, k = delaval.rotating_frame_matrices(speed)
    a = np.block([[np.zeros((3, 3)), np.eye(3)], [-np.linalg.solve(m, k), -np.linalg.solve(m, c)]])
    lam = scipy.linalg.eigvals(a)
    fe = run_rotating_frame(_preset_with_crack(0.5), [speed], n_modes=6).eigenvalues[0]
    if np.all(np.abs(lam.real) < 1e-9 * np.abs(lam)):  # outside the band: two bending frequencies
        expected = np.sort(np.abs(lam.imag[lam.imag > 0]))[:2]
        got = np.sort(np.abs(fe[np.abs(fe.imag) > 1e-9 * np.abs(fe)].imag))[:2]
        np.testing.assert_allclose(got, expected, rtol=ROTATING_RTOL)
    else:  # inside the band: a real pair +/- sigma (divergence in the rotating frame)
        np.testing.assert_allclose(np.abs(fe.real).max(), lam.real.max(), rtol=GROWTH_RTOL)
