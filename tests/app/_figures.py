"""What every Plotly figure of the app must be: valid in Plotly's schema and already in the form Plotly gives it.

The app's Plotly panes send a figure dictionary as it is, without building a validated ``plotly`` Figure on
every change (``app.common._KeptLayoutPlotly._to_figure``). So each figure is checked here, once, against the
schema: the validated figure must hold the same traces and layout. A shorthand such as ``"title": "..."``, which
Plotly's validation turns into ``{"text": "..."}`` and plotly.js 3 no longer reads, fails. Two differences are
allowed: a colour scale by name, which the validation spells out and plotly.js knows by the same name; and
Python Plotly's default template, which the validation adds to the layout (9.5 kB of JSON that went with every
new FE mode shape): without it plotly.js draws with its own defaults, which the material theme then styles.
"""

from typing import Any

import plotly.graph_objects as go
from app.common import plotly_pane
from app.plots import same_figure

#: The colour scales plotly.js 3 knows by name (src/components/colorscale/scales.js); Python's Plotly knows more.
PLOTLY_JS_SCALES = {
    "Greys", "YlGnBu", "Greens", "YlOrRd", "Bluered", "RdBu", "Reds", "Blues", "Picnic", "Rainbow", "Portland",
    "Jet", "Hot", "Blackbody", "Earth", "Electric", "Viridis", "Cividis",
}  # fmt: skip


def _alike(ours: Any, theirs: Any, path: str) -> None:
    if isinstance(ours, dict) and isinstance(theirs, dict):
        assert ours.keys() == theirs.keys(), (path, sorted(ours), sorted(theirs))
        for key in ours:
            _alike(ours[key], theirs[key], f"{path}.{key}")
    elif path.endswith(".colorscale") and isinstance(ours, str):
        assert ours in PLOTLY_JS_SCALES, (path, ours)
    else:
        assert same_figure(ours, theirs), path


def assert_sent_as_plotly_reads_it(figure: dict[str, Any]) -> None:
    """``figure`` is valid for Plotly (unknown keys or bad values raise) and the pane sends it unchanged."""
    validated = go.Figure(figure)  # raises on an unknown property or an invalid value
    sent = plotly_pane(figure)._to_figure(figure)
    assert len(sent._data) == len(validated._data)
    for i, (ours, theirs) in enumerate(zip(sent._data, validated._data, strict=True)):
        _alike(ours, theirs, f"data[{i}]")
    theirs = dict(validated._layout)
    theirs.pop("template", None)  # Python Plotly's default template, not the figure's
    _alike(sent._layout, theirs, "layout")
