"""The finite-element rotor page (paper 001): sidebar controls and the Campbell, unbalance, run-up and 3D views.

``FERotorPage`` is a Viewer whose ``__panel__`` is the main area and whose ``sidebar`` holds the controls, so
``app/main.py`` can mount it next to the de Laval page; ``create_fe_app()`` serves it alone. Two copies of the
form exist: the *live* one follows every slider movement and drives the cheap views (Campbell diagram,
unbalance response, mode shape: Bokeh figures whose sources are patched, :mod:`app.fe.live`); the *settled*
one follows a slider when it is released (``value_throttled``) and drives the run-up and the stability map.
Every computation of a server session runs in the shared compute pool within the session budget
(``app.limits.run_within_budget``), the newest request winning; its result reaches the views only while the
session is alive (``app.limits.apply_to_session``). URL state, uploads and exports: :mod:`app.fe.state`;
readouts: :mod:`app.fe.readouts`.
"""

from __future__ import annotations

import asyncio
import collections
import contextlib
import functools
import warnings
from collections.abc import AsyncIterator
from pathlib import Path
from typing import Any

import panel as pn
import panel_material_ui as pmui
import param
from panel_material_ui.template.base import Page

from app.common import Gate, control, download_buttons, link_url, plotly_pane, sections, shown_or_requested
from app.fe import analysis_plots, compute, live, notes, plots, state
from app.fe import runup_views as rv
from app.fe.forms import FERotorForm, FESettings, portable, preset_label
from app.fe.presets import figure_presets
from app.fe.readouts import (
    Notice,
    RunUpViews,
    attempt,
    campbell_readout,
    drive_readout,
    runup_readout,
    runups,
    stability_job,
    stability_readout,
    support_text,
)
from app.fe.state import FIELDS, URL_PREFIX, accept_upload, mirror
from app.forms import field_names
from app.limits import MAX_ELEMENTS, MAX_UPLOAD_BYTES, BudgetExceeded, apply_to_session, run_within_budget
from app.plots import same_figure
from app.units import rpm_to_rad_s
from app.updates import Lane, batched, busy_capable, in_next_message, made, set_busy
from rotorlab.analyses.stability import StabilityMapResult
from rotorlab.io import RotorFileError

__all__ = [
    "FIELDS", "URL_PREFIX", "FERotorPage", "accept_upload", "campbell_readout", "create_fe_app", "mirror",
    "runup_readout",
]  # fmt: skip
_mirror = mirror  # the name the state tests use

ASSETS = Path(__file__).resolve().parents[2] / "assets"
TITLE = "rotorlab · cracked FE rotor"
NO_FIGURE = ""
#: The cards that draw the run-up (its views and its analysis).
RUNUP_CARDS = ("runup", "analysis")
#: Longest wait of a run-up or stability job for the live job of the same change [s] (that job takes
#: 40-100 ms; a slow one must not hold the run-up back much longer).
LIVE_FIRST_WAIT = 0.5


