"""rotorlab's Panel app: ``panel serve app/main.py``.

The template is ``panel_material_ui.Page``: Panel 1.9 depends on panel-material-ui, so it costs no extra
package; it is the maintained successor of the classic templates, has a collapsible sidebar, a light/dark
toggle and responsive layout, and its widgets carry ARIA labels (the browser tests find the crack-depth
slider by its label, as a screen reader would).
"""

from __future__ import annotations

import math
import sys
import warnings
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

_ROOT = Path(__file__).resolve().parent.parent
if str(_ROOT) not in sys.path:  # `panel serve app/main.py` puts only app/ on sys.path
    sys.path.insert(0, str(_ROOT))

import panel as pn  # noqa: E402
import panel_material_ui as pmui  # noqa: E402
import param  # noqa: E402
from panel.util import edit_readonly  # noqa: E402
from panel_material_ui.template.base import Page  # noqa: E402

from app.common import download_buttons, link_url, sections  # noqa: E402
from app.forms import field_names  # noqa: E402
from app.units import m_to_mm, rad_s_to_rpm  # noqa: E402
from app.views.campbell import CampbellView, StabilityView, eigen_pair  # noqa: E402
from app.views.forced import ForcedResponseView, forced_pair  # noqa: E402
from app.views.presets import PRESETS  # noqa: E402
from app.views.sidebar import ControlPanel  # noqa: E402
from app.views.status import StatusArea  # noqa: E402
from app.views.time_response import TimeResponseView, time_results  # noqa: E402

ASSETS = _ROOT / "assets"
TITLE = "rotorlab · cracked-rotor laboratory"
INTRO = (
    "A de Laval rotor (disc of 3 kg at mid-span of a 1 m shaft of 20 mm diameter) with an open transverse "
    "crack at mid-span, after Papadopoulos & Dimarogonas, *J. Sound Vib.* 117 (1987) 81-93. Move the "
    "sliders: the eigenvalue, stability and forced-response diagrams follow at once, the time response when "
    "a slider is released."
)
ABOUT = """
**How to use.** Pick a model in the sidebar; open a view's card with the arrow at its right (several can be open; a
card is drawn when it is first opened, which keeps the first page quick, and only the cards on the screen follow
the controls: one you scroll to catches up at once). Move a slider with the mouse, or click its thumb and use the
arrow keys; the info icon of a control says what it does and its range. Cheap views (eigenvalues, forced response)
follow a slider while it moves, the time response follows when it is released (a "computing…" badge shows over a
view whose new result takes longer than 0.3 s). *Presets* reproduce the paper's figures, with a caption. In a
plot: drag to pan, scroll to zoom, click a legend entry to hide its curve; the toolbar's save button (the camera of
the 3D view) exports a PNG, *Export* downloads the data (CSV, JSON) and the inputs (TOML). The address bar holds the
model and every control: copy it to share the view. A value of a link that is not valid, or a result that could
not be computed, is reported above the views.
"""
#: The models a user can pick, in the order shown; the key is also the ``model`` value of the URL query.
#: A page is added with one entry here and one builder in PAGE_BUILDERS.
MODELS = {
    "delaval": "Open-crack de Laval rotor (paper 000)",
    "fe": "FE rotor on flexible supports (paper 001)",
    "cardan": "Cardan twin-rotor in fluid (paper 002)",
    "study": "Parameter study (sweeps of the FE rotor)",
}

pn.extension()  # not "plotly": app.plotly_loader fetches plotly.js once the page is drawn


def _card(title: str, *body: Any) -> pmui.Card:
    return pmui.Card(*body, title=title, collapsible=False, sizing_mode="stretch_width", margin=(5, 5))


