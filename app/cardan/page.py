"""The Cardan-in-fluid and signal-analysis page (paper 002): :class:`CardanPage` and a standalone app.

The live views (waveforms, spectrum, spectrogram, orbit, full spectrum, readouts) follow the
sliders: every change of the live form starts a computation in a worker thread (three
cached simulations of milliseconds and their analyses; the server's shared pool and wall-time budget of
:mod:`app.limits`), and only the newest request may replace the views (a
generation counter). The synchrosqueezing and the 3D trajectory (plotly's 3D redraw is the slowest thing
in the browser) follow the *settled* form, which copies a slider's value only on
release (``value_throttled``), also in a worker thread, under a busy indicator. The plot data are computed in
the same threads; on the event loop an update only replaces the data of the Bokeh figures' sources, so the
browser patches the existing figures.
"""

from __future__ import annotations

import asyncio
import dataclasses
import functools
import warnings
from collections.abc import Callable, Iterator, Mapping
from typing import Any

import numpy as np
import panel as pn
import panel_material_ui as pmui
import param
from panel_material_ui.template.base import Page

from app.cardan import compute, plots
from app.cardan.forms import (
    FORM_FIELDS,
    SIGNALS,
    CardanForm,
    CardanSettings,
    FigurePreset,
    form_values,
    load_figure_presets,
)
from app.common import (
    Gate,
    clone_parameter,
    control,
    download_buttons,
    link_url,
    mirror,
    plotly_pane,
    sections,
    shown_or_requested,
)
from app.limits import BudgetExceeded, apply_to_session, run_within_budget, session_alive
from app.units import m_to_mm, rad_s_to_rpm
from app.updates import Burst, Lane, batched, busy_capable, in_next_message, set_busy
from rotorlab.analyses.cardan import CardanResult
from rotorlab.elements.fluid import LAMINAR_REYNOLDS_LIMIT

TITLE = "rotorlab · Cardan twin-rotor in fluid"
INTRO = (
    "Two de Laval shafts joined by a Hooke's joint, driven by a motor with an oscillating torque; the drive "
    "shaft runs in a viscous fluid and may carry a breathing crack (paper 002 of this project; parameters of "
    "`assets/presets/paper002_cardan.toml`; the paper's Tables 1-2 are lost, so every number not printed in "
    "its text is chosen and explained there). Pick a figure preset to reproduce a figure of the paper. The "
    "views follow the sliders live; the synchrosqueezed view follows when a slider is released. Plots save as "
    "PNG with the toolbar's save tool (the 3D view: the camera button of its bar)."
)

WAVEFORM_NOTE = """
**What to look for.** The drive disc whirls at 1X (the shaft frequency) about its static sag under gravity;
the torsional deflections sit at the static wind-up under the 100 N m load. The Hooke's joint's non-uniform
output speed, ``tan Θ = tan θ₁ / cos β``, winds the shafts at 2X, and the 5 Hz torque oscillation adds a slow
beat. A crack adds 2X and 3X to the lateral motion.
"""
SPECTRUM_NOTE = """
**What to look for.** Amplitudes (peak, flat-top window, steady second half of the record) in the signal's
unit; the dotted lines mark 1X, 2X, 3X. More viscous fluid damps the drive disc, lowering 1X (most near the
critical speed, about 1280 rpm). A breathing crack makes the shaft stiffness vary with the angle, which puts
energy into 2X and 3X: compare with the dashed healthy rotor. With misalignment the joint's own 2X can hide
the crack's 2X (they add with a phase), so 3X is then the clearer sign.
"""
SPECTROGRAM_NOTE = """
**What to look for.** How the spectrum changes in time (|STFT|, 0.256 s windows, dB re the largest cell);
the dashed order lines are k·ω₁/2π from the simulated drive-disc speed ω₁. Bright bands that follow an
order line are synchronous vibration; the torque oscillation modulates them at 5 Hz.
"""
SQUEEZE_NOTE = """
**What to look for.** The synchrosqueezed wavelet transform sharpens each component to its instantaneous
frequency (IF); the cyan line is the strongest ridge (on the transform's 2.2 % frequency grid). The white
line is the IF of the signal band-passed to 0.5X-3.5X, f(t) = (1/2π) d arg z/dt (z the analytic signal): the
crack's 2X and 3X beat against 1X and make it oscillate within each revolution, by about f·2A₂/A₁. Paper 002's
crack index is its mean range over the revolutions, R = (1/n) Σⱼ (IF_max,j − IF_min,j). With the joint
aligned R grows with the crack depth; with misalignment the joint's own 2X dominates it. Computed when a
slider is released.
"""
FULL_NOTE = """
**What to look for.** The FFT of x + iy splits the orbit into circles whirling forward (+f, with the shaft)
and backward (−f). Unbalance whirls forward at +1X; the joint's secondary moments and the crack add ±2X; an
elliptical orbit (anisotropic stiffness of an open crack) has a backward −1X part.
"""
TRAJECTORY_NOTE = """
**What to look for.** The drive-disc centre (X, Y) drawn along time t over the analysed half: a helix at 1X
whose radius breathes with the torque oscillation; 2X from the crack or the joint adds a second twist per
turn. Drag to rotate; the camera button saves a PNG. Redrawn when a slider is released.
"""
ORBIT_NOTE = """
**What to look for.** The path of the drive-disc centre (X vertical, gravity down, equal scales). Healthy
and aligned, it is a circle at 1X around the static sag, x = m e Ω²/(k − (m + mₐ)Ω² + i(c + c_f)Ω); 2X from a
crack or the joint adds an inner loop or flattens it. The red dots are the keyphasor marks (θ₁ = 0 once per
revolution): at steady 1X they sit on one spot; a spread of marks shows non-synchronous motion. The fluid's
added mass and damping shrink and shift the orbit.
"""

