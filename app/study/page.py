"""The Study page: parameter sweeps of the FE rotor in the browser (issue #10), :class:`StudyPage` and an app.

Pick one or two parameters and a metric in the sidebar and press *Run study*: the cases run through
:func:`rotorlab.sweep` in a worker thread (or two worker processes) while the event loop stays free; the
progress bar follows the finished cases and *Cancel* stops the study between cases (the finished ones are
kept). One parameter gives a line, two a heat map. Clicking a case shows it and calls
``StudyPage.on_open(values)`` with the case's swept values (SI, by parameter name: ``support_stiffness``,
``support_damping``, ``crack_depth``, ``acceleration``, ... as in :data:`app.study.forms.PARAMETERS`).
"""

from __future__ import annotations

import asyncio
import functools
import io
import tempfile
import threading
import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import holoviews as hv
import panel as pn
import panel_material_ui as pmui
import param
from panel_material_ui.template.base import Page

from app.common import link_url
from app.limits import apply_to_session, compute_pool
from app.study import compute, plots
from app.study.compute import StudyOutcome
from app.study.forms import MAX_CASES, METRICS, NONE, PARAMETERS, StudyForm
from app.updates import busy_capable, set_busy
from rotorlab.study import write_study

ASSETS = Path(__file__).resolve().parents[2] / "assets"
PRESET_FILE = ASSETS / "presets" / "paper001_support_study.toml"
TITLE = "rotorlab · parameter studies"
#: Seconds between two refreshes of the progress bar while a study runs.
POLL_INTERVAL = 0.25
#: Form fields kept in the URL (prefixed ``study_``, so they do not collide with another page's).
URL_FIELDS = [name for name in StudyForm.param if name.startswith("study_")]
INTRO = (
    "Parameter studies of the FE rotor: every case is a full analysis of the rotor with the swept values "
    f"(`rotorlab.sweep`), at most {MAX_CASES} cases per study. Choose the parameters and the metric in the sidebar "
    "and press **Run study**; click a point or a cell to open that case."
)
NOTE = r"""
**What to look for.** Each point or cell is one case: the rotor file with the swept values, run through the
chosen analysis, reduced to one number (e.g. the peak whirl radius r = max √(X² + Y²) at mid-span of a run-up
solved from M q̈ + (C + Ω G) q̇ + K q = F(t), paper 001 eq. 20). On a heat map the colorbar gives the value; grey
cells with a red cross are cases without a value (failed, diverged or cancelled; hover for the reason). Trends
to check: more support damping lowers the resonance peak; stiffer supports raise the critical speed; a deeper
crack lowers it and adds 2X. The camera icon of the toolbar saves the plot as PNG; the buttons below export
the whole study (CSV, one row a case, or NetCDF with units and the study's inputs).
"""


def load_preset(path: Path = PRESET_FILE) -> tuple[str, str, dict[str, Any]]:
    """(title, caption, form values) of a study preset file."""
    doc = tomllib.loads(path.read_text(encoding="utf-8"))
    return str(doc["study"]["title"]), str(doc["study"]["caption"]).strip(), dict(doc["form"])


