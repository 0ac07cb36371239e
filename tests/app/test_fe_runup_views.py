"""The FE page's run-up and analysis views on Bokeh sources (app/fe/runup_views.py) without a browser: the
columns are the computed results in display units, the figures carry units, legends and the healthy overlay,
a new run replaces the sources' data (figures and ranges kept), and the physics read from the columns agrees
with an independent method (the 1X order peaks past the Campbell diagram's critical speed; the full spectrum's
forward 1X radius is the harmonic analysis' steady response)."""

import math

import numpy as np
import pytest
from _figures import assert_sent_as_plotly_reads_it
from _legends import assert_static_legends
from app.common import plotly_pane
from app.fe import analysis, analysis_plots, compute, plots
from app.fe import runup_views as rv
from app.fe.forms import ORBIT_FILTERS, FESettings
from app.fe.page import FERotorPage
from app.fe.readouts import runups
from app.plots import MAX_TRACE_POINTS
from app.units import rad_s_to_rpm
from bokeh.document import Document
from bokeh.models import DataRange1d

#: Plotted vs computed values after a unit conversion (m -> mm, rad/s -> rpm) [-]: only float rounding.
CONVERSION_RTOL = 1e-12
#: Full-spectrum forward 1X radius vs the steady harmonic 1X amplitude [-]: as tests/app/test_fe_analysis.py
#: (the free vibration left by the passage leaks through the window's side lobes; measured 3.5 %).
STEADY_1X_RTOL = 0.08
#: What the latency benchmark counts as modal / steady (benchmarks/bench_app_latency.STEADY_PREFIXES).
STEADY_PREFIXES = ("fe_campbell_", "fe_bode_")


@pytest.fixture(scope="module")
def views():  # type: ignore[no-untyped-def]
    return runups(FESettings(crack_depth=0.3, crack_model="mayes"), True)


def test_runup_columns_are_the_run_in_display_units(views) -> None:  # type: ignore[no-untyped-def]
    data = rv.runup_data(views)
    speed, radius = plots.envelope(views.run)
    np.testing.assert_allclose(data["envelope"]["fe_runup_speed"], rad_s_to_rpm(speed), rtol=CONVERSION_RTOL)
    np.testing.assert_allclose(data["envelope"]["fe_runup_amplitude"], 1e3 * radius, rtol=CONVERSION_RTOL)
    h_speed, _ = plots.envelope(views.healthy)
    np.testing.assert_allclose(data["envelope_healthy"]["fe_runup_healthy_speed"], rad_s_to_rpm(h_speed))
    tr, j = views.run.result, views.run.node
    t, x = data["waveform"]["fe_time"], data["waveform"]["fe_displacement_x"]
    assert t.size <= MAX_TRACE_POINTS and t[0] == tr.t[0]
    np.testing.assert_allclose(x, 1e3 * np.interp(t, tr.t, tr.x[:, j]), rtol=CONVERSION_RTOL)  # samples of X
    crit = data["critical"]["fe_drive_critical_speed"]
    assert views.critical is not None
    np.testing.assert_allclose(crit, rad_s_to_rpm(views.critical), rtol=CONVERSION_RTOL)
    np.testing.assert_allclose(data["critical"]["fe_drive_critical_time"], [tr.t[0], tr.t[-1]])
    speed_col = data["speed"]["fe_drive_speed"]
    assert speed_col.max() == pytest.approx(rad_s_to_rpm(tr.speed.max()), rel=1e-3)  # decimated: near the top


def test_analysis_columns_are_the_analysis_in_display_units(views) -> None:  # type: ignore[no-untyped-def]
    an, healthy = views.analysis, views.healthy_analysis
    data = rv.analysis_data(an, healthy)
    cols = analysis.order_columns(an.orders)
    # order lines: f = h Ω / 2π, from the spectrogram's speed
    np.testing.assert_allclose(data["line 1X"]["fe_sg_frequency"], an.spectrogram.speed / (2 * math.pi),
                               rtol=CONVERSION_RTOL)  # fmt: skip
    np.testing.assert_allclose(data["line 3X"]["fe_sg_frequency"], 3 * data["line 1X"]["fe_sg_frequency"])
    (image,) = data["spectrogram"]["fe_sg_level"]
    assert image.shape == (int((an.spectrogram.frequency <= rv.top_frequency(an)).sum()), an.spectrogram.time.size)
    np.testing.assert_allclose(image, an.spectrogram.magnitude[: image.shape[0]], rtol=CONVERSION_RTOL)
    low, high = rv.spectrogram_level_range(an)
    assert high == pytest.approx(image.max()) and high - low == rv.SPECTROGRAM_RANGE_DB
    amp = data["order 2X"]["fe_order_amplitude"]
    finite = np.isfinite(amp)
    assert finite.sum() > 0.5 * amp.size
    np.testing.assert_allclose(amp[finite], 1e3 * an.orders.amplitude[finite, cols[2.0]], rtol=CONVERSION_RTOL)
    np.testing.assert_allclose(data["order 1X"]["fe_order_phase"], np.degrees(an.orders.phase_unwrapped[:, cols[1.0]]))
    np.testing.assert_allclose(data["order 1X"]["fe_order_speed"], rad_s_to_rpm(an.orders.speed))
    polar = data["polar 1X"]["fe_polar_re"] + 1j * data["polar 1X"]["fe_polar_im"]
    np.testing.assert_allclose(polar, 1e3 * an.orders.phasor[:, cols[1.0]], rtol=CONVERSION_RTOL)
    assert data["polar healthy 2X"]["fe_polar_re"].size == healthy.orders.speed.size
    forward, backward = data["full forward"], data["full backward"]
    np.testing.assert_allclose(forward["fe_full_radius"], 1e3 * an.full.forward[: forward["fe_full_radius"].size])
    assert np.all(backward["fe_full_frequency"] <= 0.0) and np.all(forward["fe_full_frequency"] >= 0.0)
    # without the healthy rotor its columns are empty (the curves vanish, the figures stay)
    alone = rv.analysis_data(an)
    assert alone["order healthy 1X"]["fe_order_amplitude"].size == 0 and alone.keys() == data.keys()


