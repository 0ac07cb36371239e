"""The finite-element rotor page (paper 001): sidebar controls and the Campbell, unbalance, run-up and 3D views.

``FERotorPage`` is a Viewer whose ``__panel__`` is the main area and whose ``sidebar`` holds the controls, so
``app/main.py`` can mount it next to the de Laval page; ``create_fe_app()`` serves it alone. Two copies of the
form exist: the *live* one follows every slider movement and drives the cheap views (Campbell diagram,
unbalance response, ~0.3 s); the *settled* one follows a slider when it is released (``value_throttled``) and
drives the run-up, which is computed off the event loop with a busy indicator, the newest request winning.
"""

from __future__ import annotations

import asyncio
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import holoviews as hv
import numpy as np
import panel as pn
import panel_material_ui as pmui
import param
from panel_material_ui.template.base import Page

from app.fe import analysis_plots, compute, notes, plots
from app.fe.analysis import RunUpAnalysis, analyse
from app.fe.compute import RunUp
from app.fe.forms import PRESETS, FERotorForm, FESettings
from app.forms import field_names
from app.units import m_to_mm, rad_s_to_rpm
from rotorlab.analyses.campbell import CampbellResult

ASSETS = Path(__file__).resolve().parents[2] / "assets"
TITLE = "rotorlab · cracked FE rotor"
_WIDGETS: dict[type[param.Parameter[Any]], type[Any]] = {
    param.Number: pmui.FloatSlider,
    param.Selector: pmui.Select,
    param.Boolean: pmui.Switch,
}


@dataclass(frozen=True, slots=True, kw_only=True)
class RunUpViews:
    """What the run-up views draw: the run-up, the healthy rotor's (or None) and their analyses."""

    run: RunUp
    healthy: RunUp | None
    analysis: RunUpAnalysis
    healthy_analysis: RunUpAnalysis | None
    settings: FESettings
    critical: float | None


def _values(form: FERotorForm) -> dict[str, Any]:
    return {name: getattr(form, name) for name in field_names(form)}


def _finite(run: RunUp) -> RunUp:
    tr = run.result
    if not all(np.isfinite(a).all() for a in (tr.t, tr.speed, tr.angle, tr.x, tr.y)):
        raise ValueError("the run-up produced non-finite values (NaN or inf); nothing was plotted")
    return run


def runups(settings: FESettings, compare: bool) -> RunUpViews:
    """The run-up for ``settings`` and, if ``compare`` and cracked, the healthy rotor's (cached), analysed.

    Raises ValueError when a result holds NaN or inf (the page then shows the message and keeps its views).
    """
    healthy = _finite(compute.runup(settings, healthy=True)) if compare and settings.cracked else None
    run = _finite(compute.runup(settings))
    criticals = plots.forward_criticals(compute.campbell(settings))
    return RunUpViews(
        run=run, healthy=healthy, analysis=analyse(run), healthy_analysis=analyse(healthy) if healthy else None,
        settings=settings, critical=criticals[0].speed if criticals else None,
    )  # fmt: skip


def _criticals_line(cr: CampbellResult) -> str:
    groups = []
    for h in cr.harmonics:
        found = [c for c in cr.critical_speeds if c.harmonic == h]
        if found:
            text = ", ".join(
                f"{rad_s_to_rpm(c.speed):,.0f} ({'F' if c.whirl == 1 else 'B' if c.whirl == -1 else '?'})"
                for c in found
            )
            groups.append(f"{h}X: {text}")
    return "; ".join(groups) or "none in range"


def campbell_readout(cr: CampbellResult, healthy: CampbellResult | None) -> str:
    """Markdown: the critical speeds by harmonic (F forward, B backward) [rpm], unstable ranges, and the
    shift of the first forward 1X critical speed from the healthy rotor's."""
    bands = ", ".join(f"{rad_s_to_rpm(lo):,.0f}–{rad_s_to_rpm(hi):,.0f} rpm" for lo, hi in plots.unstable_ranges(cr))
    line = f"**Critical speeds [rpm]:** {_criticals_line(cr)} · **unstable:** {bands or 'nowhere in range'}"
    if healthy is not None:
        mine, ref = plots.forward_criticals(cr), plots.forward_criticals(healthy)
        if mine and ref:
            shift = rad_s_to_rpm(mine[0].speed - ref[0].speed)
            line += (
                f" · **first forward 1X critical vs healthy:** {rad_s_to_rpm(mine[0].speed):,.1f} vs "
                f"{rad_s_to_rpm(ref[0].speed):,.1f} rpm (shift {shift:+,.1f} rpm, "
                f"{100.0 * shift / rad_s_to_rpm(ref[0].speed):+.2f} %)"
            )
    return line


