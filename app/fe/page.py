"""The finite-element rotor page (paper 001): sidebar controls and the Campbell, unbalance, run-up and 3D views.

``FERotorPage`` is a Viewer whose ``__panel__`` is the main area and whose ``sidebar`` holds the controls, so
``app/main.py`` can mount it next to the de Laval page; ``create_fe_app()`` serves it alone. Two copies of the
form exist: the *live* one follows every slider movement and drives the cheap views (Campbell diagram,
unbalance response, ~0.3 s); the *settled* one follows a slider when it is released (``value_throttled``) and
drives the run-up, which is computed off the event loop with a busy indicator, the newest request winning.
"""

from __future__ import annotations

import contextlib
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import holoviews as hv
import numpy as np
import panel as pn
import panel_material_ui as pmui
import param
from panel_material_ui.template.base import Page

from app.common import download_buttons, link_url
from app.fe import analysis_plots, compute, notes, plots
from app.fe.analysis import RunUpAnalysis, analyse
from app.fe.compute import RunUp
from app.fe.forms import FERotorForm, FESettings, preset_label, register_upload, rotor_data
from app.fe.presets import figure_presets
from app.forms import field_names
from app.limits import MAX_ELEMENTS, MAX_UPLOAD_BYTES, BudgetExceeded, run_within_budget
from app.units import m_to_mm, rad_s_to_rpm, rpm_to_rad_s
from rotorlab.analyses.campbell import CampbellResult
from rotorlab.analyses.stability import StabilityMapResult
from rotorlab.io import RotorFileError, load_rotor, parse_rotor_file

