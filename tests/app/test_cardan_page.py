"""The Cardan page (paper 002) without a browser: form -> SI parameters, plots hold the computed data in display
units, and the physics the views show is checked against closed forms (the drive disc's 1X unbalance response,
the annular-gap Reynolds number) and against the healthy rotor (the crack's 2X).
"""

import math

import numpy as np
import panel_material_ui as pmui
import param
import pytest
from _figures import assert_sent_as_plotly_reads_it
from _legends import assert_static_legends
from app.cardan import compute, plots
from app.cardan.forms import BASE_ROTOR, VISCOSITIES, CardanForm, CardanSettings, build_rotor, load_figure_presets
from app.cardan.page import (
    CARD_SOURCES,
    URL_PREFIX,
    CardanPage,
    compare_readout,
    create_cardan_app,
    index_readout,
    reynolds_readout,
    squeeze_readout,
    status_readout,
)
from app.common import apply_query, csv_payload, to_toml
from app.units import m_to_mm
from app.viewport import InView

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


def _col(data: dict, source: str, column: str = "y") -> np.ndarray:
    return np.asarray(data[source][column])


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
    data = plots.spectrum_data(analysis, compute.analyse(s.healthy()))
    freq = _col(data, "spec_this", "x")
    amp = _col(data, "spec_this")
    band = (analysis.spectrum.frequency > 0) & (analysis.spectrum.frequency <= 4 * analysis.shaft_frequency)
    expected = m_to_mm(np.asarray(analysis.spectrum.amplitude[band]))
    np.testing.assert_array_equal(freq, analysis.spectrum.frequency[band])
    shown = expected > plots.LOG_FLOOR * expected.max()  # below the floor the log axis shows the floor
    np.testing.assert_allclose(amp[shown], expected[shown], rtol=CONVERSION_RTOL)
    marks = _col(data, "spec_orders")
    np.testing.assert_allclose(marks, m_to_mm(analysis.order_amplitudes), rtol=CONVERSION_RTOL)


def test_torsion_signal_is_shown_in_rad_and_waveforms_in_mm() -> None:
    s = CardanForm(signal="torsion_drive").settings
    analysis = compute.analyse(s)
    marks = _col(plots.spectrum_data(analysis), "spec_orders")
    np.testing.assert_allclose(marks, analysis.order_amplitudes, rtol=CONVERSION_RTOL)
    result = compute.simulate(s)
    waves = plots.waveform_data(result)
    x = _col(waves, "wave_x")
    step = math.ceil(result.t.size / 4000)
    np.testing.assert_allclose(x, m_to_mm(np.asarray(result.x1))[::step], rtol=CONVERSION_RTOL)
    np.testing.assert_allclose(_col(waves, "tors_1"), result.torsion_drive[::step])
    orbit_x = _col(plots.orbit_data(result), "orbit_all")  # X is drawn up the page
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
        data = plots.spectrum_data(compute.analyse(CardanForm(viscosity=viscosity).settings))
        amps.append(_col(data, "spec_orders")[0])
    assert amps[0] > amps[1] > amps[2]


def test_the_crack_raises_two_x_against_the_healthy_rotor() -> None:
    s = _aligned(crack=True, depth_ratio=0.3).settings
    cracked, healthy = compute.analyse(s), compute.analyse(s.healthy())
    two_x = _col(plots.spectrum_data(cracked, healthy), "spec_orders")[1]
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
    sq = compute.squeeze(settings)
    assert sq.if_index is not None
    readout = squeeze_readout(sq)
    assert f"R = {sq.if_index.mean_range:.3g} Hz" in readout and f"{sq.oscillation.mean_range:.3g} Hz" in readout


