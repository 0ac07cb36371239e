"""The FE rotor page (app/fe) without a browser: form -> SI settings -> rotor file, plots carry the computed data
in display units, and the physics the page shows moves the right way (stiffer supports, more damping)."""

import dataclasses
import math

import numpy as np
import panel as pn
import panel_material_ui as pmui
import param
import pytest
from _legends import assert_static_legends
from _sessions import connected, session_document
from app.fe import compute, live, plots, state
from app.fe import runup_views as rv
from app.fe.forms import PRESETS, FERotorForm, FESettings, preset_supports, rotor_data
from app.fe.page import FERotorPage, campbell_readout, create_fe_app, runup_readout, runups
from app.plots import MAX_TRACE_POINTS, same_figure
from app.units import rad_s_to_rpm, rpm_to_rad_s
from app.viewport import InView

from rotorlab.analyses.campbell import run_campbell
from rotorlab.io import load_rotor

#: Plotted vs computed values after a unit conversion [-]: only float rounding separates them.
CONVERSION_RTOL = 1e-12
#: Rigid-shaft estimates of the two lowest modes on soft supports (k = 1e4 N/m, sqrt(2k/m) bounce and
#: sqrt(6k/m) rocking) vs the FE model [-]: the flexible shaft in series with the springs lowers them by about
#: (f / f_bending)^2 plus rotary inertia; measured 0.8 % and 0.6 %.
RIGID_SHAFT_RTOL = 0.015
#: The page's Ritz-reduced Campbell sweep vs the exact one [-]: the basis is built from the modes at rest, and
#: the two-disk rotor's gyroscopic moments at 6000 rpm turn its upper modes away from them: measured up to
#: 3.8e-5 among the modes in the view (stiff supports; 1.2e-3 with the basis of tracked + 4 modes used before
#: rotorlab.analyses.modal.ritz_basis_size). The paper 001 rotor's: ~1e-10. A pixel of the view is ~2e-3 of
#: its height.
RITZ_RTOL = 1e-4
#: Paper 001 rotor (Table 1): aluminium, L = 1.2 m, D = 50 mm [kg/m^3, m, m].
DENSITY, LENGTH, DIAMETER = 2700.0, 1.2, 0.05
#: Damping step that must lower the run-up peak [N s/m]: the paper's 20 and ten times it.
LOW_DAMPING, HIGH_DAMPING = 20.0, 200.0


def _columns(data: dict[str, dict[str, np.ndarray]], name: str) -> tuple[np.ndarray, np.ndarray]:
    x, y = data[name].values()
    return np.asarray(x, float), np.asarray(y, float)


@pytest.fixture(autouse=True)
def _fresh_panel_state() -> None:
    pn.state.clear_caches()


