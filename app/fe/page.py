"""The finite-element rotor page (paper 001): sidebar controls and the Campbell, unbalance, run-up and 3D views.

``FERotorPage`` is a Viewer whose ``__panel__`` is the main area and whose ``sidebar`` holds the controls, so
``app/main.py`` can mount it next to the de Laval page; ``create_fe_app()`` serves it alone. Two copies of the
form exist: the *live* one follows every slider movement and drives the cheap views (Campbell diagram,
unbalance response, ~0.3 s); the *settled* one follows a slider when it is released (``value_throttled``) and
drives the run-up, which is computed off the event loop with a busy indicator, the newest request winning.
"""

from __future__ import annotations

import asyncio
from pathlib import Path
from typing import Any

import holoviews as hv
import panel as pn
import panel_material_ui as pmui
import param
from panel_material_ui.template.base import Page

from app.fe import compute, plots
from app.fe.compute import RunUp
from app.fe.forms import PRESETS, FERotorForm, FESettings
from app.forms import field_names
from app.units import m_to_mm, rad_s_to_rpm
from rotorlab.analyses.campbell import CampbellResult

ASSETS = Path(__file__).resolve().parents[2] / "assets"
TITLE = "rotorlab · cracked FE rotor"
INTRO = (
    "A finite-element rotor on flexible, damped supports after Mehralian, Firouz-Abadi & Yousefi (paper 001): "
    "by default the aluminium shaft of their Table 1 (L = 1.2 m, D = 50 mm, 12 Euler-Bernoulli elements, "
    "supports k = 1e5 N/m, c = 20 N s/m, 3 g unbalance at 25 mm at mid-span). Set a crack depth a/D > 0 to "
    "crack it. The Campbell diagram and the unbalance response follow the sliders at once; the run-up is "
    "recomputed when a slider is released."
)
CAMPBELL_NOTE = r"""
**What to look for.** Each curve is a damped natural frequency f = Im(λ)/2π of the rotor at spin speed Ω,
from the quadratic eigenproblem (λ²M + λ(C + ΩG) + K)φ = 0 (paper 001, eq. 20). The gyroscopic matrix G
splits each pair into a forward whirl (rising, solid) and a backward whirl (falling, dashed). Where a branch
crosses a line f = hΩ/60 (1X, 2X, 3X) the rotor has a critical speed (diamonds): 1X by unbalance, 2X and 3X
by the breathing crack and gravity. Stiffer supports raise the low, support-dominated modes. A crack lowers
the bending frequencies (here frozen open at shaft angle 0) and, with the healthy rotor overlaid (faint),
the shift of the first critical speed is its signature; red bands would mark speeds with an unstable mode.
"""
BODE_NOTE = r"""
**What to look for.** The steady response X(t) = Re(x e^{iΩt}) to the unbalance force mεΩ² at the unbalance
(or disc) node of the uncracked rotor: the amplitude peaks at the 1X critical speeds of the Campbell diagram
and the phase of X lags by 90° there and by ~180° above. Support damping c lowers and widens the peak; with
c = 0 the peak is unbounded. A linear harmonic solution has no breathing crack, so the crack's effect shows
in the run-up below.
"""
RUNUP_NOTE = r"""
**What to look for.** The rotor accelerates from rest at α to the end speed (Ω = αt) with gravity and its
crack breathing (HHT-α time integration on 12 modes plus static corrections). The envelope is the orbit
radius at mid-span per revolution: it peaks just **after** the 1X critical speed, later and lower the faster
the run-up (the rotor has no time to build the steady resonance). A crack adds 2X and 3X peaks at 1/2 and
1/3 of the critical speed (sub-critical resonances) and lowers the main one; the dashed curve is the healthy
rotor. The waveform shows the beating after the passage; the orbit shows the last revolutions at the held end
speed, where the free vibration left by the passage still beats with the 1X orbit while the support damping
removes it (an inner loop would be the crack's 2X).
"""
SHAFT_NOTE = r"""
**What to look for.** The whole shaft at the instant of the largest mid-span deflection, X (vertical,
gravity down) and Y along the axis z, nodes marked; drag to rotate, the view is kept when the data change.
On soft supports the first critical speed is a near-rigid bounce of the shaft on its supports, so the shape
is almost straight; stiff supports leave the bending shape.
"""
_WIDGETS: dict[type[param.Parameter[Any]], type[Any]] = {
    param.Number: pmui.FloatSlider,
    param.Selector: pmui.Select,
    param.Boolean: pmui.Switch,
}
RunUps = tuple[RunUp, RunUp | None]


def _values(form: FERotorForm) -> dict[str, Any]:
    return {name: getattr(form, name) for name in field_names(form)}


def runups(settings: FESettings, compare: bool) -> RunUps:
    """The run-up for ``settings`` and, if ``compare`` and cracked, the healthy rotor's (cached)."""
    healthy = compute.runup(settings, healthy=True) if compare and settings.cracked else None
    return compute.runup(settings), healthy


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
    """Markdown: the envelope peak at mid-span [mm] and its speed [rpm], vs the healthy rotor's."""
    speed, radius = plots.envelope(run)
    k = int(radius.argmax())
    line = f"**Run-up peak at mid-span:** {m_to_mm(radius[k]):.4g} mm at {rad_s_to_rpm(speed[k]):,.0f} rpm"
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


