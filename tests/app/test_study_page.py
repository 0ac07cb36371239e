"""The Study page without a browser: small 1-D and 2-D studies through the page's bound functions.

The plotted values are compared with an independent call of ``rotorlab.sweep`` (spec and grid written here by
hand, not through the page's ``compute`` module), so a value drawn at the wrong parameter, in the wrong unit or
on a transposed heat map fails. The physics check is paper 001's trend: more support damping lowers the peak
of the unbalance response (Figs. 5-6).
"""

from __future__ import annotations

import csv
import io

import holoviews as hv
import numpy as np
import pytest
from app.study import compute, plots
from app.study.forms import MAX_CASES, PARAMETERS, StudyForm
from app.study.page import PRESET_FILE, StudyPage, load_preset
from app.units import RAD_S_PER_RPM

from rotorlab.metrics import PeakAmplitude, PeakSpeed
from rotorlab.study import UnbalanceAnalysis, sweep

K = "bearing.*.kxx,bearing.*.kyy"
C = "bearing.*.cxx,bearing.*.cyy"
MID = 6  # mid-span node of the 12-element paper 001 rotor
DAMPING = [5.0, 50.0, 500.0]  # [N s/m]
STIFFNESS = [5e4, 2e5]  # [N/m]
END_RPM = 4500.0
#: The page and the reference run the same code on the same SI inputs: equal but for the mm / rpm scaling.
SAME_RTOL = 1e-12


def _reference(grid: dict[str, list[float]]) -> object:
    """The same study straight through rotorlab.sweep: the page's speeds, written out here."""
    end = END_RPM * RAD_S_PER_RPM
    speeds = np.linspace(compute.SWEEP_START * end, end, compute.N_STEADY_SPEEDS)
    metrics = [PeakAmplitude(node=MID, name="steady_peak"), PeakSpeed(node=MID, name="resonance_speed")]
    return sweep("paper001_fe_rotor", grid, UnbalanceAnalysis(speeds=speeds), metrics)


def _page(**values: object) -> StudyPage:
    page = StudyPage()
    first = {k: values.pop(k) for k in ("study_x", "study_y") if k in values}
    page.form.param.update(**first)
    page.form.param.update(study_metric="steady_peak", study_end_speed=END_RPM, **values)
    return page


def _overlay(page: StudyPage) -> hv.Overlay:
    view = page.figure(page.outcome, page.form.study_metric)
    (pane,) = [p for p in view.objects if hasattr(p, "object") and isinstance(p.object, hv.Overlay)]
    return pane.object


def _layer(overlay: hv.Overlay, kind: type) -> hv.Element:
    (layer,) = [e for e in overlay if type(e) is kind]
    return layer


@pytest.fixture(scope="module")
def line_page() -> StudyPage:
    page = _page(study_x="support_damping", study_y="none", study_x_low=DAMPING[0], study_x_high=DAMPING[-1],
                 study_x_points=len(DAMPING), study_x_log=True)  # fmt: skip
    page.run()
    return page


def test_one_parameter_plots_the_swept_values(line_page: StudyPage) -> None:
    assert line_page.message == ""
    curve = _layer(_overlay(line_page), hv.Curve)
    x, y = curve.dimension_values(0), curve.dimension_values(1)
    swept = list(line_page.outcome.request.axes[0].values)
    np.testing.assert_allclose(x, DAMPING, rtol=SAME_RTOL)
    ref = _reference({C: swept})
    np.testing.assert_allclose(y, ref["steady_peak"].values * 1e3, rtol=SAME_RTOL)  # [mm]
    assert line_page.progress.value == 100


def test_more_support_damping_lowers_the_peak(line_page: StudyPage) -> None:
    y = _layer(_overlay(line_page), hv.Curve).dimension_values(1)
    assert np.all(np.isfinite(y)) and np.all(np.diff(y) < 0.0)


def test_switching_to_a_metric_of_the_same_analysis_needs_no_run(line_page: StudyPage) -> None:
    line_page.form.study_metric = "resonance_speed"
    try:
        y = _layer(_overlay(line_page), hv.Curve).dimension_values(1)
    finally:
        line_page.form.study_metric = "steady_peak"
    swept = list(line_page.outcome.request.axes[0].values)
    np.testing.assert_allclose(y, _reference({C: swept})["resonance_speed"].values / RAD_S_PER_RPM,
                               rtol=SAME_RTOL)  # fmt: skip