def test_squeeze_plot_holds_the_ridge_and_the_index() -> None:
    sq = compute.squeeze(CardanForm(duration=1.0).settings)
    data = plots.squeeze_data(sq)
    ridge = _col(data, "ssq_ridge")
    step = math.ceil(sq.ridge.frequency.size / 4000)
    np.testing.assert_array_equal(ridge, sq.ridge.frequency[::step])
    cycles = sq.oscillation.cycle_range
    assert sq.oscillation.mean_range == pytest.approx(float(np.mean(cycles)), rel=CONVERSION_RTOL)
    assert sq.if_index is not None
    inst = _col(data, "ssq_if")
    np.testing.assert_array_equal(inst, sq.if_index.frequency[:: math.ceil(sq.if_index.frequency.size / 4000)])


def test_a_new_page_makes_the_figures_of_its_closed_cards_when_they_are_first_drawn() -> None:
    from bokeh.models import Plot

    page = CardanPage()
    layout = page.__panel__()
    root = layout.get_root()  # what a new session does: only the spectrum's card is open
    assert page.figures.made() == ("spectrum",) and len(list(root.select({"type": Plot}))) == 1
    page.form.viscosity = 5.0  # while closed: drawn into the sources, no figure made
    assert page.figures.made() == ("spectrum",)
    cards = {card.title.split(" ")[0]: card for card in layout.select(pmui.Card)}
    cards["Time"].collapsed = False  # drawn: both waveforms made, from the sources of this moment
    assert page.figures.made() == ("spectrum", "lateral", "torsion") and len(list(root.select({"type": Plot}))) == 3
    renderer = next(r for r in page.figures["lateral"].renderers if r.data_source is page.sources["wave_x"])
    np.testing.assert_array_equal(renderer.data_source.data["y"], plots.live_data(compute.live(page.form.settings))
                                  ["wave_x"]["y"])  # fmt: skip
    assert len(page.figures) == len(list(page.figures.values())) == 7  # looked up: made (the legends' test)
    assert set(page.figures.made()) == set(page.figures)
    frame = page._orbit_frame  # the orbit, made last, has the frame drawn while it was not
    assert frame is not None and page.figures["orbit"].x_range.end == pytest.approx(frame["y1"][0])
    with pytest.raises(KeyError):
        page.figures["waterfall"]


def test_page_renders_and_the_squeeze_follows_only_the_settled_form() -> None:
    page = CardanPage()
    layout = page.__panel__()
    layout.get_root()
    for card in layout.select(pmui.Card):  # every view card open (and, without a browser, taken as on the screen)
        card.collapsed = False
    assert page.sidebar.objects
    page.form.viscosity = 5.0
    expected = plots.live_data(compute.live(page.form.settings))
    for name in ("spec_this", "wave_x", "orbit_marks", "full_fwd", "stft_2X"):  # the figures' sources follow
        np.testing.assert_array_equal(page.sources[name].data["y"], expected[name]["y"])
    assert page.form.settings.viscosity == 5.0 and page.settled.settings.viscosity == 0.5
    page.settle()
    assert page.settled.settings.viscosity == 5.0
    traj = page.trajectory.object["data"][0]
    assert np.asarray(traj["z"]) == pytest.approx(
        np.asarray(plots.trajectory_figure(page.views.result)["data"][0]["z"])
    )
    slider = page.widgets["viscosity"]  # a DiscreteSlider: its value_throttled is the option index
    slider.value = 1.0
    with param.edit_constant(slider):  # as the browser's release event sets it
        slider.value_throttled = VISCOSITIES.index(1.0)
    assert page.settled.settings.viscosity == 1.0
    assert create_cardan_app().sidebar


