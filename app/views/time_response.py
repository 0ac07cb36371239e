"""Damped time response at the operating speed (paper 000, Fig. 7) and its signal analysis.

Orbit with keyphasor marks, raw and filtered to 1X/2X; rotatable x-y-z trajectory; spectrum and spectrogram.
Bound to the *settled* forms (a slider's release); computed off the event loop (the integration, its analysis
and the healthy rotor's, ~50 ms), the newest request winning, with a busy indicator; the results are patched
into the existing figures.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np
import panel as pn
import panel_material_ui as pmui

from app import compute, plots
from app.common import plotly_pane
from app.forms import DeLavalForm, RunForm, RunSettings
from app.units import m_to_mm, rad_s_to_rpm
from app.updates import (
    Deferrable,
    Lane,
    batched,
    busy_capable,
    compute_in_worker,
    deferred_while_hidden,
    in_next_message,
    made,
    set_busy,
)
from app.views.status import StatusArea
from rotorlab.analyses.delaval import DeLavalTimeResult
from rotorlab.models.delaval import DeLavalRotor

ORBIT_EXPLANATION = r"""
**What to look for.** The disc centre in the stationary X-Y plane at constant speed Ω from rest, solving
Mq̈ + (C + ΩG)q̇ + Kq = F(t) exactly (matrix exponential; paper 000 eqs. 4.1-4.4 used Runge-Kutta). X is
vertical, the weight points down. Faint: the start-up transient, which the damping removes; bold: the last two
revolutions. Green and purple: the orbit filtered to 1X and 2X (angle-domain demodulation, x = Re(X_k e^{ikΩt}));
dots: the keyphasor, once per revolution when the crack normal ξ points down (Φ = Ωt = 2πn). **What the crack
changes.** Under its weight alone a healthy shaft just sags to a point (dashed grey); the crack's rotating
stiffness turns the sag into a 2X loop, largest near the sub-critical speed (about 720 rpm at a/D = 0.5).
"""
TRAJECTORY_EXPLANATION = r"""
**What to look for.** The same motion in X-Y-Z, Z along the shaft axis (Figure 7b); drag to rotate (the view
is kept when the data change), colour = time; the camera button saves a PNG. **What the crack changes.** A
healthy shaft does not move axially; the open crack couples bending with extension (the stiffness term k₁₅),
so the lateral orbit drags an axial oscillation with it: the crack's most specific signature.
"""
SPECTRUM_EXPLANATION = r"""
**What to look for.** |X(f)|, |Y(f)|, |Z(f)| of the second half of the record (Hann window, amplitude-correct:
a tone A cos 2πft reads A), with the 1X, 2X, 3X frequencies kΩ/2π dotted. The unbalance gives 1X; the crack
turns the rotating weight into a 2X line, and the axial Z line exists only with a crack (not drawn for a
healthy shaft). The spectrogram shows the whole record: the start-up transient at the bending natural
frequency (~24 Hz) decays as e^{−ζωt}, the order lines (white) stay.
"""


@dataclass(frozen=True, slots=True)
class TimeResults:
    """A time response, its analysis, and the healthy rotor's (None when not compared or uncracked)."""

    response: DeLavalTimeResult
    analysis: compute.TimeAnalysis
    healthy: DeLavalTimeResult | None
    healthy_analysis: compute.TimeAnalysis | None


def time_results(rotor: DeLavalRotor, run: RunSettings) -> TimeResults:
    """The response and analysis of ``rotor`` and, if ``run.compare`` and cracked, of the healthy rotor (cached)."""
    compare = run.compare and rotor.crack_depth > 0.0
    healthy = compute.healthy(rotor)
    return TimeResults(
        compute.time_response(rotor, run),
        compute.time_analysis(rotor, run),
        compute.time_response(healthy, run) if compare else None,
        compute.time_analysis(healthy, run) if compare else None,
    )


