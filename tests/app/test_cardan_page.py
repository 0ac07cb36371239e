"""The Cardan page (paper 002) without a browser: form -> SI parameters, plots hold the computed data in display
units, and the physics the views show is checked against closed forms (the drive disc's 1X unbalance response,
the annular-gap Reynolds number) and against the healthy rotor (the crack's 2X).
"""

import math

import holoviews as hv
import numpy as np
import param
import pytest
from app.cardan import compute, plots
from app.cardan.forms import BASE_ROTOR, VISCOSITIES, CardanForm, CardanSettings, build_rotor
from app.cardan.page import CardanPage, compare_readout, create_cardan_app, reynolds_readout
from app.units import m_to_mm

#: Float round trip of display-unit conversions (rpm, mm, degrees) [-].
CONVERSION_RTOL = 1e-12
#: 1X amplitude read from the spectrum vs the closed-form unbalance response [-]. The flat-top window's
#: amplitude error is below 0.01 dB (1.2e-3) and the start-up transient has decayed to exp(-zeta w t) < 1e-2
#: of its (already small, near-equilibrium) start after 2 s; measured agreement 2e-5.
ONE_X_RTOL = 2e-3
#: Without crack and misalignment nothing excites 2X: what the spectrum shows there is leakage of 1X and of the
#: decaying start-up transient, measured 1e-6 of 1X for a 2 s record [-].
HEALTHY_2X_SHARE = 1e-4
#: Mean of the STFT's 1X line vs the mean shaft frequency of the window [-]: both average the same speed, the
#: STFT only at its slice centres, so the 5 Hz torque ripple (speed ripple well under 1 %) can differ a little.
SPEED_RIPPLE = 1e-2
#: Least 2X growth the a/D = 0.3 crack must show against the healthy rotor [-] (measured about 3e4).
CRACK_2X_GROWTH = 100.0


def _aligned(**fields: object) -> CardanForm:
    """Form with the joint aligned and no torque ripple, so the drive disc is a plain de Laval rotor."""
    return CardanForm(misalignment=0.0, torque_amplitude=0.0, **fields)


def _data(element: hv.Overlay, label: str, dim: str) -> np.ndarray:
    for el in element:
        if el.label == label:
            return np.asarray(el.dimension_values(dim))
    raise AssertionError(f"no element {label!r} in {[e.label for e in element]}")


def test_form_converts_display_units_to_si() -> None:
    form = CardanForm(speed=1200.0, outer_radius=50.0, misalignment=15.0, viscosity=2.0, density=1000.0)
    s = form.settings
    assert s.speed == pytest.approx(1200.0 * 2.0 * math.pi / 60.0, rel=CONVERSION_RTOL)
    assert s.outer_radius == pytest.approx(0.05, rel=CONVERSION_RTOL)
    assert s.misalignment == pytest.approx(math.radians(15.0), rel=CONVERSION_RTOL)
    rotor = build_rotor(s)
    assert rotor.motor.reference_speed == s.speed and rotor.misalignment == s.misalignment
    assert rotor.fluid is not None and (rotor.fluid.viscosity, rotor.fluid.density) == (2.0, 1000.0)
    assert rotor.fluid.outer_radius == s.outer_radius
    assert rotor.crack is None and rotor.drive == BASE_ROTOR.drive


def test_switches_remove_fluid_and_place_the_crack() -> None:
    form = CardanForm(fluid=False, crack=True, depth_ratio=0.4, crack_model="mayes")
    rotor = build_rotor(form.settings)
    assert rotor.fluid is None
    assert rotor.crack is not None and not rotor.crack.response_dependent
    deeper = build_rotor(CardanForm(crack=True, depth_ratio=0.5, crack_model="mayes").settings)
    assert deeper.crack is not None and deeper.crack.table.max() > rotor.crack.table.max()  # more compliance


def test_settings_validation_names_the_field() -> None:
    good = CardanForm().settings
    fields = {f: getattr(good, f) for f in good.__dataclass_fields__}
    with pytest.raises(ValueError, match=r"outer_radius.*\[m\]"):
        CardanSettings(**{**fields, "outer_radius": 0.01})
    with pytest.raises(ValueError, match=r"viscosity.*Pa s"):
        CardanSettings(**{**fields, "viscosity": 0.0})


