"""Paper 000 trend on the FE rotor: the damped time response shows axial motion only when the shaft is cracked.

Source: C. A. Papadopoulos, A. D. Dimarogonas, "Coupled longitudinal and bending vibrations of a rotating shaft
with an open crack", J. Sound Vib. 117(1) (1987) 81-93, section 4 (time response: the x-y-z orbits of the
disc; the crack's c15 compliance couples bending normal to the crack edge with extension). The elements of the
intact rotor never couple axial and lateral motion, so there the axial response is zero to rounding; the cracked
element (flexibility-based, rotorlab.elements.cracked_shaft) carries the coupling.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from tests.unit.test_transient import MID, paper001_crack, paper001_rotor

from rotorlab.analyses.drives import ConstantSpeed
from rotorlab.analyses.transient import TransientOptions, TransientOutputs, run_transient
from rotorlab.elements.bearing import Bearing

pytestmark = pytest.mark.validation

# Intact: axial displacement is rounding noise relative to the lateral one (measured 1.3e-14).
INTACT_AXIAL_MAX = 1e-9
# Cracked a/D = 0.3: measured axial/lateral ratio 3.4e-4 (open and Mayes); a tenth of that bound marks "present".
CRACKED_AXIAL_MIN = 2e-5


def _axial_ratio(crack_name: str | None) -> float:
    axial = Bearing(kxx=1e5, kyy=1e5, cxx=20.0, cyy=20.0, kzz=1e7, czz=50.0)  # thrust bearing at node 0
    rotor = replace(paper001_rotor(), bearings=((0, axial), (12, paper001_rotor().bearings[1][1])))
    res = run_transient(
        rotor,
        ConstantSpeed(speed=100.0),
        0.5,
        outputs=TransientOutputs(nodes=(MID,)),
        options=TransientOptions(time_step=2e-4),
        crack=None if crack_name is None else paper001_crack(crack_name),
    )
    assert res.success
    return float(np.abs(res.z[:, 0]).max() / np.abs(res.x[:, 0]).max())


def test_no_axial_motion_without_crack() -> None:
    assert _axial_ratio(None) < INTACT_AXIAL_MAX


@pytest.mark.parametrize("name", ["open", "mayes"])
def test_axial_motion_with_crack(name: str) -> None:
    assert _axial_ratio(name) > CRACKED_AXIAL_MIN