class DeLavalPage:
    """The de Laval page (paper 000): ``sidebar`` with its controls and ``main`` with its views."""

    def __init__(self) -> None:
        self.status = StatusArea("Not computed or not shown")
        self.controls = controls = ControlPanel()
        live = {"rotor": controls.rotor, "run": controls.run, "status": self.status}
        settled = {"rotor": controls.settled_rotor, "run": controls.settled_run, "status": self.status}
        self.url_alert = self._link_url()
        self.campbell = CampbellView(**live)
        self.stability = StabilityView(**live, settled_rotor=controls.settled_rotor, settled_run=controls.settled_run)
        self.forced = ForcedResponseView(**live)
        self.time = TimeResponseView(**settled)
        self.caption = pn.pane.Markdown("", sizing_mode="stretch_width", name="preset caption")
        presets = pmui.Row(*[self._preset_button(key) for key in PRESETS], sizing_mode="stretch_width")
        with warnings.catch_warnings():  # pmui 0.16's FileDownload warns that its own default button_style is
            warnings.simplefilter("ignore", PendingDeprecationWarning)  # deprecated, whatever variant is given
            exports = download_buttons("rotorlab_delaval", self.tables, self.parameters)
        self.sidebar = pn.Column(controls, sizing_mode="stretch_width")
        self.main = pmui.Column(
            self.url_alert,
            self.status,
            pn.pane.Markdown(INTRO, sizing_mode="stretch_width"),
            _card("Presets: the figures of paper 000", presets, self.caption),
            sections(
                ("Eigenvalues and stability (Campbell diagram)", self.campbell),
                ("Stability map over speed × crack depth", self.stability),
                ("Forced response: unbalance and disc weight", self.forced),
                ("Time response at the operating speed: orbit, 3D trajectory, spectrum", self.time),
            ),
            _card("Export", pn.pane.Markdown("The plotted data (CSV, one file per table in a zip; JSON with the "
                                             "parameters) and the inputs (TOML)."), exports),
            sizing_mode="stretch_width",
        )  # fmt: skip

    def _link_url(self) -> pmui.Alert:
        """Every field of both settled forms in the URL query; the live forms take the validated values.

        Settled: a slider's value reaches the link when it is released, not at every step of a drag (rewriting
        the query string was 9 % of the event loop's time in the load test, ``benchmarks/bench_load.py``).
        """
        controls = self.controls
        alerts = [link_url(form, field_names(form)) for form in (controls.settled_rotor, controls.settled_run)]
        controls.follow_settled()
        alert = alerts[0]
        alert.severity = "warning"  # pmui's Alert shows `severity` (default "success", a green tick)
        problems = [a.object for a in alerts if a.visible]
        if problems:
            alert.object, alert.visible = "\n".join(problems), True
        return alert

    def _preset_button(self, key: str) -> pmui.Button:
        preset = PRESETS[key]
        # No tooltip: MUI makes a tooltip the button's accessible name, which must stay its label.
        button = pmui.Button(label=preset.label, variant="outlined")
        button.on_click(lambda _event: self.apply_preset(key))
        return button

    def apply_preset(self, key: str) -> None:
        """Set the forms to a preset's values and show its caption."""
        preset = PRESETS[key]
        self.controls.rotor.param.update(**preset.rotor)
        self.controls.run.param.update(**preset.run)
        self.controls.settle()
        self.caption.object = preset.caption

    def parameters(self) -> dict[str, Any]:
        """The inputs: the form fields in display units and the SI rotor (for the TOML and JSON exports)."""
        rotor, run = self.controls.rotor, self.controls.run
        si = self.controls.rotor.to_params()
        return {
            "model": "delaval",
            "controls": {**{n: getattr(rotor, n) for n in field_names(rotor)},
                         **{n: list(v) if isinstance(v := getattr(run, n), tuple) else v for n in field_names(run)}},
            "rotor_si": {"mass": si.mass, "length": si.length, "radius": si.radius,
                         "youngs_modulus": si.youngs_modulus, "poisson_ratio": si.poisson_ratio,
                         "crack_depth": si.crack_depth, "damping_ratio": si.damping_ratio,
                         "eccentricities": list(si.eccentricities), "gravity": si.gravity},
        }  # fmt: skip

    def tables(self) -> dict[str, dict[str, Any]]:
        """The plotted results as tables (columns with units): eigenvalues, forced response, time response."""
        rotor, run = self.controls.rotor.to_params(), self.controls.run.current_settings()
        eig, _ = eigen_pair(rotor, run)
        fr, _ = forced_pair(rotor, run)
        tr = time_results(self.controls.settled_rotor.to_params(), self.controls.settled_run.current_settings())
        eigen = {"speed [rpm]": rad_s_to_rpm(eig.speeds)}
        for j in range(eig.stationary_frequencies.shape[1]):
            eigen[f"lambda_{j + 1} stationary [cpm]"] = rad_s_to_rpm(eig.stationary_frequencies[:, j])
            eigen[f"growth_{j + 1} [1/s]"] = eig.growth_rates[:, j]
        forced = {"speed [rpm]": rad_s_to_rpm(fr.speeds)}
        for j, name in enumerate(("xi", "eta", "u")):
            forced[f"unbalance {name} [mm]"] = m_to_mm(fr.unbalance[:, j])
            forced[f"weight {name} [mm]"] = m_to_mm(fr.gravity[:, j])
        r = tr.response
        time = {"t [s]": r.t, "x [mm]": m_to_mm(r.x), "y [mm]": m_to_mm(r.y), "z [mm]": m_to_mm(r.z)}
        return {"eigenvalues": eigen, "forced_response": forced, "time_response": time}


def _build_delaval() -> tuple[Any, Any]:
    page = DeLavalPage()
    return page.sidebar, page.main


