"""rotorlab's Panel app: ``panel serve app/main.py``.

The template is ``panel_material_ui.Page``: Panel 1.9 depends on panel-material-ui, so it costs no extra
package; it is the maintained successor of the classic templates, has a collapsible sidebar, a light/dark
toggle and responsive layout, and its widgets carry ARIA labels (the browser tests find the crack-depth
slider by its label, as a screen reader would).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

_ROOT = Path(__file__).resolve().parent.parent
if str(_ROOT) not in sys.path:  # `panel serve app/main.py` puts only app/ on sys.path
    sys.path.insert(0, str(_ROOT))

import panel as pn  # noqa: E402
import panel_material_ui as pmui  # noqa: E402
from panel_material_ui.template.base import Page  # noqa: E402

from app.views.campbell import CampbellView  # noqa: E402
from app.views.forced import ForcedResponseView  # noqa: E402
from app.views.sidebar import ControlPanel  # noqa: E402
from app.views.time_response import TimeResponseView  # noqa: E402

ASSETS = _ROOT / "assets"
TITLE = "rotorlab · cracked-rotor laboratory"
INTRO = (
    "A de Laval rotor (disc of 3 kg at mid-span of a 1 m shaft of 20 mm diameter) with an open transverse "
    "crack at mid-span, after Papadopoulos & Dimarogonas, *J. Sound Vib.* 117 (1987) 81-93. Move the "
    "sliders: the eigenvalue and forced-response diagrams follow at once, the time response when a slider "
    "is released."
)
#: The models a user can pick, in the order shown; the key is also the ``model`` value of the URL query.
MODELS = {
    "delaval": "Open-crack de Laval rotor (paper 000)",
    "fe": "FE rotor on flexible supports (paper 001)",
    "cardan": "Cardan twin-rotor in fluid (paper 002)",
}

pn.extension("plotly")


def _card(title: str, body: Any) -> pmui.Card:
    return pmui.Card(body, title=title, collapsible=False, sizing_mode="stretch_width", margin=(5, 5))


class DeLavalPage:
    """The de Laval page (paper 000): ``sidebar`` with its controls and ``main`` with its three views."""

    def __init__(self) -> None:
        controls = ControlPanel()
        campbell = CampbellView(rotor=controls.rotor, run=controls.run)
        forced = ForcedResponseView(rotor=controls.rotor, run=controls.run)
        time = TimeResponseView(rotor=controls.settled_rotor, run=controls.settled_run)
        self.sidebar = pn.Column(controls, sizing_mode="stretch_width")
        self.main = pmui.Column(
            pn.pane.Markdown(INTRO, sizing_mode="stretch_width"),
            _card("Eigenvalues and stability (Campbell diagram)", campbell),
            _card("Forced response: unbalance and disc weight", forced),
            _card("Time response at the operating speed: orbit and 3D trajectory", time),
            sizing_mode="stretch_width",
        )


def _build(model: str) -> tuple[Any, Any]:
    """Sidebar and main area of one model's page (imported on first use: each page costs start-up time)."""
    if model == "fe":
        from app.fe.page import FERotorPage

        page: Any = FERotorPage()
        return page.sidebar, page
    if model == "cardan":
        from app.cardan.page import CardanPage

        page = CardanPage()
        return page.sidebar, page
    delaval = DeLavalPage()
    return delaval.sidebar, delaval.main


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
        self.sidebar = pn.Column(sizing_mode="stretch_width")
        self.main = pn.Column(sizing_mode="stretch_width")
        self.selector.param.watch(self._show, "value")
        self._show()

    def _show(self, *_: Any) -> None:
        key = self.selector.value
        if key not in self._pages:
            self._pages[key] = _build(key)
        side, main = self._pages[key]
        self.sidebar.objects = [side]
        self.main.objects = [main]


def create_app() -> Page:
    """Build one session's page: the model selector, the selected model's controls and views."""
    switcher = ModelSwitcher()
    if pn.state.location is not None:  # shareable links: ?model=fe
        pn.state.location.sync(switcher.selector, {"value": "model"})
    css = (ASSETS / "css" / "app.css").read_text(encoding="utf-8")
    main = pmui.Column(switcher.main, sizing_mode="stretch_width", stylesheets=[css])
    return Page(
        title=TITLE,
        sidebar=[switcher.selector, switcher.sidebar],
        main=[main],
        sidebar_width=330,
        logo=str(ASSETS / "logo.svg"),
        favicon=str(ASSETS / "logo.svg"),
    )


if pn.state.served:
    create_app().servable(title=TITLE)
