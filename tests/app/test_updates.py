"""app.updates: the busy badge changes only inline styles; batched holds a connected document."""

from __future__ import annotations

import asyncio
import functools
import inspect
import logging
import os
import threading
from collections.abc import Callable

import panel as pn
import panel_material_ui as pmui
import pytest
from _sessions import SessionContext, connected, session_document
from app.updates import (
    BUSY_PROPERTY,
    BUSY_SELECTOR,
    BUSY_STYLESHEET,
    CONTROL_DEBOUNCE_MS,
    Burst,
    Lane,
    batched,
    busy_capable,
    coalesced,
    compute_in_worker,
    in_next_message,
    is_busy,
    offloaded,
    prompt,
    set_busy,
)
from bokeh.document import Document
from panel.io.state import set_curdoc

from app import limits, updates


def test_busy_badge_is_a_style_not_a_class_or_visibility() -> None:
    box = busy_capable(pn.Column(pn.pane.Markdown("x"), styles={"background": "white"}))
    assert BUSY_STYLESHEET in box.stylesheets
    assert box.styles == {"background": "white", BUSY_PROPERTY: "0"}
    classes, visible = list(box.css_classes), box.visible
    set_busy(box, True)
    assert is_busy(box) and box.styles == {"background": "white", BUSY_PROPERTY: "1"}
    set_busy(box, False)
    assert not is_busy(box)
    # what makes Bokeh lay out the whole page again is left alone, and nothing inherited by the plots in the box
    # (opacity, cursor) is set on it: the veil and the badge are the box's own pseudo-elements
    assert box.css_classes == classes and box.visible == visible and not box.loading
    assert "::before" in BUSY_STYLESHEET and "::after" in BUSY_STYLESHEET and "transition" not in BUSY_STYLESHEET
    assert f'[style*="{BUSY_PROPERTY}: 1"]' == BUSY_SELECTOR  # how the browser tests find a busy box


