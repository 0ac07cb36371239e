"""Result -> plot data and figures: the plotted data is the computed data, in display units, with nothing lost."""

import math
from dataclasses import replace

import numpy as np
import pytest
from _figures import assert_sent_as_plotly_reads_it
from _legends import assert_static_legends
from bokeh.document import Document
from bokeh.document.events import ColumnDataChangedEvent
from bokeh.models import ColumnDataSource, GlyphRenderer, SaveTool
from bokeh.plotting import figure

from app import compute, plots
from rotorlab.analyses.delaval import (
    DeLavalEigenResult,
    run_delaval_eigen,
    run_delaval_forced,
    run_delaval_time,
)
from rotorlab.models.delaval import DeLavalRotor

#: rpm and mm are obtained by one multiplication: only round-off separates plot and result.
DATA_RTOL = 1e-12
#: Conversion factors written out independently of app.units.
RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)
MM_PER_M = 1000.0

ROTOR = DeLavalRotor(crack_depth=0.5, eccentricities=(0.001, 0.004), gravity=True)
SPEEDS = np.linspace(0.0, 320.0, 161)  # 0-3056 rpm: both bending critical speeds (about 149 and 153 rad/s)


def _finite(values: np.ndarray) -> np.ndarray:
    values = np.asarray(values, dtype=float)
    return values[np.isfinite(values)]


@pytest.fixture(scope="module")
def eig() -> DeLavalEigenResult:
    return run_delaval_eigen(ROTOR, SPEEDS)


def test_campbell_curves_hold_every_eigenvalue_in_rpm(eig: DeLavalEigenResult) -> None:
    data = plots.campbell_data(eig)
    expected = eig.stationary_frequencies * RPM_PER_RAD_S
    axial, physical = eig.axial_mode, eig.physical_branch
    for name, mask in [("whirl", ~axial & physical), ("mirror", ~axial & ~physical), ("axial", axial)]:
        y, x = data[name]["campbell_frequency"], data[name]["campbell_speed"]
        # Branches are joined column by column (transpose), so compare in that order.
        np.testing.assert_allclose(_finite(y), expected.T[mask.T], rtol=DATA_RTOL)
        np.testing.assert_allclose(
            _finite(np.where(np.isfinite(y), x, np.nan)),
            np.broadcast_to(eig.speeds * RPM_PER_RAD_S, mask.T.shape)[mask.T],
            rtol=DATA_RTOL,
        )
    total = sum(_finite(data[n]["campbell_frequency"]).size for n in ("whirl", "mirror", "axial"))
    assert total == eig.stationary_frequencies.size  # all six curves, every speed
    assert data["healthy"]["campbell_frequency"].size == 0  # no comparison asked


def test_campbell_marks_bands_and_critical_speeds(eig: DeLavalEigenResult) -> None:
    data = plots.campbell_data(eig)
    assert eig.bands, "undamped a/D = 0.5 must be unstable between its two critical speeds (paper 000 s.3)"
    bands = np.c_[data["bands"]["campbell_band_start"], data["bands"]["campbell_band_end"]]
    np.testing.assert_allclose(bands, np.array(eig.bands) * RPM_PER_RAD_S, rtol=DATA_RTOL)
    lo, hi = min(eig.critical_speeds), max(eig.critical_speeds)
    for start, end in eig.bands:  # the instability of the second kind lies between the bending criticals
        assert lo * (1 - 1e-9) <= start < end <= hi * (1 + 1e-9)
    forward = np.array(eig.critical_speeds) * RPM_PER_RAD_S
    backward = np.array(eig.backward_critical_speeds) * RPM_PER_RAD_S
    np.testing.assert_allclose(data["critical"]["campbell_speed"], np.r_[forward, backward], rtol=DATA_RTOL)
    np.testing.assert_allclose(data["critical"]["campbell_frequency"], np.r_[forward, -backward], rtol=DATA_RTOL)
    assert _finite(data["diagonals"]["campbell_frequency"]).max() == pytest.approx(SPEEDS[-1] * RPM_PER_RAD_S)


def test_campbell_of_an_uncracked_rotor_shades_nothing() -> None:
    data = plots.campbell_data(run_delaval_eigen(replace(ROTOR, crack_depth=0.0), SPEEDS))
    assert data["bands"]["campbell_band_start"].size == 0


def test_campbell_overlays_the_healthy_whirls(eig: DeLavalEigenResult) -> None:
    healthy = run_delaval_eigen(replace(ROTOR, crack_depth=0.0), SPEEDS)
    data = plots.campbell_data(eig, healthy)
    np.testing.assert_array_equal(
        data["healthy"]["campbell_frequency"], plots.campbell_data(healthy)["whirl"]["campbell_frequency"]
    )