def _build_fe() -> tuple[Any, Any]:
    from app.fe.page import FERotorPage

    page = FERotorPage()
    return page.sidebar, page


def _build_cardan() -> tuple[Any, Any]:
    from app.cardan.page import CardanPage

    page = CardanPage()
    return page.sidebar, page


#: One builder per key of MODELS: () -> (sidebar, main). A page module is imported by its builder, on first
#: use (each costs start-up time). A 4th page: ``MODELS["study"] = "..."`` and ``PAGE_BUILDERS["study"] = ...``.
def _build_study() -> tuple[Any, Any]:
    from app.study.page import StudyPage

    page = StudyPage()
    return page.sidebar, page


PAGE_BUILDERS: dict[str, Callable[[], tuple[Any, Any]]] = {
    "delaval": _build_delaval,
    "fe": _build_fe,
    "cardan": _build_cardan,
    "study": _build_study,
}
#: How a study case's swept values (SI, by the Study page's parameter names) become FE page fields (display
#: units): field name and conversion. Parameters without an FE control (study speed, viscosity...) are listed
#: as not transferred.
_STUDY_TO_FE: dict[str, tuple[str, Callable[[float], float]]] = {
    "support_stiffness": ("log_support_stiffness", lambda k: math.log10(k) if k > 0.0 else -math.inf),
    "support_damping": ("support_damping", float),
    "crack_depth": ("crack_depth", float),
    "acceleration": ("acceleration", float),
    "stall_torque": ("motor_torque", float),
}


def study_case_to_fe(values: Mapping[str, float], preset: str | None, form: Any) -> tuple[dict[str, Any], list[str]]:
    """FE page fields for a study case, and notes on what could not be carried over as it is.

    ``form`` is the FE page's form (its parameters give the bounds): a value outside the FE control's range
    is clipped to it and noted; the study's base rotor becomes the FE preset when the FE page knows it.
    """
    fields: dict[str, Any] = {}
    notes: list[str] = []
    if preset is not None and preset in form.param.preset.objects:
        fields["preset"] = preset
    if "stall_torque" in values:
        fields["drive"] = "torque"
    for name, value in values.items():
        if name not in _STUDY_TO_FE:
            notes.append(f"{name} = {value:.4g} has no control on the FE page (not carried over)")
            continue
        field, convert = _STUDY_TO_FE[name]
        shown = convert(float(value))
        low, high = form.param[field].bounds
        clipped = min(max(shown, low), high)
        if clipped != shown:
            notes.append(f"{field} = {shown:.4g} is outside the FE control's range [{low:g}, {high:g}]: {clipped:g}")
        fields[field] = clipped
    return fields, notes


def _build(model: str) -> tuple[Any, Any]:
    """Sidebar and main area of one model's page; a page that fails to build shows why instead."""
    try:
        return PAGE_BUILDERS[model]()
    except Exception as exc:  # the shell stays usable: the other models can still be picked
        message = pmui.Alert(object=f"This page could not be built: {type(exc).__name__}: {exc}", severity="error",
                             title="Error", sizing_mode="stretch_width")  # fmt: skip
        return pn.Column(), message


class ModelSwitcher:
    """A model selector whose pages are built on first selection and kept for the rest of the session."""

    def __init__(self, initial: str = "delaval") -> None:
        self.selector = pmui.RadioButtonGroup(
            label="Model",
            options={label: key for key, label in MODELS.items()},
            value=initial if initial in MODELS else "delaval",
            orientation="vertical",
            sizing_mode="stretch_width",
            description="Which rotor model the laboratory shows; each has its own controls below.",
        )
        self._pages: dict[str, tuple[Any, Any]] = {}
        #: The page objects by model key (the FE page receives the cases the Study page opens).
        self.pages: dict[str, Any] = {}
        #: What the last case opened from the Study page could not carry over (shown on the FE page).
        self.case_note = pn.pane.Markdown("", sizing_mode="stretch_width", visible=False)
        self.sidebar = pn.Column(sizing_mode="stretch_width")
        self.main = pn.Column(sizing_mode="stretch_width")
        self.selector.param.watch(self._show, "value")
        self._show()

    def _show(self, *_: Any) -> None:
        # Built pages stay in the document and are hidden, not removed: removing a page while one of its plots
        # is being updated (a plotly figure after a run-up) breaks that update in the browser ("_guiEditing"),
        # and a page shown again needs no re-render.
        key = self.selector.value
        if key not in self._pages:
            side, main = _build(key)
            self.pages[key] = main
            if key == "study" and hasattr(main, "on_open"):
                main.on_open = self.open_case
            extra = [self.case_note] if key == "fe" else []
            self._pages[key] = (pn.Column(side, sizing_mode="stretch_width"),
                                pn.Column(*extra, main, sizing_mode="stretch_width"))  # fmt: skip
            self.sidebar.append(self._pages[key][0])
            self.main.append(self._pages[key][1])
        for name, (side, main) in self._pages.items():
            side.visible = main.visible = name == key

    def open_case(self, values: Mapping[str, float]) -> None:
        """Show the FE page with a study case's values (the Study page's "open this case")."""
        study = self.pages.get("study")
        preset = getattr(getattr(study, "form", None), "study_preset", None)
        self.selector.value = "fe"  # builds the FE page on first use
        fe = self.pages.get("fe")
        if not hasattr(fe, "apply"):
            return
        fields, notes = study_case_to_fe(values, preset, fe.form)
        fe.apply(fields)
        opened = ", ".join(f"{k} = {v:.4g}" for k, v in values.items())
        self.case_note.object = f"**Opened from the study:** {opened}." + "".join(f"\n- {n}" for n in notes)
        self.case_note.visible = True