def test_every_source_belongs_to_a_card_and_a_card_off_the_screen_is_drawn_once_shown() -> None:
    page = CardanPage()
    assert all(name.startswith(sum(CARD_SOURCES.values(), ())) for name in page.sources)  # none is never drawn
    cards = {card.title.split(" ")[0]: card for card in page.__panel__().select(pmui.Card)}
    orbit, spectrum = cards["Orbit"], cards["Spectrum:"]
    orbit.collapsed = False
    probe = orbit.objects[0].objects[0]
    assert isinstance(probe, InView)
    probe.in_view = False  # scrolled off the screen
    before = {name: list(page.sources[name].data["y"]) for name in ("orbit_steady", "spec_this")}
    page.form.viscosity = 5.0
    expected = plots.live_data(compute.live(page.form.settings))
    np.testing.assert_array_equal(page.sources["spec_this"].data["y"], expected["spec_this"]["y"])  # on screen
    assert list(page.sources["orbit_steady"].data["y"]) == before["orbit_steady"]  # held
    probe.in_view = True
    np.testing.assert_array_equal(page.sources["orbit_steady"].data["y"], expected["orbit_steady"]["y"])
    assert spectrum.objects[0].objects[0].in_view


def test_spectrogram_is_drawn_in_simulation_time_with_its_order_lines() -> None:
    """Same time axis as the synchrosqueezed view (they are linked): the analysed half, not 0 to its length."""
    analysis = compute.analyse(CardanForm().settings)
    data = plots.spectrogram_data(analysis)
    image = data["stft_image"]
    start, end = image["x"][0], image["x"][0] + image["dw"][0]
    half_cell = 0.5 * image["dw"][0] / image["image"][0].shape[1]
    assert analysis.t[0] <= start + half_cell and end - half_cell <= analysis.t[-1]
    one_x = _col(data, "stft_1X")
    np.testing.assert_allclose(one_x, analysis.stft.order_lines[0], rtol=CONVERSION_RTOL)
    assert np.mean(one_x) == pytest.approx(analysis.shaft_frequency, rel=SPEED_RIPPLE)


def test_uniform_display_rows_pick_the_nearest_transform_row() -> None:
    rows = np.geomspace(1.0, 100.0, 50)  # log-spaced like CWT rows
    grid, index = plots.uniform_rows(rows)
    assert grid.size == plots.TF_DISPLAY_ROWS and np.allclose(np.diff(grid), np.diff(grid)[0])
    nearest = np.abs(grid[:, None] - rows[None, :]).argmin(axis=1)
    np.testing.assert_array_equal(index, nearest)


#: Least rise of the IF-oscillation index from one depth to the next with the joint aligned [-] (measured >= 1.3;
#: tests/validation/test_cardan_paper002.py asserts the same on the model directly).
INDEX_STEP_GROWTH = 1.05
#: Least growth of the healthy rotor's 2X when the joint is misaligned by 10 deg instead of 0 [-]: aligned and
#: uncracked, 2X is leakage (1e-6 of 1X); the joint's secondary moments make it about 0.3 of 1X.
MISALIGNMENT_2X_GROWTH = 100.0


def test_the_synchrosqueezing_is_computed_when_a_card_that_shows_it_is_shown() -> None:
    page = CardanPage()
    cards = {card.title.split(" ")[0]: card for card in page.__panel__().select(pmui.Card)}
    before, trajectory = page.squeezed, page.trajectory.object
    page.form.viscosity = 5.0
    page.settle()
    assert page.squeezed is before and page.trajectory.object is trajectory  # both of its cards are closed
    cards["Full"].collapsed = False  # the 3-D trajectory's card: computed, both cards' parts drawn or kept
    assert page.squeezed is not before
    np.testing.assert_array_equal(page.squeezed.magnitude, compute.squeeze(page.settled.settings).magnitude)
    expected = plots.trajectory_figure(compute.simulate(page.settled.settings))["data"][0]["z"]
    assert np.asarray(page.trajectory.object["data"][0]["z"]) == pytest.approx(np.asarray(expected))
    squeezed = page.squeezed
    cards["Time-frequency:"].collapsed = False  # the other card draws the same result: nothing is computed
    assert page.squeezed is squeezed
    np.testing.assert_array_equal(page.sources["ssq_ridge"].data["y"], plots.squeeze_data(squeezed)["ssq_ridge"]["y"])


