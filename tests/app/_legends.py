"""What every legend of the app must be: drawn from stand-ins (``app.plots.legend_of_stand_ins``), so that no
data source with data is reachable from it (BokehJS rebuilds a legend whenever a model reachable from its items
changes)."""

from typing import Any

from app.plots import STAND_IN
from bokeh.models import ColumnDataSource, GlyphRenderer


def assert_static_legends(fig: Any) -> None:
    """Every legend item of ``fig`` draws from stand-ins, each sharing the glyph of a renderer of ``fig``, and
    nothing reachable from the legends holds data."""
    assert fig.legend, fig.title.text
    renderers = [r for r in fig.renderers if isinstance(r, GlyphRenderer) and STAND_IN not in r.tags]
    for legend in fig.legend:
        for item in legend.items:
            for stand_in in item.renderers:
                assert STAND_IN in stand_in.tags, (fig.title.text, item.label)
                assert any(r.glyph is stand_in.glyph for r in renderers), (fig.title.text, item.label)
                assert stand_in in fig.renderers
        reachable = legend.references()
        assert not any(r in reachable for r in renderers), fig.title.text
        for model in reachable:
            if isinstance(model, ColumnDataSource):
                assert all(len(column) == 0 for column in model.data.values()), (fig.title.text, model.data)