def _order_amplitude(analysis: compute.TimeAnalysis, order: float, axis: int = 0) -> float:
    spec = analysis.spectra[axis]
    k = int(np.argmin(np.abs(spec.frequency - order * analysis.rotation)))
    return float(spec.amplitude[max(k - 1, 0) : k + 2].max())


def time_readout(res: TimeResults) -> str:
    """Markdown: the speed, peak lateral and axial motion, 1X and 2X of X, and the differences vs healthy."""
    tr, an = res.response, res.analysis
    lateral = m_to_mm(float(np.max(np.hypot(tr.x, tr.y))))
    axial = m_to_mm(float(np.max(np.abs(np.asarray(tr.z)[plots.steady_mask(tr)]))))
    one, two = m_to_mm(_order_amplitude(an, 1.0)), m_to_mm(_order_amplitude(an, 2.0))
    line = (
        f"**At {rad_s_to_rpm(tr.speed):,.0f} rpm:** largest lateral displacement {lateral:.3g} mm · "
        f"steady axial amplitude {axial:.3g} mm · X spectrum 1X {one:.3g} mm, 2X {two:.3g} mm."
    )
    if res.healthy is not None and res.healthy_analysis is not None:
        h_two = m_to_mm(_order_amplitude(res.healthy_analysis, 2.0))
        h_axial = m_to_mm(float(np.max(np.abs(np.asarray(res.healthy.z)))))
        growth = f"{two / h_two:.3g}×" if h_two > 1e-12 else "from nothing"
        line += f" **vs healthy:** 2X {two:.3g} vs {h_two:.2g} mm ({growth}); axial {axial:.3g} vs {h_axial:.2g} mm."
    if tr.unstable:
        line += " **Unstable at this speed:** the free vibration grows without bound."
    return line