#: Height kept for the synchrosqueezed view while it is computed [px] (its readout and plot).
SQUEEZE_MIN_HEIGHT = plots.PLOT_HEIGHT + 120


def reynolds_readout(result: CardanResult) -> tuple[str, str]:
    """Markdown line on the fluid's Reynolds number and the alert severity ("success", "warning", "info")."""
    if not np.isfinite(result.reynolds):
        return "**No fluid** around the drive shaft (in air): no added mass, no fluid damping.", "info"
    flag = "laminar" if result.laminar else "**turbulent**"
    text = (
        f"**Reynolds number Re = {result.reynolds:,.0f}**: {flag} (limit {LAMINAR_REYNOLDS_LIMIT:,.0f}). "
        f"Added mass {result.added_mass:.3g} kg, fluid damping {result.fluid_damping:.3g} N s/m at the drive disc."
    )
    if not result.laminar:
        text += " The fluid model assumes laminar flow: its added mass and damping are not valid here."
        return text, "warning"
    return text, "success"


def status_readout(views: compute.LiveViews) -> tuple[str, str]:
    """Markdown line on the simulation's status and the alert severity ("success", "warning", "error")."""
    result = views.result
    if not views.finite:
        return (f"**Not plotted:** the simulation gave non-finite values ({result.message}); the views keep the "
                "last valid result.", "error")  # fmt: skip
    if not result.success:
        return f"**Simulation stopped early:** {result.message}. The views show the part computed.", "warning"
    return (f"Simulated {result.t[-1]:.2f} s in {1e3 * result.wall_time:.1f} ms ({result.n_steps} RK4 steps of "
            f"{1e3 * compute.TIME_STEP:g} ms).", "success")  # fmt: skip


def compare_readout(cracked: compute.SignalAnalysis, healthy: compute.SignalAnalysis, crack: bool) -> str:
    """Markdown line: 1X/2X/3X amplitudes of this rotor, and the 2X/3X growth against the healthy rotor."""
    convert, label = plots.to_display(cracked.signal), SIGNALS[cracked.signal]
    unit = label.rsplit("[", 1)[-1].rstrip("]")
    amps = convert(cracked.order_amplitudes)
    line = ", ".join(f"{k}X {a:.3g}" for k, a in zip(compute.ORDERS, amps, strict=True))
    text = f"**{label.split(' [')[0]}** at {cracked.shaft_frequency:.2f} Hz shaft frequency: {line} {unit}."
    if not crack:
        return text + " Switch the crack on to compare with this healthy rotor."
    ratios = []
    for i in (1, 2):
        ref = healthy.order_amplitudes[i]
        ratios.append(f"{i + 1}X ×{cracked.order_amplitudes[i] / ref:.3g}" if ref > 0 else f"{i + 1}X new")
    return text + " **Against the healthy rotor:** " + ", ".join(ratios) + "."