class StudyPage(pn.viewable.Viewer):
    """The Study page: ``sidebar`` (what to study) and ``__panel__`` (progress, plot, case, export)."""

    outcome = param.ClassSelector(class_=StudyOutcome, default=None, allow_None=True, doc="The last study.")
    running = param.Boolean(default=False, doc="A study is running.")
    message = param.String(default="", doc="Why the last request did not run (empty if it did).")
    selected = param.String(default="", doc="Markdown of the clicked case.")
    caption = param.String(default="", doc="Caption of the loaded study preset.")

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        self.form = StudyForm()
        #: Called with the clicked case's swept values {parameter name: SI value}; set it to open the case
        #: elsewhere (app/main.py: the FE page). None: the case is only shown here.
        self.on_open: Callable[[dict[str, float]], None] | None = None
        self._stop = threading.Event()
        self._done, self._total, self._workers = 0, 0, 0
        self._generation = 0
        self.widgets = {name: self._widget(name) for name in self.form.param if name.startswith("study_")}
        self.progress = pmui.LinearProgress(value=0, variant="determinate", sizing_mode="stretch_width",
                                            description="Finished cases of the running study.")  # fmt: skip
        self.progress_text = pn.pane.Markdown("", sizing_mode="stretch_width")
        self.run_button = pmui.Button(label="Run study", variant="contained", sizing_mode="stretch_width")
        self.cancel_button = pmui.Button(label="Cancel", variant="outlined", disabled=True, sizing_mode="stretch_width")
        self.preset_button = pmui.Button(label="Paper 001 support study (Figs. 5–6)", variant="outlined",
                                         sizing_mode="stretch_width")  # fmt: skip
        self.run_button.on_click(self.run)
        self.cancel_button.on_click(self.cancel)
        self.preset_button.on_click(self.load_paper001)
        self.param.watch(self._buttons, "running")
        self.form.param.watch(self._unit_labels, ["study_x", "study_y"])
        self._unit_labels()
        self._plot_box = busy_capable(pn.Column(sizing_mode="stretch_width"))
        self.sidebar = pn.Column(
            pmui.Typography("Parameter study", variant="subtitle2"),
            self.preset_button,
            *[self.widgets[n] for n in ("study_preset", "study_metric")],
            pmui.Typography("Parameter 1", variant="subtitle2"),
            *[self.widgets[f"study_x{s}"] for s in ("", "_low", "_high", "_points", "_log")],
            pmui.Typography("Parameter 2", variant="subtitle2"),
            *[self.widgets[f"study_y{s}"] for s in ("", "_low", "_high", "_points", "_log")],
            pmui.Typography("Analysis", variant="subtitle2"),
            *[
                self.widgets[n]
                for n in (
                    "study_end_speed",
                    "study_acceleration",
                    "study_at_speed",
                    "study_stall_torque",
                    "study_crack_depth",
                    "study_crack_model",
                    "study_workers",
                )
            ],  # fmt: skip
            pn.pane.Markdown(
                pn.bind(self.plan_text, *[self.form.param[n] for n in self.widgets]), sizing_mode="stretch_width"
            ),  # fmt: skip
            pmui.Row(self.run_button, self.cancel_button, sizing_mode="stretch_width"),
            sizing_mode="stretch_width",
        )

    # -- widgets ---------------------------------------------------------------------------------------------------
    def _widget(self, name: str) -> Any:
        parameter = self.form.param[name]
        kinds: list[tuple[type, type]] = [
            (param.Selector, pmui.Select), (param.Boolean, pmui.Switch), (param.Integer, pmui.IntInput),
            (param.Number, pmui.FloatInput),
        ]  # fmt: skip
        widget_type = next(w for p, w in kinds if isinstance(parameter, p))
        return widget_type.from_param(parameter, sizing_mode="stretch_width")

    def _unit_labels(self, *_: Any) -> None:
        for axis, which in (("x", 1), ("y", 2)):
            name = getattr(self.form, f"study_{axis}")
            unit = "" if name == NONE else f" [{PARAMETERS[name].unit}]"
            for end, word in (("low", "from"), ("high", "to")):
                self.widgets[f"study_{axis}_{end}"].label = f"parameter {which} {word}{unit}"
            for suffix in ("_low", "_high", "_points", "_log"):
                self.widgets[f"study_{axis}{suffix}"].disabled = name == NONE

    def _buttons(self, *_: Any) -> None:
        self.run_button.disabled = self.preset_button.disabled = self.running
        self.cancel_button.disabled = not self.running

    def plan_text(self, *_: Any) -> str:
        """Markdown: the number of cases and the estimated time, or why the study cannot run."""
        try:
            study = compute.request(self.form)
        except ValueError as exc:
            return f"**Cannot run:** {exc}"
        family = self.form.family()
        seconds = study.n_cases * family.cost / max(1, study.workers)
        return (f"**{study.n_cases} cases** (at most {MAX_CASES}) · {family.label} · about {seconds:.2g} s "
                "(measured per-case cost on 2 cores; worker processes add ~5 s to start)")  # fmt: skip

    # -- running ---------------------------------------------------------------------------------------------------
    def load_paper001(self, *_: Any) -> None:
        """Fill the form with paper 001's support study (the preset file) and run it."""
        _title, caption, values = load_preset()
        first = {k: values.pop(k) for k in ("study_x", "study_y") if k in values}
        self.form.param.update(**first)  # their watchers reset the ranges: set those after
        self.form.param.update(**values)
        self.caption = caption
        self.run()

    def _progress(self, done: int, total: int) -> None:
        """Called by rotorlab.sweep after every case, in the thread that runs it."""
        self._done, self._total = done, total

    def _show_progress(self) -> None:
        done, total = self._done, max(self._total, 1)
        self.progress.value = round(100.0 * done / total)
        state = "finished" + ("; running…" if self.running else "")
        text = f"{done} of {self._total} cases {state} ({self.progress.value} %)"
        if self.running and done == 0 and self._workers:
            text += f" · starting {self._workers} worker processes (each loads rotorlab and compiles its kernels)"
        self.progress_text.object = text

    def cancel(self, *_: Any) -> None:
        """Stop the running study after the cases in progress (their results are kept)."""
        self._stop.set()

    def run(self, *_: Any) -> None:
        """Start the study of the form; in a server session off the event loop, else here and now."""
        if self.running:
            return
        try:
            study = compute.request(self.form)
        except ValueError as exc:
            self.message = str(exc)
            return
        self.message = ""
        self._stop = stop = threading.Event()
        self._generation += 1
        generation = self._generation
        self._done, self._total, self._workers = 0, study.n_cases, study.workers
        self.running = True
        self._show_progress()
        doc = pn.state.curdoc
        if doc is None or doc.session_context is None:  # no server session (tests, notebooks): compute here
            self._finish(compute.run_study(study, progress=self._progress, cancel=stop.is_set))
            return
        set_busy(self._plot_box, True)

        async def job() -> None:
            # in the app's shared, bounded compute pool (app.limits); not under its per-request time budget:
            # a study shows its progress and the user may cancel it
            work = functools.partial(compute.run_study, study, progress=self._progress, cancel=stop.is_set)
            # After each await the views are changed only through apply_to_session (the document lock, and
            # nothing at all once the session is closed); a closed session's study is cancelled.
            task = asyncio.get_running_loop().run_in_executor(compute_pool(), work)
            while not task.done():
                await asyncio.wait({task}, timeout=POLL_INTERVAL)
                if not apply_to_session(doc, self._show_progress):
                    stop.set()  # the browser left: free the pool after the running case
            if generation != self._generation:
                return
            try:
                outcome = task.result()
            except Exception as exc:  # an error outside the cases (the cases themselves never raise)
                apply_to_session(doc, self._failed, f"The study stopped: {type(exc).__name__}: {exc}")
                return
            apply_to_session(doc, self._finished, generation, outcome)

        pn.state.execute(job)

    def _failed(self, message: str) -> None:
        self.message = message
        self.running = False
        set_busy(self._plot_box, False)

    def _finished(self, generation: int, outcome: StudyOutcome) -> None:
        if generation == self._generation:  # not replaced by a newer study while waiting for the tick
            self._finish(outcome)
            set_busy(self._plot_box, False)

    def _finish(self, outcome: StudyOutcome) -> None:
        self.running = False
        self._show_progress()
        self.selected = ""
        self.outcome = outcome

    # -- views -----------------------------------------------------------------------------------------------------
    def figure(self, outcome: StudyOutcome | None, metric: str) -> pn.viewable.Viewable:
        """The plot of ``outcome`` (``metric`` if it has it, else its own), clickable, or a placeholder."""
        if outcome is None:
            return pn.pane.Markdown("*No study yet: press **Run study**, or load the paper 001 preset.*")
        shown = metric if metric in outcome.dataset else outcome.request.metric
        z, _ = plots.values(outcome, shown)
        if not (z == z).any():
            return pn.pane.Alert(f"No case has a value: {plots.summary(outcome)}", alert_type="warning")
        overlay = plots.study_plot(outcome, shown)
        tap = hv.streams.Tap(source=overlay, x=None, y=None)
        tap.add_subscriber(lambda x, y: self.open_at(x, y))
        note = "" if shown == metric else (f"*{METRICS[metric].label} is not in this study: press Run study. "
                                           f"Shown: {METRICS[shown].label}.*")  # fmt: skip
        return pn.Column(pn.pane.Markdown(note), pn.pane.HoloViews(overlay), sizing_mode="stretch_width")

    def open_at(self, x: float | None, y: float | None) -> dict[str, float] | None:
        """Open the case nearest a click at (x, y) (display units): show it and call ``on_open``."""
        outcome = self.outcome
        if outcome is None or x is None:
            return None
        index = plots.nearest_case(outcome.request, x, y)
        if index is None:
            return None
        values = compute.case_values(outcome.request, index)
        self.selected = plots.case_text(outcome, index)
        if self.on_open is not None:
            self.on_open(values)
        return values

    def _download(self, suffix: str) -> io.BytesIO:
        if self.outcome is None:
            return io.BytesIO(b"")
        with tempfile.TemporaryDirectory() as folder:
            path = write_study(self.outcome.dataset, Path(folder) / f"study{suffix}")
            return io.BytesIO(path.read_bytes())

    def downloads(self) -> pmui.Row:
        """CSV (one row a case) and NetCDF (the dataset with units and inputs) of the last study."""
        buttons = []
        for suffix, label, what in ((".csv", "CSV", "the study, one row a case"),
                                    (".nc", "NetCDF", "the study dataset (units and inputs)")):  # fmt: skip
            button = pmui.FileDownload(callback=functools.partial(self._download, suffix), embed=False,
                                       filename=f"rotorlab_study{suffix}", label=label,
                                       description=f"Download {what}.", sizing_mode="stretch_width")  # fmt: skip
            button.variant = "outlined"  # after construction: with both, Panel 1.9 warns about button_style
            buttons.append(button)
        return pmui.Row(*buttons, sizing_mode="stretch_width")

    def __panel__(self) -> pn.viewable.Viewable:
        self._plot_box[:] = [
            pn.pane.Markdown(self.param.caption, sizing_mode="stretch_width"),
            pn.panel(pn.bind(self.figure, self.param.outcome, self.form.param.study_metric)),
            pn.pane.Markdown(self.param.selected, sizing_mode="stretch_width"),
            pn.pane.Markdown(
                self.param.outcome.rx.pipe(lambda o: "" if o is None else plots.summary(o)), sizing_mode="stretch_width"
            ),  # fmt: skip
        ]
        url_alert = link_url(self.form, URL_FIELDS)
        alert = pmui.Alert(self.param.message, alert_type="warning", sizing_mode="stretch_width",
                           visible=self.param.message.rx.pipe(bool))  # fmt: skip
        return pmui.Column(
            pn.pane.Markdown(INTRO, sizing_mode="stretch_width"),
            url_alert,
            alert,
            pmui.Row(self.progress, self.progress_text, sizing_mode="stretch_width"),
            pmui.Card(self._plot_box, title="Study", collapsible=False, sizing_mode="stretch_width", margin=(5, 5)),
            self.downloads(),
            pn.pane.Markdown(NOTE, sizing_mode="stretch_width"),
            sizing_mode="stretch_width",
        )


def create_study_app(on_open: Callable[[dict[str, float]], None] | None = None) -> Page:
    """A standalone page with only the Study page (for its tests and ``panel serve app/study/page.py``).

    ``on_open`` becomes the page's :attr:`StudyPage.on_open` (a test records the opened cases with it).
    """
    study = StudyPage()
    study.on_open = on_open
    return Page(
        title=TITLE,
        sidebar=[study.sidebar],
        main=[study],
        sidebar_width=330,
        logo=str(ASSETS / "logo.svg"),
        favicon=str(ASSETS / "logo.svg"),
    )


if pn.state.served:
    create_study_app().servable(title=TITLE)
