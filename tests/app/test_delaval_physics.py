"""The de Laval page's data change as the physics of paper 000 says, checked through the views' bound functions.

* A deeper open crack weakens the shaft normal to the crack edge: the lower (weak-direction) forward critical
  speed falls, from the healthy sqrt(48 EI / (m L^3)) (checked against that closed form, written out here);
* the disc weight, rotating at -Omega in the shaft frame, gives a 2X response only through the crack's
  stiffness asymmetry: 2X grows with the depth;
* the axial (Z) motion exists only with a crack (the bending-extension coupling of the compliance matrix).
"""

import math

import numpy as np
import pytest
from app.forms import PAPER_ROTOR, DeLavalForm, RunForm
from app.views.campbell import CampbellView, StabilityView
from app.views.forced import ForcedResponseView
from app.views.time_response import TimeResponseView, time_readout

#: Relative agreement of the healthy critical speed with the closed form: the sweep's crossing is found by
#: root bracketing to ~1e-10; the stationary frame uses the same E, I, m, L.
CLOSED_FORM_RTOL = 1e-6
RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)
#: Largest 2X of the healthy rotor relative to the cracked one (a/D = 0.5) [-]: leakage only (see the test).
HEALTHY_2X_LEAKAGE = 1e-2
#: Growth rate counted as unstable [1/s]: undamped, the healthy rotor's real parts are round-off (~1e-13 1/s)
#: around zero; 1e-6 of the bending eigenvalue (~150 rad/s).
UNSTABLE_GROWTH = 1.5e-4


def _first_critical(rotor: DeLavalForm, run: RunForm) -> float:
    view = CampbellView(rotor=rotor, run=run)
    forward = np.asarray(view.sources["critical"].data["campbell_speed"])
    return float(forward[np.asarray(view.sources["critical"].data["campbell_frequency"]) > 0].min())


def _two_x(view: TimeResponseView) -> float:
    f = np.asarray(view.spectrum_sources["x"].data["spectrum_frequency"])
    a = np.nan_to_num(np.asarray(view.spectrum_sources["x"].data["spectrum_amplitude"]))
    two = 2.0 * view.run.operating_speed / 60.0
    k = int(np.argmin(np.abs(f - two)))
    return float(a[k - 1 : k + 2].max())


def test_healthy_critical_speed_is_the_closed_form() -> None:
    e, r, m, length = (PAPER_ROTOR[k] for k in ("youngs_modulus", "radius", "mass", "length"))
    inertia = math.pi * r**4 / 4.0
    expected = math.sqrt(48.0 * e * inertia / (m * length**3)) * RPM_PER_RAD_S
    got = _first_critical(DeLavalForm(crack_depth=0.0, damping_ratio=0.0), RunForm())
    assert got == pytest.approx(expected, rel=CLOSED_FORM_RTOL)


def test_a_deeper_crack_lowers_the_weak_direction_critical_speed() -> None:
    run = RunForm()
    speeds = [_first_critical(DeLavalForm(crack_depth=d, damping_ratio=0.0), run) for d in (0.0, 0.2, 0.35, 0.5)]
    assert all(b < a for a, b in zip(speeds, speeds[1:], strict=False)), speeds


def test_a_deeper_crack_raises_2x_and_only_a_crack_moves_the_disc_axially() -> None:
    run = RunForm(operating_speed=700.0, duration=3.0, compare=False)  # near the sub-critical (2X) resonance
    rotor = DeLavalForm(crack_depth=0.0, unbalance=False, gravity=True)
    view = TimeResponseView(rotor=rotor, run=run)
    two_x, axial = [], []
    for depth in (0.0, 0.25, 0.5):
        rotor.crack_depth = depth
        view.request()  # no server session: computed in line
        two_x.append(_two_x(view))
        axial.append(len(view.spectrum_sources["z"].data["spectrum_amplitude"]))
    # healthy: the weight only sags the shaft; what the 2X bin holds is the Hann window's leakage of that
    # 0.38 mm static sag and of the decaying start-up transient, ~0.25 % of the cracked rotor's 2X
    assert two_x[0] < HEALTHY_2X_LEAKAGE * two_x[2]
    assert two_x[0] < two_x[1] < two_x[2]
    assert axial[0] == 0 and axial[1] > 0 and axial[2] > 0  # the Z line only when cracked
    assert "steady axial amplitude 0 mm" not in time_readout(view.results())


def test_forced_axial_response_only_when_cracked() -> None:
    run = RunForm()
    healthy = ForcedResponseView(rotor=DeLavalForm(crack_depth=0.0), run=run).data(2)
    cracked = ForcedResponseView(rotor=DeLavalForm(crack_depth=0.3), run=run).data(2)
    assert np.isnan(healthy["unbalance"]["forced_amplitude"]).all()
    assert np.isfinite(cracked["unbalance"]["forced_amplitude"][1:]).all()


def test_the_unstable_band_widens_with_the_depth_in_the_stability_map() -> None:
    view = StabilityView(rotor=DeLavalForm(damping_ratio=0.0), run=RunForm())
    (growth,) = view.sources["map"].data["stability_growth"]
    assert not (np.asarray(growth)[0] > UNSTABLE_GROWTH).any()  # healthy: isotropic, stable everywhere
    bands = view.sources["bands"].data
    depth = (np.asarray(bands["stability_band_bottom"]) + np.asarray(bands["stability_band_top"])) / 2
    width = np.asarray(bands["stability_band_end"]) - np.asarray(bands["stability_band_start"])
    assert depth.min() > 0.0  # no band without a crack
    w_half, w_full = width[np.isclose(depth, 0.25)].sum(), width[np.isclose(depth, 0.5)].sum()
    assert w_full > w_half > 0.0  # the band widens with the depth