def test_campbell_y_range_reaches_the_longitudinal_pair_only_when_the_sweep_does(eig: DeLavalEigenResult) -> None:
    assert plots.campbell_ylim(eig) < eig.longitudinal_frequency * RPM_PER_RAD_S  # bending region only
    wide = run_delaval_eigen(ROTOR, np.linspace(0.0, 5000.0, 101))
    assert plots.campbell_ylim(wide) > wide.longitudinal_frequency * RPM_PER_RAD_S


@pytest.mark.parametrize("component", [0, 1, 2], ids=["xi", "eta", "u"])
def test_forced_curves_are_the_amplitudes_in_mm(component: int) -> None:
    fr = run_delaval_forced(replace(ROTOR, damping_ratio=0.01), SPEEDS)
    data = plots.forced_data(fr, component)
    for name, amplitude in [("unbalance", fr.unbalance), ("weight", fr.gravity)]:
        np.testing.assert_allclose(data[name]["forced_speed"], SPEEDS * RPM_PER_RAD_S, rtol=DATA_RTOL)
        drawn = data[name]["forced_amplitude"]
        expected = amplitude[:, component] * MM_PER_M
        positive = expected > 0
        np.testing.assert_allclose(drawn[positive], expected[positive], rtol=DATA_RTOL)
        assert np.isnan(drawn[~positive]).all()  # a log axis cannot draw zero: left out, not faked
    np.testing.assert_allclose(
        data["marks"]["forced_resonance"], [fr.subcritical_speed * RPM_PER_RAD_S], rtol=DATA_RTOL
    )


def test_forced_axial_curve_is_empty_without_a_crack() -> None:
    # Paper 000 s.3.2: with no crack the coupling terms vanish and u = 0 exactly, so nothing is drawn.
    healthy = run_delaval_forced(replace(ROTOR, crack_depth=0.0, damping_ratio=0.01), SPEEDS)
    assert np.isnan(plots.forced_data(healthy, 2)["unbalance"]["forced_amplitude"]).all()
    cracked = run_delaval_forced(replace(ROTOR, damping_ratio=0.01), SPEEDS)
    drawn = plots.forced_data(cracked, 2)["unbalance"]["forced_amplitude"]
    assert np.isfinite(drawn[SPEEDS > 0]).all()  # at rest the unbalance force m eps omega^2 is zero


def test_orbit_and_trajectory_hold_the_time_response_in_mm() -> None:
    speed = 75.0
    tr = run_delaval_time(replace(ROTOR, damping_ratio=0.02), speed, 1.0, n_samples=2001)
    data = plots.orbit_data(tr, compute.analyse(tr))
    np.testing.assert_allclose(data["path"]["orbit_x"], tr.y * MM_PER_M, rtol=DATA_RTOL)  # Y horizontal
    np.testing.assert_allclose(data["path"]["orbit_y"], tr.x * MM_PER_M, rtol=DATA_RTOL)  # X vertical
    t_last = tr.t[plots.steady_mask(tr)]
    revolution = 2 * math.pi / speed
    # The bold loop spans STEADY_REVOLUTIONS revolutions, to within one sample.
    assert t_last[-1] - t_last[0] == pytest.approx(plots.STEADY_REVOLUTIONS * revolution, abs=tr.t[1])
    np.testing.assert_allclose(data["steady"]["orbit_y"], tr.x[plots.steady_mask(tr)] * MM_PER_M, rtol=DATA_RTOL)
    assert data["marks"]["orbit_x"].size == plots.STEADY_REVOLUTIONS  # one keyphasor mark per revolution

    figure = plots.trajectory_figure(tr)
    assert_sent_as_plotly_reads_it(figure)
    trace = figure["data"][0]
    assert trace["type"] == "scatter3d"
    step = math.ceil(tr.t.size / plots.MAX_3D_POINTS)  # the 3D view draws every step-th sample
    for axis, values in (("x", tr.x), ("y", tr.y), ("z", tr.z)):
        np.testing.assert_allclose(trace[axis], values[::step] * MM_PER_M, rtol=DATA_RTOL)
    assert figure["layout"]["uirevision"]  # constant: a rotated camera survives data updates
    for axis in ("xaxis", "yaxis", "zaxis"):
        assert figure["layout"]["scene"][axis]["title"]["text"].endswith("[mm]")


def test_long_time_traces_are_decimated_not_truncated() -> None:
    tr = run_delaval_time(ROTOR, 75.0, 2.0, n_samples=3 * plots.MAX_3D_POINTS + 1)
    trace = plots.trajectory_figure(tr)["data"][0]
    assert len(trace["x"]) <= plots.MAX_3D_POINTS
    assert trace["x"][0] == tr.x[0] * MM_PER_M  # starts at the start...
    assert tr.t[-1] - tr.t[::3][-1] == 0.0  # ...and the stride reaches the end