def test_spectrum_plot_holds_the_spectrum_in_mm() -> None:
    s = CardanForm().settings
    analysis = compute.analyse(s)
    element = plots.spectrum_plot(analysis, compute.analyse(s.healthy()))
    freq = _data(element, "this rotor", "cardan_frequency")
    amp = _data(element, "this rotor", "cardan_amplitude")
    band = (analysis.spectrum.frequency > 0) & (analysis.spectrum.frequency <= 4 * analysis.shaft_frequency)
    expected = m_to_mm(np.asarray(analysis.spectrum.amplitude[band]))
    np.testing.assert_array_equal(freq, analysis.spectrum.frequency[band])
    shown = expected > plots.LOG_FLOOR * expected.max()  # below the floor the log axis shows the floor
    np.testing.assert_allclose(amp[shown], expected[shown], rtol=CONVERSION_RTOL)
    marks = _data(element, "1X, 2X, 3X", "cardan_amplitude")
    np.testing.assert_allclose(marks, m_to_mm(analysis.order_amplitudes), rtol=CONVERSION_RTOL)


def test_torsion_signal_is_shown_in_rad_and_waveforms_in_mm() -> None:
    s = CardanForm(signal="torsion_drive").settings
    analysis = compute.analyse(s)
    marks = _data(plots.spectrum_plot(analysis), "1X, 2X, 3X", "cardan_amplitude")
    np.testing.assert_allclose(marks, analysis.order_amplitudes, rtol=CONVERSION_RTOL)
    result = compute.simulate(s)
    lateral, torsion = plots.waveform_plots(result)
    x = _data(lateral, "drive disc X", "cardan_lateral")
    step = math.ceil(result.t.size / 4000)
    np.testing.assert_allclose(x, m_to_mm(np.asarray(result.x1))[::step], rtol=CONVERSION_RTOL)
    np.testing.assert_allclose(_data(torsion, "drive shaft φ₁", "cardan_torsion"), result.torsion_drive[::step])
    orbit_x = _data(plots.orbit_plot(result), "from start", "cardan_orbit_x")
    np.testing.assert_allclose(orbit_x, m_to_mm(np.asarray(result.x1))[::step], rtol=CONVERSION_RTOL)


@pytest.mark.parametrize("viscosity", [0.01, 5.0])
def test_one_x_matches_the_closed_form_unbalance_response(viscosity: float) -> None:
    """|x| = m e w^2 / |k - (m + m_a) w^2 + i (c + c_f) w| for the aligned, uncracked drive disc."""
    s = _aligned(viscosity=viscosity, duration=4.0).settings
    rotor, analysis = build_rotor(s), compute.analyse(s)
    added_mass, fluid_damping = rotor.fluid_lumped()
    d, w = rotor.drive, 2.0 * math.pi * analysis.shaft_frequency
    dyn = d.bending_stiffness - (d.disc_mass + added_mass) * w**2 + 1j * (d.lateral_damping + fluid_damping) * w
    assert analysis.order_amplitudes[0] == pytest.approx(d.disc_mass * d.eccentricity * w**2 / abs(dyn), rel=ONE_X_RTOL)


def test_raising_viscosity_lowers_the_drive_disc_one_x() -> None:
    amps = []
    for viscosity in (0.01, 0.5, 5.0):
        element = plots.spectrum_plot(compute.analyse(CardanForm(viscosity=viscosity).settings))
        amps.append(_data(element, "1X, 2X, 3X", "cardan_amplitude")[0])
    assert amps[0] > amps[1] > amps[2]


