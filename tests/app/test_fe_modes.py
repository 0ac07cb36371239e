"""The FE page's mode shape (3D) and Floquet stability map without a browser: the drawn shape is the computed
mode, the first mode of soft supports is the rigid bounce (a straight line), stiffer supports raise the mode,
and the stability map of a damped rotor is stable, with the current depth drawn."""

import math

import numpy as np
import pytest
from app.fe import compute, plots
from app.fe.forms import FESettings
from app.fe.page import FERotorPage, stability_readout

#: A straight (rigid-bounce) shape: largest deviation of the X shape from its mean over the nodes, relative [-].
#: On k = 1e4 N/m the shaft bends by about (f_bounce / f_bending)^2 = (8.9 Hz / 69 Hz)^2 = 1.6 % of the bounce
#: (measured 2.0 %).
STRAIGHT_TOL = 0.05


def test_mode_figure_draws_the_computed_shape_at_eight_phases() -> None:
    page = FERotorPage()
    figure = page.mode_shape(FESettings(), 2, 1000.0)
    modal = compute.modal(FESettings(), 1000.0 * 2 * math.pi / 60)
    shape = np.asarray(modal.mode_shapes[1])
    scale = max(np.abs(shape[0::6]).max(), np.abs(shape[1::6]).max())
    np.testing.assert_allclose(figure["data"][0]["z"], np.real(shape[0::6]) / scale, rtol=1e-12, atol=1e-15)
    # the other phases: one trace of MODE_PHASES - 1 lines, each ended by a gap; then the node orbits
    later = figure["data"][1]
    assert len(figure["data"]) == 3 and figure["layout"]["uirevision"]
    gaps = np.flatnonzero(np.isnan(later["z"]))  # float arrays (binary columns), a NaN ends each line
    n = shape[0::6].size
    np.testing.assert_array_equal(gaps, (n + 1) * np.arange(1, plots.MODE_PHASES) - 1)
    assert not np.isnan(np.delete(np.column_stack([later[k] for k in "xyz"]), gaps, axis=0)).any()
    turn = np.exp(2j * math.pi * 3 / plots.MODE_PHASES)  # the third of them: wt = 3 x 45 deg
    np.testing.assert_allclose(later["z"][2 * (n + 1):3 * (n + 1) - 1], np.real(shape[0::6] * turn) / scale,
                               rtol=1e-12, atol=1e-15)  # fmt: skip
    assert plots.mode_label(modal, 1) in figure["layout"]["title"]["text"]


def test_soft_supports_bounce_straight_and_stiffer_supports_raise_the_mode() -> None:
    soft = compute.modal(FESettings(support_stiffness=1.0e4), 1.0)
    x = np.abs(np.asarray(soft.mode_shapes[0])[0::6]) + np.abs(np.asarray(soft.mode_shapes[0])[1::6])
    assert np.ptp(x) < STRAIGHT_TOL * x.max()  # rigid bounce on the springs
    stiff = compute.modal(FESettings(support_stiffness=1.0e5), 1.0)
    assert stiff.natural_frequencies[0] > 2.5 * soft.natural_frequencies[0]  # sqrt(10) for a rigid shaft


def test_stability_map_of_the_damped_rotor_is_stable_and_follows_the_depth() -> None:
    page = FERotorPage()
    assert page.stability is None and "crack" in stability_readout(None)
    page.form.crack_depth = 0.3
    page.settle()
    sm, settings = page.stability
    assert sm.spectral_radius.shape == (len(compute.STABILITY_DEPTHS), compute.STABILITY_SPEEDS)
    assert not sm.unstable.any() and np.all(sm.spectral_radius < 1.0)  # support damping: every motion decays
    before = sm
    page.form.crack_depth = 0.4
    page.settle()
    assert page.stability[0] is before and page.stability[1].crack_depth == 0.4  # no recomputation for a depth
    assert page.stability_parts["depth"].location == pytest.approx(0.4)  # the current-depth line of the map
    assert "stable" in stability_readout(page.stability)
