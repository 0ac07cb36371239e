"""Viewers and the page, driven without a browser: widgets -> forms -> views -> the data in the figures."""

from typing import Any

import numpy as np
import panel as pn
import panel_material_ui as pmui
import pytest
from app.forms import DeLavalForm, RunForm, field_names
from app.viewport import InView
from app.views.campbell import CampbellView, StabilityView, campbell_readout
from app.views.forced import ForcedResponseView
from app.views.sidebar import ControlPanel
from app.views.status import StatusArea
from app.views.time_response import TimeResponseView

from app import compute, main
from rotorlab.cracks.compliance import MAX_DEPTH_RATIO


def test_control_panel_has_one_labelled_widget_per_field() -> None:
    controls = ControlPanel()
    names = field_names(controls.rotor) + field_names(controls.run)
    assert sorted(controls.widgets) == sorted(names)
    slider = controls.widgets["crack_depth"]
    assert isinstance(slider, pmui.FloatSlider)
    assert slider.label == "crack depth a/D [-]"
    assert (slider.start, slider.end) == (0.0, MAX_DEPTH_RATIO)  # the numerics' own limit
    assert slider.description.startswith(controls.rotor.param.crack_depth.doc)  # the tooltip...
    assert f"Range 0–{MAX_DEPTH_RATIO:g}." in slider.description  # ...states the range


def test_slider_moves_the_live_form_and_release_moves_the_settled_one() -> None:
    controls = ControlPanel()
    slider = controls.widgets["crack_depth"]
    slider.value = 0.3  # a drag in progress
    assert controls.rotor.crack_depth == 0.3
    assert controls.settled_rotor.crack_depth == 0.5  # the time integration waits for the release
    slider.value_throttled = 0.3  # mouse up
    assert controls.settled_rotor.crack_depth == 0.3
    assert controls.settled_rotor.rotor == controls.rotor.rotor


def test_switches_move_both_forms_at_once() -> None:
    controls = ControlPanel()
    controls.widgets["gravity"].value = False
    assert controls.rotor.gravity is False and controls.settled_rotor.gravity is False
    controls.widgets["compare"].value = False
    assert controls.settled_run.settings.compare is False


def test_two_control_panels_do_not_share_forms() -> None:
    # Each browser session builds its own page; a class-level default form would leak between sessions.
    first, second = ControlPanel(), ControlPanel()
    first.widgets["crack_depth"].value = 0.1
    assert second.rotor.crack_depth == 0.5


def test_campbell_view_patches_its_sources_when_the_crack_deepens() -> None:
    rotor, run = DeLavalForm(damping_ratio=0.0), RunForm()
    view = CampbellView(rotor=rotor, run=run)
    source = view.sources["whirl"]
    before = np.array(source.data["campbell_frequency"])
    figure = view.figure
    rotor.crack_depth = 0.3
    assert view.figure is figure and view.sources["whirl"] is source  # the same figure, new data
    assert len(source.data["campbell_frequency"]) == len(before)  # the same curves
    assert not np.allclose(np.nan_to_num(source.data["campbell_frequency"]), np.nan_to_num(before))


def test_campbell_readout_lists_the_critical_speeds_and_the_shift_in_rpm() -> None:
    rotor, run = DeLavalForm(damping_ratio=0.0), RunForm()
    eig = compute.eigen(rotor.to_params(), run.current_settings())
    healthy = compute.eigen(compute.healthy(rotor.to_params()), run.current_settings())
    text = campbell_readout(eig, healthy)
    assert text.count(" rpm") >= 4 and "unstable:" in text and "nowhere" not in text
    assert "vs healthy" in text and "shift -" in text  # the crack lowers the first critical speed


def test_compare_overlays_the_healthy_rotor_everywhere_and_only_when_asked() -> None:
    rotor, run = DeLavalForm(), RunForm(duration=1.0)
    views = CampbellView(rotor=rotor, run=run), ForcedResponseView(rotor=rotor, run=run)
    time = TimeResponseView(rotor=rotor, run=run)
    time.request()
    sizes = lambda: (  # noqa: E731
        len(views[0].sources["healthy"].data["campbell_frequency"]),
        len(views[1].sources[0]["healthy_unbalance"].data["forced_amplitude"]),
        len(time.orbit_sources["healthy"].data["orbit_x"]),
        len(time.spectrum_sources["healthy"].data["spectrum_amplitude"]),
    )
    assert all(n > 0 for n in sizes())
    run.compare = False
    time.request()  # no server session: computed in line
    assert sizes() == (0, 0, 0, 0)