def test_the_crack_raises_two_x_against_the_healthy_rotor() -> None:
    s = _aligned(crack=True, depth_ratio=0.3).settings
    cracked, healthy = compute.analyse(s), compute.analyse(s.healthy())
    element = plots.spectrum_plot(cracked, healthy)
    two_x = _data(element, "1X, 2X, 3X", "cardan_amplitude")[1]
    assert healthy.order_amplitudes[1] < HEALTHY_2X_SHARE * healthy.order_amplitudes[0]
    assert two_x > CRACK_2X_GROWTH * m_to_mm(healthy.order_amplitudes[1])
    growth = cracked.order_amplitudes[1] / healthy.order_amplitudes[1]
    assert f"2X ×{growth:.3g}" in compare_readout(cracked, healthy, crack=True)


def test_reynolds_readout_and_turbulent_warning() -> None:
    s = CardanForm().settings
    result = compute.simulate(s)
    gap = s.outer_radius - BASE_ROTOR.drive.radius
    reynolds = s.density * s.speed * BASE_ROTOR.drive.radius * gap / s.viscosity  # surface speed x gap
    assert result.reynolds == pytest.approx(reynolds, rel=CONVERSION_RTOL)
    text, severity = reynolds_readout(result)
    assert severity == "success" and "laminar" in text
    text, severity = reynolds_readout(compute.simulate(CardanForm(viscosity=0.001).settings))
    assert severity == "warning" and "turbulent" in text
    assert reynolds_readout(compute.simulate(CardanForm(fluid=False).settings))[1] == "info"


def test_squeezed_view_shows_the_index() -> None:
    settings = CardanForm(duration=1.0).settings
    readout = CardanPage.squeeze_index(settings)
    assert f"R = {compute.squeeze(settings).oscillation.mean_range:.3g} Hz" in readout


def test_squeeze_plot_holds_the_ridge_and_the_index() -> None:
    sq = compute.squeeze(CardanForm(duration=1.0).settings)
    element = plots.squeeze_plot(sq)
    ridge = _data(element, "IF ridge", "cardan_tf_frequency")
    step = math.ceil(sq.ridge.frequency.size / 4000)
    np.testing.assert_array_equal(ridge, sq.ridge.frequency[::step])
    cycles = sq.oscillation.cycle_range
    assert sq.oscillation.mean_range == pytest.approx(float(np.mean(cycles)), rel=CONVERSION_RTOL)


def test_page_renders_and_the_squeeze_follows_only_the_settled_form() -> None:
    page = CardanPage()
    page.__panel__().get_root()
    assert page.sidebar.objects
    page.form.viscosity = 5.0
    assert page.form.settings.viscosity == 5.0 and page.settled.settings.viscosity == 0.5
    page.settle()
    assert page.settled.settings.viscosity == 5.0
    slider = page.widgets["viscosity"]  # a DiscreteSlider: its value_throttled is the option index
    slider.value = 1.0
    with param.edit_constant(slider):  # as the browser's release event sets it
        slider.value_throttled = VISCOSITIES.index(1.0)
    assert page.settled.settings.viscosity == 1.0
    assert create_cardan_app().sidebar


def test_spectrogram_is_drawn_in_simulation_time_with_its_order_lines() -> None:
    """Same time axis as the synchrosqueezed view (they are linked): the analysed half, not 0 to its length."""
    analysis = compute.analyse(CardanForm().settings)
    element = plots.spectrogram_plot(analysis)
    mesh = next(el for el in element if isinstance(el, hv.Image))
    times = np.asarray(mesh.dimension_values("cardan_tf_time", expanded=False))
    assert analysis.t[0] <= times.min() and times.max() <= analysis.t[-1]
    one_x = _data(element, "1X", "cardan_tf_frequency")
    np.testing.assert_allclose(one_x, analysis.stft.order_lines[0], rtol=CONVERSION_RTOL)
    assert np.mean(one_x) == pytest.approx(analysis.shaft_frequency, rel=SPEED_RIPPLE)


def test_uniform_display_rows_pick_the_nearest_transform_row() -> None:
    rows = np.geomspace(1.0, 100.0, 50)  # log-spaced like CWT rows
    grid, index = plots.uniform_rows(rows)
    assert grid.size == plots.TF_DISPLAY_ROWS and np.allclose(np.diff(grid), np.diff(grid)[0])
    nearest = np.abs(grid[:, None] - rows[None, :]).argmin(axis=1)
    np.testing.assert_array_equal(index, nearest)