def _initial_model() -> str:
    """The ``model`` of the session's URL query (so only that page is built), else the de Laval rotor."""
    args = pn.state.session_args if pn.state.curdoc is not None and pn.state.curdoc.session_context else {}
    raw = args.get("model", [b""])[0]
    key = raw.decode(errors="replace") if isinstance(raw, bytes) else str(raw)
    return key if key in MODELS else "delaval"


def create_app(model: str | None = None) -> Page:
    """Build one session's page: the model selector, the controls and views of ``model`` (default: the one of
    the session's URL query, else the de Laval rotor)."""
    switcher = ModelSwitcher(model or _initial_model())
    if pn.state.location is not None:  # shareable links: ?model=fe
        pn.state.location.sync(switcher.selector, {"value": "model"})
    css = (ASSETS / "css" / "app.css").read_text(encoding="utf-8")
    about = pmui.Card(pn.pane.Markdown(ABOUT, sizing_mode="stretch_width"), title="About / how to use",
                      collapsed=True, sizing_mode="stretch_width", margin=(5, 5))  # fmt: skip
    main = pmui.Column(about, switcher.main, sizing_mode="stretch_width", stylesheets=[css])
    page = Page(
        title=TITLE,
        sidebar=[switcher.selector, switcher.sidebar],
        main=[main],
        sidebar_width=330,
        logo=str(ASSETS / "logo.svg"),
        favicon=str(ASSETS / "logo.svg"),
        busy_indicator=None,
    )
    # The template follows pn.state.busy, which flips twice per browser event; each flip re-sets a property of
    # the page's root component, and Panel then walks every model of the document (panel/reactive.py,
    # _patch_datamodel_ref): ~40 % of the server's time per slider step here (py-spy). The views show their own
    # busy indicators (app.updates on what is being recomputed), so the template's is switched off.
    with edit_readonly(page):
        page.busy = False
    _unwatch_refs(page)
    return page


def warm_up() -> None:
    """Build each model's page once in this process, outside a session, with its Bokeh models, and drop it.

    The server calls it at start-up (``app.server.install_session_hooks``), before it serves: a process's first
    session of a page otherwise pays for what only a first build does (the first models of each Bokeh and
    Panel class, Bokeh's checks of each callback's signature, the page's first results, which ``pn.cache``
    then holds for every session). The de Laval page of a server just started was fully rendered 3.9 s after
    the request against 5.1 and 5.9 s without (``benchmarks/bench_app_latency.py``'s first page, two runs each,
    2026-12-18), its HTML answered after 1.0-1.2 s against 2.7 s; the warm-up takes ~5 s of the start.
    """
    from bokeh.document import Document

    for model in MODELS:
        page = create_app(model)
        root = page.get_root(Document())
        page._cleanup(root)  # what Panel does when a session's document is destroyed
        pn.state._views.pop(root.ref["id"], None)


def _unwatch_refs(obj: param.Parameterized) -> None:
    """Remove the watchers ``obj``'s parameter references placed on other objects (here: on ``pn.state``).

    pmui's Page sets ``busy = pn.state.param.busy``, a reference: param watches the process-global
    ``pn.state`` on the page's behalf. Assigning a plain value afterwards drops the reference but, in param
    2.4, not that watcher, so every page ever built stayed reachable from ``pn.state`` (its whole document of
    views and results: the memory that did not come back after sessions closed) and each flip of
    ``pn.state.busy`` (two per browser event) called one watcher per page ever served.
    """
    private = obj._param__private
    for _names, watcher in private.ref_watchers:
        owner = watcher.cls if watcher.inst is None else watcher.inst
        owner.param.unwatch(watcher)
    private.ref_watchers = []


if pn.state.served:
    create_app().servable(title=TITLE)