def runup_readout(run: RunUp, healthy: RunUp | None) -> str:
    """Markdown: the envelope peak at the output node [mm] and its speed [rpm], vs the healthy rotor's."""
    speed, radius = plots.envelope(run)
    k = int(radius.argmax())
    where = f"node {run.result.nodes[run.node]}, z = {run.result.node_positions[run.node]:.3g} m"
    line = (
        f"**Run peak at the output node ({where}):** {m_to_mm(radius[k]):.4g} mm at {rad_s_to_rpm(speed[k]):,.0f} rpm"
    )
    if healthy is not None:
        h_speed, h_radius = plots.envelope(healthy)
        j = int(h_radius.argmax())
        change = 100.0 * (radius[k] - h_radius[j]) / h_radius[j] if h_radius[j] > 0.0 else float("nan")
        line += (
            f" · **healthy:** {m_to_mm(h_radius[j]):.4g} mm at {rad_s_to_rpm(h_speed[j]):,.0f} rpm "
            f"(peak change {change:+.1f} %)"
        )
    if not run.result.success:
        line += f" · **stopped early:** {run.result.message}"
    return line


#: Share of the first 1X critical speed within which a motor-driven rotor counts as "at" the critical [-].
CAPTURE_BAND = 0.05
#: Share of the run time spent in that band above which a rotor that never got through is "captured" [-].
CAPTURE_SHARE = 0.25


def drive_readout(views: RunUpViews) -> str:
    """Markdown: the drive and, for the motor, whether the rotor got through the first 1X critical speed."""
    s, tr = views.settings, views.run.result
    if s.drive == "ramp":
        kind = "run-down" if s.run_down else "run-up"
        return (f"**Drive:** prescribed {kind} {rad_s_to_rpm(s.start_speed):,.0f} → {rad_s_to_rpm(s.end_speed):,.0f} "
                f"rpm at {s.acceleration:g} rad/s², {tr.t[-1]:.2f} s simulated.")  # fmt: skip
    speed = np.asarray(tr.speed, dtype=float)
    line = (f"**Motor drive:** T₀ = {s.motor_torque:g} N m; speed at {tr.t[-1]:.2f} s: "
            f"{rad_s_to_rpm(speed[-1]):,.0f} rpm (top {rad_s_to_rpm(speed.max()):,.0f} rpm)")  # fmt: skip
    if views.critical is None:
        return line + "; no 1X critical speed in range."
    crit = views.critical
    near = float(np.mean(np.abs(speed - crit) < CAPTURE_BAND * crit)) * float(tr.t[-1])
    line += (
        f"; {near:.2f} s within ±{100 * CAPTURE_BAND:.0f} % of the first 1X critical ({rad_s_to_rpm(crit):,.0f} rpm)"
    )
    if speed.max() > (1.0 + CAPTURE_BAND) * crit:
        return line + " · **passed the critical speed**."
    if near > CAPTURE_SHARE * float(tr.t[-1]):
        return line + " · **captured at the critical speed (Sommerfeld effect)**: more torque or less unbalance."
    return line + " · has not reached the critical speed in the run time."