def index_readout(views: compute.LiveViews) -> str:
    """Markdown line: the IF-oscillation index of this rotor, of the healthy one, and 1X with / without fluid."""
    this, healthy = views.analysis.if_index, views.healthy.if_index
    parts = []
    if this is not None:
        text = f"**IF-oscillation index R = {this.mean_range:.3g} Hz** over {this.oscillation.n_cycles} revolutions"
        if views.settings.crack and healthy is not None:
            change = this.mean_range - healthy.mean_range
            text += f" (healthy rotor {healthy.mean_range:.3g} Hz, difference {change:+.3g} Hz)"
        parts.append(text + ".")
    other = views.other_fluid.order_amplitudes[0]
    if other > 0:
        here = "in fluid" if views.settings.fluid else "in air"
        there = "in air" if views.settings.fluid else "in fluid"
        parts.append(f"1X {here} is ×{views.analysis.order_amplitudes[0] / other:.3g} of 1X {there}.")
    return " ".join(parts)


def squeeze_readout(sq: compute.SqueezeAnalysis) -> str:
    """Markdown line with the IF-oscillation index of paper 002 (band-passed IF) and the ridge's own range."""
    osc = sq.oscillation
    mean = float(np.mean(sq.ridge.frequency))
    row = int(np.clip(np.searchsorted(sq.frequency, mean), 1, sq.frequency.size - 1))
    grid = float(sq.frequency[row] - sq.frequency[row - 1])
    index = f"**R = {sq.if_index.mean_range:.3g} Hz** (band-passed IF). " if sq.if_index is not None else ""
    return (
        f"{index}The ridge (mean {mean:.2f} Hz) moves on the transform's frequency grid, {grid:.2g} Hz apart "
        f"there; its own per-revolution range, {osc.mean_range:.3g} Hz, cannot resolve a smaller oscillation."
    )


#: Quiet time that ends a burst of settled requests [s]. A burst of key presses sets the settled form at every
#: press. A request that follows the last one by at least this much starts the settled views
#: (synchrosqueezing, 3D) at once: a single press or a released drag. A request within a burst waits this long
#: and is computed only if no newer one came meanwhile: a burst computes its first value and its last, and the
#: live views have the machine to themselves in between. (Waiting before every request cost each single press
#: these 0.3 s: the transient views' update took a median 462 ms, `benchmarks/bench_app_latency.py`.)
SETTLED_DELAY = 0.3
#: URL query prefix of this page's fields: several pages share one document (``crack``, ``speed`` elsewhere).
URL_PREFIX = "cd_"
NO_PRESET = ""


#: The data sources of each view card, by the start of their names (plots.live_data / plots.squeeze_data).
CARD_SOURCES: dict[str, tuple[str, ...]] = {
    "spectrum": ("spec_",),
    "waveforms": ("wave_", "tors_"),
    "time-frequency": ("stft_", "ssq_"),
    "orbit": ("orbit_",),
    "full": ("full_",),
}


def _stack(*objects: Any) -> pmui.Column:
    return pmui.Column(*objects, sizing_mode="stretch_width")


#: The form's fields under prefixed names, so the URL reads ``?cd_speed=1200`` (validated by the same bounds).
CardanURLState = type(
    "CardanURLState",
    (param.Parameterized,),
    {URL_PREFIX + n: clone_parameter(CardanForm.param[n]) for n in FORM_FIELDS},
)


def _mirror(form: CardanForm, *followers: CardanForm) -> param.Parameterized:
    """A CardanURLState kept equal to ``form`` both ways, its link values also set in ``followers``
    (:func:`app.common.mirror`)."""
    return mirror(CardanURLState, URL_PREFIX, FORM_FIELDS, form, *followers)