class TimeResponseView(pn.viewable.Viewer, Deferrable):
    """Orbit, 3D trajectory, spectrum and spectrogram; bound to the *settled* forms, computed off the loop."""

    def __init__(self, *, rotor: DeLavalForm, run: RunForm, status: StatusArea | None = None, **params: Any) -> None:
        super().__init__(**params)
        self.rotor, self.run = rotor, run
        self.status = status or StatusArea()
        self._generation = 0
        self._lane = Lane()  # one time response computing at a time, the newest request next
        res = self.results()
        #: The newest results and whether their rotor is cracked: the figures are made from them when first
        #: needed (app.updates.made).
        self._latest = (res, self.rotor.crack_depth > 0.0)
        self.trajectory = plotly_pane(plots.trajectory_figure(res.response), sizing_mode="stretch_width",
                                      name="trajectory")  # fmt: skip
        self.text = pn.pane.Markdown(time_readout(res), sizing_mode="stretch_width")
        self.box = busy_capable(pn.Column(sizing_mode="stretch_width"))
        rotor.param.watch(self.request, "rotor")
        run.param.watch(self.request, "settings")

    @functools.cached_property
    def _plots(self) -> dict[str, Any]:
        res, cracked = self._latest
        orbit = plots.orbit_data(res.response, res.analysis, res.healthy)
        out: dict[str, Any] = {"orbit_sources": plots.sources(orbit)}
        out["orbit"] = plots.orbit_figure(out["orbit_sources"])
        plots.set_orbit_ranges(out["orbit"], orbit)
        spectrum = plots.spectrum_data(res.analysis, res.healthy_analysis, cracked=cracked)
        out["spectrum_sources"] = plots.sources(spectrum)
        out["spectrum"] = plots.spectrum_figure(out["spectrum_sources"])
        out["spectrogram_sources"] = plots.sources(plots.spectrogram_data(res.analysis))
        out["spectrogram"] = plots.spectrogram_figure(out["spectrogram_sources"])
        return out

    @property
    def orbit_sources(self) -> dict[str, Any]:
        """The orbit's data sources (raw steady orbit, filtered orbits, keyphasor marks, healthy rotor)."""
        return self._plots["orbit_sources"]  # type: ignore[no-any-return]

    @property
    def orbit(self) -> Any:
        """The orbit figure (x-y at the disc)."""
        return self._plots["orbit"]

    @property
    def spectrum_sources(self) -> dict[str, Any]:
        """The spectrum's data sources (x, y, z, healthy rotor, order marks)."""
        return self._plots["spectrum_sources"]  # type: ignore[no-any-return]

    @property
    def spectrum(self) -> Any:
        """The spectrum figure."""
        return self._plots["spectrum"]

    @property
    def spectrogram_sources(self) -> dict[str, Any]:
        """The spectrogram's data sources."""
        return self._plots["spectrogram_sources"]  # type: ignore[no-any-return]

    @property
    def spectrogram(self) -> Any:
        """The spectrogram figure."""
        return self._plots["spectrogram"]

    def results(self) -> TimeResults:
        """The time results for the forms' current values."""
        return time_results(self.rotor.to_params(), self.run.current_settings())

    @deferred_while_hidden
    def request(self, *_: Any) -> None:
        """Recompute off the event loop (in-line without a server session); the newest request wins."""
        self._generation += 1
        generation, rotor, run = self._generation, self.rotor.to_params(), self.run.current_settings()
        doc = pn.state.curdoc
        if doc is None or doc.session_context is None:
            self._compute_and_show(rotor, run)
            return
        set_busy(self.box, True)
        cracked = rotor.crack_depth > 0.0
        compute_in_worker(doc, time_results, (rotor, run), lambda res: self._show(res, cracked),
                          lambda: generation == self._generation, self._lane)  # fmt: skip

    def catch_up(self) -> None:
        self.request()  # in the worker: the card is drawn at once, busy until the result arrives

    def _compute_and_show(self, rotor: DeLavalRotor, run: RunSettings) -> None:
        try:
            res: TimeResults | Exception = time_results(rotor, run)
        except Exception as exc:
            res = exc
        self._show(res, rotor.crack_depth > 0.0)

    @batched
    def _show(self, res: TimeResults | Exception, cracked: bool) -> None:
        set_busy(self.box, False)
        if isinstance(res, Exception):
            self.status.report("Time response", f"not computed: {res}")
            return
        tr = res.response
        if not plots.finite(tr.x, tr.y, tr.z):
            self.status.report("Time response", "the response is not finite (unstable and overflowing): not plotted")
            return
        self.status.clear("Time response")
        self._latest = (res, cracked)
        if made(self, "_plots"):
            orbit = plots.orbit_data(tr, res.analysis, res.healthy)
            plots.update(self.orbit_sources, orbit)
            plots.set_orbit_ranges(self.orbit, orbit)
            spectrum = plots.spectrum_data(res.analysis, res.healthy_analysis, cracked=cracked)
            plots.update(self.spectrum_sources, spectrum)
            plots.update(self.spectrogram_sources, plots.spectrogram_data(res.analysis))
        in_next_message(setattr, self.trajectory, "object", plots.trajectory_figure(tr))  # the 2D views first
        self.text.object = time_readout(res)

    def __panel__(self) -> pn.viewable.Viewable:
        md = {"sizing_mode": "stretch_width"}
        self.box[:] = [
            self.text,
            pmui.Row(
                pmui.Column(pn.pane.Bokeh(self.orbit, name="orbit"), pn.pane.Markdown(ORBIT_EXPLANATION, **md),
                            width=plots.ORBIT_SIZE + 60),
                pmui.Column(self.trajectory, pn.pane.Markdown(TRAJECTORY_EXPLANATION, **md), **md),
                **md,
            ),
            pmui.Row(pn.pane.Bokeh(self.spectrum, **md), pn.pane.Bokeh(self.spectrogram, **md), **md),
            pn.pane.Markdown(SPECTRUM_EXPLANATION, **md),
        ]  # fmt: skip
        return self.box
