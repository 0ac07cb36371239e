"""The FE page's run-up analysis (app/fe/analysis.py, runup_views.py) without a browser: the plotted data is
the signal-processing result in display units, and the physics moves the right way (a crack raises 2X near half
the critical speed, the 1X order peaks past the critical speed, the full spectrum's 1X radius is the steady
unbalance response of the harmonic analysis, a second, independent method)."""

import math

import numpy as np
import pytest
from app.fe import analysis, analysis_plots, compute, plots
from app.fe import runup_views as rv
from app.fe.forms import ORBIT_FILTERS, FESettings
from app.fe.page import FERotorPage, runups
from app.units import rad_s_to_rpm

#: Plotted vs computed values after a unit conversion [-]: only float rounding separates them.
CONVERSION_RTOL = 1e-12
#: Full-spectrum forward 1X radius over the last 5 revolutions vs the steady harmonic 1X amplitude [-]: the
#: free vibration left by the passage (26 Hz, three bins from 1X) has not died out and leaks through the Hann
#: window's side lobes; measured 3.5 % on the paper 001 rotor.
STEADY_1X_RTOL = 0.08
#: 2X near half the critical speed, cracked (a/D = 0.3) over healthy [-]: measured ~2000 (the healthy rotor's
#: 2X is the order tracking's leakage, ~1e-9 m); 100 leaves a wide margin.
CRACK_2X_RATIO = 100.0


def _half_critical_2x(an: analysis.RunUpAnalysis, critical: float) -> float:
    track, cols = an.orders, analysis.order_columns(an.orders)
    near = (track.speed > 0.4 * critical) & (track.speed < 0.6 * critical)
    return float(track.amplitude[near, cols[2.0]].max())


@pytest.fixture(scope="module")
def cracked() -> tuple[analysis.RunUpAnalysis, analysis.RunUpAnalysis, FESettings]:
    settings = FESettings(crack_depth=0.3, crack_model="mayes")
    views = runups(settings, True)
    assert views.healthy_analysis is not None
    return views.analysis, views.healthy_analysis, settings


def test_a_crack_raises_2x_near_half_the_critical_speed(cracked) -> None:  # type: ignore[no-untyped-def]
    an, healthy, settings = cracked
    critical = plots.forward_criticals(compute.campbell(settings, healthy=True))[0].speed
    cracked_2x, healthy_2x = _half_critical_2x(an, critical), _half_critical_2x(healthy, critical)
    assert cracked_2x > CRACK_2X_RATIO * healthy_2x
    deeper = analysis.analyse(compute.runup(FESettings(crack_depth=0.45, crack_model="mayes")))
    assert _half_critical_2x(deeper, critical) > 1.5 * cracked_2x
    # the 1X order peaks just past the steady critical speed (run-up delay), within 20 %
    cols = analysis.order_columns(an.orders)
    peak = an.orders.speed[np.argmax(an.orders.amplitude[:, cols[1.0]])]
    assert critical < peak < 1.2 * critical


def test_full_spectrum_forward_1x_is_the_steady_unbalance_response(cracked) -> None:  # type: ignore[no-untyped-def]
    _, healthy, settings = cracked
    steady = abs(compute.unbalance_response(settings).x[-1, 6])  # isotropic: circular orbit of this radius
    full = healthy.full
    k = int(np.argmin(np.abs(full.frequency - settings.end_speed / (2 * math.pi))))
    assert full.forward[k] == pytest.approx(steady, rel=STEADY_1X_RTOL)
    assert full.backward[k] < 0.01 * full.forward[k]  # isotropic supports: no backward 1X
    shown = rv.analysis_data(healthy)  # the full-spectrum view's columns
    x, y = shown["full forward"]["fe_full_frequency"], shown["full forward"]["fe_full_radius"]
    np.testing.assert_allclose(y, 1e3 * full.forward[: y.size], rtol=CONVERSION_RTOL)
    bx = shown["full backward"]["fe_full_frequency"]
    assert np.all(bx <= 0.0) and np.all(x >= 0.0)


