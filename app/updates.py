"""How the views change what the browser shows without making it lay out the whole page again.

Two costs dominated a slider step in the browser (measured with Chromium's profiler on the de Laval page,
2 cores, software rendering; ``benchmarks/bench_app_latency.py`` for the end-to-end figures):

* **one message per property change.** Without a hold, every changed data source, range and text of a step
  goes to the browser as its own ``PATCH-DOC`` message (33 for one de Laval step), each decoded and applied on
  its own. :func:`batched` holds the document while a view updates, so a view's changes travel as one message.
* **layout invalidation by the busy indicator.** Panel's ``loading`` adds a CSS class, and a change of
  ``css_classes`` (or of ``visible``) makes Bokeh re-measure every plot of the page (70-120 ms per toggle on
  the de Laval page, twice per run). :func:`set_busy` instead changes only the inline ``styles`` of the box,
  which Bokeh applies without a layout pass: a custom property that the box's stylesheet turns into a
  "computing…" badge and a veil over the box's content. Neither the box's size nor the page's layout change,
  and a computation shorter than :data:`BUSY_DELAY` shows none.

With both, a de Laval crack-depth step went from 630 ms to 220 ms (modal / steady views painted) and from
680 ms to 430 ms (transient views) on this machine.

A third cost was a wait on the server: Panel acts on a change sent by the browser only 50 ms after it arrived
(``Syncable._debounce``), to merge the values of a drag. :func:`prompt` shortens it for the controls; a drag
then costs an idle server one update per value it sends, while on a busy server :func:`coalesced` merges them.

A view in a card that is closed or scrolled off the screen (``app.common.sections``) is not seen; :class:`Deferrable`
and :func:`deferred_while_hidden` let it skip its updates until it is shown and catch up once when it is revealed.
"""

from __future__ import annotations

import asyncio
import contextlib
import dataclasses
import functools
import logging
import math
import time
from collections.abc import AsyncIterator, Callable
from typing import Any, ParamSpec, TypeVar

import panel as pn

from app.limits import apply_to_session, run_within_budget, session_alive

_log = logging.getLogger(__name__)

P = ParamSpec("P")
R = TypeVar("R")
W = TypeVar("W")

#: How long the server waits after a control's change for more changes before it acts on them [ms]. Panel
#: waits 50 ms; timed with the server's and the browser's clocks (de Laval page, crack-depth key press, only
#: the Campbell card open), that wait was a third of the 150-190 ms from the key press to the plot painted.
CONTROL_DEBOUNCE_MS = 5

#: The CSS custom property that marks a busy box ("1") or an idle one ("0").
BUSY_PROPERTY = "--rotorlab-busy"
#: A CSS selector matching every busy box of the page (Playwright's CSS engine pierces the shadow roots).
BUSY_SELECTOR = f'[style*="{BUSY_PROPERTY}: 1"]'
#: A computation is shown busy only once it has taken this long [s]. A badge that comes and goes within a few
#: frames tells nothing and is not free: each toggle restyles the box and everything in it, which the browser
#: does again when it next paints a plot (Bokeh reads each visual's CSS variables). The de Laval page's time
#: response (~0.2 s) toggled it at each slider step while the step's modal views were waiting to be drawn.
BUSY_DELAY = 0.3
#: Opacity of the white veil over a busy box's content [-]: its plots are stale until the new results arrive.
BUSY_VEIL = 0.4
#: The box's stylesheet: a veil over its content (``::before``) and a badge in its top-right corner
#: (``::after``), both shown while the property is 1. Both are pseudo-elements of the box, absolutely placed,
#: with no pointer events: showing them changes no size and restyles none of the plots (the box's own opacity
#: or cursor would: both are inherited by every element in it). No transition: it repainted the page at every
#: frame of it.
BUSY_STYLESHEET = f"""
:host {{ position: relative; }}
:host::before, :host::after {{
  {BUSY_PROPERTY}: inherit;
  position: absolute; z-index: 20; pointer-events: none;
  opacity: var({BUSY_PROPERTY}, 0);
}}
:host::before {{ content: ""; inset: 0; background: rgba(255, 255, 255, {BUSY_VEIL}); }}
:host::after {{
  content: "computing\\2026";
  top: 4px; right: 12px;
  padding: 1px 10px; border-radius: 10px;
  font: 600 12px/1.7 system-ui, sans-serif; color: #fff; background: #1565c0;
  box-shadow: 0 1px 3px rgba(0, 0, 0, 0.3);
}}
"""