def test_time_view_follows_the_operating_speed() -> None:
    rotor, run = DeLavalForm(), RunForm(duration=1.0)
    view = TimeResponseView(rotor=rotor, run=run)
    before = np.array(view.orbit_sources["steady"].data["orbit_x"])
    run.operating_speed = 900.0
    view.request()
    after = np.array(view.orbit_sources["steady"].data["orbit_x"])
    assert after.shape != before.shape or not np.allclose(after, before)
    assert "At 900 rpm" in view.text.object


def test_stability_view_moves_its_depth_line_and_computes_the_map_in_line_without_a_session() -> None:
    rotor, run = DeLavalForm(damping_ratio=0.0), RunForm()
    view = StabilityView(rotor=rotor, run=run)
    (growth,) = view.sources["map"].data["stability_growth"]
    assert growth.shape == (compute.MAP_DEPTHS.size, compute.MAP_SPEEDS)
    assert (growth > 0).any()  # undamped: the open crack's bands
    rotor.crack_depth = 0.2
    np.testing.assert_array_equal(view.sources["depth"].data["stability_depth"], [0.2, 0.2])


def test_stability_map_follows_the_settled_forms_and_its_depth_line_the_live_ones() -> None:
    live, settled, run = DeLavalForm(damping_ratio=0.0), DeLavalForm(damping_ratio=0.0), RunForm()
    view = StabilityView(rotor=live, run=run, settled_rotor=settled, settled_run=run)
    (undamped,) = view.sources["map"].data["stability_growth"]
    live.param.update(damping_ratio=0.05, crack_depth=0.3)  # a drag step: the line moves, the map stays
    np.testing.assert_array_equal(view.sources["depth"].data["stability_depth"], [0.3, 0.3])
    np.testing.assert_array_equal(view.sources["map"].data["stability_growth"][0], undamped)
    settled.param.update(damping_ratio=0.05, crack_depth=0.3)  # the release: a new map, damped
    (damped,) = view.sources["map"].data["stability_growth"]
    assert (damped < undamped).all()  # external damping lowers every growth rate
    np.testing.assert_array_equal(view.sources["depth"].data["stability_depth"], [0.3, 0.3])


