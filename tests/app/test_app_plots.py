"""Result -> plot functions: the plotted data is the computed data, in display units, with nothing lost."""

import math
from dataclasses import replace

import holoviews as hv
import numpy as np
import pytest

from app import plots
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


def _element(overlay: hv.Overlay, label: str) -> hv.Element:
    found = [el for el in overlay if el.label == label]
    assert len(found) == 1, [el.label for el in overlay]
    return found[0]


def _finite(values: np.ndarray) -> np.ndarray:
    values = np.asarray(values, dtype=float)
    return values[np.isfinite(values)]


@pytest.fixture(scope="module")
def eig() -> DeLavalEigenResult:
    return run_delaval_eigen(ROTOR, SPEEDS)


def test_campbell_curves_hold_every_eigenvalue_in_rpm(eig: DeLavalEigenResult) -> None:
    overlay = plots.campbell_plot(eig)
    expected = eig.stationary_frequencies * RPM_PER_RAD_S
    axial, physical = eig.axial_mode, eig.physical_branch
    for label, mask in [
        ("bending whirl", ~axial & physical),
        ("bending, mirror branch", ~axial & ~physical),
        ("longitudinal", axial),
    ]:
        curve = _element(overlay, label)
        # Branches are joined column by column (transpose), so compare in that order.
        np.testing.assert_allclose(_finite(curve.dimension_values(1)), expected.T[mask.T], rtol=DATA_RTOL)
        np.testing.assert_allclose(
            _finite(np.where(np.isfinite(curve.dimension_values(1)), curve.dimension_values(0), np.nan)),
            np.broadcast_to(eig.speeds * RPM_PER_RAD_S, mask.T.shape)[mask.T],
            rtol=DATA_RTOL,
        )
    total = sum(
        _finite(_element(overlay, lab).dimension_values(1)).size
        for lab in ("bending whirl", "bending, mirror branch", "longitudinal")
    )
    assert total == eig.stationary_frequencies.size  # all six curves, every speed


def test_campbell_marks_bands_and_critical_speeds(eig: DeLavalEigenResult) -> None:
    overlay = plots.campbell_plot(eig)
    assert eig.bands, "undamped a/D = 0.5 must be unstable between its two critical speeds (paper 000 s.3)"
    spans = _element(overlay, "unstable")
    np.testing.assert_allclose(spans.array(), np.array(eig.bands) * RPM_PER_RAD_S, rtol=DATA_RTOL)
    lo, hi = min(eig.critical_speeds), max(eig.critical_speeds)
    for start, end in eig.bands:  # the instability of the second kind lies between the bending criticals
        assert lo * (1 - 1e-9) <= start < end <= hi * (1 + 1e-9)
    marks = _element(overlay, "critical speeds")
    forward = np.array(eig.critical_speeds) * RPM_PER_RAD_S
    backward = np.array(eig.backward_critical_speeds) * RPM_PER_RAD_S
    np.testing.assert_allclose(marks.dimension_values(0), np.r_[forward, backward], rtol=DATA_RTOL)
    np.testing.assert_allclose(marks.dimension_values(1), np.r_[forward, -backward], rtol=DATA_RTOL)
    diagonal = _element(overlay, "λ = ±Ω")
    assert _finite(diagonal.dimension_values(1)).max() == pytest.approx(SPEEDS[-1] * RPM_PER_RAD_S)
    hv.render(overlay)  # builds the Bokeh figure without error


def test_campbell_of_an_uncracked_rotor_shades_nothing() -> None:
    overlay = plots.campbell_plot(run_delaval_eigen(replace(ROTOR, crack_depth=0.0), SPEEDS))
    assert len(_element(overlay, "unstable").array()) == 0


def test_campbell_y_range_reaches_the_longitudinal_pair_only_when_the_sweep_does(eig: DeLavalEigenResult) -> None:
    near = plots.campbell_plot(eig).get_dimension("campbell_frequency").range[1]
    assert near < eig.longitudinal_frequency * RPM_PER_RAD_S  # bending region only
    wide = run_delaval_eigen(ROTOR, np.linspace(0.0, 5000.0, 101))
    far = plots.campbell_plot(wide).get_dimension("campbell_frequency").range[1]
    assert far > wide.longitudinal_frequency * RPM_PER_RAD_S