def test_spectrum_reads_the_2x_amplitude_of_a_least_squares_fit() -> None:
    """The window-corrected 2X line equals an independent fit of A cos 2Ωt + B sin 2Ωt (steady second half)."""
    speed = 75.0  # near the sub-critical resonance: a strong 2X from the weight
    tr = run_delaval_time(replace(ROTOR, eccentricities=(0.0, 0.0), damping_ratio=0.05), speed, 4.0, n_samples=8001)
    analysis = compute.analyse(tr)
    data = plots.spectrum_data(analysis)
    f, amp = data["x"]["spectrum_frequency"], data["x"]["spectrum_amplitude"]
    k = int(np.argmin(np.abs(f - 2 * speed / (2 * math.pi))))
    half = tr.t >= 2.0
    t, x = tr.t[half], tr.x[half] * MM_PER_M
    basis = np.c_[np.ones_like(t), np.cos(2 * speed * t), np.sin(2 * speed * t), np.cos(speed * t), np.sin(speed * t)]
    coef = np.linalg.lstsq(basis, x, rcond=None)[0]
    # Hann window, record not an integer number of 2X periods: scalloping up to 15 % (the bin nearest 2X, with
    # its neighbours taking the rest); the peak of three bins is within that of the fitted amplitude.
    assert np.nanmax(amp[k - 1 : k + 2]) == pytest.approx(float(np.hypot(coef[1], coef[2])), rel=0.16)
    np.testing.assert_allclose(data["orders"]["spectrum_order"], [1, 2, 3] * np.array(speed / (2 * math.pi)))


def test_axial_spectrum_only_when_cracked() -> None:
    tr = run_delaval_time(ROTOR, 75.0, 2.0, n_samples=4001)
    assert np.isfinite(plots.spectrum_data(compute.analyse(tr), cracked=True)["z"]["spectrum_amplitude"]).any()
    assert plots.spectrum_data(compute.analyse(tr), cracked=False)["z"]["spectrum_amplitude"].size == 0
    healthy = run_delaval_time(replace(ROTOR, crack_depth=0.0), 75.0, 2.0, n_samples=4001)
    assert not np.any(healthy.z)  # no crack, no coupling: the axial line would be empty anyway


def test_spectrogram_image_and_order_lines() -> None:
    tr = run_delaval_time(ROTOR, 75.0, 2.0, n_samples=4001)
    analysis = compute.analyse(tr)
    data = plots.spectrogram_data(analysis)
    (image,) = data["image"]["spectrogram_db"]
    band = analysis.spectrogram.frequency <= plots._f_max(analysis)
    assert image.shape == (band.sum(), analysis.spectrogram.time.size)  # rows = frequencies (bottom up)
    np.testing.assert_allclose(_finite(data["orders"]["spectrogram_frequency"]),
                               np.repeat([1.0, 2.0, 3.0], image.shape[1]) * 75.0 / (2 * math.pi))  # fmt: skip


def test_every_figure_has_a_save_tool_axis_units_and_a_legend(eig: DeLavalEigenResult) -> None:
    tr = run_delaval_time(ROTOR, 75.0, 1.0, n_samples=2001)
    analysis = compute.analyse(tr)
    smap = plots.StabilityMap(speeds=SPEEDS, depths=np.linspace(0, 0.5, 3), growth=np.zeros((3, SPEEDS.size)))
    figures = [
        plots.campbell_figure(plots.sources(plots.campbell_data(eig))),
        plots.forced_figure(plots.sources(plots.forced_data(run_delaval_forced(ROTOR, SPEEDS), 0)), 0),
        plots.orbit_figure(plots.sources(plots.orbit_data(tr, analysis))),
        plots.spectrum_figure(plots.sources(plots.spectrum_data(analysis))),
        plots.spectrogram_figure(plots.sources(plots.spectrogram_data(analysis))),
        plots.stability_figure(plots.sources(plots.stability_data(smap, 0.3))),
    ]
    for fig in figures:
        assert any(isinstance(t, SaveTool) for t in fig.toolbar.tools), fig.title.text  # PNG export
        for axis in (fig.xaxis[0], fig.yaxis[0]):
            assert axis.axis_label.endswith("]"), axis.axis_label  # a quantity with its unit
        assert fig.legend and fig.legend[0].items, fig.title.text
        assert_static_legends(fig)  # new data do not rebuild the legend in the browser