def test_deeper_crack_raises_the_if_index_in_the_page() -> None:
    page = CardanPage()
    page.form.param.update(misalignment=0.0, signal="y1")
    indices = []
    for depth in (0.1, 0.3, 0.5):
        page.form.param.update(crack=True, depth_ratio=depth)
        index = page.views.analysis.if_index
        assert index is not None
        indices.append(index.mean_range)
        assert f"R = {index.mean_range:.3g} Hz" in index_readout(page.views)
    healthy = page.views.healthy.if_index
    assert healthy is not None
    ladder = [healthy.mean_range, *indices]
    assert all(b > INDEX_STEP_GROWTH * a for a, b in zip(ladder, ladder[1:], strict=False)), ladder


def test_misalignment_raises_two_x() -> None:
    aligned = compute.analyse(CardanForm(misalignment=0.0).settings)
    misaligned = compute.analyse(CardanForm(misalignment=10.0).settings)
    assert misaligned.order_amplitudes[1] > MISALIGNMENT_2X_GROWTH * aligned.order_amplitudes[1]
    views = compute.live(CardanForm(misalignment=10.0).settings)
    assert _col(plots.live_data(views), "spec_orders")[1] == pytest.approx(
        m_to_mm(misaligned.order_amplitudes[1]), rel=CONVERSION_RTOL
    )