class FERotorPage(pn.viewable.Viewer):
    """The FE rotor page: ``sidebar`` (controls) and ``__panel__`` (the views)."""

    runup = param.Parameter(default=None, doc="RunUpViews of the settled form (run-up, healthy, analyses).")
    stability = param.Parameter(default=None, doc="(StabilityMapResult, settings) of the settled form, or None.")

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        #: Live form: follows every slider movement (Campbell, unbalance response, mode shape).
        self.form = FERotorForm()
        #: Settled form: follows a slider when it is released (the run-up and its analysis).
        self.settled = FERotorForm(**state.values(self.form))
        self.widgets: dict[str, Any] = {name: control(self.form, name, self.settled) for name in field_names(self.form)}
        self._generations: dict[str, int] = {}
        #: One lane per view (live, runup, stability): its jobs one at a time, the newest request next.
        self._lanes: collections.defaultdict[str, Lane] = collections.defaultdict(Lane)
        #: The pending live job (done when its result is computed): the run-up and stability jobs wait for it.
        self._live_job: asyncio.Future[None] | None = None
        self._closed = False
        #: The view cards' bodies (set in __panel__): each card's drawing waits while it is closed or off the screen.
        self.gates = {name: Gate() for name in ("campbell", "bode", "runup", "analysis", "stability")}
        #: Each part of the live views (app.fe.live.PARTS): the card's gate it is drawn through, and how.
        self._live_views = {
            "campbell": (self.gates["campbell"], self._draw_campbell),
            "bode": (self.gates["bode"], self._draw_bode),
            "mode": (self.gates["runup"], self._draw_mode),  # the mode shape is in the run-up card
        }
        self.live_alert = Notice("The Campbell diagram, Bode plots and mode shape were not updated", "error")
        first = live.live_results(self.form.current(), self.form.compare, self.form.mode_number, self.form.mode_speed)
        self.campbell_sources = live.sources(live.campbell_data(first.campbell, first.healthy))
        self.campbell_figure = live.campbell_figure(self.campbell_sources)
        self._bode_result = first  # the latest results with the Bode part (its figures are made from them)
        self.campbell_text = pn.pane.Markdown("", sizing_mode="stretch_width")
        self.mode_pane = plotly_pane(live.mode_view(first), sizing_mode="stretch_width", name="fe_mode")
        self._show_live(first)
        self.form.param.watch(self._request_live, ["settings", "compare", "mode_number", "mode_speed"])
        self.runup_alert = Notice("The run-up could not be shown", "error")
        self.stability_alert = Notice("The stability map could not be computed", "warning")
        # Bokeh layouts with the busy badge of app.updates (no layout pass when it shows)
        self._runup_box = busy_capable(pn.Column(sizing_mode="stretch_width"))
        self._analysis_box = busy_capable(pn.Column(sizing_mode="stretch_width"))
        self._stability_box = busy_capable(pn.Column(sizing_mode="stretch_width"))
        self.runup = runups(self.settled.current(), self.settled.compare)
        self._build_runup_views(self.runup)
        self.param.watch(self._draw_runup, "runup")
        self.form.param.watch(self._draw_orbit, "orbit_filter")
        self._stability_inputs: object = None
        self.stability_text = pn.pane.Markdown(stability_readout(None), sizing_mode="stretch_width")
        self.param.watch(self._draw_stability, "stability")
        self.settled.param.watch(self._request_runup, ["settings", "compare"])
        self.settled.param.watch(self._request_stability, ["settings"])
        self.figures = figure_presets()
        self.figure = pmui.Select(
            label="paper 001 figure",
            options={"(none: set by the controls)": NO_FIGURE, **{f.title: k for k, f in self.figures.items()}},
            value=NO_FIGURE, sizing_mode="stretch_width",
            description="Set the controls to reproduce a figure of paper 001; its caption appears above the views.",
        )  # fmt: skip
        self.figure.param.watch(self._apply_figure, "value")
        self.caption = pn.pane.Markdown("", sizing_mode="stretch_width")
        self.upload = pmui.FileInput(
            accept=".toml", max_file_size=MAX_UPLOAD_BYTES, label="Upload a rotor file (.toml)",
            description=f"A rotor file in rotorlab's TOML format (SI units; see assets/presets), at most "
            f"{MAX_UPLOAD_BYTES // 1024} kB and {MAX_ELEMENTS} elements; it becomes the rotor preset.",
            sizing_mode="stretch_width",
        )  # fmt: skip
        self.upload.param.watch(self._uploaded, "value")
        self.upload_alert = Notice("The rotor file was not accepted", "error")
        self.url_alert = link_url(mirror(self.settled, self.form), [URL_PREFIX + n for n in FIELDS])
        #: The supports' values in SI units, below the sliders. Sent on the next tick: as a reactive expression
        #: of the settings it was rendered and sent within the step's callback, before the live views' job
        #: started (7-14 ms of each FE step's 25-40 ms from the key's message to the job, 2026-12-18).
        self.support_readout = pn.pane.Markdown(support_text(self.form.current()), sizing_mode="stretch_width")
        self.form.param.watch(self._show_supports, ["settings"])
        self.settle()
        self.sidebar = pn.Column(
            pmui.Typography("FE rotor (paper 001)", variant="subtitle2"),
            self.figure,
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
            *[self.widgets[n] for n in ("output_position", "orbit_filter", "mode_number", "mode_speed")],
            pmui.Typography("Rotor file", variant="subtitle2"),
            self.upload,
            self.upload_alert.box,
            self.support_readout,
            sizing_mode="stretch_width",
        )
        pn.state.on_session_destroyed(self._release)

    def _release(self, *_: Any) -> None:
        """The session is closed: drop pending results and the large per-session state (the run-up)."""
        self._closed = True
        self._generations.clear()
        with param.discard_events(self):  # nothing is drawn any more: only the memory is given back
            self.param.update(runup=None, stability=None)

    def settle(self) -> None:
        """Copy the live values into the settled form (e.g. after a programmatic change)."""
        self.settled.param.update(**state.values(self.form))

    def apply(self, values: dict[str, Any]) -> None:
        """Set the live and the settled form from ``values`` (form field -> value in display units, as the
        sidebar shows them; e.g. ``{"crack_depth": 0.3, "log_support_stiffness": 5.5}``).

        The preset is applied first (it resets the supports and the file's crack), then the other fields, so a
        dict can choose a preset and override its values. Raises ValueError naming an unknown field or a value
        its parameter rejects; nothing is changed then.
        """
        unknown = sorted(set(values) - set(FIELDS))
        if unknown:
            raise ValueError(f"unknown FE field(s) {unknown}; known: {list(FIELDS)}")
        probe = FERotorForm()
        for key in self.form.param.preset.objects:  # this page's uploads
            probe.add_preset(key)
        if "preset" in values:
            probe.preset = values["preset"]
        probe.param.update(**{k: v for k, v in values.items() if k != "preset"})  # raises on a bad value
        if "preset" in values:
            self.form.preset = values["preset"]
        self.form.param.update(**{k: v for k, v in values.items() if k != "preset"})
        self.settle()

    def _apply_figure(self, *_: Any) -> None:
        key = self.figure.value
        if key == NO_FIGURE:
            self.caption.object = ""
            return
        figure = self.figures[key]
        self.apply(figure.form)
        self.caption.object = f"**{figure.title}.** {figure.caption}"

    def _uploaded(self, *_: Any) -> None:
        raw, name = self.upload.value, str(self.upload.filename or "rotor.toml")
        if not raw:
            return
        doc = pn.state.curdoc
        if doc is None or doc.session_context is None:
            self._accept(name, bytes(raw))
        else:  # the upload arrives in the widget's message handler: change the page from a callback of its own
            pn.state.execute(lambda: self._accept(name, bytes(raw)), schedule=True)

    def _accept(self, name: str, raw: bytes) -> None:
        try:
            key = accept_upload(name, raw)
        except (RotorFileError, ValueError) as exc:
            self.upload_alert.object = f"`{name}`: {exc}"
            self.upload_alert.visible = True
            return
        self.upload_alert.visible = False
        for form in (self.form, self.settled):
            form.add_preset(key)
        self.apply({"preset": key})

    def _show(self, result: RunUpViews | Exception) -> None:
        if isinstance(result, Exception):
            self.runup_alert.object = f"{result} (the views show the last valid run-up)."
            self.runup_alert.visible = True
            return
        self.runup_alert.visible = False
        self.runup = result

    def _show_stability(self, result: tuple[StabilityMapResult, FESettings] | Exception) -> None:
        if isinstance(result, Exception):
            self.stability_alert.object = f"{result}"
            self.stability_alert.visible = True
            return
        self.stability_alert.visible = False
        self.stability = result

    def _show_live(self, result: live.LiveResults | Exception) -> None:
        """Patch the live views' sources (a message instead, the last plots kept, for an error or NaN/inf).
        The 3D mode shape follows in a message of its own (``in_next_message``). A part the results do not hold
        (its card was off the screen when they were asked for) is asked for when its card is shown."""
        if not isinstance(result, Exception) and not live.finite(result):
            result = ValueError("the results hold non-finite values (NaN or inf); the last valid plots are kept")
        if isinstance(result, Exception):
            self.live_alert.object = f"{result}"
            self.live_alert.visible = True
            return
        if self.live_alert.visible:
            self.live_alert.visible = False
        for part, (gate, draw) in self._live_views.items():
            gate.draw(part, functools.partial(draw, result) if result.has(part) else self._request_live)

    def _live_parts(self) -> tuple[str, ...]:
        """The live parts whose card is on the screen (the others are computed when it is shown)."""
        return tuple(part for part, (gate, _) in self._live_views.items() if not gate.held)

    def _draw_mode(self, result: live.LiveResults) -> None:
        in_next_message(self._set, self.mode_pane, live.mode_view(result))

    def _draw_campbell(self, result: live.LiveResults) -> None:
        live.update(self.campbell_sources, live.campbell_data(result.campbell, result.healthy))
        live.set_campbell_ranges(self.campbell_figure, result.campbell)
        self.campbell_text.object = campbell_readout(result.campbell, result.healthy)

    def _draw_bode(self, result: live.LiveResults) -> None:
        self._bode_result = result
        if made(self, "_bode_plots"):  # else they are made from it when first needed
            live.update(self.bode_sources, live.bode_data(result.unbalance, result.node))
            self.bode_figures[0].title.text = live.bode_title(result.unbalance, result.node)

    # -- the figures of the cards closed at the start, made when first needed: when the card is first drawn
    # (Gate.around(make=...)), or read by a test. A page's first build then makes 1 of its 13 Bokeh figures
    # (the Campbell diagram): 0.18 s instead of 0.6 s of the server's time per new session (2026-12-18).
    # Until then their drawings only keep what the figures will be made from (the page's newest results).

    @functools.cached_property
    def _bode_plots(self) -> tuple[dict[str, Any], tuple[Any, Any]]:
        result = self._bode_result
        sources = live.sources(live.bode_data(result.unbalance, result.node))
        figures = live.bode_figures(sources)
        figures[0].title.text = live.bode_title(result.unbalance, result.node)
        return sources, figures

    @property
    def bode_sources(self) -> dict[str, Any]:
        """The Bode card's data sources (amplitude and phase vs speed at the output node)."""
        return self._bode_plots[0]

    @property
    def bode_figures(self) -> tuple[Any, Any]:
        """The Bode card's figures (amplitude, phase)."""
        return self._bode_plots[1]

    @functools.cached_property
    def _runup_plots(self) -> tuple[dict[str, Any], dict[str, Any]]:
        views, which = self.runup, self.form.orbit_filter
        sources = rv.sources(self._runup_columns(views))
        figures = rv.figures(sources)
        rv.set_titles(figures, rv.titles(views, which))
        rv.set_level_range(figures, rv.spectrogram_level_range(views.analysis))
        return sources, figures

    @property
    def runup_sources(self) -> dict[str, Any]:
        """The data sources of the run-up card's and the analysis card's figures (one set for both)."""
        return self._runup_plots[0]

    @property
    def runup_figures(self) -> dict[str, Any]:
        """The run-up card's and the analysis card's figures by name (and the spectrogram's ``"mapper"``)."""
        return self._runup_plots[1]

    @functools.cached_property
    def _stability_plots(self) -> tuple[dict[str, Any], dict[str, Any]]:
        sources = rv.sources(rv.stability_data(None))
        parts = rv.stability_figure(sources)
        rv.set_stability(parts, sources, *self._stability_now())
        return sources, parts

    @property
    def stability_sources(self) -> dict[str, Any]:
        """The stability map card's data sources."""
        return self._stability_plots[0]

    @property
    def stability_parts(self) -> dict[str, Any]:
        """The stability map card's figure, colour mapper and current-depth line."""
        return self._stability_plots[1]

    def _job(self, name: str, boxes: tuple[Any, ...], fn: Any, args: tuple[Any, ...], done: Any) -> None:
        """``done(fn(*args))`` in a server session: the "live" job in the live process, the others in the
        worker pool (so ``fn`` and ``args`` must be picklable; an uploaded rotor travels with ``with_upload``),
        within the session budget (busy ``boxes``, newest request wins, dropped once the session is closed); at
        once otherwise (tests, notebooks). An error or the exceeded budget reaches ``done`` as an exception
        (shown as a message). In the compute thread, where the run-ups and the stability map ran before, their
        Python held the interpreter lock the event loop needed (mixed-class load test: p95 1.06-1.70 s with them
        there, 0.85 s in the worker pool)."""
        self._generations[name] = generation = self._generations.get(name, 0) + 1
        doc = pn.state.curdoc
        if doc is None or doc.session_context is None:
            done(attempt(fn, *args))
            return
        _set_busy(boxes, True)  # not while the page is built (app.updates.set_busy): the link's values applied

        @batched  # the view's changes and the badge's end in one message
        def finish(result: Any) -> None:
            if self._closed or generation != self._generations.get(name):  # a newer request owns the view
                return
            try:
                done(result)
            finally:  # a view that failed to draw must not leave its box busy
                _set_busy(boxes, False)

        def is_newest() -> bool:
            return not self._closed and generation == self._generations.get(name)

        async def job() -> None:
            async with self._live_first(name), self._lanes[name].turn(is_newest) as newest:
                if not newest:  # a newer request of this view was made while the previous one computed
                    return
                where = {"live": True} if name == "live" else {"process": True}
                try:
                    result = await run_within_budget(attempt, fn, *args, **where)
                except BudgetExceeded as exc:
                    result = exc
            apply_to_session(doc, finish, result)  # dropped if the session was closed meanwhile

        pn.state.execute(job)

    @contextlib.asynccontextmanager
    async def _live_first(self, name: str) -> AsyncIterator[None]:
        """Order the pooled jobs of one change: the cheap live job computes first. A run-up started beside it
        (one key press starts both) takes the cores from it; so the other jobs wait until the
        pending live job has its result, at most ``LIVE_FIRST_WAIT``."""
        if name != "live":
            pending = self._live_job
            if pending is not None and not pending.done():
                await asyncio.wait([pending], timeout=LIVE_FIRST_WAIT)
            yield
            return
        self._live_job = mine = asyncio.get_running_loop().create_future()
        try:
            yield
        finally:
            if not mine.done():
                mine.set_result(None)

    def _draw_stability(self, *_: Any) -> None:
        self.gates["stability"].draw("map", self._draw_stability_now)

    def _stability_now(self) -> tuple[StabilityMapResult | None, float]:
        """The map to draw (None: none yet) and the crack depth of its settings [-]."""
        return (None, 0.0) if self.stability is None else (self.stability[0], self.stability[1].crack_depth)

    @batched
    def _draw_stability_now(self) -> None:
        """Draw ``self.stability`` (a new map, or the current depth's line moved: a crack-depth step sends only
        the line's position and the readout)."""
        if made(self, "_stability_plots"):
            rv.set_stability(self.stability_parts, self.stability_sources, *self._stability_now())
        self._set(self.stability_text, stability_readout(self.stability))

    def _show_supports(self, *_: Any) -> None:
        in_next_message(self._set, self.support_readout, support_text(self.form.current()))

    def _request_live(self, *_: Any) -> None:
        settings = self.form.current()
        args = (settings, self.form.compare, self.form.mode_number, self.form.mode_speed, self._live_parts())
        job = portable(settings.preset, live.live_results)
        self._job("live", (), job, args, self._show_live)

    def _request_runup(self, *_: Any) -> None:
        """Compute the run-up of the settled settings if one of its two cards is on the screen; else when one
        is shown (a request drawn through their gates). Hidden, it took the cores from the views on the screen:
        two run-ups and their analyses, ~0.1 s of a worker, at each step of a slider of the rotor."""
        if not shown_or_requested([self.gates[name] for name in RUNUP_CARDS], "runup request", self._request_runup):
            return
        settings, compare = self.settled.current(), self.settled.compare
        job = portable(settings.preset, runups)
        self._job("runup", (self._runup_box, self._analysis_box), job, (settings, compare), self._show)

    def _request_stability(self, *_: Any) -> None:
        """Recompute the stability map when its inputs changed (not the crack depth or the drive) and the
        rotor is cracked; the map is shown once per page, the first time on the first cracked settings."""
        settings = self.settled.current()
        inputs = compute._stability_key(settings)
        if not settings.cracked or inputs == self._stability_inputs:
            if self.stability is not None:
                self.stability = (self.stability[0], settings)  # move the current-depth line
            return
        if not shown_or_requested([self.gates["stability"]], "map request", self._request_stability):
            return  # computed when its card is shown (~30 ms of a worker)
        self._stability_inputs = inputs
        job = portable(settings.preset, stability_job)
        self._job("stability", (self._stability_box,), job, (settings,), self._show_stability)

    # -- exports: the plotted data as tables, the inputs as a rotor file with the form values (app.fe.state) ----

    def parameters(self) -> dict[str, Any]:
        """The live settings as a rotor file (SI) whose ``[meta.form]`` holds the page's form values."""
        return state.parameters(self.form)

    def campbell_tables(self) -> state.Tables:
        """Campbell diagram of the live settings: frequencies [Hz] per mode vs speed [rpm], critical speeds."""
        return state.campbell_tables(self.form.current())

    def unbalance_tables(self) -> state.Tables:
        """Unbalance response of the live settings at the output node (amplitude [mm], phase [deg])."""
        return state.unbalance_tables(self.form.current())

    def runup_tables(self) -> state.Tables:
        """The settled run at the output node: time series, envelope and order tracks (computed here if its
        cards have been hidden since the settings changed)."""
        settings, compare = self.settled.current(), self.settled.compare
        views = self.runup
        if views is None or not views.made_for(settings, compare):
            views = runups(settings, compare)
        return state.runup_tables(views)

    def _downloads(self, stem: str, tables: Any) -> Any:
        with warnings.catch_warnings():  # app.common passes variant= to pmui.FileDownload (reported to the lead)
            warnings.filterwarnings("ignore", "Both 'variant' and 'button_style'", PendingDeprecationWarning)
            return download_buttons(stem, tables, self.parameters)

    # -- plots for the current values (the bound callables below, also used by tests) -----------------------

    @staticmethod
    def mode_shape(settings: FESettings, number: int, speed_rpm: float) -> dict[str, Any]:
        """Plotly figure of mode ``number`` (1-based) at ``speed_rpm`` [rpm] of the live settings."""
        modal = compute.modal(settings, rpm_to_rad_s(float(speed_rpm)))
        return plots.mode_figure(modal, min(int(number), modal.natural_frequencies.size) - 1)

    # -- the run-up and analysis views: Bokeh figures built once, their sources' data replaced per run ---------

    def _runup_columns(self, views: RunUpViews) -> rv.Data:
        orbit = rv.orbit_data(views.analysis, self.form.orbit_filter, views.healthy_analysis)
        return {**rv.runup_data(views), **rv.analysis_data(views.analysis, views.healthy_analysis), **orbit}

    def _build_runup_views(self, views: RunUpViews) -> None:
        """The run-up and analysis readouts and Plotly panes, drawn for ``views`` (the figures are made when
        first needed: ``_runup_plots``)."""
        self.runup_text = pn.pane.Markdown("", sizing_mode="stretch_width")
        self.drive_text = pn.pane.Markdown("", sizing_mode="stretch_width")
        self.shaft_pane = plotly_pane(None, sizing_mode="stretch_width", name="fe_shaft")
        self.waterfall_pane = plotly_pane(None, sizing_mode="stretch_width", name="fe_waterfall")
        self._draw_runup()

    @staticmethod
    def _set(pane: Any, value: Any) -> None:
        """Give ``pane`` a new object only when it differs (an equal Plotly figure is not sent again)."""
        if not same_figure(pane.object, value):
            pane.object = value

    def _draw_runup(self, *_: Any) -> None:
        """Draw ``self.runup`` into the run-up card and the analysis card, each now or once it is shown."""
        views = self.runup
        if views is None:
            return
        self.gates["runup"].draw("runup", functools.partial(self._draw_runup_card, views))
        self.gates["analysis"].draw("analysis", functools.partial(self._draw_analysis_card, views))

    @batched
    def _draw_runup_card(self, views: RunUpViews) -> None:
        """The run-up card: envelope, drive speed, waveform (new source data), readouts and the deflected shaft."""
        if made(self, "_runup_plots"):
            rv.update(self.runup_sources, rv.runup_data(views))
        self._set(self.runup_text, runup_readout(views.run, views.healthy))
        self._set(self.drive_text, drive_readout(views))
        in_next_message(self._set, self.shaft_pane, plots.shaft_figure(views.run, views.healthy))

    @batched
    def _draw_analysis_card(self, views: RunUpViews) -> None:
        """The analysis card: spectrogram, orders, polar, full spectrum, orbit (new source data, titles) and the
        waterfall."""
        which = self.form.orbit_filter
        if made(self, "_runup_plots"):
            data = {**rv.analysis_data(views.analysis, views.healthy_analysis),
                    **rv.orbit_data(views.analysis, which, views.healthy_analysis)}  # fmt: skip
            rv.update(self.runup_sources, data)
            rv.set_titles(self.runup_figures, rv.titles(views, which))
            rv.set_level_range(self.runup_figures, rv.spectrogram_level_range(views.analysis))
        in_next_message(self._set, self.waterfall_pane, analysis_plots.waterfall_figure(views.analysis))

    @batched
    def _draw_orbit(self, *_: Any) -> None:
        """The orbit filter changed: only the orbit's sources and title."""
        views = self.runup
        if views is None or not made(self, "_runup_plots"):
            return
        which = self.form.orbit_filter
        rv.update(self.runup_sources, rv.orbit_data(views.analysis, which, views.healthy_analysis))
        rv.set_titles(self.runup_figures, {"orbit": rv.titles(views, which)["orbit"]})

    def _bokeh(self, name: str, **kwargs: Any) -> pn.pane.Bokeh:
        return pn.pane.Bokeh(self.runup_figures[name], name=f"fe_{name}", **kwargs)

    def _runup_views(self) -> list[Any]:
        side = {"sizing_mode": "stretch_width"}
        return [
            self.runup_alert.box,
            self.runup_text,
            self._bokeh("envelope", **side),
            self.drive_text,
            self._bokeh("speed", **side),
            pn.pane.Markdown(notes.DRIVE, **side),
            self._bokeh("waveform", **side),
            pn.pane.Markdown(notes.RUNUP, **side),
            pmui.Row(self.shaft_pane, self.mode_pane, **side),
            pn.pane.Markdown(notes.SHAFT, **side),
        ]

    def _analysis_views(self) -> list[Any]:
        side = {"sizing_mode": "stretch_width"}
        return [
            self._bokeh("spectrogram", **side),
            pn.pane.Markdown(notes.SPECTROGRAM, **side),
            self._bokeh("order_amplitude", **side),
            pmui.Row(self._bokeh("order_phase", **side), self._bokeh("polar"), **side),
            pn.pane.Markdown(notes.ORDERS, **side),
            self.waterfall_pane,
            pn.pane.Markdown(notes.WATERFALL, **side),
            pmui.Row(self._bokeh("full", **side), self._bokeh("orbit"), **side),
            pmui.Row(pn.pane.Markdown(notes.FULL, **side), pn.pane.Markdown(notes.ORBIT, **side), **side),
        ]

    # -- the cards' contents, the ones closed at the start made when first drawn (Gate.around(make=...))

    def _bode_card(self) -> Any:
        return pmui.Column(
            *[
                pn.pane.Bokeh(fig, sizing_mode="stretch_width", name=f"fe_bode_{i}")
                for i, fig in enumerate(self.bode_figures)
            ],
            pn.pane.Markdown(notes.BODE, sizing_mode="stretch_width"),
            self._downloads("fe_unbalance_response", self.unbalance_tables),
            sizing_mode="stretch_width",
        )

    def _runup_card(self) -> Any:
        self._runup_box[:] = [*self._runup_views(), self._downloads("fe_runup", self.runup_tables)]
        return self._runup_box

    def _analysis_card(self) -> Any:
        self._analysis_box[:] = self._analysis_views()
        return self._analysis_box

    def _stability_card(self) -> Any:
        self._stability_box[:] = [
            self.stability_alert.box,
            pn.pane.Bokeh(self.stability_parts["figure"], sizing_mode="stretch_width", name="fe_stability"),
            self.stability_text,
            pn.pane.Markdown(notes.STABILITY, sizing_mode="stretch_width"),
        ]  # fmt: skip
        return self._stability_box

    def __panel__(self) -> pn.viewable.Viewable:
        campbell = pmui.Column(
            self.live_alert.box,
            pn.pane.Bokeh(self.campbell_figure, sizing_mode="stretch_width", name="fe_campbell"),
            self.campbell_text,
            pn.pane.Markdown(notes.CAMPBELL, sizing_mode="stretch_width"),
            self._downloads("fe_campbell", self.campbell_tables),
            sizing_mode="stretch_width",
        )
        gates = self.gates  # each card through its gate
        return pmui.Column(
            self.url_alert,
            pn.pane.Markdown(notes.INTRO, sizing_mode="stretch_width"),
            self.caption,
            pn.pane.Markdown(self.form.param.preset.rx.pipe(lambda p: f"**Rotor:** {preset_label(p)}")),
            sections(
                (
                    "Campbell diagram: natural frequencies, critical speeds, stability",
                    gates["campbell"].around(campbell),
                ),
                ("Unbalance response (Bode)", gates["bode"].around(make=self._bode_card)),
                ("Run-up through the critical speed", gates["runup"].around(make=self._runup_card)),
                (
                    "Run-up analysis: spectrogram, order tracking, waterfall, full spectrum, orbit",
                    gates["analysis"].around(make=self._analysis_card),
                ),
                ("Floquet stability over speed and crack depth", gates["stability"].around(make=self._stability_card)),
            ),
            sizing_mode="stretch_width",
        )


@batched
def _set_busy(boxes: tuple[Any, ...], busy: bool) -> None:
    """Mark ``boxes`` busy or idle in one message (the run-up's two cards were two messages per key press,
    each a pass of the server over the page's models)."""
    for box in boxes:
        set_busy(box, busy)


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
    pn.extension()  # plotly.js: app.plotly_loader
    create_fe_app().servable(title=TITLE)