def test_a_legend_of_stand_ins_hides_the_curves_without_reaching_their_data() -> None:
    fig = figure(title="t", x_axis_label="x [m]", y_axis_label="y [m]")
    source = ColumnDataSource({"x": [0.0, 1.0], "y": [1.0, 2.0], "z": [3.0, 4.0]})
    line = fig.line("x", "y", source=source, legend_label="curve")
    dots = fig.scatter("x", "z", source=source, legend_label="curve")  # two renderers, one entry
    fig.legend.click_policy = "hide"
    plots.legend_of_stand_ins(fig)
    plots.legend_of_stand_ins(fig)  # twice: the stand-ins are kept, not stood in for
    (item,) = fig.legend[0].items
    assert [r.glyph for r in item.renderers] == [line.glyph, dots.glyph]  # the same marks in the legend
    assert len(fig.renderers) == 4
    assert_static_legends(fig)
    (follow,) = {id(cb) for r in item.renderers for cb in r.js_property_callbacks["change:visible"]}  # one
    for renderer, stand_in in zip((line, dots), item.renderers, strict=True):
        assert stand_in.data_source.data == {"x": [], "y": [], "z": []}  # the glyphs' columns, no rows
        # the entry's click (the stand-in's visibility) reaches the renderer by its id, not by a reference
        assert stand_in.tags[1] == renderer.id and renderer not in stand_in.references()
        (callback,) = stand_in.js_property_callbacks["change:visible"]
        assert "get_model_by_id(cb_obj.tags[1])" in callback.code
    assert all(isinstance(r, GlyphRenderer) for r in fig.renderers)


def test_finite_refuses_nan_and_inf() -> None:
    assert plots.finite(np.ones(3), np.array([1 + 2j]))
    assert not plots.finite(np.array([1.0, np.nan]))
    assert not plots.finite(np.array([np.inf]))


def test_update_sends_only_the_columns_that_changed() -> None:
    src = plots.sources({"curve": {"x": np.arange(3.0), "y": np.zeros(3), "z": np.array([1.0, np.nan, 2.0])}})
    doc = Document()
    doc.add_root(src["curve"])
    events: list[object] = []
    doc.on_change(events.append)
    plots.update(src, {"curve": {"x": np.arange(3.0), "y": np.zeros(3), "z": np.array([1.0, np.nan, 2.0])}})
    assert events == []  # the same values (NaN equal to NaN): nothing sent
    plots.update(src, {"curve": {"x": np.arange(3.0), "y": np.ones(3), "z": np.array([1.0, np.nan, 2.0])}})
    (event,) = events
    assert isinstance(event, ColumnDataChangedEvent) and event.cols == ["y"]  # only y travels
    np.testing.assert_array_equal(src["curve"].data["y"], np.ones(3))
    events.clear()
    plots.update(src, {"curve": {"x": np.arange(4.0), "y": np.ones(4), "z": np.zeros(4)}})  # new lengths: all
    (event,) = events
    assert isinstance(event, ColumnDataChangedEvent) and sorted(event.cols or src["curve"].data) == ["x", "y", "z"]
    assert {k: len(v) for k, v in src["curve"].data.items()} == {"x": 4, "y": 4, "z": 4}


def test_gapped_ends_every_line_with_a_nan() -> None:
    lines = np.arange(6.0).reshape(2, 3)
    np.testing.assert_array_equal(plots.gapped(lines), [0.0, 1.0, 2.0, np.nan, 3.0, 4.0, 5.0, np.nan])
    np.testing.assert_array_equal(plots.gapped(np.ones(2)), [1.0, 1.0, np.nan])  # one line
    assert plots.gapped(lines).dtype == np.float64


def test_same_figure_compares_arrays_by_value() -> None:
    def fig(z: list[float], title: str = "a") -> dict[str, object]:
        return {"data": [{"x": np.arange(3.0), "z": np.array(z), "line": {"width": 2}}], "layout": {"title": title}}

    assert plots.same_figure(fig([1.0, np.nan, 2.0]), fig([1.0, np.nan, 2.0]))  # NaN equal to NaN
    assert not plots.same_figure(fig([1.0, np.nan, 2.0]), fig([1.0, np.nan, 3.0]))
    assert not plots.same_figure(fig([1.0, 2.0]), fig([1.0, 2.0, 3.0]))  # another length
    assert not plots.same_figure(fig([1.0]), fig([1.0], "b"))
    assert not plots.same_figure(fig([1.0]), {**fig([1.0]), "frames": []})  # another key
    assert not plots.same_figure({"x": np.ones(2)}, {"x": [1.0, 1.0]})  # an array is not a list
    assert plots.same_figure(None, None) and not plots.same_figure(None, fig([1.0]))