def batched(method: Callable[P, R]) -> Callable[P, R]:
    """Decorate a view's update so that all the Bokeh changes it makes reach the browser as one message.

    ``pn.io.hold`` collects the document events of the body and sends them together when it exits (nested
    holds join the outer one; without a document it does nothing, as in tests and notebooks).

    Only a document whose browser has connected is held. Panel drops the events a hold collected on a
    document it believes unconnected (the full document is sent on connection, so they would be redundant);
    a document that connected without Panel noticing (seen after ``pn.state.reset()`` between two servers in
    one process) would then never receive them. Unheld, Bokeh sends every change itself, as without this
    decorator.
    """

    @functools.wraps(method)
    def wrapper(*args: P.args, **kwargs: P.kwargs) -> R:
        doc = _connected_doc()
        if doc is None:
            return method(*args, **kwargs)
        with pn.io.hold(doc):
            return method(*args, **kwargs)

    return wrapper


def _connected_doc() -> Any:
    """The current session's document if its browser has connected (see :func:`batched`), else None."""
    doc = pn.state.curdoc
    if doc is None or not getattr(pn.state, "_connected", {}).get(doc):
        return None
    return doc


def in_next_message(fn: Callable[..., Any], /, *args: Any) -> None:
    """``fn(*args)`` on the next tick of the current session, if its browser has connected, else at once.

    For a view slow to convert and to draw, a Plotly figure: Panel converts and validates the figure on the
    event loop (about 40 ms a step under load, py-spy) and the browser redraws it in WebGL. Called inside an
    update, it lets that update's other changes reach the browser first, as their own message, and the browser
    draws them while the server converts the figure. The calls made before that tick run together in it, in
    their order (the newest figure is the last one set), their changes held as one message: each message
    costs the server a pass over the document's models. Dropped if the session is closed before the tick
    (:func:`app.limits.apply_to_session`).
    """
    doc = _connected_doc()
    if doc is None:
        fn(*args)
        return
    waiting: list[tuple[Callable[..., Any], tuple[Any, ...]]] | None = getattr(doc, _NEXT_MESSAGE, None)
    if waiting is not None:  # a tick is scheduled: join its message
        waiting.append((fn, args))
        return
    setattr(doc, _NEXT_MESSAGE, [(fn, args)])

    def run() -> None:
        with pn.io.hold(doc):
            for later, later_args in doc.__dict__.pop(_NEXT_MESSAGE, []):
                _logged(later, *later_args)

    if not apply_to_session(doc, run):
        doc.__dict__.pop(_NEXT_MESSAGE, None)


def prompt(widget: W) -> W:
    """``widget``, its changes acted on :data:`CONTROL_DEBOUNCE_MS` after they arrive instead of Panel's 50 ms.

    A key press or a click on the track sends one value, which no longer waits. The values a slider sends while
    it is dragged (one per mouse move) are processed one by one rather than those of 50 ms together; on an idle
    server each then updates the views (one eigen-analysis and forced response for the de Laval page, ~20 ms),
    on a busy one the updates they cause are merged by :func:`coalesced`. (``_debounce`` is Panel 1.9's class
    attribute for this wait; it is set on the instance, and ``tests/app/test_updates.py`` checks that Panel
    still reads it.)
    """
    widget._debounce = CONTROL_DEBOUNCE_MS  # type: ignore[attr-defined]
    return widget


#: Attributes of a session's document: its coalesced updates due at the next round, {(view id, method):
#: :class:`_Update`}, and the round computing (a future, resolved once it has been shown). Kept on the
#: document, not in a module-level map, so that a session destroyed meanwhile takes them with it. Updates are
#: requested, snapshotted and shown on the server's event loop (the server runs no Panel threads:
#: ``app/server.py``), so they need no lock; only the offloaded computations run elsewhere (the live process),
#: on snapshots.
_DUE = "_rotorlab_due"
_COMPUTING = "_rotorlab_computing"
#: Attribute of a session's document: the calls of :func:`in_next_message` waiting for their tick.
_NEXT_MESSAGE = "_rotorlab_next_message"
#: Attribute of a session's document: the time.monotonic() at which its last round was shown [s] (see
#: :func:`compute_in_worker`).
_SHOWN_AT = "_rotorlab_shown_at"
#: A worker's result is shown at least this long after the session's last live round [s], and waits at most
#: ROUND_WAIT [s] for a round still computing: the browser then draws the cheap views of a step in a frame
#: of their own, before the expensive ones.
CHEAP_FIRST_DELAY = 0.03
ROUND_WAIT = 0.5
#: The rounds computing (a task is only weakly referenced by the event loop).
_ROUNDS: set[asyncio.Task[None]] = set()