@pytest.mark.parametrize("component", [0, 1, 2], ids=["xi", "eta", "u"])
def test_forced_curves_are_the_amplitudes_in_mm(component: int) -> None:
    fr = run_delaval_forced(replace(ROTOR, damping_ratio=0.01), SPEEDS)
    overlay = plots.forced_response_plot(fr, component)
    for label, amplitude in [("unbalance", fr.unbalance), ("disc weight", fr.gravity)]:
        curve = _element(overlay, label)
        np.testing.assert_allclose(curve.dimension_values(0), SPEEDS * RPM_PER_RAD_S, rtol=DATA_RTOL)
        drawn = curve.dimension_values(1)
        expected = amplitude[:, component] * MM_PER_M
        positive = expected > 0
        np.testing.assert_allclose(drawn[positive], expected[positive], rtol=DATA_RTOL)
        assert np.isnan(drawn[~positive]).all()  # a log axis cannot draw zero: left out, not faked
    lines = _element(overlay, "resonance speeds")
    np.testing.assert_allclose(lines.dimension_values(0), [fr.subcritical_speed * RPM_PER_RAD_S], rtol=DATA_RTOL)
    hv.render(overlay)


def test_forced_axial_curve_is_empty_without_a_crack() -> None:
    # Paper 000 s.3.2: with no crack the coupling terms vanish and u = 0 exactly, so nothing is drawn.
    healthy = run_delaval_forced(replace(ROTOR, crack_depth=0.0, damping_ratio=0.01), SPEEDS)
    axial = _element(plots.forced_response_plot(healthy, 2), "unbalance").dimension_values(1)
    assert np.isnan(axial).all()
    cracked = run_delaval_forced(replace(ROTOR, damping_ratio=0.01), SPEEDS)
    drawn = _element(plots.forced_response_plot(cracked, 2), "unbalance").dimension_values(1)
    assert np.isfinite(drawn[SPEEDS > 0]).all()  # at rest the unbalance force m eps omega^2 is zero


def test_orbit_and_trajectory_hold_the_time_response_in_mm() -> None:
    speed = 75.0
    tr = run_delaval_time(replace(ROTOR, damping_ratio=0.02), speed, 1.0, n_samples=2001)
    orbit = plots.orbit_plot(tr)
    path = _element(orbit, "from rest")
    np.testing.assert_allclose(path.dimension_values(0), tr.y * MM_PER_M, rtol=DATA_RTOL)  # Y horizontal
    np.testing.assert_allclose(path.dimension_values(1), tr.x * MM_PER_M, rtol=DATA_RTOL)  # X vertical
    last = _element(orbit, "last revolutions")
    t_last = tr.t[plots.steady_mask(tr)]
    revolution = 2 * math.pi / speed
    # The bold loop spans STEADY_REVOLUTIONS revolutions, to within one sample.
    assert t_last[-1] - t_last[0] == pytest.approx(plots.STEADY_REVOLUTIONS * revolution, abs=tr.t[1])
    np.testing.assert_allclose(last.dimension_values(1), tr.x[plots.steady_mask(tr)] * MM_PER_M, rtol=DATA_RTOL)
    hv.render(orbit)

    figure = plots.trajectory_figure(tr)
    trace = figure["data"][0]
    assert trace["type"] == "scatter3d"
    for axis, values in (("x", tr.x), ("y", tr.y), ("z", tr.z)):
        np.testing.assert_allclose(trace[axis], values * MM_PER_M, rtol=DATA_RTOL)
    assert figure["layout"]["uirevision"]  # constant: a rotated camera survives data updates
    for axis in ("xaxis", "yaxis", "zaxis"):
        assert figure["layout"]["scene"][axis]["title"]["text"].endswith("[mm]")


def test_long_time_traces_are_decimated_not_truncated() -> None:
    tr = run_delaval_time(ROTOR, 75.0, 2.0, n_samples=3 * plots.MAX_TRACE_POINTS + 1)
    trace = plots.trajectory_figure(tr)["data"][0]
    assert len(trace["x"]) <= plots.MAX_TRACE_POINTS
    assert trace["x"][0] == tr.x[0] * MM_PER_M  # starts at the start...
    assert tr.t[-1] - tr.t[::3][-1] == 0.0  # ...and the stride reaches the end
