"""Viewers and the page, driven without a browser: widgets -> forms -> views, and the page builds."""

import holoviews as hv
import numpy as np
import panel as pn
import panel_material_ui as pmui
import pytest
from app.forms import DeLavalForm, RunForm, field_names
from app.views.campbell import CampbellView, campbell_readout
from app.views.forced import ForcedResponseView
from app.views.sidebar import ControlPanel
from app.views.time_response import TimeResponseView

from app import compute, main, plots
from rotorlab.cracks.compliance import MAX_DEPTH_RATIO


def _curve_values(overlay: object, label: str) -> np.ndarray:
    (curve,) = [el for el in overlay if el.label == label]  # type: ignore[attr-defined]
    return np.asarray(curve.dimension_values(1), dtype=float)


def test_control_panel_has_one_labelled_widget_per_field() -> None:
    controls = ControlPanel()
    names = field_names(controls.rotor) + field_names(controls.run)
    assert sorted(controls.widgets) == sorted(names)
    slider = controls.widgets["crack_depth"]
    assert isinstance(slider, pmui.FloatSlider)
    assert slider.label == "crack depth a/D [-]"
    assert (slider.start, slider.end) == (0.0, MAX_DEPTH_RATIO)  # the numerics' own limit
    assert slider.description == controls.rotor.param.crack_depth.doc  # the tooltip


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


def test_two_control_panels_do_not_share_forms() -> None:
    # Each browser session builds its own page; a class-level default form would leak between sessions.
    first, second = ControlPanel(), ControlPanel()
    first.widgets["crack_depth"].value = 0.1
    assert second.rotor.crack_depth == 0.5


def test_campbell_view_follows_the_crack_depth() -> None:
    rotor, run = DeLavalForm(damping_ratio=0.0), RunForm()
    view = CampbellView(rotor=rotor, run=run)
    before = _curve_values(view.plot(), "bending whirl")
    assert "unstable:** 1," in view.readout()  # undamped a/D = 0.5: a band near 1 430 rpm
    rotor.crack_depth = 0.0
    after = _curve_values(view.plot(), "bending whirl")
    assert not np.array_equal(before, after, equal_nan=True)
    assert "nowhere in range" in view.readout()  # an uncracked Jeffcott rotor is stable


def test_campbell_readout_lists_the_critical_speeds_in_rpm() -> None:
    view = CampbellView(rotor=DeLavalForm(), run=RunForm())
    eig = compute.eigen(view.rotor.rotor, view.run.settings)
    text = campbell_readout(eig)
    assert text == view.readout()
    for speed in eig.critical_speeds:  # each forward critical speed, rounded to 1 rpm
        assert f"{speed * 60 / (2 * np.pi):,.0f} rpm" in text


def test_forced_view_follows_the_gravity_toggle() -> None:
    rotor = DeLavalForm()
    view = ForcedResponseView(rotor=rotor, run=RunForm())
    assert np.isfinite(_curve_values(view.plot(0), "disc weight")).any()
    rotor.gravity = False
    assert np.isnan(_curve_values(view.plot(0), "disc weight")).all()  # zero response: nothing drawn


def test_time_view_follows_the_operating_speed() -> None:
    rotor, run = DeLavalForm(), RunForm(duration=0.5)
    view = TimeResponseView(rotor=rotor, run=run)
    x_before = view.trajectory()["data"][0]["x"]
    run.operating_speed = 900.0
    figure = view.trajectory()
    assert not np.array_equal(x_before, figure["data"][0]["x"])
    assert "900 rpm" in view.readout()
    assert len(_curve_values(view.orbit(), "from rest")) <= plots.MAX_TRACE_POINTS


def test_create_app_builds_the_page_with_every_view() -> None:
    page = main.create_app()
    assert isinstance(page, pmui.Page)
    labels = {w.label for obj in page.sidebar for w in obj.select(pmui.FloatSlider)}
    assert "crack depth a/D [-]" in labels
    root = page.get_root()  # the whole Bokeh model tree, as a served session would get it
    models = list(root.references())
    sources = [m for m in models if type(m).__name__ == "ColumnDataSource"]
    columns = {name for source in sources for name in source.data}
    # Every plot's own dimension names reach the page, which the browser test relies on.
    assert {"campbell_frequency", "forced_xi", "forced_u", "orbit_x"} <= columns
    assert any(type(m).__name__ == "PlotlyPlot" for m in models)  # the 3D trajectory
    pn.state.reset()


def test_an_empty_speed_range_is_reported_and_not_used() -> None:
    controls = ControlPanel()
    alert = controls.__panel__().objects[-1]
    valid = controls.run.settings
    controls.widgets["speed_range"].value = (1000.0, 1000.0)  # both thumbs on one speed
    assert controls.run.settings == valid  # the views keep a computable sweep
    assert alert.visible and "1,000–1,000 rpm is empty" in alert.object
    controls.widgets["speed_range"].value = (1000.0, 2000.0)
    assert not alert.visible and controls.run.settings.speed_max > valid.speed_min


def _ranges(root: object) -> list[tuple[float, float]]:
    return sorted(
        (m.start, m.end)
        for m in root.references()  # type: ignore[attr-defined]
        if type(m).__name__ == "Range1d"
    )


def test_campbell_axes_follow_the_speed_range() -> None:
    # A DynamicMap keeps plot options of its first frame: the axes must come from per-frame dimension ranges.
    rotor, run = DeLavalForm(), RunForm()
    root = pn.panel(CampbellView(rotor=rotor, run=run)).get_root()
    # rpm -> rad/s -> rpm round-trips to within round-off.
    assert any(end == pytest.approx(3000.0, rel=1e-12) for _, end in _ranges(root))  # the speed axis
    run.speed_range = (0.0, 50_000.0)
    # The Bokeh figure on the server (which the browser mirrors) now spans the new sweep.
    assert any(end == pytest.approx(50_000.0, rel=1e-12) for _, end in _ranges(root))
    pn.state.reset()


def test_views_render_with_no_excitation_at_all() -> None:
    # Unbalance and weight both off: every response is exactly zero, which a log axis cannot show.
    rotor, run = DeLavalForm(unbalance=False, gravity=False), RunForm(duration=0.2)
    forced = ForcedResponseView(rotor=rotor, run=run)
    time = TimeResponseView(rotor=rotor, run=run)
    for component in range(3):
        overlay = forced.plot(component)
        assert np.isnan(_curve_values(overlay, "unbalance")).all()
        hv.render(overlay)
    hv.render(time.orbit())
    assert not np.any(time.trajectory()["data"][0]["x"])  # the disc stays at rest
    assert "largest lateral displacement 0 mm" in time.readout()