@dataclasses.dataclass(frozen=True, slots=True)
class _Update:
    """A due update: a plain one is ``run`` on the event loop; an offloaded one is ``prepare``d there when its
    round starts (its snapshot and computation), computed in the live process, and its outcome ``show``n."""

    run: Callable[[], None] | None = None
    prepare: Callable[[], Callable[[], Any]] | None = None
    show: Callable[[Any], None] | None = None


def offloaded(prepare: Callable[[Any], Callable[[], Any]], show: Callable[[Any, Any], None]) -> Callable[[Any], None]:
    """A view's update in two parts, for :func:`coalesced`: ``prepare(view)`` snapshots the view's state on
    the event loop and returns the computation (on that snapshot only, and picklable: it runs in the live
    process); ``show(view, outcome)`` draws its result, or the exception it raised. Called directly (no
    session: tests, catch-up, the page's construction) it computes at once, here."""

    def update(self: Any, *_: Any) -> None:
        show(self, _outcome(prepare(self)))

    update.offload = (prepare, show)  # type: ignore[attr-defined]
    return update


def _outcome(compute: Callable[[], Any]) -> Any:
    """``compute()``, or the exception it raised."""
    try:
        return compute()
    except Exception as exc:
        return exc


def coalesced(method: Callable[..., None]) -> Callable[..., None]:
    """Decorate a view's update that reads the current state (and ignores its arguments) so that the calls made
    before the server gets to it run it once, with the newest state, together with the other views' updates.

    In a connected session the update is deferred to the session's next *round*: every coalesced update due in
    the session runs in it, inside one ``pn.io.hold``, so a slider step that changes the Campbell diagram, the
    forced response and the stability map's depth line reaches the browser as one message, not three. Each
    message costs the server a pass over all the document's models (Bokeh's ``Serializer`` takes a reference to
    each) and the browser a patch to apply, so a page with all its cards open paid that several times per step.

    An :func:`offloaded` update (``method`` or, through :func:`batched`, the function it wraps) computes off
    the event loop: the round snapshots each one's state on the loop, computes them all in one job of the
    live process (:func:`app.limits.run_within_budget` with ``live=True``; the compute thread if the server
    has no worker processes), then shows them and runs the others on the loop. The eigen-analyses and forced
    responses of the de Laval page were 45 % of the event loop's time under the load test; in the live process
    they take none of it, nor its interpreter lock. A snapshot (``prepare``'s result) must therefore be
    picklable: a module-level function with its arguments, e.g. a ``functools.partial``.
    A session has one round at a time: calls arriving while its round computes (the next values of a drag)
    only find their update due for the next round, which starts, with the newest state, when this one has
    been shown. So under load a drag costs one update per round, not one per value the browser sent, and a
    stale result never replaces a newer one. Without a connected session (tests, notebooks, page
    construction) the update runs at once.
    """
    offload = getattr(method, "offload", None)  # functools.wraps (batched) copies it from the wrapped function

    @functools.wraps(method)
    def wrapper(self: Any, *args: Any, **kwargs: Any) -> None:
        doc = _connected_doc()
        if doc is None:
            method(self, *args, **kwargs)
            return
        due: dict[tuple[int, Any], _Update] | None = getattr(doc, _DUE, None)
        if due is None:
            due = {}
            if not getattr(doc, _COMPUTING, False):  # else the round computing starts the next one
                try:
                    doc.add_next_tick_callback(functools.partial(_run_due, doc))
                except (AttributeError, RuntimeError):  # the session is being destroyed: nothing to update
                    return
            setattr(doc, _DUE, due)
        if (id(self), method) not in due:
            if offload is None:
                due[(id(self), method)] = _Update(run=functools.partial(method, self, *args, **kwargs))
            else:
                prepare, show = offload
                due[(id(self), method)] = _Update(
                    prepare=functools.partial(prepare, self), show=functools.partial(show, self)
                )

    return wrapper