class FERotorPage(pn.viewable.Viewer):
    """The FE rotor page: ``sidebar`` (controls) and ``__panel__`` (the views)."""

    runup = param.Parameter(default=None, doc="RunUpViews of the settled form (run-up, healthy, analyses).")

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        #: Live form: follows every slider movement (Campbell, unbalance response, mode shape).
        self.form = FERotorForm()
        #: Settled form: follows a slider when it is released (the run-up and its analysis).
        self.settled = FERotorForm(**_values(self.form))
        self.widgets: dict[str, Any] = {name: self._widget(name) for name in field_names(self.form)}
        self._generation = 0
        self.runup_alert = pmui.Alert("", alert_type="error", visible=False, sizing_mode="stretch_width",
                                      title="The run-up could not be shown")  # fmt: skip
        self._runup_box = pmui.Column(sizing_mode="stretch_width")
        self._analysis_box = pmui.Column(sizing_mode="stretch_width")
        self.runup = runups(self.settled.current(), self.settled.compare)
        self.settled.param.watch(self._request_runup, ["settings", "compare"])
        self.sidebar = pn.Column(
            pmui.Typography("FE rotor (paper 001)", variant="subtitle2"),
            *[self.widgets[n] for n in ("preset", "log_support_stiffness", "support_anisotropy", "support_damping")],
            pmui.Typography("Crack", variant="subtitle2"),
            *[self.widgets[n] for n in ("crack_depth", "crack_model", "crack_position")],
            pmui.Typography("Run", variant="subtitle2"),
            *[
                self.widgets[n]
                for n in (
                    "drive",
                    "start_speed",
                    "end_speed",
                    "acceleration",
                    "motor_torque",
                    "motor_duration",
                    "unbalance",
                    "unbalance_factor",
                    "gravity",
                    "compare",
                )
            ],
            pmui.Typography("Views", variant="subtitle2"),
            *[self.widgets[n] for n in ("output_position", "orbit_filter")],
            pn.pane.Markdown(self.form.param.settings.rx.pipe(_support_text), sizing_mode="stretch_width"),
            sizing_mode="stretch_width",
        )

    def _widget(self, name: str) -> Any:
        parameter = self.form.param[name]
        widget = _WIDGETS[type(parameter)].from_param(parameter, sizing_mode="stretch_width")
        event = "value_throttled" if "value_throttled" in widget.param else "value"

        def settle(change: param.parameterized.Event) -> None:
            setattr(self.settled, name, change.new)

        widget.param.watch(settle, event)
        return widget

    def settle(self) -> None:
        """Copy the live values into the settled form (e.g. after a programmatic change)."""
        self.settled.param.update(**_values(self.form))

    def _show(self, result: RunUpViews | Exception) -> None:
        if isinstance(result, Exception):
            self.runup_alert.object = f"{result} (the views show the last valid run-up)."
            self.runup_alert.visible = True
            return
        self.runup_alert.visible = False
        self.runup = result

    def _request_runup(self, *_: Any) -> None:
        self._generation += 1
        generation, settings, compare = self._generation, self.settled.current(), self.settled.compare
        doc = pn.state.curdoc
        if doc is None or doc.session_context is None:  # no server session (tests, notebooks): compute here
            self._show(_attempt(settings, compare))
            return
        self._runup_box.loading = self._analysis_box.loading = True

        async def job() -> None:
            result = await asyncio.to_thread(_attempt, settings, compare)
            if generation == self._generation:  # a newer request owns the view
                self._show(result)
                self._runup_box.loading = self._analysis_box.loading = False

        pn.state.execute(job)

    # -- plots for the current values (the bound callables below, also used by tests) -----------------------
    @staticmethod
    def _campbell(settings: FESettings, compare: bool) -> tuple[CampbellResult, CampbellResult | None]:
        healthy = compute.campbell(settings, healthy=True) if compare and settings.cracked else None
        return compute.campbell(settings), healthy

    def campbell_plot(self, settings: FESettings, compare: bool) -> hv.Overlay:
        """Campbell diagram of ``settings`` (healthy overlaid if ``compare``)."""
        return plots.campbell_plot(*self._campbell(settings, compare))

    def campbell_text(self, settings: FESettings, compare: bool) -> str:
        """Critical-speed readout of ``settings``."""
        return campbell_readout(*self._campbell(settings, compare))

    @staticmethod
    def bode(settings: FESettings, which: int) -> hv.Overlay:
        """Bode amplitude (``which`` = 0) or phase (1) of the unbalance response."""
        rotor = compute.build_rotor(settings, healthy=True)
        return plots.bode_plots(compute.unbalance_response(settings), compute.output_node(rotor, settings))[which]

    @staticmethod
    def orbit(views: RunUpViews, which: str) -> hv.Overlay:
        """The run-up orbit at the output node, raw or filtered to ``which``, healthy overlaid."""
        return analysis_plots.keyphasor_orbit_plot(views.analysis, which, views.healthy_analysis)

    def _dmap(self, fn: Any, *refs: Any, stretch: bool = True) -> pn.pane.HoloViews:
        return pn.pane.HoloViews(hv.DynamicMap(pn.bind(fn, *refs)), sizing_mode="stretch_width" if stretch else None)

    def _runup_views(self) -> list[Any]:
        run = self.param.runup
        return [
            self.runup_alert,
            pn.pane.Markdown(run.rx.pipe(lambda v: runup_readout(v.run, v.healthy)), sizing_mode="stretch_width"),
            self._dmap(lambda v: plots.envelope_plot(v.run, v.healthy), run),
            pn.pane.Markdown(run.rx.pipe(drive_readout), sizing_mode="stretch_width"),
            self._dmap(lambda v: plots.speed_plot(v.run, v.healthy, v.critical), run),
            pn.pane.Markdown(notes.DRIVE, sizing_mode="stretch_width"),
            self._dmap(lambda v: plots.waveform_plot(v.run), run),
            pn.pane.Markdown(notes.RUNUP, sizing_mode="stretch_width"),
            pn.pane.Plotly(run.rx.pipe(lambda v: plots.shaft_figure(v.run, v.healthy)), sizing_mode="stretch_width",
                           name="fe_shaft"),
            pn.pane.Markdown(notes.SHAFT, sizing_mode="stretch_width"),
        ]  # fmt: skip

    def _analysis_views(self) -> list[Any]:
        run = self.param.runup
        side = {"sizing_mode": "stretch_width"}
        return [
            self._dmap(lambda v: analysis_plots.spectrogram_plot(v.analysis), run),
            pn.pane.Markdown(notes.SPECTROGRAM, **side),
            self._dmap(lambda v: analysis_plots.order_bode_plots(v.analysis, v.healthy_analysis)[0], run),
            pmui.Row(
                self._dmap(lambda v: analysis_plots.order_bode_plots(v.analysis, v.healthy_analysis)[1], run),
                self._dmap(lambda v: analysis_plots.polar_plot(v.analysis, v.healthy_analysis), run, stretch=False),
                **side,
            ),
            pn.pane.Markdown(notes.ORDERS, **side),
            pn.pane.Plotly(run.rx.pipe(lambda v: analysis_plots.waterfall_figure(v.analysis)), name="fe_waterfall",
                           **side),
            pn.pane.Markdown(notes.WATERFALL, **side),
            pmui.Row(
                self._dmap(lambda v: analysis_plots.full_spectrum_plot(v.analysis, v.healthy_analysis), run),
                self._dmap(self.orbit, run, self.form.param.orbit_filter, stretch=False),
                **side,
            ),
            pmui.Row(pn.pane.Markdown(notes.FULL, **side), pn.pane.Markdown(notes.ORBIT, **side), **side),
        ]  # fmt: skip

    def __panel__(self) -> pn.viewable.Viewable:
        live = (self.form.param.settings, self.form.param.compare)
        campbell = pmui.Column(
            self._dmap(self.campbell_plot, *live),
            pn.pane.Markdown(pn.bind(self.campbell_text, *live), sizing_mode="stretch_width"),
            pn.pane.Markdown(notes.CAMPBELL, sizing_mode="stretch_width"),
            sizing_mode="stretch_width",
        )
        bode = pmui.Column(
            *[self._dmap(self.bode, self.form.param.settings, i) for i in (0, 1)],
            pn.pane.Markdown(notes.BODE, sizing_mode="stretch_width"),
            sizing_mode="stretch_width",
        )
        self._runup_box[:] = self._runup_views()
        self._analysis_box[:] = self._analysis_views()
        return pmui.Column(
            pn.pane.Markdown(notes.INTRO, sizing_mode="stretch_width"),
            pn.pane.Markdown(self.form.param.preset.rx.pipe(lambda p: f"**Preset:** {PRESETS[p]}")),
            _card("Campbell diagram: natural frequencies, critical speeds, stability", campbell),
            _card("Unbalance response (Bode)", bode),
            _card("Run-up through the critical speed", self._runup_box),
            _card("Run-up analysis: spectrogram, order tracking, waterfall, full spectrum, orbit", self._analysis_box),
            sizing_mode="stretch_width",
        )


def _attempt(settings: FESettings, compare: bool) -> RunUpViews | Exception:
    """``runups`` or the error it raised (shown by the page instead of a traceback)."""
    try:
        return runups(settings, compare)
    except (ValueError, ArithmeticError) as exc:
        return exc


def _support_text(settings: FESettings) -> str:
    kyy = settings.support_stiffness * settings.support_anisotropy
    return (f"Supports: kxx = {settings.support_stiffness:.3g} N/m, kyy = {kyy:.3g} N/m, "
            f"c = {settings.support_damping:.3g} N s/m.")  # fmt: skip


def _card(title: str, body: Any) -> pmui.Card:
    return pmui.Card(body, title=title, collapsible=False, sizing_mode="stretch_width", margin=(5, 5))


def create_fe_app() -> Page:
    """A standalone page with only the FE rotor page (for its own tests and ``panel serve app/fe/page.py``)."""
    fe = FERotorPage()
    return Page(
        title=TITLE,
        sidebar=[fe.sidebar],
        main=[fe],
        sidebar_width=330,
        logo=str(ASSETS / "logo.svg"),
        favicon=str(ASSETS / "logo.svg"),
    )


if pn.state.served:
    pn.extension("plotly")
    create_fe_app().servable(title=TITLE)
