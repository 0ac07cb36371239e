"""The FE page's run controls without a browser: support anisotropy, run-down, motor drive (speed as an output,
Sommerfeld capture), gravity and the output position move the results as closed forms and physics say."""

import math

import numpy as np
import pytest
from app.fe import compute, plots
from app.fe import runup_views as rv
from app.fe.forms import FERotorForm, FESettings
from app.fe.page import FERotorPage, drive_readout, runups
from app.units import rpm_to_rad_s

#: Paper 001 rotor (Table 1): aluminium, L = 1.2 m, D = 50 mm, E = 70 GPa [kg/m^3, m, m, Pa].
DENSITY, LENGTH, DIAMETER, YOUNG = 2700.0, 1.2, 0.05, 70.0e9
#: Rigid-shaft bounce sqrt(2k/m) in X and Y with kyy = 2 kxx: the ratio of the two lowest frequencies is sqrt(2)
#: when the shaft is far stiffer than the supports (k = 1e4 N/m); the shaft's flexibility lowers the stiffer
#: direction a little more (measured 0.6 %).
ANISOTROPY_RTOL = 0.015
#: Static sag at mid-span: Euler-Bernoulli elements with consistent loads give exact nodal deflections, so only
#: the static solve's round-off (and the integrator's start) separate them [-].
SAG_RTOL = 1e-6
#: Initial angular acceleration of the motor drive vs T(Ω0) / J [-]: the motor line falls over the first ten steps
#: and the unbalance reaction adds a small torque (measured 0.8 %).
MOTOR_RTOL = 0.02


def _polar_inertia() -> float:
    mass = DENSITY * math.pi * DIAMETER**2 / 4 * LENGTH
    return 0.5 * mass * (DIAMETER / 2) ** 2


def test_anisotropic_supports_split_the_bounce_modes_and_add_backward_whirl() -> None:
    k = 1.0e4
    cr = compute.campbell(FESettings(support_stiffness=k, support_anisotropy=2.0))
    low, high = cr.frequencies[0, :2]  # X bounce on kxx, Y bounce on kyy = 2 kxx, at (practically) rest
    assert high / low == pytest.approx(math.sqrt(2.0), rel=ANISOTROPY_RTOL)
    iso, aniso = (runups(FESettings(support_anisotropy=a), False).analysis.full for a in (1.0, 2.0))
    k1 = int(np.argmin(np.abs(iso.frequency - rpm_to_rad_s(2500.0) / (2 * math.pi))))
    assert iso.backward[k1] < 0.01 * iso.forward[k1]  # circular forward orbit
    assert aniso.backward[k1] > 0.2 * aniso.forward[k1]  # elliptical: (a - b) / 2 backward


def test_run_down_decelerates_and_peaks_below_the_critical_speed() -> None:
    settings = FESettings(start_speed=rpm_to_rad_s(2500.0), end_speed=rpm_to_rad_s(600.0))
    assert settings.run_down and settings.top_speed == pytest.approx(rpm_to_rad_s(2500.0))
    run = compute.runup(settings)
    speed = np.asarray(run.result.speed)
    assert speed[0] == pytest.approx(settings.start_speed) and speed[-1] == pytest.approx(settings.end_speed)
    assert np.all(np.diff(speed) <= 1e-9)
    critical = plots.forward_criticals(compute.campbell(settings))[0].speed
    at, radius = plots.envelope(run)
    assert 0.8 * critical < at[radius.argmax()] < critical  # the resonance lags the passage: below it going down
    assert "run-down" in drive_readout(runups(settings, False))


def test_motor_drive_accelerates_the_polar_inertia_and_a_weak_one_is_captured() -> None:
    start, end = 120.0, rpm_to_rad_s(2000.0)
    strong = FESettings(drive="torque", motor_torque=1.0, unbalance_factor=10.0, start_speed=start, end_speed=end)
    views = runups(strong, False)
    tr = views.run.result
    alpha0 = (tr.speed[10] - tr.speed[0]) / (tr.t[10] - tr.t[0])
    torque = strong.motor_torque * (1.0 - start / (compute.NO_LOAD_FACTOR * end))  # the motor line at Ω0
    assert alpha0 == pytest.approx(torque / _polar_inertia(), rel=MOTOR_RTOL)
    assert "passed the critical speed" in drive_readout(views)
    weak = runups(FESettings(**{**_fields(strong), "motor_torque": 0.1}), False)
    assert views.critical is not None and weak.run.result.speed.max() < 1.05 * views.critical
    assert "captured at the critical speed (Sommerfeld effect)" in drive_readout(weak)
    speed_view = rv.runup_data(weak)  # the speed plot: this rotor and the critical line, no healthy rotor
    assert speed_view["speed"]["fe_drive_speed"].size and speed_view["critical"]["fe_drive_critical_speed"].size
    assert speed_view["speed_healthy"]["fe_drive_healthy_speed"].size == 0


def _fields(settings: FESettings) -> dict[str, object]:
    return {name: getattr(settings, name) for name in settings.__dataclass_fields__}


def test_gravity_switch_removes_the_static_sag() -> None:
    area, inertia = math.pi * DIAMETER**2 / 4, math.pi * DIAMETER**4 / 64
    weight = DENSITY * area * 9.80665
    sag = weight * LENGTH / (2 * 1.0e5) + 5 * weight * LENGTH**4 / (384 * YOUNG * inertia)  # springs + beam
    on, off = compute.runup(FESettings()), compute.runup(FESettings(gravity=False))
    assert on.result.x[0, on.node] == pytest.approx(sag, rel=SAG_RTOL)
    assert abs(off.result.x[0, off.node]) < SAG_RTOL * sag  # no weight: no sag (round-off only)


def test_output_position_picks_the_node_without_a_new_run() -> None:
    page = FERotorPage()
    before = page.runup
    page.widgets["output_position"].value_throttled = 0.25
    page.form.output_position = 0.25
    assert page.runup.run.result is before.run.result  # same cached run-up, read elsewhere
    assert page.runup.analysis.node == 3 and page.runup.run.node == 3
    assert page.runup.analysis.position == pytest.approx(0.3)  # z/L = 0.25 of 1.2 m: node 3 of 0.1 m elements


def test_form_controls_have_units_ranges_and_tooltips() -> None:
    form = FERotorForm()
    for name in ("support_anisotropy", "start_speed", "drive", "motor_torque", "motor_duration", "gravity",
                 "output_position", "unbalance_factor", "orbit_filter"):  # fmt: skip
        parameter = form.param[name]
        assert parameter.doc and len(parameter.doc) > 40, name
        if isinstance(parameter, type(form.param.start_speed)):
            assert parameter.bounds is not None and "[" in (parameter.label or ""), name