def test_physics_read_from_the_columns_matches_independent_methods(views) -> None:  # type: ignore[no-untyped-def]
    settings = views.settings
    data = rv.analysis_data(views.analysis, views.healthy_analysis)
    # the run-up passes the first forward 1X critical of the (independent) Campbell diagram: the 1X order
    # amplitude peaks just past it (the run-up's delay), within 20 %
    critical = rad_s_to_rpm(plots.forward_criticals(compute.campbell(settings, healthy=True))[0].speed)
    order = data["order healthy 1X"]
    peak = order["fe_order_speed"][np.nanargmax(order["fe_order_amplitude"])]
    assert critical < peak < 1.2 * critical
    # the healthy rotor's forward 1X radius at the end speed is the harmonic analysis' steady response
    full = data["full healthy forward"]
    k = int(np.argmin(np.abs(full["fe_full_frequency"] - settings.end_speed / (2 * math.pi))))
    steady = 1e3 * abs(compute.unbalance_response(settings).x[-1, views.run.node])
    assert full["fe_full_radius"][k] == pytest.approx(steady, rel=STEADY_1X_RTOL)


@pytest.mark.parametrize("which", list(ORBIT_FILTERS))
def test_orbit_columns_hold_the_orbit_and_keyphasor_marks(views, which: str) -> None:  # type: ignore[no-untyped-def]
    an = views.analysis
    data = rv.orbit_data(an, which, views.healthy_analysis)
    orbit = an.orbits[which]
    np.testing.assert_allclose(data["marks"]["fe_kp_mark_x"], 1e3 * orbit.mark_x, rtol=CONVERSION_RTOL)
    np.testing.assert_allclose(data["orbit"]["fe_kp_orbit_y"], 1e3 * orbit.y, rtol=CONVERSION_RTOL)
    assert data["orbit healthy"]["fe_kp_healthy_x"].size == views.healthy_analysis.orbits[which].x.size
    assert which in rv.titles(views, which)["orbit"]


def test_figures_have_units_legends_and_the_healthy_overlay(views) -> None:  # type: ignore[no-untyped-def]
    data = {**rv.runup_data(views), **rv.analysis_data(views.analysis, views.healthy_analysis),
            **rv.orbit_data(views.analysis, "raw", views.healthy_analysis)}  # fmt: skip
    src = rv.sources(data)
    figs = rv.figures(src)
    for name, fig in figs.items():
        if name == "mapper":
            continue
        for axis in (*fig.xaxis, *fig.yaxis):
            assert "[" in axis.axis_label and "]" in axis.axis_label, (name, axis.axis_label)  # a unit
        labels = [item.label["value"] for item in fig.legend[0].items]
        assert labels, name
        assert_static_legends(fig)  # new data do not rebuild the legend in the browser
        if name not in ("waveform", "spectrogram"):
            assert any("healthy" in label for label in labels), (name, labels)
        assert isinstance(fig.x_range, DataRange1d)  # follows the data until the user zooms
        assert "save" in {type(t).__name__.lower().removesuffix("tool") for t in fig.toolbar.tools}
    assert figs["orbit"].y_range.flipped  # X drawn downwards (gravity)
    columns = {c for s in src.values() for c in s.data}
    assert all(c.startswith("fe_") and not c.startswith(STEADY_PREFIXES) for c in columns)  # transient views


def _json_numbers(value: object) -> int:
    """How many numbers a model's JSON value holds (lists, dictionaries, nested)."""
    if isinstance(value, dict):
        return sum(_json_numbers(v) for v in value.values())
    if isinstance(value, list | tuple):
        return sum(_json_numbers(v) for v in value)
    return int(isinstance(value, float | int) and not isinstance(value, bool))