class FERotorPage(pn.viewable.Viewer):
    """The FE rotor page: ``sidebar`` (controls) and ``__panel__`` (the views)."""

    runup = param.Parameter(default=None, doc="(run-up, healthy run-up or None) for the settled form.")

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        #: Live form: follows every slider movement (Campbell, unbalance response).
        self.form = FERotorForm()
        #: Settled form: follows a slider when it is released (the run-up).
        self.settled = FERotorForm(**_values(self.form))
        self.widgets: dict[str, Any] = {name: self._widget(name) for name in field_names(self.form)}
        self._generation = 0
        self._runup_box = pmui.Column(sizing_mode="stretch_width")
        self.runup = runups(self.settled.current(), self.settled.compare)
        self.settled.param.watch(self._request_runup, ["settings", "compare"])
        self.sidebar = pn.Column(
            pmui.Typography("FE rotor (paper 001)", variant="subtitle2"),
            *[self.widgets[n] for n in ("preset", "log_support_stiffness", "support_damping")],
            pmui.Typography("Crack", variant="subtitle2"),
            *[self.widgets[n] for n in ("crack_depth", "crack_model", "crack_position")],
            pmui.Typography("Run-up", variant="subtitle2"),
            *[self.widgets[n] for n in ("end_speed", "acceleration", "unbalance", "compare")],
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

    def _request_runup(self, *_: Any) -> None:
        self._generation += 1
        generation, settings, compare = self._generation, self.settled.current(), self.settled.compare
        doc = pn.state.curdoc
        if doc is None or doc.session_context is None:  # no server session (tests, notebooks): compute here
            self.runup = runups(settings, compare)
            return
        self._runup_box.loading = True

        async def job() -> None:
            result = await asyncio.to_thread(runups, settings, compare)
            if generation == self._generation:  # a newer request owns the view
                self.runup = result
                self._runup_box.loading = False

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
        return plots.bode_plots(compute.unbalance_response(settings), compute.output_node(rotor))[which]

    def __panel__(self) -> pn.viewable.Viewable:
        live = (self.form.param.settings, self.form.param.compare)
        run = self.param.runup
        campbell = pmui.Column(
            pn.pane.HoloViews(hv.DynamicMap(pn.bind(self.campbell_plot, *live)), sizing_mode="stretch_width"),
            pn.pane.Markdown(pn.bind(self.campbell_text, *live), sizing_mode="stretch_width"),
            pn.pane.Markdown(CAMPBELL_NOTE, sizing_mode="stretch_width"),
            sizing_mode="stretch_width",
        )
        bode = pmui.Column(
            *[
                pn.pane.HoloViews(hv.DynamicMap(pn.bind(self.bode, self.form.param.settings, i)),
                                  sizing_mode="stretch_width")
                for i in (0, 1)
            ],
            pn.pane.Markdown(BODE_NOTE, sizing_mode="stretch_width"),
            sizing_mode="stretch_width",
        )  # fmt: skip
        self._runup_box[:] = [
            pn.pane.Markdown(run.rx.pipe(lambda r: runup_readout(*r)), sizing_mode="stretch_width"),
            pn.pane.HoloViews(hv.DynamicMap(pn.bind(lambda r: plots.envelope_plot(*r), run)),
                              sizing_mode="stretch_width"),
            pmui.Row(
                pn.pane.HoloViews(hv.DynamicMap(pn.bind(lambda r: plots.waveform_plot(r[0]), run)),
                                  sizing_mode="stretch_width"),
                pn.pane.HoloViews(hv.DynamicMap(pn.bind(lambda r: plots.orbit_plot(r[0]), run))),
                sizing_mode="stretch_width",
            ),
            pn.pane.Markdown(RUNUP_NOTE, sizing_mode="stretch_width"),
            pn.pane.Plotly(pn.bind(_shaft, run), sizing_mode="stretch_width",
                           name="fe_shaft"),
            pn.pane.Markdown(SHAFT_NOTE, sizing_mode="stretch_width"),
        ]  # fmt: skip
        return pmui.Column(
            pn.pane.Markdown(INTRO, sizing_mode="stretch_width"),
            pn.pane.Markdown(self.form.param.preset.rx.pipe(lambda p: f"**Preset:** {PRESETS[p]}")),
            _card("Campbell diagram: natural frequencies, critical speeds, stability", campbell),
            _card("Unbalance response (Bode)", bode),
            _card("Run-up through the critical speed", self._runup_box),
            sizing_mode="stretch_width",
        )


def _shaft(runs: RunUps) -> dict[str, Any]:
    return plots.shaft_figure(*runs)


def _support_text(settings: FESettings) -> str:
    return f"Supports: k = {settings.support_stiffness:.3g} N/m, c = {settings.support_damping:.3g} N s/m."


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