def test_a_settled_change_asks_for_the_map_at_once_and_a_live_one_sends_only_a_new_depth(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # In a session the line follows the session's next round (coalesced) with the other live views, but the
    # map's job is asked for when the settled form changes: the worker computes it while the round computes.
    # A damping step moves no line, so the line's data are not sent again (it repainted the whole map).
    import app.views.campbell as campbell
    from _sessions import connected, session_document

    live, settled, run = DeLavalForm(damping_ratio=0.0), DeLavalForm(damping_ratio=0.0), RunForm()
    view = StabilityView(rotor=live, run=run, settled_rotor=settled, settled_run=run)
    line = view.sources["depth"].data
    asked: list[float] = []
    monkeypatch.setattr(campbell, "compute_in_worker", lambda doc, fn, args, *_: asked.append(args[0].damping_ratio))
    doc = session_document()
    with connected(doc):
        live.damping_ratio = 0.05  # a drag step of the damping: nothing for the map's view to send or ask
        assert asked == []
        settled.damping_ratio = 0.05  # its release: the job is asked for now, before the session's round
        assert asked == [0.05]
        assert doc.session_callbacks  # the round, not run yet
        for callback in list(doc.session_callbacks):
            callback.callback()  # the round: the same depth, and the map asked for already
        assert asked == [0.05]
        assert view.sources["depth"].data is line
        live.crack_depth = 0.3
        for callback in list(doc.session_callbacks):
            callback.callback()
    np.testing.assert_array_equal(view.sources["depth"].data["stability_depth"], [0.3, 0.3])
    assert asked == [0.05]


def _columns_and_models(page: pmui.Page) -> tuple[set[str], list[object]]:
    root = page.get_root()  # the whole Bokeh model tree, as a served session would get it
    models = list(root.references())
    sources = [m for m in models if type(m).__name__ == "ColumnDataSource"]
    return {name for source in sources for name in source.data}, models


def test_create_app_builds_the_page_with_every_view() -> None:
    page = main.create_app()
    assert isinstance(page, pmui.Page)
    labels = {w.label for obj in page.sidebar for w in obj.select(pmui.FloatSlider)}
    assert "crack depth a/D [-]" in labels
    columns, models = _columns_and_models(page)
    assert "campbell_frequency" in columns  # the card open at the start...
    later = {"forced_amplitude", "orbit_x", "spectrum_amplitude", "spectrogram_db", "stability_growth"}
    assert not later & columns  # ...the closed ones are not drawn yet
    assert not any(type(m).__name__ == "PlotlyPlot" for m in models)
    closed = [card for card in page.main[0].select(pmui.Card) if card.collapsed]
    assert len(closed) >= 4  # About, stability map, forced response, time response
    for card in closed:
        card.collapsed = False  # what the card's arrow does in the browser
    columns, models = _columns_and_models(page)
    # Every view's own column names reach the page, which the browser tests and the benchmark rely on.
    assert later | {"campbell_frequency"} <= columns
    assert any(type(m).__name__ == "PlotlyPlot" for m in models)  # the 3D trajectory
    pn.state.reset()


@pytest.mark.parametrize("model", ["delaval", "fe", "cardan"])
def test_the_automatic_ranges_of_every_figure_stay_in_the_browser(model: str) -> None:
    # app.plots.browser_ranges: BokehJS sends a synced DataRange1d's new ends back after each paint, one message
    # per figure and step (the server never reads them). Every card open, so that every figure is made.
    from bokeh.models import DataRange1d, Range1d

    _side, shown = main.PAGE_BUILDERS[model]()
    shown = pn.panel(shown)  # the FE and Cardan pages are Viewers
    for card in shown.select(pmui.Card):
        card.collapsed = False
    models = list(shown.get_root().references())
    automatic = [m for m in models if isinstance(m, DataRange1d)]
    assert len(automatic) >= 3  # e.g. the de Laval forced response's speed axis and its three amplitude axes
    assert [m for m in automatic if m.syncable] == []
    assert all(m.syncable for m in models if isinstance(m, Range1d))  # those the server sets: as before
    pn.state.reset()


def test_a_page_that_fails_to_build_shows_why(monkeypatch: pytest.MonkeyPatch) -> None:
    def broken() -> None:
        raise RuntimeError("deliberate")

    monkeypatch.setitem(main.PAGE_BUILDERS, "fe", broken)
    _side, shown = main._build("fe")
    assert isinstance(shown, pmui.Alert) and "deliberate" in shown.object


def test_an_empty_speed_range_is_reported_and_not_used() -> None:
    controls = ControlPanel()
    alert = controls.__panel__().objects[-1]
    valid = controls.run.settings
    controls.widgets["speed_range"].value = (1000.0, 1000.0)  # both thumbs on one speed
    assert controls.run.settings == valid  # the views keep a computable sweep
    assert alert.visible and "1,000–1,000 rpm is empty" in alert.object
    controls.widgets["speed_range"].value = (1000.0, 2000.0)
    assert not alert.visible and controls.run.settings.speed_max > valid.speed_min


def test_campbell_axes_follow_the_speed_range() -> None:
    rotor, run = DeLavalForm(), RunForm()
    view = CampbellView(rotor=rotor, run=run)
    # rpm -> rad/s -> rpm round-trips to within round-off.
    assert view.figure.x_range.end == pytest.approx(3000.0, rel=1e-12)
    run.speed_range = (0.0, 50_000.0)
    assert view.figure.x_range.end == pytest.approx(50_000.0, rel=1e-12)  # the browser mirrors this model
    assert view.figure.y_range.end > 43_000.0  # the longitudinal pair is in range now


def test_views_render_with_no_excitation_at_all() -> None:
    # Unbalance and weight both off: every response is exactly zero, which a log axis cannot show.
    rotor, run = DeLavalForm(unbalance=False, gravity=False), RunForm(duration=0.2)
    forced = ForcedResponseView(rotor=rotor, run=run)
    time = TimeResponseView(rotor=rotor, run=run)
    for component in range(3):
        assert np.isnan(forced.data(component)["unbalance"]["forced_amplitude"]).all()
    pn.panel(time).get_root()
    assert not np.any(time.orbit_sources["path"].data["orbit_x"])  # the disc stays at rest
    assert "largest lateral displacement 0 mm" in time.text.object


def test_a_result_that_is_not_finite_is_not_plotted_but_reported(monkeypatch: pytest.MonkeyPatch) -> None:
    from app.views import time_response

    rotor, run, status = DeLavalForm(), RunForm(duration=0.5), StatusArea()
    view = TimeResponseView(rotor=rotor, run=run, status=status)
    before = dict(view.orbit_sources["steady"].data)
    real = time_response.time_results

    def overflowing(*args: object) -> time_response.TimeResults:
        res = real(*args)  # type: ignore[arg-type]
        bad = np.array(res.response.x, dtype=float)
        bad[-1] = np.inf
        fields = {f: getattr(res.response, f) for f in res.response.__dataclass_fields__}
        response = type(res.response)(**{**fields, "x": bad})
        return time_response.TimeResults(response, res.analysis, res.healthy, res.healthy_analysis)

    monkeypatch.setattr(time_response, "time_results", overflowing)
    run.operating_speed = 700.0
    view.request()
    assert status.alert.visible and "not finite" in status.messages["Time response"]
    np.testing.assert_array_equal(view.orbit_sources["steady"].data["orbit_x"], before["orbit_x"])  # kept


def test_a_view_in_a_closed_card_waits_until_the_card_is_opened_then_catches_up() -> None:
    page = main.DeLavalPage()
    forced, campbell = page.forced, page.campbell

    def shown() -> np.ndarray:  # the forced-response curve the view holds
        return np.array(forced.sources[0]["unbalance"].data["forced_amplitude"], dtype=float)

    def fresh() -> np.ndarray:  # the curve for the controls' current values
        return np.array(forced.data(0)["unbalance"]["forced_amplitude"], dtype=float)

    def whirl() -> np.ndarray:
        return np.nan_to_num(np.array(campbell.sources["whirl"].data["campbell_frequency"], dtype=float))

    forced_before, campbell_before = shown(), whirl()
    page.controls.rotor.crack_depth = 0.3  # a change while the forced-response card was never opened...
    after = whirl()
    assert after.shape != campbell_before.shape or not np.allclose(after, campbell_before)  # ...the open card follows
    np.testing.assert_array_equal(shown(), forced_before)  # ...this one waits
    card = next(c for c in page.main.select(pmui.Card) if c.title.startswith("Forced response"))
    assert card.collapsed and len(card.objects[0].objects) == 1  # not drawn: its column holds only the probe
    assert isinstance(card.objects[0].objects[0], InView)
    card.collapsed = False  # opened: the view catches up with the controls, then its plots are put in
    assert len(card.objects[0].objects) == 2  # the probe and the view (as its layout)
    np.testing.assert_allclose(shown(), fresh())
    assert not np.allclose(shown(), forced_before)
    page.controls.rotor.crack_depth = 0.4  # open and on the screen: follows every change
    np.testing.assert_allclose(shown(), fresh())
    pn.state.reset()


def test_a_new_page_makes_the_figures_of_its_closed_cards_when_they_are_first_shown() -> None:
    from app.updates import made
    from bokeh.document import Document
    from bokeh.models import Plot

    from app import plots

    page = main.DeLavalPage()
    root = pn.Column(*page.main).get_root(Document())  # what a new session does
    closed = {"Forced response": page.forced, "Time response": page.time, "Stability map": page.stability}
    assert len(list(root.select({"type": Plot}))) == 1 and not any(made(v, "_plots") for v in closed.values())
    page.controls.rotor.crack_depth = 0.3  # while closed: the figures are still not made
    assert not any(made(v, "_plots") for v in closed.values())
    cards = {c.title: c for c in page.main.select(pmui.Card)}
    forced = next(c for t, c in cards.items() if t.startswith("Forced response"))
    forced.collapsed = False  # shown: its figures are made, with the data of this moment
    assert [made(v, "_plots") for v in closed.values()] == [True, False, False]
    expected = page.forced.data(0)["unbalance"]["forced_amplitude"]
    np.testing.assert_allclose(page.forced.sources[0]["unbalance"].data["forced_amplitude"], expected)
    assert len(list(root.select({"type": Plot}))) == 1 + 3  # drawn into the page
    for card in cards.values():
        card.collapsed = False
    assert all(made(v, "_plots") for v in closed.values())
    assert page.stability.sources["depth"].data["stability_depth"].tolist() == [0.3, 0.3]
    res = page.time.results()
    expected = plots.orbit_data(res.response, res.analysis, res.healthy)["steady"]["orbit_x"]
    np.testing.assert_allclose(page.time.orbit_sources["steady"].data["orbit_x"], expected)
    pn.state.reset()


def test_the_load_benchmark_sees_a_card_filled_only_once_its_views_are_in(bench_load: Any) -> None:
    # benchmarks/bench_load.py starts its clock when every card it opened holds its views; it reads the page's
    # Bokeh models, as the server sends them, with card_filled. Before the card is opened its column holds the
    # viewport probe alone (a bare "non-empty" test passed there, and the load started with fills queued).
    from bokeh.document import Document

    page = main.DeLavalPage()
    root = pn.Column(*page.main).get_root(Document())
    cards = list(page.main.select(pmui.Card))
    # a pmui card is a ReactComponent whose properties, collapsed and objects, live in its data model
    models = {card.title: card._models[root.ref["id"]][0].data for card in cards}
    assert all("collapsed" in model.properties() for model in models.values())
    filled = {title: bench_load.card_filled(model) for title, model in models.items()}
    views = [title for title in filled if title.startswith(("Eigenvalues", "Stability", "Forced", "Time"))]
    assert len(views) == 4  # the view cards; the presets and export cards hold their widgets from the start
    assert [title for title in views if filled[title]] == views[:1]  # the Campbell card, open at the start
    for card in cards:
        card.collapsed = False
    assert all(bench_load.card_filled(model) for model in models.values())
    pn.state.reset()


def test_a_view_scrolled_out_of_view_or_closed_again_waits_and_catches_up_once_when_shown() -> None:
    page = main.DeLavalPage()
    forced = page.forced
    card = next(c for c in page.main.select(pmui.Card) if c.title.startswith("Forced response"))
    probe = card.objects[0].objects[0]
    card.collapsed = False

    def shown() -> np.ndarray:
        return np.array(forced.sources[0]["unbalance"].data["forced_amplitude"], dtype=float)

    def fresh() -> np.ndarray:
        return np.array(forced.data(0)["unbalance"]["forced_amplitude"], dtype=float)

    calls: list[int] = []
    original = forced.catch_up
    forced.catch_up = lambda: (calls.append(1), original())[-1]  # type: ignore[method-assign]
    # the browser reports the card's column out of the viewport and back in; the card is closed and opened
    for target, name, hidden in ((probe, "in_view", False), (card, "collapsed", True)):
        calls.clear()
        setattr(target, name, hidden)
        before = shown()
        page.controls.rotor.crack_depth = 0.45 if page.controls.rotor.crack_depth != 0.45 else 0.35
        np.testing.assert_array_equal(shown(), before)  # held: not recomputed, not sent to the browser
        page.controls.rotor.crack_depth += 0.02  # a second change while hidden: still one catch-up
        setattr(target, name, not hidden)
        assert calls == [1]
        np.testing.assert_allclose(shown(), fresh())
        assert not np.allclose(shown(), before)
    calls.clear()
    probe.in_view = False
    probe.in_view = True  # shown again with nothing due: no work
    assert calls == []
    pn.state.reset()


@pytest.mark.parametrize("card_title", ["Stability map", "Time response"])
def test_the_map_and_time_views_also_wait_in_a_closed_card_and_catch_up_once(card_title: str) -> None:
    page = main.DeLavalPage()
    view = page.stability if card_title == "Stability map" else page.time

    def held() -> np.ndarray:  # what the view shows of the crack depth: the map's depth line, or the orbit
        if view is page.stability:
            return np.array(page.stability.sources["depth"].data["stability_depth"], dtype=float)
        return np.array(page.time.orbit_sources["steady"].data["orbit_x"], dtype=float)

    before = held()
    page.controls.rotor.crack_depth = 0.3
    page.controls.settle()  # the time response follows the settled forms (a slider's release)
    np.testing.assert_array_equal(held(), before)  # held while its card was never opened
    calls: list[int] = []
    original = view.catch_up
    view.catch_up = lambda: (calls.append(1), original())[-1]  # type: ignore[method-assign]
    card = next(c for c in page.main.select(pmui.Card) if c.title.startswith(card_title))
    card.collapsed = False
    after = held()
    assert after.shape != before.shape or not np.allclose(after, before)  # caught up with the new depth
    card.collapsed = True
    card.collapsed = False  # closing and opening again: already drawn, nothing to catch up
    assert calls == [1]
    pn.state.reset()


def test_a_card_body_that_cannot_be_held_is_refused() -> None:
    # Every card's body is held while it is hidden (a view, or a Gate around a page's own content): a plain pane
    # would be drawn and updated off the screen, which the pages no longer allow.
    from app.common import Gate, sections

    with pytest.raises(TypeError, match="'Notes' must be an app.updates.Deferrable"):
        sections(("Notes", pn.pane.Markdown("text")))
    column = sections(("Notes", Gate(pn.pane.Markdown("text"))))
    # BokehJS's stylesheet guard (app.stylesheets), the card, and the loader of plotly.js for the 3-D views
    # (app.plotly_loader)
    assert [type(o).__name__ for o in column.objects] == ["StyleSheetGuard", "Card", "PlotlyLoader"]