def test_viscosity_damps_the_lateral_waveform() -> None:
    """More viscous fluid, smaller steady whirl: the waveform's steady half shrinks (1X checked above)."""
    spans = []
    for viscosity in (0.01, 5.0):
        views = compute.live(CardanForm(viscosity=viscosity).settings)
        x = _col(plots.live_data(views), "wave_x")
        spans.append(float(np.ptp(x[x.size // 2 :])))
    assert spans[1] < spans[0]


def test_other_fluid_and_healthy_curves_are_overlaid() -> None:
    views = compute.live(CardanForm(crack=True).settings)
    other = _col(plots.live_data(views), "spec_other")
    assert plots.live_labels(views)["other"] == "same rotor in air"
    band = (views.other_fluid.spectrum.frequency > 0) & (
        views.other_fluid.spectrum.frequency <= plots.MAX_ORDER_SHOWN * views.other_fluid.shaft_frequency
    )
    expected = m_to_mm(np.asarray(views.other_fluid.spectrum.amplitude[band]))
    shown = expected > plots.LOG_FLOOR * expected.max()
    np.testing.assert_allclose(other[shown], expected[shown], rtol=CONVERSION_RTOL)
    assert "in fluid is ×" in index_readout(views)


def test_orbit_keyphasor_marks_sit_on_the_orbit_once_per_revolution() -> None:
    views = compute.live(CardanForm().settings)
    marks = views.orbit.marks
    assert marks is not None
    assert np.median(np.diff(marks.time)) == pytest.approx(1.0 / views.orbit.shaft_frequency, rel=SPEED_RIPPLE)
    shown = _col(plots.live_data(views), "orbit_marks")  # X up the page
    np.testing.assert_allclose(shown, m_to_mm(np.asarray(marks.x)), rtol=CONVERSION_RTOL)


def test_full_spectrum_has_forward_one_x() -> None:
    """Unbalance whirls forward: the +1X radius is the largest line and is the 1X amplitude of the disc."""
    views = compute.live(CardanForm(misalignment=0.0, torque_amplitude=0.0).settings)
    data = plots.live_data(views)
    f, r, back = _col(data, "full_fwd", "x"), _col(data, "full_fwd"), _col(data, "full_bwd")
    peak = f[np.argmax(r)]
    assert peak == pytest.approx(views.orbit.shaft_frequency, abs=2.0 / (views.result.t[-1] / 2))  # 2 bins
    assert r.max() > 10 * back.max()


def test_trajectory_figure_holds_the_steady_half_in_mm() -> None:
    views = compute.live(CardanForm().settings)
    fig = plots.trajectory_figure(views.result)
    assert_sent_as_plotly_reads_it(fig)
    trace = fig["data"][0]
    window = compute.steady_window(views.result)
    step = math.ceil(views.result.t[window].size / plots.MAX_3D_POINTS)
    np.testing.assert_allclose(trace["z"], m_to_mm(np.asarray(views.result.x1[window]))[::step], rtol=CONVERSION_RTOL)
    assert fig["layout"]["uirevision"]


def test_presets_set_the_controls_and_show_the_caption() -> None:
    presets = load_figure_presets()
    assert len(presets) >= 4
    page = CardanPage()
    for key, preset in presets.items():
        page.preset.value = key
        assert {n: getattr(page.form, n) for n in preset.values} == preset.values
        assert {n: getattr(page.settled, n) for n in preset.values} == preset.values
        assert preset.title in page.caption.object
        assert page.views.settings == page.form.settings and page.squeezed.if_index is not None
    air = presets["paper002_fig6_air"].values
    assert air["fluid"] is False and air["crack"] is True


def test_url_state_is_prefixed_and_validated() -> None:
    page = CardanPage()
    names = [URL_PREFIX + n for n in page.widgets]
    problems = apply_query(page.url_state, names, {"cd_speed": "1200", "cd_viscosity": "7", "speed": "999"})
    assert page.form.speed == 1200.0 and page.views.settings.speed == pytest.approx(1200 * math.pi / 30)
    assert len(problems) == 1 and "cd_viscosity" in problems[0]  # 7 Pa s is not on the slider
    assert page.form.viscosity == 0.5
    assert page.settled.speed == 1200.0  # the link's values go to both forms
    before = page.url_state.cd_depth_ratio
    page.form.depth_ratio = 0.45  # a drag's step: the link does not follow...
    assert page.url_state.cd_depth_ratio == before
    page.settled.depth_ratio = 0.45  # ...its release does
    assert page.url_state.cd_depth_ratio == 0.45


def test_downloads_hold_the_plotted_data_and_the_settings() -> None:
    page = CardanPage()
    page.form.crack = True
    tables = page.tables()
    np.testing.assert_allclose(tables["waveforms"]["x1 [mm]"], m_to_mm(np.asarray(page.views.result.x1)))
    content, name = csv_payload("cardan", tables)
    assert name == "cardan_csv.zip" and content[:2] == b"PK"
    text = to_toml(page.parameters())
    assert "[form]" in text and "crack = true" in text and "[settings_si]" in text


def test_non_finite_results_are_not_plotted() -> None:
    page = CardanPage()
    good = page.views
    bad = compute.LiveViews(**{**{f: getattr(good, f) for f in good.__dataclass_fields__}, "finite": False})
    page._deliver("live", (bad, {}, {}))
    assert page.views is good and "Not plotted" in page.problem
    assert status_readout(good)[1] == "success"


def test_a_simulation_over_its_step_budget_is_reported(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(compute, "SIM_MAX_STEPS", 1500)  # under the 2 s record's 2000 steps
    page = CardanPage()
    page.form.speed = 1234.0  # a settings value no other test simulated (the cache is per settings)
    text, severity = status_readout(page.views)
    assert severity == "warning" and "stopped early" in text and "step budget of 1500 steps" in text
    assert page.views.result.t[-1] == pytest.approx(1.5)


def test_every_legend_of_the_page_draws_from_stand_ins() -> None:
    # New data do not rebuild a legend in the browser (app.plots.legend_of_stand_ins; tests/app/_legends.py).
    page = CardanPage()
    bokeh = [fig for fig in page.figures.values() if hasattr(fig, "legend")]
    assert len(bokeh) >= 5
    for fig in bokeh:
        if fig.legend:
            assert_static_legends(fig)