def _run_due(doc: Any) -> None:
    """Start a round of the updates due in ``doc``: the offloaded ones compute in the live process (one job),
    then :func:`_show_round` shows everything on the session's next tick; without any, it shows at once."""
    if getattr(doc, _COMPUTING, False):
        return  # the round computing starts the next one when it is shown
    due: dict[tuple[int, Any], _Update] = doc.__dict__.pop(_DUE, {})
    if not due:  # already run by the round before (its tick was scheduled while that one was shown)
        return
    jobs, outcomes = {}, {}
    for key, update in due.items():
        if update.prepare is not None:
            try:
                jobs[key] = update.prepare()
            except Exception as exc:  # no snapshot to compute: the view shows why
                outcomes[key] = exc
    if not jobs or not session_alive(doc):
        _show_round(doc, due, {**outcomes, **dict(zip(jobs, _compute_all(list(jobs.values())), strict=True))})
        return
    setattr(doc, _COMPUTING, asyncio.get_running_loop().create_future())

    async def compute() -> None:
        try:
            # the jobs travel to the live process, their keys (views) stay here
            computed = dict(zip(jobs, await run_within_budget(_compute_all, list(jobs.values()), live=True),
                                strict=True))  # fmt: skip
        except Exception as exc:  # over budget: every view of the round says so
            computed = dict.fromkeys(jobs, exc)
        except BaseException:  # cancelled (the server stops): the session's next change starts a round again
            _round_done(doc.__dict__.pop(_COMPUTING, None))
            raise
        # dropped if the session was closed meanwhile
        apply_to_session(doc, _show_round, doc, due, {**outcomes, **computed})

    task = asyncio.get_running_loop().create_task(compute())
    _ROUNDS.add(task)
    task.add_done_callback(_ROUNDS.discard)


def _compute_all(jobs: list[Callable[[], Any]]) -> list[Any]:
    """In the live process (or the compute thread): each job's result or exception, in order."""
    return [_outcome(job) for job in jobs]


def _show_round(doc: Any, due: dict[tuple[int, Any], _Update], outcomes: dict[Any, Any]) -> None:
    """Show a round (outcomes of the offloaded updates, the others run now) in the order the updates were first
    requested, their changes held together; one that fails is logged and does not keep the others from
    running. Then start the next round if updates came due meanwhile."""
    computing = doc.__dict__.pop(_COMPUTING, None)
    with pn.io.hold(doc):
        for key, update in due.items():
            if update.show is not None:  # offloaded: every one has its outcome
                _logged(update.show, outcomes[key])
            elif update.run is not None:
                _logged(update.run)
    setattr(doc, _SHOWN_AT, time.monotonic())
    _round_done(computing)
    if getattr(doc, _DUE, None):
        _run_due(doc)


def _logged(fn: Callable[..., Any], /, *args: Any) -> None:
    """``fn(*args)``; an exception is logged, so that one view that fails to draw keeps no other from it."""
    try:
        fn(*args)
    except Exception:
        _log.exception("a view's update failed")


def _round_done(computing: asyncio.Future[None] | None) -> None:
    """Resolve the future of a round that was computing (if any)."""
    if computing is not None and not computing.done():
        computing.set_result(None)


async def _cheap_views_first(doc: Any) -> None:
    """Wait until the live round computing in ``doc`` (if any) has been shown, at most :data:`ROUND_WAIT`, and
    until :data:`CHEAP_FIRST_DELAY` after the last round was shown."""
    computing = getattr(doc, _COMPUTING, None)
    if computing is not None and not computing.done():
        with contextlib.suppress(asyncio.TimeoutError):
            await asyncio.wait_for(asyncio.shield(computing), ROUND_WAIT)
    wait = getattr(doc, _SHOWN_AT, -math.inf) + CHEAP_FIRST_DELAY - time.monotonic()
    if wait > 0:
        await asyncio.sleep(wait)


class Deferrable:
    """A view that can be held while it is not drawn: ``hold()`` it, and its :func:`deferred_while_hidden`
    updates only note that they are due; ``reveal()`` then runs :meth:`catch_up` once (if one was due). Not
    held, it updates as before. An error of a held view is reported when it catches up."""

    _held = False
    _due = False

    def hold(self) -> None:
        """Skip updates from now on until :meth:`reveal` (its card is closed or off the screen)."""
        self._held = True

    def reveal(self) -> None:
        """Update now if an update was skipped while held, and from now on at every change."""
        self._held = False
        if self._due:
            self._due = False
            self.catch_up()

    def catch_up(self) -> None:
        """Bring the view up to date at once (its plots are drawn right after): by default its ``_refresh``,
        the update without its decorators; a view that computes elsewhere overrides this."""
        self._refresh()  # type: ignore[attr-defined]


