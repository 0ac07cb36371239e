"""app.limits.apply_to_session: a job's result reaches a live session's document, never a destroyed one.

A real Bokeh ``ServerSession`` is built on a plain Document (no server, no websocket): its ``destroy()`` is
the very teardown that made late results fail under load (issue 9: 22 x ``AttributeError ...
'_change_callbacks'`` from ``add_next_tick_callback`` on a destroyed document).
"""

from __future__ import annotations

import asyncio
import concurrent.futures
from typing import Any

import pytest
from app.limits import apply_to_session, session_alive
from bokeh.document import Document
from bokeh.server.contexts import BokehSessionContext
from bokeh.server.session import ServerSession
from tornado.ioloop import IOLoop


class _ServerContext:  # BokehSessionContext only keeps it
    pass


def _session() -> tuple[Document, ServerSession]:
    doc = Document()
    context = BokehSessionContext("s1", _ServerContext(), doc)  # type: ignore[arg-type]
    doc._session_context = lambda: context  # type: ignore[assignment]  (Bokeh stores a weakref-like callable)
    session = ServerSession("s1", doc, io_loop=IOLoop.current(), token="t")
    context._set_session(session)
    return doc, session


async def _ticks() -> None:
    """Let the event loop run the next-tick callbacks (Bokeh's wrapper takes the document lock first)."""
    for _ in range(5):
        await asyncio.sleep(0.01)


async def _live() -> list[Any]:
    doc, _ = _session()
    seen: list[Any] = []
    assert session_alive(doc)
    assert apply_to_session(doc, seen.append, 42) is True
    assert seen == []  # not at once: on the event loop's next tick, with the document lock
    await _ticks()
    return seen


def _run(coro: Any) -> Any:
    """``asyncio.run(coro)`` on a thread of its own: earlier tests of the suite (Playwright's sync API, in-process
    servers) can leave an event loop running on the main thread, where ``asyncio.run`` refuses to start."""
    with concurrent.futures.ThreadPoolExecutor(max_workers=1) as pool:
        return pool.submit(asyncio.run, coro).result(timeout=60)


def test_live_session_applies_on_next_tick() -> None:
    assert _run(_live()) == [42]


async def _destroyed() -> None:
    doc, session = _session()
    session.destroy()
    # the failure this guards against: Bokeh's own call raises once the document is torn down
    with pytest.raises(AttributeError, match="_change_callbacks"):
        doc.add_next_tick_callback(lambda: None)
    seen: list[Any] = []
    assert not session_alive(doc)
    assert apply_to_session(doc, seen.append, 1) is False
    await _ticks()
    assert seen == []


def test_destroyed_session_drops_the_result_without_error() -> None:
    _run(_destroyed())


async def _destroyed_after_scheduling() -> list[Any]:
    doc, session = _session()
    seen: list[Any] = []
    assert apply_to_session(doc, seen.append, 1)
    session._destroyed = True  # ServerSession.destroy's first step, before the queued tick runs
    await _ticks()
    return seen


def test_session_destroyed_after_scheduling_does_not_run() -> None:
    assert _run(_destroyed_after_scheduling()) == []


def test_no_session_counts_as_gone() -> None:
    assert not session_alive(None)
    assert not session_alive(Document())  # never served, or its context cleared by Document.destroy
    assert apply_to_session(Document(), print, "x") is False