class CardanPage(pn.viewable.Viewer):
    """The Cardan page: ``.sidebar`` holds the controls, ``__panel__`` the views."""

    views = param.Parameter(default=None, doc="compute.LiveViews of the newest live settings.")
    squeezed = param.Parameter(default=None, doc="compute.SqueezeAnalysis of the newest settled settings.")
    problem = param.String(default="", doc="Why the newest live result is not plotted ('' when it is).")

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        #: Live form: follows every slider movement (simulation, spectra, orbit).
        self.form = CardanForm()
        #: Settled form: follows a slider when it is released (synchrosqueezing).
        self.settled = CardanForm()
        self.presets: dict[str, FigurePreset] = load_figure_presets()
        self.widgets = {
            name: control(self.form, name, self.settled, pmui.DiscreteSlider if name == "viscosity" else None)
            for name in FORM_FIELDS
        }
        self.preset = pmui.Select(
            label="paper 002 figure",
            options={"(none: set by the controls)": NO_PRESET, **{p.title: k for k, p in self.presets.items()}},
            value=NO_PRESET,
            sizing_mode="stretch_width",
            description="Set every control to reproduce a figure of paper 002 (its caption appears above the views).",
        )
        self.preset.param.watch(self._apply_preset, "value")
        self.caption = pn.pane.Markdown("", sizing_mode="stretch_width")
        self._generation = {"live": 0, "squeeze": 0}
        self._settled_burst = Burst(SETTLED_DELAY)  # tells a single press from a burst of them
        self._lanes = {"live": Lane(), "squeeze": Lane()}  # a view's jobs one at a time, the newest next
        # hidden by its style, not by `visible`: toggling `visible` makes the browser lay out the whole page
        self.busy = pmui.LinearProgress(variant="indeterminate", sizing_mode="stretch_width",
                                        styles={"visibility": "hidden"})  # fmt: skip
        #: The view cards' bodies (set in __panel__): each card's drawing waits while it is closed or off the screen.
        self.gates = {card: Gate() for card in CARD_SOURCES}
        first = _live_job(self.form.settings)
        squeezed = _squeeze_job(self.settled.settings)
        self.trajectory = plotly_pane(squeezed[3], sizing_mode="stretch_width")
        #: The figures' data sources, by name (plots.live_data / plots.squeeze_data); updates replace their data.
        self.sources = plots.empty_sources({**first[1], **squeezed[1]})
        self._orbit_frame: Any = None  # the orbit's axis ranges, set on its figure once it is made
        self.figures = _Figures(self.sources, self._finish_figure)
        self._deliver("live", first)
        self._deliver("squeeze", squeezed)
        self.form.param.watch(self._request_live, "settings")
        self.settled.param.watch(self._request_squeeze, "settings")
        self._squeeze_box = busy_capable(pn.Column(sizing_mode="stretch_width", min_height=SQUEEZE_MIN_HEIGHT))
        self.url_state = _mirror(self.settled, self.form)
        self.url_alert = link_url(self.url_state, [URL_PREFIX + n for n in FORM_FIELDS])
        self.settle()
        with warnings.catch_warnings():  # app.common passes variant= to pmui.FileDownload (reported to the lead)
            warnings.filterwarnings("ignore", "Both 'variant' and 'button_style'", PendingDeprecationWarning)
            self.downloads = download_buttons("cardan", self.tables, self.parameters)
        self.sidebar = pmui.Column(*self._sidebar_items(), sizing_mode="stretch_width")

    def _sidebar_items(self) -> list[Any]:
        w = self.widgets
        head = {"fluid": "Fluid", "crack": "Crack", "misalignment": "Drive line", "signal": "Analysis"}
        items: list[Any] = [pmui.Typography("Figures of paper 002", variant="subtitle2"), self.preset]
        for name in FORM_FIELDS:
            if name in head:
                items.append(pmui.Typography(head[name], variant="subtitle2"))
            items.append(w[name])
        items += [pmui.Typography("Export", variant="subtitle2"), self.downloads]
        return items

    def settle(self) -> None:
        """Copy the live values into the settled form (e.g. after a programmatic change)."""
        self.settled.param.update(**form_values(self.form))

    def _apply_preset(self, event: param.parameterized.Event) -> None:
        preset = self.presets.get(event.new)
        if preset is None:
            self.caption.object = ""
            return
        self.form.param.update(**preset.values)
        self.settle()
        self.caption.object = f"**{preset.title}.** {preset.caption}"

    # -- computations off the event loop, newest request wins -----------------------------------------------
    def _deliver(self, which: str, payload: tuple[Any, ...]) -> None:
        result, data, labels = payload[:3]
        if which == "live" and not result.finite:  # never plot non-finite values: keep the last views, say why
            self.problem = status_readout(result)[0]
            return
        for card, prefixes in CARD_SOURCES.items():
            columns = {name: value for name, value in data.items() if name.startswith(prefixes)}
            if columns:
                self.gates[card].draw(which, functools.partial(self._draw_sources, columns))
        if which == "squeeze":
            self.gates["full"].draw(
                "trajectory", functools.partial(in_next_message, setattr, self.trajectory, "object", payload[3])
            )  # after the 2D views
            self.squeezed = result
            return
        self.gates["spectrum"].draw("labels", functools.partial(self._draw_labels, labels))
        self.gates["orbit"].draw("frame", functools.partial(self._draw_orbit_frame, data["orbit_frame"]))
        self.problem = ""
        self.views = result

    def _draw_orbit_frame(self, frame: Any) -> None:
        self._orbit_frame = frame
        if "orbit" in self.figures.made():
            plots.set_orbit_frame(self.figures["orbit"], frame)

    def _finish_figure(self, name: str, figure: Any) -> None:
        """What a figure made after the page needs beyond its sources' data: the orbit its frame."""
        if name == "orbit" and self._orbit_frame is not None:
            plots.set_orbit_frame(figure, self._orbit_frame)

    def _draw_sources(self, data: dict[str, Any]) -> None:
        for name, columns in data.items():
            self.sources[name].data = columns

    def _draw_labels(self, labels: dict[str, str]) -> None:
        spectrum = self.figures["spectrum"]
        if spectrum.title.text != labels["spectrum_title"]:  # send only what changed
            spectrum.yaxis.axis_label, spectrum.title.text = labels["spectrum_axis"], labels["spectrum_title"]
        if getattr(spectrum.legend.items[1].label, "value", None) != labels["other"]:
            spectrum.legend.items[1].label = {"value": labels["other"]}

    def _busy(self, which: str, on: bool) -> None:
        """Show or hide a busy indicator by inline styles only (app.updates: no layout pass in the browser)."""
        if which == "live":
            self.busy.styles = {**self.busy.styles, "visibility": "visible" if on else "hidden"}
        else:
            set_busy(self._squeeze_box, on)

    def _run(self, which: str, fn: Callable[[CardanSettings], Any], settings: CardanSettings) -> None:
        self._generation[which] += 1
        generation = self._generation[which]
        doc = pn.state.curdoc
        if doc is None or doc.session_context is None:  # no server session (tests, notebooks): compute here
            self._deliver(which, fn(settings))
            return
        self._busy(which, True)

        def newest() -> bool:  # no newer request owns the view
            return generation == self._generation[which]

        @batched  # the views' changes and the indicator's end in one message
        def finish(payload: Any, message: str) -> None:  # on the event loop with the document lock
            if not newest():
                return
            if message:
                self.problem = message
            else:
                self._deliver(which, payload)
            self._busy(which, False)

        async def job() -> None:
            if which == "squeeze" and self._settled_burst.within(asyncio.get_running_loop().time()):
                await asyncio.sleep(SETTLED_DELAY)
                if not newest():
                    return
            async with self._lanes[which].turn(newest) as current:
                if not current or not session_alive(doc):  # superseded meanwhile, or the browser left
                    return
                payload, message = None, ""
                try:  # the live views in the live process, the synchrosqueezing in the worker pool
                    payload = await run_within_budget(fn, settings, live=which == "live", process=which != "live")
                except BudgetExceeded as exc:
                    message = str(exc)
            if newest():  # dropped if the session was closed meanwhile
                apply_to_session(doc, finish, payload, message)

        pn.state.execute(job)

    def _request_live(self, *_: Any) -> None:
        self._run("live", _live_job, self.form.settings)

    def _request_squeeze(self, *_: Any) -> None:
        """The synchrosqueezing and the 3D trajectory of the settled settings if the time-frequency card or the
        full-spectrum card (which show them) is on the screen; else when one of them is shown. Hidden, they took
        50-130 ms of a worker per step from the views on the screen."""
        cards = [self.gates["time-frequency"], self.gates["full"]]
        if shown_or_requested(cards, "squeeze request", self._request_squeeze):
            self._run("squeeze", _squeeze_job, self.settled.settings)

    # -- exports ---------------------------------------------------------------------------------------------
    def tables(self) -> dict[str, dict[str, Any]]:
        """The plotted data in display units: waveforms, spectra (this rotor, healthy, other fluid), orders."""
        v: compute.LiveViews = self.views
        r = v.result
        unit = SIGNALS[v.analysis.signal].rsplit("[", 1)[-1].rstrip("]")
        convert = plots.to_display(v.analysis.signal)
        spectra = {"frequency [Hz]": v.analysis.spectrum.frequency}
        for label, a in (("this rotor", v.analysis), ("healthy", v.healthy), ("other fluid", v.other_fluid)):
            spectra[f"{label} amplitude [{unit}]"] = convert(np.asarray(a.spectrum.amplitude))
        return {
            "waveforms": {
                "time [s]": r.t,
                "x1 [mm]": m_to_mm(np.asarray(r.x1)),
                "y1 [mm]": m_to_mm(np.asarray(r.y1)),
                "x2 [mm]": m_to_mm(np.asarray(r.x2)),
                "y2 [mm]": m_to_mm(np.asarray(r.y2)),
                "torsion drive [rad]": r.torsion_drive,
                "torsion driven [rad]": r.torsion_driven,
                "drive speed [rpm]": rad_s_to_rpm(np.asarray(r.drive_speed)),
            },
            "spectrum": spectra,
            "orders": {
                "order [-]": np.asarray(compute.ORDERS, dtype=float),
                f"this rotor [{unit}]": convert(v.analysis.order_amplitudes),
                f"healthy [{unit}]": convert(v.healthy.order_amplitudes),
            },
        }

    def parameters(self) -> dict[str, Any]:
        """The controls (display units, a ``[form]`` table a figure preset can hold) and the SI settings."""
        si = dataclasses.asdict(self.form.settings)
        return {"title": "Cardan page settings", "caption": "exported from the rotorlab dashboard",
                "form": form_values(self.form), "settings_si": si}  # fmt: skip

    # -- views of a LiveViews value (tests call them directly) ------------------------------------------------
    @staticmethod
    def compare(views: compute.LiveViews) -> str:
        """The 1X/2X/3X readout, the growth against the healthy rotor, the IF index and the fluid's effect."""
        text = compare_readout(views.analysis, views.healthy, views.settings.crack)
        return text + " " + index_readout(views)

    def _plot(self, name: str, *, stretch: bool = True) -> pn.pane.Bokeh:
        sizing = {"sizing_mode": "stretch_width"} if stretch else {}
        return pn.pane.Bokeh(self.figures[name], **sizing)

    def _alerts(self) -> list[Any]:
        views = self.param.views
        reynolds = pmui.Alert(
            object=views.rx.pipe(lambda v: reynolds_readout(v.result)[0]),
            severity=views.rx.pipe(lambda v: reynolds_readout(v.result)[1]),
            sizing_mode="stretch_width",
        )
        problem = self.param.problem
        status = pmui.Alert(
            object=pn.bind(lambda v, p: p or status_readout(v)[0], views, problem),
            severity=pn.bind(lambda v, p: "error" if p else status_readout(v)[1], views, problem),
            sizing_mode="stretch_width",
        )
        return [self.url_alert, self.busy, reynolds, status]

    # -- the cards' contents, the ones closed at the start made when first drawn (Gate.around(make=...))

    def _waveforms_card(self) -> Any:
        return _stack(pmui.Row(self._plot("lateral"), self._plot("torsion"), sizing_mode="stretch_width"),
                      pn.pane.Markdown(WAVEFORM_NOTE))  # fmt: skip

    def _time_frequency_card(self) -> Any:
        self._squeeze_box[:] = [
            pn.pane.Markdown(self.param.squeezed.rx.pipe(squeeze_readout), sizing_mode="stretch_width"),
            self._plot("squeeze"),
        ]  # fmt: skip
        spectrogram = _stack(self._plot("spectrogram"), pn.pane.Markdown(SPECTROGRAM_NOTE))
        squeeze = _stack(self._squeeze_box, pn.pane.Markdown(SQUEEZE_NOTE))
        return pmui.Row(spectrogram, squeeze, sizing_mode="stretch_width")

    def _orbit_card(self) -> Any:
        return pmui.Row(self._plot("orbit", stretch=False), pn.pane.Markdown(ORBIT_NOTE), sizing_mode="stretch_width")

    def _full_card(self) -> Any:
        full = _stack(self._plot("full"), pn.pane.Markdown(FULL_NOTE))
        return pmui.Row(full, _stack(self.trajectory, pn.pane.Markdown(TRAJECTORY_NOTE)), sizing_mode="stretch_width")

    def __panel__(self) -> pn.viewable.Viewable:
        compare = pn.pane.Markdown(self.param.views.rx.pipe(self.compare), sizing_mode="stretch_width")
        gates = self.gates  # each card through its gate
        return pmui.Column(
            pn.pane.Markdown(INTRO, sizing_mode="stretch_width"),
            self.caption,
            *self._alerts(),
            sections(
                ("Spectrum: compare with the healthy rotor and the other fluid state",
                 gates["spectrum"].around(_stack(compare, self._plot("spectrum"), pn.pane.Markdown(SPECTRUM_NOTE)))),
                ("Time waveforms", gates["waveforms"].around(make=self._waveforms_card)),
                ("Time-frequency: spectrogram and synchrosqueezing",
                 gates["time-frequency"].around(make=self._time_frequency_card)),
                ("Orbit of the drive disc, with keyphasor marks", gates["orbit"].around(make=self._orbit_card)),
                ("Full spectrum and 3D trajectory", gates["full"].around(make=self._full_card)),
            ),
            sizing_mode="stretch_width",
        )  # fmt: skip