def made(view: object, plots: str) -> bool:
    """Whether ``view``'s figures cached as ``plots`` (a ``functools.cached_property``) have been made.

    A view in a card closed at the start makes its Bokeh figures when they are first needed (drawn, or read by
    a test), from the newest results it was given: a page's build then makes only the figures of its first
    card (the FE page 0.18 s instead of 0.6 s of the server's time per new session). Until then its drawings
    only keep the results."""
    return plots in vars(view)


def deferred_while_hidden(method: Callable[..., None]) -> Callable[..., None]:
    """Decorate a :class:`Deferrable` view's update: while the view is held, a call only marks it due."""

    @functools.wraps(method)
    def wrapper(self: Any, *args: Any, **kwargs: Any) -> None:
        if self._held:
            self._due = True
            return
        method(self, *args, **kwargs)

    return wrapper


class Burst:
    """Tells a request that follows a quiet time from one within a burst of requests.

    Key presses on a slider set its ``value_throttled`` (a release) at every step, so a held arrow key sends
    a release every few tens of milliseconds. A view that computes on release should start at once for a
    single press or a released drag, and skip the middle of a burst.

    Parameters
    ----------
    quiet : float
        Shortest gap after the previous request [s] for a request to count as the first of its burst.
    """

    def __init__(self, quiet: float) -> None:
        self.quiet = quiet
        self._last = -math.inf

    def within(self, now: float) -> bool:
        """Whether a request at ``now`` [s] (any monotonic clock) follows the previous one by less than
        :attr:`quiet`. Notes ``now`` as the previous request."""
        last, self._last = self._last, now
        return now - last < self.quiet


class Lane:
    """One view's jobs, one at a time, the newest first: a request made while its view's previous job still
    computes waits for it, and of the requests that waited only the newest computes (the others are stale).

    A slider drag sends a value at every step. Without a lane each step's job took a compute thread at once
    and computed in parallel with the steps before it, only to be dropped when it finished, the threads
    taking the GIL from the event loop's own work. With a lane a view has at most one job computing and one
    waiting, whatever the number of threads. The load test (benchmarks/bench_load.py, 7 FE sessions, 4
    threads; release to the last plot of the live views and the run-up) went from p50 1.7 s / p95 2.5 s to
    0.99 / 1.7 s.
    """

    def __init__(self) -> None:
        self._lock: asyncio.Lock | None = None  # made on the session's event loop, at its first use

    @contextlib.asynccontextmanager
    async def turn(self, current: Callable[[], bool]) -> AsyncIterator[bool]:
        """Wait for the view's previous job; yields whether this request should compute (``current()``
        still holds: no newer request was made meanwhile). The next request's turn comes at the exit."""
        if self._lock is None:
            self._lock = asyncio.Lock()
        async with self._lock:
            yield current()


def compute_in_worker(
    doc: Any,
    fn: Callable[..., Any],
    args: tuple[Any, ...],
    show: Callable[[Any], None],
    current: Callable[[], bool],
    lane: Lane,
) -> None:
    """``show(fn(*args))`` for a server session's view: computed in a worker process of app.limits within the
    session budget, shown on the session's next tick (with its document lock) if ``current()`` still holds
    (the newest request wins) and the session is alive. An error, the exceeded budget included, reaches
    ``show`` as the exception (shown in the page, never raised into the event loop).

    The cheap views first: a result is not shown before the session's live round then computing (the
    :func:`coalesced` views of the same step) has been shown, nor until :data:`CHEAP_FIRST_DELAY` after it.
    The browser then draws them in a frame of their own. When both arrived together it drew them in one
    frame: with every card of the de Laval page open, a step painted the Campbell diagram after 292-346 ms
    (4 runs of ``benchmarks/bench_app_latency.py --reps 5 --models delaval``), 196-226 ms with the wait; the
    time response 293-341 ms, then 351-363 ms.

    Parameters
    ----------
    doc : bokeh.document.Document
        The session's document, captured when the request was made.
    fn : callable
        A module-level, picklable computation; ``args`` its picklable arguments.
    show : callable
        Draws the result (or the exception).
    current : callable
        Whether the request is still the newest of its view (checked before it computes, in its ``lane``,
        and when the result is in).
    lane : Lane
        The view's lane: the request waits for the view's previous job and is skipped if a newer one was made
        meanwhile.
    """

    async def job() -> None:
        async with lane.turn(current) as newest:
            if not newest or not session_alive(doc):  # superseded, or closed while queued: nobody to show it to
                return
            try:
                result = await run_within_budget(fn, *args, process=True)
            except Exception as exc:
                result = exc
        if current():
            await _cheap_views_first(doc)
        if current():
            apply_to_session(doc, show, result)  # dropped if the session was closed meanwhile

    pn.state.execute(job)


