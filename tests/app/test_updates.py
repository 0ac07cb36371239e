"""app.updates: the busy badge changes only inline styles; batched holds a connected document."""

from __future__ import annotations

import asyncio
import threading

import panel as pn
from app.updates import (
    BUSY_PROPERTY,
    BUSY_SELECTOR,
    BUSY_STYLESHEET,
    Lane,
    batched,
    busy_capable,
    coalesced,
    is_busy,
    set_busy,
)
from bokeh.document import Document
from panel.io.state import set_curdoc


def test_busy_badge_is_a_style_not_a_class_or_visibility() -> None:
    box = busy_capable(pn.Column(pn.pane.Markdown("x"), styles={"background": "white"}))
    assert BUSY_STYLESHEET in box.stylesheets
    assert box.styles == {"background": "white", BUSY_PROPERTY: "0", "cursor": "auto", "opacity": "1"}
    classes, visible = list(box.css_classes), box.visible
    set_busy(box, True)
    assert is_busy(box) and box.styles["cursor"] == "progress" and box.styles["background"] == "white"
    set_busy(box, False)
    assert not is_busy(box) and box.styles["cursor"] == "auto"
    # what makes Bokeh lay out the whole page again is left alone
    assert box.css_classes == classes and box.visible == visible and not box.loading
    assert f'[style*="{BUSY_PROPERTY}: 1"]' == BUSY_SELECTOR  # how the browser tests find a busy box


def test_set_busy_sends_nothing_when_unchanged() -> None:
    box = busy_capable(pn.Column())
    events: list[object] = []
    box.param.watch(events.append, "styles")
    set_busy(box, False)  # already idle
    assert events == []
    set_busy(box, True)
    set_busy(box, True)
    assert len(events) == 1


def test_no_busy_badge_while_a_server_page_is_built() -> None:
    # A box made busy before the browser connected stayed busy in the browser although its job finished; the
    # first results of a page fill in without a badge, later requests show it.
    class _Context:  # what set_busy looks at: a server session's context (BokehSessionContext), not destroyed
        destroyed = False

    box = busy_capable(pn.Column())
    doc = Document()
    context = _Context()
    doc._session_context = lambda: context  # type: ignore[assignment]  (Bokeh stores a weakref-like callable)
    with set_curdoc(doc):
        set_busy(box, True)  # the page is being built: its browser has not connected
        assert not is_busy(box)
        pn.state._connected[doc] = True  # as Panel marks a session whose browser sent "document ready"
        try:
            set_busy(box, True)
            assert is_busy(box)
        finally:
            del pn.state._connected[doc]
    set_busy(box, False)
    set_busy(box, True)  # no document (tests, notebooks): shown
    assert is_busy(box)


def test_batched_holds_a_connected_document_only() -> None:
    seen: list[object] = []

    @batched
    def update(x: int) -> int:
        doc = pn.state.curdoc
        seen.append(doc.callbacks.hold_value if doc is not None else "no document")
        return 2 * x

    assert update(1) == 2 and seen == ["no document"]  # tests, notebooks: a plain call
    doc = Document()
    with set_curdoc(doc):
        assert update(2) == 4  # not connected: Bokeh's own dispatch, no hold
        pn.state._connected[doc] = True  # as Panel marks a session whose browser sent "document ready"
        pn.state._thread_id_[doc] = threading.get_ident()  # ... built on this thread (its event loop's)
        try:
            assert update(3) == 6
        finally:
            del pn.state._connected[doc], pn.state._thread_id_[doc]
    assert seen == ["no document", None, "combine"]
    assert doc.callbacks.hold_value is None  # released afterwards


class _View:
    def __init__(self) -> None:
        self.state, self.drawn = 0, []

    @coalesced
    def update(self, *_: object) -> None:
        self.drawn.append(self.state)  # reads the newest state, ignores its arguments


def test_coalesced_runs_once_per_tick_with_the_newest_state() -> None:
    view = _View()
    view.update()  # no session: at once
    assert view.drawn == [0]
    doc = Document()
    with set_curdoc(doc):
        pn.state._connected[doc] = True
        try:
            for value in (1, 2, 3):  # three slider values before the server gets to the first
                view.state = value
                view.update("event")
            callbacks = list(doc.session_callbacks)
            assert len(callbacks) == 1 and view.drawn == [0]  # one update scheduled, nothing drawn yet
            callbacks[0].callback()  # the next tick
            assert view.drawn == [0, 3]
            view.state = 4
            view.update()  # after the tick a new call schedules again (the run one removed itself)
            (again,) = list(doc.session_callbacks)
            assert again is not callbacks[0]
            again.callback()
            assert view.drawn == [0, 3, 4]
        finally:
            del pn.state._connected[doc]


def test_lane_computes_one_job_at_a_time_and_only_the_newest_of_those_that_waited() -> None:
    lane, newest, computed = Lane(), [0], []
    running = {"now": 0, "most": 0}

    async def request(generation: int) -> None:
        async with lane.turn(lambda: generation == newest[0]) as current:
            if not current:
                return
            running["now"] += 1
            running["most"] = max(running["most"], running["now"])
            await asyncio.sleep(0.01)  # the computation, off the loop
            computed.append(generation)
            running["now"] -= 1

    async def drag() -> None:
        jobs = []
        for generation in range(1, 6):  # five slider steps while the first still computes
            newest[0] = generation
            jobs.append(asyncio.create_task(request(generation)))
            await asyncio.sleep(0)
        await asyncio.gather(*jobs)
        newest[0] = 6  # a later step, once the lane is free, computes at once
        await request(6)

    asyncio.run(drag())
    assert computed == [1, 5, 6]  # steps 2-4 were superseded while they waited
    assert running["most"] == 1