class _Figures(Mapping[str, Any]):
    """The page's figures by name, each made from the page's sources when first looked up: a new page makes the
    first card's (the spectrum), the others when their card is first drawn (``app.updates.made``); the sources
    hold the data drawn meanwhile."""

    NAMES = ("spectrum", "lateral", "torsion", "spectrogram", "squeeze", "orbit", "full")

    def __init__(self, sources: dict[str, Any], finish: Callable[[str, Any], None]) -> None:
        self._sources, self._finish = sources, finish
        self._made: dict[str, Any] = {}

    def __getitem__(self, name: str) -> Any:
        if name not in self._made:
            if name not in self.NAMES:
                raise KeyError(name)
            src = self._sources
            if name in ("lateral", "torsion"):
                self._made["lateral"], self._made["torsion"] = plots.waveform_figures(src)
            else:
                make = {"spectrum": plots.spectrum_figure, "spectrogram": plots.spectrogram_figure,
                        "squeeze": plots.squeeze_figure, "orbit": plots.orbit_figure,
                        "full": plots.full_figure}  # fmt: skip
                self._made[name] = make[name](src)
            self._finish(name, self._made[name])
        return self._made[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self.NAMES)

    def __len__(self) -> int:
        return len(self.NAMES)

    def made(self) -> tuple[str, ...]:
        """The names of the figures made so far."""
        return tuple(self._made)


def _live_job(settings: CardanSettings) -> tuple[compute.LiveViews, plots.Data, dict[str, str]]:
    """Off the event loop: the live views' results, their plot data and their labels."""
    views = compute.live(settings)
    if not views.finite:
        return views, {}, {}
    return views, plots.live_data(views), plots.live_labels(views)


def _squeeze_job(
    settings: CardanSettings,
) -> tuple[compute.SqueezeAnalysis, plots.Data, dict[str, str], dict[str, Any]]:
    """Off the event loop: the synchrosqueezing and its plot data, and the 3D trajectory's figure."""
    sq = compute.squeeze(settings)
    return sq, plots.squeeze_data(sq), {}, plots.trajectory_figure(compute.simulate(settings))


def create_cardan_app() -> Page:
    """A standalone page (sidebar controls, main views) for this page's own tests and demos."""
    pn.extension()  # plotly.js: app.plotly_loader
    page = CardanPage()
    return Page(title=TITLE, sidebar=[page.sidebar], main=[page], sidebar_width=330)