def busy_capable(component: Any) -> Any:
    """Give ``component`` (a Panel layout or pane) the busy badge's stylesheet and return it."""
    component.stylesheets = [*component.stylesheets, BUSY_STYLESHEET]
    component.styles = {**component.styles, BUSY_PROPERTY: "0"}
    return component


#: Attribute of a box waiting to be shown busy: the session document whose timer shows it; and attribute of
#: that document: {id(box): (box, time.monotonic() at which it is due)} (see :func:`set_busy`).
_BUSY_DOC = "_rotorlab_busy_doc"
_BUSY_DUE = "_rotorlab_busy_due"


def set_busy(component: Any, busy: bool) -> None:
    """Show or hide the busy badge of a box made :func:`busy_capable` (inline styles only: no layout pass).

    In a connected server session the badge is shown only if the box is still busy :data:`BUSY_DELAY` after
    it was made so (one timer of the session shows every box then due, in one message); hiding it is at once
    and cancels a badge not yet shown. Without a session (tests, notebooks) it is shown at once.

    While a server session's page is still being built (its browser not connected yet), the badge is not
    shown: a box made busy then stayed busy in the browser although its job finished and its plots filled
    in (the page's first jobs, e.g. the de Laval stability map, which waits for a worker process). The
    first results of a page fill in where its plots are, without a badge.
    """
    if busy and _building_page():
        return
    waiting = component.__dict__.get(_BUSY_DOC)
    doc = _connected_doc() if busy else None
    if doc is not None and waiting is doc:
        return  # due to be shown already: busy since it was first made so (a drag's steps do not delay it)
    if waiting is not None:  # not shown yet, and need not be any more
        del component.__dict__[_BUSY_DOC]
        getattr(waiting, _BUSY_DUE, {}).pop(id(component), None)
    if doc is not None and not is_busy(component) and _show_busy_later(doc, component):
        return
    _set_badge(component, busy)


def _show_busy_later(doc: Any, component: Any) -> bool:
    """Note ``component`` due to be shown busy in ``doc`` after :data:`BUSY_DELAY` and start the session's
    timer if it has none; False (nothing noted) if no event loop runs here to time it."""
    try:
        loop = asyncio.get_running_loop()
    except RuntimeError:
        return False
    due: dict[int, tuple[Any, float]] | None = getattr(doc, _BUSY_DUE, None)
    if due is None:
        due = {}
        setattr(doc, _BUSY_DUE, due)
        loop.call_later(BUSY_DELAY, apply_to_session, doc, _show_due, doc)
    due[id(component)] = (component, time.monotonic() + BUSY_DELAY)
    component.__dict__[_BUSY_DOC] = doc
    return True


def _show_due(doc: Any) -> None:
    """On the session's tick: show the boxes that are due (together), and wait again for those that are not."""
    due: dict[int, tuple[Any, float]] = doc.__dict__.pop(_BUSY_DUE, {})
    now = time.monotonic() + 0.01  # a box made busy in the same step as the first is due with it
    later = {key: item for key, item in due.items() if item[1] > now}
    with pn.io.hold(doc):
        for key, (component, _) in due.items():
            if key not in later:
                component.__dict__.pop(_BUSY_DOC, None)
                _set_badge(component, True)
    if later:
        setattr(doc, _BUSY_DUE, later)
        wait = min(at for _, at in later.values()) - time.monotonic()
        asyncio.get_running_loop().call_later(max(wait, 0.0), apply_to_session, doc, _show_due, doc)


def _set_badge(component: Any, busy: bool) -> None:
    """Set the box's busy property (nothing is sent when it is unchanged)."""
    styles = {**component.styles, BUSY_PROPERTY: "1" if busy else "0"}
    if styles != component.styles:
        component.styles = styles


def _building_page() -> bool:
    """Whether the current document belongs to a server session whose browser has not connected yet."""
    doc = pn.state.curdoc
    return getattr(doc, "session_context", None) is not None and _connected_doc() is None


def is_busy(component: Any) -> bool:
    """Whether the busy badge of ``component`` is shown."""
    return bool(component.styles.get(BUSY_PROPERTY) == "1")