def test_the_3d_figures_send_their_points_as_binary_columns(views) -> None:  # type: ignore[no-untyped-def]
    # Panel moves a trace's numpy arrays into the model's data sources (binary buffers); a list stays in the
    # model's JSON, which Bokeh walks twice on every change (app.plots.gapped). Only layout numbers (camera,
    # ranges, sizes) may stay there.
    figures = {
        "mode shape": FERotorPage.mode_shape(FESettings(), 2, 1000.0),
        "deflected shaft": plots.shaft_figure(views.run, views.healthy),
        "waterfall": analysis_plots.waterfall_figure(views.analysis),
    }
    for name, figure in figures.items():
        assert_sent_as_plotly_reads_it(figure)
        model = plotly_pane(figure).get_root(Document())
        points = sum(np.asarray(trace[k]).size for trace in figure["data"] for k in "xyz" if k in trace)
        in_sources = sum(np.asarray(c[0]).size for s in model.data_sources for c in s.data.values())
        assert in_sources == points and _json_numbers(model.data) < 20, name
        assert all(np.asarray(c[0]).dtype == np.float64 for s in model.data_sources for c in s.data.values())


def test_update_sends_only_changed_sources(views) -> None:  # type: ignore[no-untyped-def]
    data = rv.analysis_data(views.analysis, views.healthy_analysis)
    src = rv.sources(data)
    kept = {name: s.data for name, s in src.items()}
    rv.update(src, rv.analysis_data(views.analysis, views.healthy_analysis))  # the same values
    assert all(src[name].data is kept[name] for name in src)
    rv.update(src, rv.analysis_data(views.analysis))  # the healthy rotor is gone: only its sources change
    changed = {name for name in src if src[name].data is not kept[name]}
    assert changed and all("healthy" in name for name in changed)


def test_page_redraws_the_views_in_place_on_a_new_run() -> None:
    page = FERotorPage()
    figs = dict(page.runup_figures)
    ranges = {name: fig.x_range for name, fig in figs.items() if name != "mapper"}
    before = page.runup_sources["order 2X"].data["fe_order_amplitude"].copy()
    page.form.crack_depth = 0.3
    page.settle()
    assert page.runup_figures == figs and all(figs[n].x_range is r for n, r in ranges.items())  # kept
    expected = rv.analysis_data(page.runup.analysis, page.runup.healthy_analysis)["order 2X"]["fe_order_amplitude"]
    after = page.runup_sources["order 2X"].data["fe_order_amplitude"]
    np.testing.assert_allclose(after, expected)
    # a deeper crack raises 2X (paper 001): measured 3.6x from the default (no crack: the largest 2X is
    # the order tracking's leakage during the fast passage of the critical) to a/D = 0.3
    assert np.nanmax(after) > 2 * np.nanmax(before)
    assert "peak change" in page.runup_text.object and page.drive_text.object.startswith("**Drive")
    raw = page.runup_sources["orbit"].data["fe_kp_orbit_x"]
    page.widgets["orbit_filter"].value = "2X"
    filtered = page.runup_sources["orbit"].data["fe_kp_orbit_x"]
    assert abs(filtered.mean()) < 0.1 * abs(raw.mean())  # the 2X filter removes the static sag
    assert "(2X)" in page.runup_figures["orbit"].title.text
    shaft = page.shaft_pane.object
    page._draw_runup()  # the same run again: the Plotly figure is not replaced
    assert page.shaft_pane.object is shaft and shaft["layout"]["uirevision"]


def test_stability_map_columns_and_the_depth_line() -> None:
    page = FERotorPage()
    empty = page.stability_sources["map"].data["fe_stab_growth"][0]
    # before a map: one transparent (NaN) cell, drawable by Bokeh (a 0 x 0 image stops the whole page rendering)
    assert (
        empty.shape == (1, 1) and np.isnan(empty).all() and page.stability_parts["figure"].title.text == rv.NO_MAP_TITLE
    )
    assert page.stability_parts["mapper"].nan_color == "rgba(0, 0, 0, 0)"  # transparent
    page.form.crack_depth = 0.3
    page.settle()
    sm, _ = page.stability
    data = rv.stability_data(sm)
    (growth,) = page.stability_sources["map"].data["fe_stab_growth"]
    np.testing.assert_allclose(growth, sm.growth_rate)  # rows: depths, columns: speeds
    speed = rad_s_to_rpm(np.asarray(sm.speeds))
    assert data["map"]["fe_stab_x"][0] + data["map"]["fe_stab_dw"][0] == pytest.approx(
        speed[-1] + 0.5 * (speed[1] - speed[0]))  # fmt: skip
    assert data["unstable"]["fe_stab_speed"].size == int(np.asarray(sm.unstable).sum())
    assert page.stability_parts["depth"].location == pytest.approx(0.3)
    assert page.stability_parts["mapper"].high == pytest.approx(np.abs(sm.growth_rate).max())
    map_data = page.stability_sources["map"].data
    page.form.crack_depth = 0.4
    page.settle()  # a depth step moves the line only: the map's data is not sent again
    assert page.stability_parts["depth"].location == pytest.approx(0.4)
    assert page.stability_sources["map"].data is map_data
    assert "0.40" in page.stability_text.object