def test_form_gives_si_settings_and_presets_reset_the_supports() -> None:
    form = FERotorForm()
    settings = form.settings
    assert settings == form.to_params()
    assert settings.support_stiffness == pytest.approx(1.0e5, rel=CONVERSION_RTOL)  # log10 slider at 5
    assert settings.support_damping == 20.0
    assert settings.end_speed == pytest.approx(rpm_to_rad_s(2500.0), rel=CONVERSION_RTOL)
    assert not settings.cracked
    form.crack_depth = 0.3
    assert form.settings.crack_depth == 0.3 and form.settings.cracked
    form.preset = "two_disk_rotor"
    k, c = preset_supports("two_disk_rotor")
    assert (form.settings.support_stiffness, form.settings.support_damping) == pytest.approx((k, c))
    assert k == 1.0e6  # the file's value, not the previous slider position


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("support_stiffness", 0.0, r"support_stiffness \[N/m\]"),
        ("support_damping", -1.0, r"support_damping \[N s/m\]"),
        ("crack_depth", 0.9, r"crack_depth a/D \[-\] must be in \[0, 0.5\]"),
        ("crack_model", "glued", "crack_model"),
        ("acceleration", 0.0, r"acceleration \[rad/s\^2\]"),
        ("preset", "paper002_cardan", "preset"),
    ],
)
def test_settings_reject_bad_values_naming_the_field(field: str, value: object, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        FESettings(**{field: value})  # type: ignore[arg-type]


def test_rotor_data_sets_supports_crack_and_unbalance() -> None:
    settings = FESettings(support_stiffness=3.0e5, support_damping=50.0, crack_depth=0.3, crack_position=0.25)
    rotor = load_rotor(rotor_data(settings))
    assert all(b.kxx == b.kyy == 3.0e5 and b.cxx == b.cyy == 50.0 for _, b in rotor.bearings)
    assert rotor.crack is not None and rotor.crack.depth_ratio == 0.3
    assert rotor.crack.element == 3  # z = 0.3 m: the left end of element 3 of the 0.1 m elements
    assert load_rotor(rotor_data(settings, healthy=True)).crack is None
    assert not load_rotor(rotor_data(dataclasses.replace(settings, unbalance=False))).unbalances
    two_disk = load_rotor(rotor_data(FESettings(preset="two_disk_rotor")))  # the file has no unbalance
    assert [u.node for u in two_disk.unbalances] == [2]  # added at the first disc


def test_campbell_plot_holds_the_computed_data_in_rpm_and_hz() -> None:
    settings = FESettings(crack_depth=0.3)
    cr, healthy = compute.campbell(settings), compute.campbell(settings, healthy=True)
    data = live.campbell_data(cr, healthy)
    x, y = _columns(data, "forward")
    forward = np.where(cr.whirl == 1, cr.frequencies, np.nan)
    n = cr.speeds.size
    np.testing.assert_allclose(x.reshape(-1, n + 1)[:, :n][0], rad_s_to_rpm(cr.speeds), rtol=CONVERSION_RTOL)
    np.testing.assert_allclose(y.reshape(-1, n + 1)[:, :n], forward.T / (2 * math.pi), rtol=CONVERSION_RTOL)
    mx, my = _columns(data, "critical")
    np.testing.assert_allclose(mx, [rad_s_to_rpm(c.speed) for c in cr.critical_speeds], rtol=CONVERSION_RTOL)
    np.testing.assert_allclose(my, [c.frequency / (2 * math.pi) for c in cr.critical_speeds], rtol=CONVERSION_RTOL)
    hx, hy = _columns(data, "1X")
    assert hy[-1] == pytest.approx(hx[-1] / 60.0)  # 1X: one cycle per revolution
    assert _columns(data, "3X")[1][-1] == pytest.approx(3 * hx[-1] / 60.0)
    assert np.isfinite(_columns(data, "healthy")[1]).sum() == np.isfinite(healthy.frequencies).sum()
    assert {"backward", "other", "2X", "unstable"} <= set(data)
    text = campbell_readout(cr, healthy)
    first = plots.forward_criticals(cr)[0]
    assert f"{rad_s_to_rpm(first.speed):,.1f}" in text and "shift" in text


@pytest.mark.parametrize(
    "settings",
    [
        FESettings(crack_depth=0.3),
        FESettings(support_stiffness=1.0e4),
        FESettings(support_stiffness=1.0e10, end_speed=rpm_to_rad_s(6000.0)),
        FESettings(support_anisotropy=4.0, crack_depth=0.45, end_speed=rpm_to_rad_s(6000.0)),
        FESettings(end_speed=rpm_to_rad_s(300.0)),
        *(FESettings(preset=p, crack_depth=0.3, end_speed=rpm_to_rad_s(6000.0)) for p in PRESETS),
    ],
    ids=lambda s: f"{s.preset}-k{s.support_stiffness:.0e}-a{s.support_anisotropy}-{rad_s_to_rpm(s.end_speed):.0f}rpm",
)
def test_the_campbell_sweep_tracks_every_mode_the_view_shows(settings: FESettings) -> None:
    """The page's sweep tracks only the modes below its ceiling (compute.CAMPBELL_CEILING): at every speed,
    the frequencies inside the view's range are those of an exact sweep of 24 modes."""
    cr = compute.campbell(settings)
    exact = run_campbell(compute.build_rotor(settings), cr.speeds, n_modes=30, basis_modes=None)
    _, (_, top_hz) = live.campbell_ranges(cr)
    top = 2 * math.pi * top_hz
    for i in range(cr.speeds.size):
        shown = np.sort(exact.frequencies[i][exact.frequencies[i] < top])
        assert shown.size < exact.frequencies.shape[1]  # the exact sweep reaches above the view
        assert cr.frequencies.shape[1] >= shown.size  # every mode in the view is tracked
        np.testing.assert_allclose(np.sort(cr.frequencies[i])[: shown.size], shown, rtol=RITZ_RTOL)
    assert cr.frequencies.shape[1] < compute.CAMPBELL_MAX_MODES  # the ceiling, not the bound, decided


def test_stiffer_supports_raise_the_first_critical_speed() -> None:
    top = rpm_to_rad_s(6000.0)  # the sweep must reach the stiff rotor's bounce critical (~5000 rpm)
    soft = FESettings(support_stiffness=1.0e5, end_speed=top)
    stiff = FESettings(support_stiffness=1.0e6, end_speed=top)
    first_soft = plots.forward_criticals(compute.campbell(soft))[0].speed
    first_stiff = plots.forward_criticals(compute.campbell(stiff))[0].speed
    assert first_stiff > 1.5 * first_soft  # bounce on the supports: ~sqrt(10) if the shaft were rigid


def test_soft_support_modes_match_the_rigid_shaft_on_springs() -> None:
    """Closed form: a rigid uniform shaft of mass m on two end springs k bounces at sqrt(2k/m) and rocks at
    sqrt(6k/m); these are Rayleigh upper bounds of the flexible shaft's two lowest modes."""
    k = 1.0e4
    cr = compute.campbell(FESettings(support_stiffness=k))
    mass = DENSITY * math.pi * DIAMETER**2 / 4 * LENGTH
    lowest = cr.frequencies[0, :4].reshape(2, 2).mean(axis=1)  # the X/Y pairs at (practically) rest
    ratios = lowest / np.sqrt(np.array([2.0, 6.0]) * k / mass)
    assert np.all(ratios <= 1.0) and np.all(ratios > 1.0 - RIGID_SHAFT_RTOL)


def test_bode_plot_holds_the_unbalance_response_at_the_unbalance_node() -> None:
    settings = FESettings()
    ur = compute.unbalance_response(settings)
    data = live.bode_data(ur, 6)
    speed, amp = data["amplitude"]["fe_bode_speed"], data["amplitude"]["fe_bode_x"]
    np.testing.assert_allclose(speed, rad_s_to_rpm(ur.speeds), rtol=CONVERSION_RTOL)
    np.testing.assert_allclose(amp, 1e3 * np.abs(ur.x[:, 6]), rtol=CONVERSION_RTOL)
    peak = rad_s_to_rpm(float(ur.speeds[np.argmax(amp)]))
    first = rad_s_to_rpm(plots.forward_criticals(compute.campbell(settings))[0].speed)
    assert abs(peak - first) < 2 * rad_s_to_rpm(float(ur.speeds[1] - ur.speeds[0])) + 0.01 * first  # peak at 1X
    lag = data["phase"]["fe_bode_phase"]
    assert lag[-1] - lag[0] == pytest.approx(-180.0, abs=30.0)  # through the resonance the response lags by ~180°


def test_more_support_damping_lowers_the_runup_peak() -> None:
    low = compute.runup(FESettings(support_damping=LOW_DAMPING))
    high = compute.runup(FESettings(support_damping=HIGH_DAMPING))
    assert low.result.success and high.result.success
    assert plots.envelope(high)[1].max() < 0.5 * plots.envelope(low)[1].max()


def test_runup_views_hold_the_transient_data() -> None:
    settings = FESettings(crack_depth=0.3)
    run, healthy = compute.runup(settings), compute.runup(settings, healthy=True)
    assert run.result.nodes[run.node] == 6  # mid-span of the 12 elements
    speed, radius = plots.envelope(run)
    shown = rv.runup_data(runups(settings, True))  # the envelope and waveform views' columns
    x, y = shown["envelope"]["fe_runup_speed"], shown["envelope"]["fe_runup_amplitude"]
    np.testing.assert_allclose(x, rad_s_to_rpm(speed), rtol=CONVERSION_RTOL)
    np.testing.assert_allclose(y, 1e3 * radius, rtol=CONVERSION_RTOL)
    # the passage: the peak comes after the steady 1X critical speed and stays below the steady peak
    first = plots.forward_criticals(compute.campbell(settings, healthy=True))[0].speed
    steady_peak = np.abs(compute.unbalance_response(settings).x[:, 6]).max()
    h_speed, h_radius = plots.envelope(healthy)
    assert h_speed[h_radius.argmax()] > first and h_radius.max() < steady_peak
    figure = plots.shaft_figure(run, healthy)
    i = plots.peak_index(run)
    np.testing.assert_allclose(figure["data"][1]["z"], 1e3 * run.result.x[i], rtol=CONVERSION_RTOL)
    assert len(figure["data"]) == 3 and figure["layout"]["uirevision"]
    tx = shown["waveform"]["fe_time"]
    assert tx[-1] <= run.result.t[-1] and tx.size <= MAX_TRACE_POINTS
    assert "healthy" in runup_readout(run, healthy) and "peak change" in runup_readout(run, healthy)


def test_page_sliders_drive_live_and_settled_forms() -> None:
    page = FERotorPage()
    slider = page.widgets["log_support_stiffness"]
    assert slider.label == "support stiffness log₁₀(k / 1 N/m) [-]"
    assert slider.description.startswith(page.form.param.log_support_stiffness.doc)  # tooltip: what it does...
    assert "Range 4–10." in slider.description  # ...and its range
    before = page.runup
    assert "kxx = 1e+05 N/m" in page.support_readout.object
    slider.value = 6.0  # a drag in progress: the live form follows, the run-up waits
    assert page.form.settings.support_stiffness == pytest.approx(1.0e6)
    assert "kxx = 1e+06 N/m, kyy = 1e+06 N/m" in page.support_readout.object  # no session: at once
    assert page.settled.settings.support_stiffness == pytest.approx(1.0e5) and page.runup is before
    moved = page.campbell_sources["critical"].data["fe_campbell_critical_speed"]  # patched at once (no session)
    slider.value_throttled = 6.0  # release
    assert page.settled.settings.support_stiffness == pytest.approx(1.0e6)
    assert page.runup is not before and page.runup.run.result.success
    rest = live.campbell_data(compute.campbell(FESettings()))["critical"]["fe_campbell_critical_speed"]
    assert moved[0] > 1.5 * rest[0]
    assert page.sidebar.objects and create_fe_app().title.startswith("rotorlab")


def test_in_a_session_the_2d_live_views_are_sent_before_the_3d_mode_shape() -> None:
    # The Campbell and Bode sources are patched in the live result's own message; the Plotly mode shape follows
    # on the next tick (its conversion would otherwise hold that message back), and with the newest result.
    page = FERotorPage()
    doc, later = session_document(), []
    doc.add_next_tick_callback = later.append  # type: ignore[method-assign]
    settings = dataclasses.replace(page.form.settings, crack_depth=0.4)
    result = live.live_results(settings, True, 1, page.form.mode_speed)
    before = page.mode_pane.object
    with connected(doc):
        page._show_live(result)
    critical = live.campbell_data(result.campbell, result.healthy)["critical"]["fe_campbell_critical_speed"]
    np.testing.assert_array_equal(page.campbell_sources["critical"].data["fe_campbell_critical_speed"], critical)
    assert page.mode_pane.object is before and len(later) == 1
    later[0]()
    expected = live.mode_view(result)
    assert same_figure(page.mode_pane.object, expected) and not same_figure(before, expected)
    page._show_live(result)  # no session (tests, notebooks): at once
    assert same_figure(page.mode_pane.object, live.mode_view(result)) and len(later) == 1


def test_in_a_session_the_support_readout_follows_on_the_next_tick() -> None:
    # Rendered within the step's callback, it held back the live views' job by 7-14 ms: it now waits a tick.
    page = FERotorPage()
    doc, later = session_document(), []
    doc.add_next_tick_callback = later.append  # type: ignore[method-assign]
    with connected(doc):
        with param.discard_events(page.form):  # the settings alone (no live request in this fake session)
            page.form.settings = dataclasses.replace(page.form.settings, support_stiffness=2.0e7)
        page._show_supports()
        assert "kxx = 1e+05 N/m" in page.support_readout.object and len(later) == 1
        later[0]()
    assert "kxx = 2e+07 N/m" in page.support_readout.object


@pytest.mark.parametrize("preset", ["two_disk_rotor", "paper000_delaval_fe"])
def test_every_preset_runs_cracked_through_the_page(preset: str) -> None:
    page = FERotorPage()
    page.form.param.update(preset=preset, crack_depth=0.3)
    page.settle()
    settings = page.settled.settings
    run, healthy = page.runup.run, page.runup.healthy
    assert run.result.success and healthy is not None and healthy.result.success  # full length, both rotors
    assert run.result.t[-1] == pytest.approx(compute.runup_duration(settings))
    # the frozen crack mixes the whirl of paper 000's massless shaft (no "F"), so check the 1X crossings only
    assert "**Critical speeds [rpm]:** 1X: " in page.campbell_text.object
    speed, amp = (page.bode_sources["amplitude"].data[k] for k in ("fe_bode_speed", "fe_bode_x"))
    assert speed.size == compute.N_BODE_SPEEDS and np.isfinite(amp).all()


def test_cards_off_the_screen_are_drawn_once_when_shown_and_the_run_up_is_computed_when_one_of_its_cards_is() -> None:
    page = FERotorPage()
    cards = {card.title.split(" ")[0] + card.title.split(" ")[1]: card for card in page.__panel__().select(pmui.Card)}
    runup, analysis, campbell = cards["Run-upthrough"], cards["Run-upanalysis:"], cards["Campbelldiagram:"]
    runup.collapsed = analysis.collapsed = False  # opened: drawn, and on the screen

    def probe(card: pmui.Card) -> InView:
        found = card.objects[0].objects[0]
        assert isinstance(found, InView)
        return found

    def columns(data: dict[str, object]) -> np.ndarray:
        return np.concatenate([np.asarray(v, dtype=float).ravel() for v in data.values()])

    def drawn(name: str) -> np.ndarray:  # a source of the run-up card (envelope) or of the analysis card (orders)
        return columns(page.runup_sources[name].data).copy()

    def fresh(name: str) -> np.ndarray:
        return columns(page._runup_columns(page.runup)[name])

    def critical() -> np.ndarray:
        return np.array(page.campbell_sources["critical"].data["fe_campbell_critical_speed"], dtype=float).copy()

    before, before_critical = {n: drawn(n) for n in ("envelope", "order 2X")}, critical()
    probe(runup).in_view = False  # scrolled off the screen: the analysis card alone is drawn
    page.form.crack_depth = page.settled.crack_depth = 0.35
    np.testing.assert_array_equal(drawn("envelope"), before["envelope"])
    np.testing.assert_allclose(drawn("order 2X"), fresh("order 2X"))
    assert not np.array_equal(drawn("order 2X"), before["order 2X"])
    probe(analysis).in_view = probe(campbell).in_view = False  # now neither run-up card, nor the Campbell diagram
    computed = page.runup
    page.form.crack_depth = page.settled.crack_depth = 0.1
    assert page.runup is computed  # neither of its cards on the screen: not computed
    exported = page.runup_tables()["time_series"]  # the export computes the settled run itself
    np.testing.assert_array_equal(exported["X [mm]"], state.runup_tables(runups(page.settled.current(), True))
                                  ["time_series"]["X [mm]"])  # fmt: skip
    np.testing.assert_array_equal(drawn("envelope"), before["envelope"])
    held = drawn("order 2X")
    np.testing.assert_allclose(held, fresh("order 2X"))  # the last run-up computed (0.35) is still the one drawn
    np.testing.assert_array_equal(critical(), critical_held := critical())
    probe(runup).in_view = True  # shown again: computed and drawn once; the other cards still wait
    assert page.runup is not computed and page.runup.settings.crack_depth == 0.1
    np.testing.assert_allclose(drawn("envelope"), fresh("envelope"))
    np.testing.assert_array_equal(drawn("order 2X"), held)
    np.testing.assert_array_equal(critical(), critical_held)
    probe(analysis).in_view = probe(campbell).in_view = True
    np.testing.assert_allclose(drawn("order 2X"), fresh("order 2X"))
    assert not np.array_equal(critical(), critical_held) and not np.array_equal(critical(), before_critical)
    pn.state.reset()


def test_a_new_page_makes_the_figures_of_its_closed_cards_when_they_are_first_shown() -> None:
    from bokeh.document import Document
    from bokeh.models import Plot

    made = ("_bode_plots", "_runup_plots", "_stability_plots")  # the page's cached figures, by card
    page = FERotorPage()
    root = pn.Column(page).get_root(Document())  # what a new session does
    assert [len(list(root.select({"type": Plot}))), [m for m in made if m in page.__dict__]] == [1, []]  # Campbell
    cards = {" ".join(card.title.split(" ")[:2]): card for card in page.__panel__().select(pmui.Card)}
    page.form.crack_depth = page.settled.crack_depth = 0.35  # while closed: nothing is computed or made
    assert page.runup.settings.crack_depth == 0.0 and not any(m in page.__dict__ for m in made)
    cards["Run-up through"].collapsed = False  # shown: the run-up is computed, the figures made from it
    assert page.runup.settings.crack_depth == 0.35 and [m for m in made if m in page.__dict__] == ["_runup_plots"]
    fresh = page._runup_columns(page.runup)
    for name in ("envelope", "order 2X", "orbit"):  # both run-up cards' sources (the analysis card shares them)
        for column, values in fresh[name].items():
            np.testing.assert_array_equal(page.runup_sources[name].data[column], values)
    assert page.runup_figures["orbit"].title.text == rv.titles(page.runup, page.form.orbit_filter)["orbit"]
    page.form.crack_depth = page.settled.crack_depth = 0.2  # on the screen: drawn into the figures made
    np.testing.assert_array_equal(page.runup_sources["envelope"].data["fe_runup_amplitude"],
                                  page._runup_columns(page.runup)["envelope"]["fe_runup_amplitude"])  # fmt: skip
    cards["Unbalance response"].collapsed = cards["Floquet stability"].collapsed = False
    assert [m for m in made if m in page.__dict__] == list(made)
    expected = live.bode_data(compute.unbalance_response(page.form.current()), page._bode_result.node)
    np.testing.assert_allclose(page.bode_sources["amplitude"].data["fe_bode_x"], expected["amplitude"]["fe_bode_x"])
    assert page.stability_parts["depth"].location == pytest.approx(0.2)
    pn.state.reset()


def test_the_live_views_compute_only_the_parts_on_the_screen_and_the_others_when_shown() -> None:
    settings = dataclasses.replace(FESettings(), crack_depth=0.3)
    only = live.live_results(settings, True, 2, 900.0, parts=("campbell",))
    assert only.campbell is not None and only.healthy is not None and only.unbalance is None and only.modal is None
    assert [only.has(p) for p in live.PARTS] == [True, False, False] and live.finite(only)
    with pytest.raises(ValueError, match="no mode shape"):
        live.mode_view(only)
    with pytest.raises(ValueError, match="parts must be among"):
        live.live_results(settings, True, 2, 900.0, parts=("orbit",))
    full = live.live_results(settings, True, 2, 900.0)
    assert [full.has(p) for p in live.PARTS] == [True, True, True] and full.mode == 1

    page = FERotorPage()
    cards = {" ".join(card.title.split(" ")[:2]): card for card in page.__panel__().select(pmui.Card)}
    assert page._live_parts() == ("campbell",)  # only the first card is open at the start
    mode_before, bode_before = page.mode_pane.object, page.bode_sources["amplitude"].data["fe_bode_x"].copy()
    page.form.param.update(mode_speed=900.0, log_support_stiffness=6.0)
    assert page.mode_pane.object is mode_before  # not computed, not drawn
    np.testing.assert_array_equal(page.bode_sources["amplitude"].data["fe_bode_x"], bode_before)
    cards["Unbalance response"].collapsed = False  # shown: computed and drawn with the form's current values
    now = page.form.current()
    expected = live.bode_data(compute.unbalance_response(now), compute.output_node(compute.build_rotor(now), now))
    np.testing.assert_allclose(page.bode_sources["amplitude"].data["fe_bode_x"], expected["amplitude"]["fe_bode_x"])
    assert page.mode_pane.object is mode_before and page._live_parts() == ("campbell", "bode")
    cards["Run-up through"].collapsed = False
    shown = page.mode_pane.object
    assert same_figure(shown, FERotorPage.mode_shape(page.form.current(), page.form.mode_number, 900.0))
    assert not same_figure(shown, mode_before) and page._live_parts() == live.PARTS
    assert tuple(page._live_views) == live.PARTS  # every part is drawn in a card
    pn.state.reset()


def test_the_stability_map_is_computed_when_its_card_is_shown() -> None:
    page = FERotorPage()
    cards = {card.title.split(" ")[0]: card for card in page.__panel__().select(pmui.Card)}
    page.form.crack_depth = 0.3
    page.settle()
    assert page.stability is None  # its card is closed: the map (0.1-0.3 s of a worker) waits
    cards["Floquet"].collapsed = False
    sm, settings = page.stability
    assert settings.crack_depth == 0.3 and sm.growth_rate.shape == (
        len(compute.STABILITY_DEPTHS),
        compute.STABILITY_SPEEDS,
    )
    np.testing.assert_allclose(page.stability_sources["map"].data["fe_stab_growth"][0], sm.growth_rate)
    pn.state.reset()


def test_every_legend_of_the_page_draws_from_stand_ins() -> None:
    # New data do not rebuild a legend in the browser (app.plots.legend_of_stand_ins; tests/app/_legends.py).
    page = FERotorPage()
    figures = [page.campbell_figure, *page.bode_figures, page.stability_parts["figure"]]
    figures += [fig for name, fig in page.runup_figures.items() if name != "mapper"]
    for fig in figures:
        assert_static_legends(fig)
