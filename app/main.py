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
TITLE = "rotorlab · cracked de Laval rotor"
INTRO = (
    "A de Laval rotor (disc of 3 kg at mid-span of a 1 m shaft of 20 mm diameter) with an open transverse "
    "crack at mid-span, after Papadopoulos & Dimarogonas, *J. Sound Vib.* 117 (1987) 81-93. Move the "
    "sliders: the eigenvalue and forced-response diagrams follow at once, the time response when a slider "
    "is released."
)

pn.extension("plotly")


def _card(title: str, body: Any) -> pmui.Card:
    return pmui.Card(body, title=title, collapsible=False, sizing_mode="stretch_width", margin=(5, 5))


def create_app() -> Page:
    """Build one session's page: sidebar controls and the three views."""
    controls = ControlPanel()
    campbell = CampbellView(rotor=controls.rotor, run=controls.run)
    forced = ForcedResponseView(rotor=controls.rotor, run=controls.run)
    time = TimeResponseView(rotor=controls.settled_rotor, run=controls.settled_run)
    css = (ASSETS / "css" / "app.css").read_text(encoding="utf-8")
    main = pmui.Column(
        pn.pane.Markdown(INTRO, sizing_mode="stretch_width"),
        _card("Eigenvalues and stability (Campbell diagram)", campbell),
        _card("Forced response: unbalance and disc weight", forced),
        _card("Time response at the operating speed: orbit and 3D trajectory", time),
        sizing_mode="stretch_width",
        stylesheets=[css],
    )
    return Page(
        title=TITLE,
        sidebar=[controls],
        main=[main],
        sidebar_width=330,
        logo=str(ASSETS / "logo.svg"),
        favicon=str(ASSETS / "logo.svg"),
    )


if pn.state.served:
    create_app().servable(title=TITLE)