ASSETS = Path(__file__).resolve().parents[2] / "assets"
TITLE = "rotorlab · cracked FE rotor"
_WIDGETS: dict[type[param.Parameter[Any]], type[Any]] = {
    param.Number: pmui.FloatSlider,
    param.Selector: pmui.Select,
    param.Boolean: pmui.Switch,
    param.Integer: pmui.IntSlider,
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


class Notice:
    """A message shown in a Markdown pane (``box``), empty while hidden: an Alert whose ``visible`` or whose
    container changed after the first render did not appear in the browser (panel-material-ui 0.16)."""

    STYLES = {
        "error": {"color": "#5f2120", "background": "#fdeded", "border-left": "4px solid #d32f2f"},
        "warning": {"color": "#663c00", "background": "#fff4e5", "border-left": "4px solid #ed6c02"},
    }

    def __init__(self, title: str, kind: str) -> None:
        self.title, self._text, self._shown = title, "", False
        style = {**self.STYLES[kind], "padding": "0 8px", "border-radius": "4px"}
        self.box = pn.pane.Markdown("", sizing_mode="stretch_width", styles=style, visible=True)
        self._style = style

    def _render(self) -> None:
        self.box.object = f"**{self.title}.** {self._text}" if self._shown else ""
        self.box.styles = self._style if self._shown else {}

    @property
    def object(self) -> str:
        """The message (Markdown)."""
        return self._text

    @object.setter
    def object(self, text: str) -> None:
        self._text = text
        self._render()

    @property
    def visible(self) -> bool:
        """Whether the message is shown."""
        return self._shown

    @visible.setter
    def visible(self, show: bool) -> None:
        self._shown = bool(show)
        self._render()


#: URL query prefix of this page's fields: several pages share one document (``crack_depth`` elsewhere).
URL_PREFIX = "fe_"
NO_FIGURE = ""


def _clone(parameter: param.Parameter[Any]) -> param.Parameter[Any]:
    """A new parameter with the type, default, bounds and options of ``parameter`` (param cannot share one)."""
    kw: dict[str, Any] = {"default": parameter.default, "label": parameter.label, "doc": parameter.doc}
    if isinstance(parameter, param.Number):
        kw.update(bounds=parameter.bounds, step=parameter.step)
    if isinstance(parameter, param.Selector):
        kw.update(objects=dict(parameter.names) if parameter.names else list(parameter.objects))
    return type(parameter)(**kw)


#: The URL fields: every form field under a prefixed name, validated by the same bounds (app.common.link_url).
FIELDS = tuple(field_names(FERotorForm))
FEURLState = type("FEURLState", (param.Parameterized,), {URL_PREFIX + n: _clone(FERotorForm.param[n]) for n in FIELDS})


def _mirror(form: FERotorForm) -> param.Parameterized:
    """An FEURLState kept equal to ``form`` both ways (an uploaded preset is not a URL value: it stays out)."""
    state = FEURLState()

    def to_form(*events: param.parameterized.Event) -> None:
        form.param.update(**{e.name[len(URL_PREFIX) :]: e.new for e in events})

    def to_state(*events: param.parameterized.Event) -> None:
        for e in events:
            with contextlib.suppress(ValueError):  # an upload's key: not shareable by link
                setattr(state, URL_PREFIX + e.name, e.new)

    for name in FIELDS:
        with contextlib.suppress(ValueError):
            setattr(state, URL_PREFIX + name, getattr(form, name))
    state.param.watch(to_form, [URL_PREFIX + n for n in FIELDS])
    form.param.watch(to_state, list(FIELDS))
    return state


class FERotorPage(pn.viewable.Viewer):
    """The FE rotor page: ``sidebar`` (controls) and ``__panel__`` (the views)."""

    runup = param.Parameter(default=None, doc="RunUpViews of the settled form (run-up, healthy, analyses).")
    stability = param.Parameter(default=None, doc="(StabilityMapResult, settings) of the settled form, or None.")

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        #: Live form: follows every slider movement (Campbell, unbalance response, mode shape).
        self.form = FERotorForm()
        #: Settled form: follows a slider when it is released (the run-up and its analysis).
        self.settled = FERotorForm(**_values(self.form))
        self.widgets: dict[str, Any] = {name: self._widget(name) for name in field_names(self.form)}
        self._generations: dict[str, int] = {}
        self.runup_alert = Notice("The run-up could not be shown", "error")
        self.stability_alert = Notice("The stability map could not be computed", "warning")
        self._runup_box = pmui.Column(sizing_mode="stretch_width")
        self._analysis_box = pmui.Column(sizing_mode="stretch_width")
        self._stability_box = pmui.Column(sizing_mode="stretch_width")
        self.runup = runups(self.settled.current(), self.settled.compare)
        self._stability_inputs: object = None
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
        self.url_alert = link_url(_mirror(self.form), [URL_PREFIX + n for n in FIELDS])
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

    def _job(self, name: str, boxes: tuple[Any, ...], fn: Any, args: tuple[Any, ...], done: Any) -> None:
        """``done(fn(*args))`` off the event loop in a server session (busy ``boxes``, newest request wins),
        at once otherwise (tests, notebooks); an error or the server's time budget reaches ``done`` as an
        exception."""
        self._generations[name] = generation = self._generations.get(name, 0) + 1
        doc = pn.state.curdoc
        if doc is None or doc.session_context is None:
            done(_attempt(fn, *args))
            return
        for box in boxes:
            box.loading = True

        async def job() -> None:
            try:
                result = await run_within_budget(_attempt, fn, *args)
            except BudgetExceeded as exc:
                result = exc
            if generation == self._generations[name]:  # a newer request owns the view
                done(result)
                for box in boxes:
                    box.loading = False

        pn.state.execute(job)

    def _request_runup(self, *_: Any) -> None:
        settings, compare = self.settled.current(), self.settled.compare
        self._job("runup", (self._runup_box, self._analysis_box), runups, (settings, compare), self._show)

    def _request_stability(self, *_: Any) -> None:
        """Recompute the stability map when its inputs changed (not the crack depth or the drive) and the
        rotor is cracked; the map is shown once per page, the first time on the first cracked settings."""
        settings = self.settled.current()
        inputs = compute._stability_key(settings)
        if not settings.cracked or inputs == self._stability_inputs:
            if self.stability is not None:
                self.stability = (self.stability[0], settings)  # move the current-depth line
            return
        self._stability_inputs = inputs
        self._job("stability", (self._stability_box,), _stability, (settings,), self._show_stability)

        # -- exports: the plotted data as tables, the inputs as a rotor file with the form values ---------------------

    def parameters(self) -> dict[str, Any]:
        """The live settings as a rotor file (SI) whose ``[meta.form]`` holds the page's form values."""
        return {**rotor_data(self.form.current()), "meta": {"form": _values(self.form)}}

    def campbell_tables(self) -> dict[str, dict[str, Any]]:
        """Campbell diagram: tracked frequencies [Hz] per mode vs speed [rpm], and the critical speeds."""
        cr = compute.campbell(self.form.current())
        table = {"speed [rpm]": rad_s_to_rpm(np.asarray(cr.speeds, dtype=float))}
        for j in range(cr.frequencies.shape[1]):
            table[f"mode {j + 1} [Hz]"] = plots.hz(cr.frequencies[:, j])
        crit = cr.critical_speeds
        return {
            "frequencies": table,
            "critical_speeds": {
                "harmonic [-]": [c.harmonic for c in crit], "whirl [-]": [c.whirl for c in crit],
                "speed [rpm]": [rad_s_to_rpm(c.speed) for c in crit],
                "frequency [Hz]": [float(plots.hz(c.frequency)) for c in crit],
            },
        }  # fmt: skip

    def unbalance_tables(self) -> dict[str, dict[str, Any]]:
        """Unbalance response at the output node: amplitude [mm] and phase [deg] of X and Y vs speed [rpm]."""
        settings = self.form.current()
        ur = compute.unbalance_response(settings)
        node = compute.output_node(compute.build_rotor(settings, healthy=True), settings)
        x, y = np.asarray(ur.x[:, node]), np.asarray(ur.y[:, node])
        return {"unbalance_response": {
            "speed [rpm]": rad_s_to_rpm(np.asarray(ur.speeds, dtype=float)),
            "|X| [mm]": m_to_mm(np.abs(x)), "phase X [deg]": np.degrees(np.angle(x)),
            "|Y| [mm]": m_to_mm(np.abs(y)), "phase Y [deg]": np.degrees(np.angle(y)),
        }}  # fmt: skip

    def runup_tables(self) -> dict[str, dict[str, Any]]:
        """The settled run at the output node: time series, envelope and order tracks."""
        views = self.runup
        tr, j = views.run.result, views.run.node
        speed, radius = plots.envelope(views.run)
        track = views.analysis.orders
        orders = {"speed [rpm]": rad_s_to_rpm(np.asarray(track.speed))}
        for k, order in enumerate(track.orders):
            if order > 0:
                orders[f"{order:g}X amplitude [mm]"] = m_to_mm(track.amplitude[:, k])
                orders[f"{order:g}X phase [deg]"] = np.degrees(track.phase[:, k])
        return {
            "time_series": {
                "time [s]": tr.t, "speed [rpm]": rad_s_to_rpm(np.asarray(tr.speed, dtype=float)),
                "X [mm]": m_to_mm(tr.x[:, j]), "Y [mm]": m_to_mm(tr.y[:, j]),
            },
            "envelope": {"speed [rpm]": rad_s_to_rpm(speed), "orbit radius [mm]": m_to_mm(radius)},
            "orders": orders,
        }  # fmt: skip

    def _downloads(self, stem: str, tables: Any) -> Any:
        with warnings.catch_warnings():  # app.common passes variant= to pmui.FileDownload (reported to the lead)
            warnings.filterwarnings("ignore", "Both 'variant' and 'button_style'", PendingDeprecationWarning)
            return download_buttons(stem, tables, self.parameters)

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
    def mode_shape(settings: FESettings, number: int, speed_rpm: float) -> dict[str, Any]:
        """Plotly figure of mode ``number`` (1-based) at ``speed_rpm`` [rpm] of the live settings."""
        modal = compute.modal(settings, rpm_to_rad_s(float(speed_rpm)))
        return plots.mode_figure(modal, min(int(number), modal.natural_frequencies.size) - 1)

    @staticmethod
    def stability_view(state: tuple[StabilityMapResult, FESettings] | None) -> hv.Overlay:
        """The stability map with the current depth, or an empty map until a crack is set."""
        if state is None:
            return hv.Overlay([hv.Text(0.5, 0.5, "Set a crack depth a/D > 0 to compute the stability map.")]).opts(
                hv.opts.Overlay(responsive=True, height=plots.PLOT_HEIGHT - 40, title="Floquet stability map"),
                hv.opts.Text(text_font_size="14pt"),
            )  # fmt: skip
        return plots.stability_plot(state[0], state[1].crack_depth)

    @staticmethod
    def orbit(views: RunUpViews, which: str) -> hv.Overlay:
        """The run-up orbit at the output node, raw or filtered to ``which``, healthy overlaid."""
        return analysis_plots.keyphasor_orbit_plot(views.analysis, which, views.healthy_analysis)

    def _dmap(self, fn: Any, *refs: Any, stretch: bool = True) -> pn.pane.HoloViews:
        return pn.pane.HoloViews(hv.DynamicMap(pn.bind(fn, *refs)), sizing_mode="stretch_width" if stretch else None)

    def _runup_views(self) -> list[Any]:
        run = self.param.runup
        return [
            self.runup_alert.box,
            pn.pane.Markdown(run.rx.pipe(lambda v: runup_readout(v.run, v.healthy)), sizing_mode="stretch_width"),
            self._dmap(lambda v: plots.envelope_plot(v.run, v.healthy), run),
            pn.pane.Markdown(run.rx.pipe(drive_readout), sizing_mode="stretch_width"),
            self._dmap(lambda v: plots.speed_plot(v.run, v.healthy, v.critical), run),
            pn.pane.Markdown(notes.DRIVE, sizing_mode="stretch_width"),
            self._dmap(lambda v: plots.waveform_plot(v.run), run),
            pn.pane.Markdown(notes.RUNUP, sizing_mode="stretch_width"),
            pmui.Row(
                pn.pane.Plotly(run.rx.pipe(lambda v: plots.shaft_figure(v.run, v.healthy)),
                               sizing_mode="stretch_width", name="fe_shaft"),
                pn.pane.Plotly(pn.bind(self.mode_shape, self.form.param.settings, self.form.param.mode_number,
                                       self.form.param.mode_speed), sizing_mode="stretch_width", name="fe_mode"),
                sizing_mode="stretch_width",
            ),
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
            self._downloads("fe_campbell", self.campbell_tables),
            sizing_mode="stretch_width",
        )
        bode = pmui.Column(
            *[self._dmap(self.bode, self.form.param.settings, i) for i in (0, 1)],
            pn.pane.Markdown(notes.BODE, sizing_mode="stretch_width"),
            self._downloads("fe_unbalance_response", self.unbalance_tables),
            sizing_mode="stretch_width",
        )
        self._runup_box[:] = [*self._runup_views(), self._downloads("fe_runup", self.runup_tables)]
        self._analysis_box[:] = self._analysis_views()
        self._stability_box[:] = [
            self.stability_alert.box,
            # replaced, not patched: its first content is a text and the map changes rarely
            pn.pane.HoloViews(pn.bind(self.stability_view, self.param.stability), sizing_mode="stretch_width"),
            pn.pane.Markdown(self.param.stability.rx.pipe(stability_readout), sizing_mode="stretch_width"),
            pn.pane.Markdown(notes.STABILITY, sizing_mode="stretch_width"),
        ]  # fmt: skip
        return pmui.Column(
            self.url_alert,
            pn.pane.Markdown(notes.INTRO, sizing_mode="stretch_width"),
            self.caption,
            pn.pane.Markdown(self.form.param.preset.rx.pipe(lambda p: f"**Rotor:** {preset_label(p)}")),
            _card("Campbell diagram: natural frequencies, critical speeds, stability", campbell),
            _card("Unbalance response (Bode)", bode),
            _card("Run-up through the critical speed", self._runup_box),
            _card("Run-up analysis: spectrogram, order tracking, waterfall, full spectrum, orbit", self._analysis_box),
            _card("Floquet stability over speed and crack depth", self._stability_box),
            sizing_mode="stretch_width",
        )


def accept_upload(filename: str, raw: bytes) -> str:
    """Validate an uploaded rotor file (size, UTF-8 TOML, every key by ``load_rotor``, supports present) and
    register it; returns its preset key. Raises RotorFileError or ValueError with a message naming the key."""
    if len(raw) > MAX_UPLOAD_BYTES:
        raise ValueError(f"the file has {len(raw):,} bytes; at most {MAX_UPLOAD_BYTES:,} are accepted")
    data = parse_rotor_file(raw, max_bytes=MAX_UPLOAD_BYTES)
    load_rotor(data, max_elements=MAX_ELEMENTS)
    if not data.get("bearing"):
        raise ValueError("[[bearing]] is missing: the FE page needs at least one support (its sliders set them)")
    key = register_upload(filename, data)
    load_rotor(rotor_data(FESettings(preset=key)), max_elements=MAX_ELEMENTS)  # with the page's supports
    return key


def _attempt(fn: Any, *args: Any) -> Any:
    """``fn(*args)`` or the error it raised (shown by the page instead of a traceback)."""
    try:
        return fn(*args)
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
        return exc


def _stability(settings: FESettings) -> tuple[StabilityMapResult, FESettings]:
    return compute.stability_map(settings), settings


def stability_readout(state: tuple[StabilityMapResult, FESettings] | None) -> str:
    """Markdown: where the map is unstable, and the least stable cell, with the cost of the map."""
    if state is None:
        return "The map is computed when the rotor has a crack (its inputs: supports, crack position and model)."
    sm, settings = state
    k = np.unravel_index(int(np.argmax(sm.growth_rate)), sm.growth_rate.shape)
    worst = (f"least stable: growth {sm.growth_rate[k]:.3g} 1/s (|μ| = {sm.spectral_radius[k]:.4f}) at "
             f"{rad_s_to_rpm(sm.speeds[k[1]]):,.0f} rpm, a/D = {sm.depth_ratios[k[0]]:.2f}")  # fmt: skip
    cells = int(sm.unstable.sum())
    row = int(np.argmin(np.abs(sm.depth_ratios - settings.crack_depth)))
    here = "unstable" if sm.unstable[row].any() else "stable"
    return (f"**Unstable cells:** {cells} of {sm.unstable.size} · {worst} · at a/D ≈ {sm.depth_ratios[row]:.2f} "
            f"(nearest the current {settings.crack_depth:.2f}) the rotor is **{here}** over the sweep.")  # fmt: skip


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
