"""The served page leaves nothing on the process-global ``pn.state`` (a closed session's page must be freed)."""

from __future__ import annotations

import gc
import weakref

import panel as pn
from app.main import create_app
from bokeh.document import Document
from panel.io.state import set_curdoc


def _state_watchers() -> int:
    return sum(len(group) for group in pn.state.param.watchers.get("busy", {}).values())


def test_pages_do_not_watch_the_global_state() -> None:
    before = _state_watchers()
    pages = []
    for _ in range(3):
        with set_curdoc(Document()):
            pages.append(weakref.ref(create_app()))
    # pmui's Page references pn.state.busy; the page drops the reference and its watcher (app.main)
    assert _state_watchers() == before
    gc.collect()
    assert all(ref() is None for ref in pages)  # nothing else keeps a page alive once its session is gone
