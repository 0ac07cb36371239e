"""The served page leaves nothing on the process-global ``pn.state`` (a closed session's page must be freed)."""

from __future__ import annotations

import gc
import weakref
from typing import Any

import panel as pn
import pytest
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


def test_the_warm_up_computes_what_a_first_session_would_and_keeps_no_page(monkeypatch: pytest.MonkeyPatch) -> None:
    import app.cardan.compute
    import app.compute
    import app.fe.compute
    from app.main import MODELS, warm_up

    pn.state.clear_caches()  # as in a server process just started
    views, watchers = dict(pn.state._views), _state_watchers()
    warm_up()
    assert pn.state._views == views and _state_watchers() == watchers  # no throwaway page stays registered
    computed: list[str] = []

    def counted(name: str) -> Any:
        def run(*_: Any, **__: Any) -> None:
            computed.append(name)
            raise RuntimeError(f"{name} computed again")

        return run

    solvers = {app.compute: ("run_delaval_eigen", "run_delaval_forced", "run_delaval_time"),
               app.fe.compute: ("run_campbell", "run_unbalance_response", "run_transient", "run_modal"),
               app.cardan.compute: ("run_cardan",)}  # fmt: skip
    for module, names in solvers.items():
        for name in names:
            monkeypatch.setattr(module, name, counted(name))
    for model in MODELS:  # a session's page of each model after the warm-up: every first result is cached
        with set_curdoc(Document()):
            create_app(model)
    assert computed == []