def test_spectrogram_and_order_plots_hold_the_analysis(cracked) -> None:  # type: ignore[no-untyped-def]
    an, healthy, _ = cracked
    shown = rv.analysis_data(an, healthy)  # the columns of the spectrogram, order and polar views
    f1 = shown["line 1X"]["fe_sg_frequency"]
    np.testing.assert_allclose(f1, an.spectrogram.speed / (2 * math.pi), rtol=CONVERSION_RTOL)  # f = Ω / 2π
    f2 = shown["line 2X"]["fe_sg_frequency"]
    np.testing.assert_allclose(f2, 2 * f1, rtol=CONVERSION_RTOL)
    cols = analysis.order_columns(an.orders)
    speed, amp = shown["order 2X"]["fe_order_speed"], shown["order 2X"]["fe_order_amplitude"]
    np.testing.assert_allclose(speed, rad_s_to_rpm(an.orders.speed), rtol=CONVERSION_RTOL)
    finite = np.isfinite(amp)
    np.testing.assert_allclose(amp[finite], 1e3 * an.orders.amplitude[finite, cols[2.0]], rtol=CONVERSION_RTOL)
    assert {"order healthy 1X", "order 1X", "order 3X"} <= set(shown)  # amplitude and phase share these sources
    assert shown["order healthy 1X"]["fe_order_phase"].size == healthy.orders.speed.size
    re, im = shown["polar 1X"]["fe_polar_re"], shown["polar 1X"]["fe_polar_im"]
    np.testing.assert_allclose(re + 1j * im, 1e3 * an.orders.phasor[:, cols[1.0]], rtol=CONVERSION_RTOL)
    figure = analysis_plots.waterfall_figure(an)
    assert len(figure["data"]) == 1 + 3 and figure["layout"]["uirevision"]  # the spectra, then 1X, 2X, 3X
    spectra = figure["data"][0]
    gaps = np.flatnonzero(np.isnan(spectra["z"]))
    assert gaps.size == analysis.WATERFALL_SPECTRA and gaps[-1] == spectra["z"].size - 1  # a line per speed,
    lines = np.split(spectra["z"], gaps + 1)[:-1]  # each ended by a gap (NaN)
    band = an.waterfall.frequency <= analysis_plots.top_frequency(an)
    np.testing.assert_allclose(lines[5][:-1], 1e3 * an.waterfall.amplitude[5, band], rtol=CONVERSION_RTOL)
    assert np.array_equal(np.isnan(spectra["x"]), np.isnan(spectra["z"]))  # x, y, z gapped alike
    assert np.array_equal(np.isnan(spectra["y"]), np.isnan(spectra["z"]))
    np.testing.assert_allclose(spectra["y"][: band.sum()], rad_s_to_rpm(an.waterfall.speed[0]), rtol=CONVERSION_RTOL)


@pytest.mark.parametrize("which", list(ORBIT_FILTERS))
def test_orbit_views_carry_keyphasor_marks(cracked, which: str) -> None:  # type: ignore[no-untyped-def]
    an, healthy, _ = cracked
    orbit = an.orbits[which]
    assert orbit.mark_x.size in (analysis.ORBIT_REVOLUTIONS, analysis.ORBIT_REVOLUTIONS + 1)  # once per revolution
    shown = rv.orbit_data(an, which, healthy)  # the orbit view's columns
    x = shown["marks"]["fe_kp_mark_x"]
    np.testing.assert_allclose(x, 1e3 * orbit.mark_x, rtol=CONVERSION_RTOL)
    assert shown["orbit healthy"]["fe_kp_healthy_x"].size == healthy.orbits[which].x.size  # healthy, same filter
    if which == "1X":  # a 1X orbit passes the keyphasor at one point every revolution (measured spread 5 %:
        assert np.ptp(orbit.mark_x) < 0.15 * np.ptp(orbit.x)  # the free vibration the filter lets through)


def test_page_orbit_selector_switches_the_filter() -> None:
    page = FERotorPage()
    page.form.crack_depth = 0.3
    page.settle()
    raw = page.runup_sources["orbit"].data["fe_kp_orbit_x"]  # X of the orbit view, raw (the default)
    page.widgets["orbit_filter"].value = "2X"
    assert page.form.orbit_filter == "2X"
    filtered = page.runup_sources["orbit"].data["fe_kp_orbit_x"]
    assert "(2X)" in page.runup_figures["orbit"].title.text
    assert abs(filtered.mean()) < 0.1 * abs(raw.mean())  # the filter removes the static sag


def test_the_healthy_analysis_is_that_of_the_healthy_run_up_and_is_kept_across_crack_depths(cracked) -> None:  # type: ignore[no-untyped-def]
    _, healthy, settings = cracked
    fresh = analysis.analyse(compute.runup(settings, healthy=True))
    np.testing.assert_array_equal(healthy.orders.amplitude, fresh.orders.amplitude)
    np.testing.assert_array_equal(healthy.spectrogram.magnitude, fresh.spectrogram.magnitude)
    assert (healthy.node, healthy.position) == (fresh.node, fresh.position)
    again, deeper = (runups(FESettings(crack_depth=d, crack_model="mayes"), True) for d in (0.3, 0.4))
    assert deeper.healthy_analysis is again.healthy_analysis  # cached: a crack-depth step does not change it
    moved = runups(FESettings(crack_depth=0.3, crack_model="mayes", output_position=0.25), True)
    assert moved.healthy_analysis is not None and moved.healthy_analysis.node != healthy.node  # read elsewhere


def test_run_up_views_say_which_settings_and_comparison_they_were_made_for() -> None:
    # the run-up export uses the page's kept views only if runups would make the same (else it computes them)
    cracked, healthy = FESettings(crack_depth=0.3, crack_model="mayes"), FESettings()
    compared = runups(cracked, True)
    assert compared.made_for(cracked, True) and not compared.made_for(cracked, False)
    assert not compared.made_for(FESettings(crack_depth=0.4, crack_model="mayes"), True)
    alone = runups(healthy, True)  # an uncracked rotor has no healthy rotor to compare with: either way
    assert alone.healthy is None and alone.made_for(healthy, True) and alone.made_for(healthy, False)