def test_a_session_shows_a_box_busy_only_after_the_delay(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(updates, "BUSY_DELAY", 0.05)
    doc = session_document()
    first, second, quick = (busy_capable(pn.Column()) for _ in range(3))

    def ticks(before: set[object]) -> list[object]:
        return [c for c in doc.session_callbacks if c not in before]

    async def session() -> None:
        with connected(doc):
            before = set(doc.session_callbacks)
            set_busy(first, True)
            set_busy(second, True)  # the same step: shown with the first, in one message
            set_busy(quick, True)
            set_busy(quick, False)  # done before the delay: never shown
            await asyncio.sleep(0.02)
            set_busy(first, True)  # a drag's next step does not postpone it
            assert not any(is_busy(box) for box in (first, second, quick)) and ticks(before) == []
            await asyncio.sleep(0.06)
            (tick,) = ticks(before)  # the timer asked for the session's tick (app.limits.apply_to_session)
            holds: list[object] = []
            original_hold = doc.hold
            doc.hold = lambda *a, **k: (holds.append(a), original_hold(*a, **k))[1]  # type: ignore[method-assign]
            tick.callback()
            doc.hold = original_hold  # type: ignore[method-assign]
            assert is_busy(first) and is_busy(second) and not is_busy(quick) and len(holds) == 1
            set_busy(first, False)  # hidden at once
            assert not is_busy(first)
            before = set(doc.session_callbacks)
            set_busy(quick, True)
            set_busy(second, False)
            await asyncio.sleep(0.03)
            set_busy(quick, False)  # cancelled while its timer runs: the timer shows nothing
            await asyncio.sleep(0.05)
            for late in ticks(before):
                late.callback()
            assert not any(is_busy(box) for box in (first, second, quick))
            assert "_rotorlab_busy_due" not in vars(doc)

    asyncio.run(session())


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
    box = busy_capable(pn.Column())
    doc = session_document()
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
        self.state, self.drawn, self.held = 0, [], []

    @coalesced
    def update(self, *_: object) -> None:
        self.drawn.append(self.state)  # reads the newest state, ignores its arguments
        self.held.append(pn.state.curdoc.callbacks.hold_value if pn.state.curdoc else None)


def test_coalesced_runs_once_per_tick_with_the_newest_state_and_the_views_together() -> None:
    view, other = _View(), _View()
    view.update()  # no session: at once
    assert view.drawn == [0]
    doc = Document()

    def scheduled(before: set[object]) -> list[object]:
        return [c for c in doc.session_callbacks if c not in before]

    with connected(doc):
        before = set(doc.session_callbacks)
        for value in (1, 2, 3):  # three slider values before the server gets to the first
            view.state, other.state = value, -value
            view.update("event")
            other.update("event")
        (tick,) = scheduled(before)  # one tick for both views
        assert view.drawn == [0] and other.drawn == []  # nothing drawn yet
        holds: list[object] = []
        original_hold = doc.hold
        doc.hold = lambda *a, **k: (holds.append(a), original_hold(*a, **k))[1]  # type: ignore[method-assign]
        tick.callback()  # the next tick: each view once, with the newest state, inside one hold
        assert view.drawn == [0, 3] and other.drawn == [-3]
        assert len(holds) == 1 and view.held[-1] is not None and other.held == [view.held[-1]]
        doc.hold = original_hold  # type: ignore[method-assign]
        before = set(doc.session_callbacks)
        view.state = 4
        view.update()  # after the tick a new call schedules again
        (again,) = scheduled(before)
        again.callback()
        assert view.drawn == [0, 3, 4] and other.drawn == [-3]


def test_a_failing_coalesced_update_does_not_keep_the_others_from_running(caplog: pytest.LogCaptureFixture) -> None:
    class _Failing(_View):
        @coalesced
        def update(self, *_: object) -> None:
            raise RuntimeError("broken view")

    broken, view = _Failing(), _View()
    doc = Document()
    with connected(doc):
        before = set(doc.session_callbacks)
        broken.update()
        view.update()
        (tick,) = [c for c in doc.session_callbacks if c not in before]
        with caplog.at_level(logging.ERROR, logger="app.updates"):
            tick.callback()
        assert view.drawn == [0]
        assert "a view's update failed" in caplog.text and "broken view" in caplog.text
        assert "_rotorlab_due" not in vars(doc)  # nothing left due


class _Offloaded:
    """A view whose update computes off the event loop: ``prepare`` snapshots ``state``, ``show`` draws."""

    def __init__(self, fail: bool = False) -> None:
        self.state, self.fail = 0, fail
        self.computed: list[tuple[int, str]] = []
        self.shown: list[object] = []
        self.held: list[object] = []

    def _prepare(self) -> Callable[[], int]:
        state = self.state  # the snapshot, taken on the event loop

        def compute() -> int:
            self.computed.append((state, threading.current_thread().name))
            if self.fail:
                raise ValueError("no such rotor")
            return 10 * state

        return compute

    def _show(self, outcome: object) -> None:
        self.shown.append(outcome if not isinstance(outcome, Exception) else f"error: {outcome}")
        self.held.append(pn.state.curdoc.callbacks.hold_value if pn.state.curdoc else None)

    _refresh = offloaded(_prepare, _show)
    update = coalesced(batched(_refresh))


def test_offloaded_updates_compute_in_the_compute_thread_one_round_at_a_time_with_the_newest_state(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # Without worker processes the live jobs run in the compute thread, where this test can watch them (its
    # jobs are closures over the test's views, which a process could not receive).
    monkeypatch.setenv(limits.COMPUTE_PROCESSES_ENV, "0")
    monkeypatch.setattr(limits, "_LIVE", None)
    view, failing, plain = _Offloaded(), _Offloaded(fail=True), _View()
    view.update()  # no session: computed and shown at once, here
    assert view.shown == [0] and view.computed == [(0, threading.current_thread().name)]
    doc = session_document()

    def ticks(before: set[object]) -> list[object]:  # (not Panel's own, which releases a hold)
        return [c for c in doc.session_callbacks if c not in before and "_unhold" not in repr(c.callback)]

    async def session() -> None:
        before = set(doc.session_callbacks)
        for value in (1, 2):  # two slider values before the server gets to the first
            view.state = plain.state = value
            view.update()
            failing.update()
            plain.update()
        (tick,) = ticks(before)
        tick.callback()  # the round starts: snapshots taken, computing in the compute thread
        assert view.shown == [0] and plain.drawn == []  # nothing shown while it computes
        view.state = plain.state = 3  # the next value of the drag arrives meanwhile...
        before = set(doc.session_callbacks)
        view.update()
        plain.update()
        assert ticks(before) == []  # ...and waits for the round computing: no second round at once
        await asyncio.gather(*updates._ROUNDS)
        (shown,) = ticks(before)  # the round's results, shown on the session's next tick
        before = set(doc.session_callbacks)
        shown.callback()
        # the offloaded view shows its snapshot's state, a plain one reads the state when the round is shown
        assert view.shown == [0, 20] and plain.drawn == [3]
        assert failing.shown == ["error: no such rotor"]  # its error is shown, never raised
        assert len(set(map(id, view.held[1:] + failing.held + plain.held))) == 1 and view.held[-1] is not None
        assert view.computed[1][1].startswith("rotorlab-compute")  # computed off the event loop
        await asyncio.gather(*updates._ROUNDS)  # the next round started when that one was shown
        (again,) = ticks(before)
        again.callback()
        assert view.shown == [0, 20, 30] and plain.drawn == [3, 3]
        assert [state for state, _ in view.computed] == [0, 2, 3]  # value 1 never computed
        assert "_rotorlab_due" not in vars(doc) and "_rotorlab_computing" not in vars(doc)

    with connected(doc):
        asyncio.run(session())


class _Squared:
    """An offloaded view whose snapshot is picklable, as the served views' are: ``pow(state, 2)``, or, with
    ``where``, the process id of whatever computes it."""

    def __init__(self, where: bool = False) -> None:
        self.state, self.where, self.shown = 3, where, []  # type: ignore[var-annotated]

    def _prepare(self) -> Callable[[], int]:
        return functools.partial(os.getpid) if self.where else functools.partial(pow, self.state, 2)

    def _show(self, outcome: object) -> None:
        self.shown.append(outcome)

    update = coalesced(offloaded(_prepare, _show))


def test_offloaded_updates_of_a_session_compute_in_the_live_process() -> None:
    value, where = _Squared(), _Squared(where=True)
    doc = session_document()

    async def session() -> None:
        before = set(doc.session_callbacks)
        value.update()
        where.update()
        (tick,) = [c for c in doc.session_callbacks if c not in before]
        before = set(doc.session_callbacks)
        tick.callback()
        await asyncio.gather(*updates._ROUNDS)
        (shown,) = [c for c in doc.session_callbacks if c not in before]
        shown.callback()

    with connected(doc):
        asyncio.run(session())
    assert value.shown == [9]
    (pid,) = where.shown
    assert pid != os.getpid() and limits.live_pool() is not None  # neither the server process nor its threads


def test_a_workers_result_is_shown_after_the_live_round_computing_and_a_moment_later(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # The browser draws a step's cheap views (the live round) in a frame of their own, then the expensive ones:
    # with both in the page at once it drew them in one frame, the cheap ones as late as the others.
    monkeypatch.setattr(updates, "ROUND_WAIT", 30.0)  # long waits, so that the test does not race the clock
    monkeypatch.setattr(updates, "CHEAP_FIRST_DELAY", 0.5)
    doc, shown = session_document(), []

    async def session() -> None:
        await limits.run_within_budget(pow, 2, 2, process=True)  # the worker pool started
        setattr(doc, updates._COMPUTING, asyncio.get_running_loop().create_future())  # a live round computing
        before = set(doc.session_callbacks)
        compute_in_worker(doc, pow, (3, 2), shown.append, lambda: True, Lane())
        (start,) = [c for c in doc.session_callbacks if c not in before]  # Panel schedules the job on a tick
        job = start.callback()
        task = asyncio.ensure_future(job) if inspect.isawaitable(job) else None
        before = set(doc.session_callbacks)
        await asyncio.sleep(1.0)  # the worker answered long ago (its result: 9)
        assert set(doc.session_callbacks) == before  # held while the round computes
        updates._show_round(doc, {}, {})  # the round is shown
        before |= set(doc.session_callbacks)  # (Panel's release of the round's hold)
        await asyncio.sleep(0.1)
        assert set(doc.session_callbacks) == before  # and a moment after it
        for _ in range(100):
            await asyncio.sleep(0.05)
            new = [c for c in doc.session_callbacks if c not in before]
            if new:
                break
        (tick,) = new
        tick.callback()
        if task is not None:
            await task

    with connected(doc):
        asyncio.run(session())
    assert shown == [9]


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


def test_in_next_message_defers_to_the_next_tick_of_a_connected_session_only() -> None:
    done: list[int] = []
    in_next_message(done.append, 1)  # no session (tests, notebooks): at once
    assert done == [1]
    doc, ticks = session_document(), []
    doc.add_next_tick_callback = ticks.append  # type: ignore[method-assign]
    with set_curdoc(doc):
        in_next_message(done.append, 2)  # the page is being built: its browser has not connected
        with connected(doc):
            in_next_message(done.append, 3)
            in_next_message(done.append, 4)
    assert done == [1, 2] and len(ticks) == 1  # one tick, one message for both
    ticks[0]()  # in the order they were asked for: the newest figure is set last
    assert done == [1, 2, 3, 4]
    scheduled = len(ticks)
    with set_curdoc(doc), connected(doc):
        in_next_message(done.append, 5)  # a call after that tick: a tick of its own
    assert len(ticks) == scheduled + 1 and done == [1, 2, 3, 4]
    ticks[-1]()
    assert done == [1, 2, 3, 4, 5]


def test_a_burst_is_told_from_single_requests() -> None:
    # A single press, a released drag or the first press of a held key starts at once (within: False); the
    # presses that follow it within the quiet time are a burst (True), and a request after a quiet time is a
    # single one again, however long the burst was.
    burst = Burst(0.3)
    times = [10.0, 10.05, 10.1, 10.35, 10.6, 11.0, 11.5, 11.79, 12.1]
    assert [burst.within(t) for t in times] == [False, True, True, True, True, False, False, True, False]


def test_a_prompt_control_is_acted_on_after_a_few_milliseconds_not_panels_fifty() -> None:
    # Panel defers a change that arrives from the browser by the component's debounce (50 ms by default); the
    # controls wait CONTROL_DEBOUNCE_MS. Driven through Panel's own code path, so a Panel that renames or
    # drops the attribute fails here instead of silently restoring the 50 ms.
    context = SessionContext()
    waits: dict[str, list[int]] = {}
    for label, widget in (("plain", pmui.FloatSlider(start=0, end=1, value=0.5)),
                          ("prompt", prompt(pmui.FloatSlider(start=0, end=1, value=0.5)))):  # fmt: skip
        doc = Document()
        model = widget.get_root(doc)
        doc._session_context = lambda: context  # type: ignore[assignment]  (a weakref-like callable)
        waits[label] = []
        doc.add_timeout_callback = lambda _cb, ms, out=waits[label]: out.append(ms)  # type: ignore[method-assign]
        widget._server_change(doc, model.ref["id"], None, "value", 0.5, 0.6)
    assert waits == {"plain": [50], "prompt": [CONTROL_DEBOUNCE_MS]}


def test_every_slider_of_the_three_pages_is_prompt() -> None:
    from app.cardan.page import CardanPage
    from app.fe.page import FERotorPage
    from app.views.sidebar import ControlPanel

    widgets = {
        "de Laval": ControlPanel().widgets,
        "FE": FERotorPage().widgets,
        "Cardan": CardanPage().widgets,
    }
    slow = [
        (page, name) for page, ws in widgets.items() for name, w in ws.items() if w._debounce != CONTROL_DEBOUNCE_MS
    ]
    assert not slow
    assert all(any("Slider" in type(w).__name__ for w in ws.values()) for ws in widgets.values())