def test_two_parameters_give_a_heat_map_in_the_right_orientation() -> None:
    page = _page(study_x="support_stiffness", study_y="support_damping", study_x_low=STIFFNESS[0],
                 study_x_high=STIFFNESS[1], study_x_points=2, study_y_low=DAMPING[0], study_y_high=DAMPING[-1],
                 study_y_points=3)  # fmt: skip
    page.run()
    mesh = _layer(_overlay(page), hv.QuadMesh)
    z = mesh.dimension_values(2, flat=False)  # rows: damping (y), columns: stiffness (x)
    k, c = (list(a.values) for a in page.outcome.request.axes)
    ref = _reference({K: k, C: c})["steady_peak"].transpose(K, C).values * 1e3
    assert z.shape == (len(DAMPING), len(STIFFNESS))
    np.testing.assert_allclose(z, ref.T, rtol=SAME_RTOL)
    assert np.all(np.diff(z, axis=0) < 0.0)  # up the damping axis the peak falls, at every stiffness
    opened: list[dict[str, float]] = []
    page.on_open = opened.append
    values = page.open_at(STIFFNESS[1] * 0.97, DAMPING[1] * 1.1)  # a click inside the cell (2e5, 50)
    assert opened == [values] and values is not None
    assert values["support_stiffness"] == pytest.approx(STIFFNESS[1])
    assert values["support_damping"] == pytest.approx(DAMPING[1])
    assert "status:** ok" in page.selected


def test_failed_cases_are_marked_not_plotted(line_page: StudyPage) -> None:
    ds = line_page.outcome.dataset.copy(deep=True)
    ds["status"].values[1] = 1  # as if the middle case had raised
    ds["message"].values[1] = "RuntimeError: made up"
    outcome = compute.StudyOutcome(request=line_page.outcome.request, dataset=ds, elapsed=0.0)
    overlay = plots.line_plot(outcome, "steady_peak")
    assert np.isnan(_layer(overlay, hv.Curve).dimension_values(1)[1])
    failed = _layer(overlay, hv.Points)
    assert failed.dimension_values(0).tolist() == pytest.approx([DAMPING[1]])
    assert failed.dimension_values("study_message").tolist() == ["RuntimeError: made up"]


def test_a_cancelled_study_shows_a_message_instead_of_a_plot(line_page: StudyPage) -> None:
    outcome = compute.run_study(line_page.outcome.request, cancel=lambda: True)
    assert np.all(outcome.dataset["status"].values == 3)
    view = line_page.figure(outcome, "steady_peak")
    assert "No case has a value" in view.object and "3 cancelled" in view.object


def test_too_many_cases_or_a_parameter_of_another_analysis_do_not_run() -> None:
    page = _page(study_x="support_stiffness", study_y="support_damping", study_x_points=30, study_y_points=30)
    page.run()
    assert page.outcome is None and str(MAX_CASES) in page.message and "900 cases" in page.message
    page = _page(study_x="acceleration", study_y="none")  # the steady response has no acceleration
    page.run()
    assert page.outcome is None and "run-up acceleration" in page.message


def test_every_parameter_default_range_is_valid() -> None:
    for name, choice in PARAMETERS.items():
        family = next(f for f in compute.FAMILIES if choice.path(f) is not None)
        low, high = choice.default
        compute.check_axis(name, low, high, choice.log, family)


def test_the_paper001_preset_is_a_valid_study_within_the_bound() -> None:
    title, caption, values = load_preset(PRESET_FILE)
    assert "Figs. 5-6" in title and "damping" in caption
    form = StudyForm()
    first = {k: values.pop(k) for k in ("study_x", "study_y")}
    form.param.update(**first)
    form.param.update(**values)
    study = compute.request(form)
    assert study.n_cases <= MAX_CASES and study.family == "runup"
    assert [a.name for a in study.axes] == ["support_stiffness", "support_damping"]


def test_exports_hold_every_case(line_page: StudyPage) -> None:
    rows = list(csv.reader(io.StringIO(line_page._download(".csv").getvalue().decode())))
    assert len(rows) == 1 + len(DAMPING) and rows[0][:2] == [f"{C} [N s/m]", "steady_peak [m]"]
    assert [row[3] for row in rows[1:]] == ["ok"] * len(DAMPING)
    netcdf = line_page._download(".nc")
    assert isinstance(netcdf, io.BytesIO) and netcdf.getvalue()[:3] == b"CDF"
