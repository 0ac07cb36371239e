"""Pieces every page shares: validated URL state, downloads (CSV, JSON, TOML) and a TOML writer.

* :func:`link_url` puts a form's fields in the page's query string (``?crack_depth=0.3&...``, a second after
  the last change) so a link reproduces the view. Values arriving from the URL are untrusted: each is parsed
  and checked by the form's own parameter (type and bounds) one at a time; a bad one is ignored, the default
  kept, and the returned alert says which and why. Nothing from the URL is evaluated.
* :func:`download_buttons` offers the current result as CSV (one table, or a zip of one CSV per table), JSON
  (the parameters and every table) and the parameters as TOML, computed when the button is pressed.
* :func:`control` makes the widget of a form field: a slider, switch or selector that acts promptly and copies
  its released value into the settled form of the expensive views.
* :func:`sections` lays out a page's views as collapsible sections; only the open ones are drawn, and a view
  is updated only while it is on the screen.
* :func:`to_toml` writes the nested mappings of a rotor or preset file (the standard library reads TOML but
  does not write it).
"""

from __future__ import annotations

import asyncio
import contextlib
import io
import json
import math
import zipfile
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import panel as pn
import panel_material_ui as pmui
import param
from bokeh.models import CustomJS

from app.forms import bounds_text
from app.limits import apply_to_session
from app.plotly_loader import PlotlyLoader
from app.plots import same_column
from app.stylesheets import StyleSheetGuard
from app.updates import Deferrable, batched, prompt
from app.viewport import InView

#: A result as tables: table name -> column name (with its unit, e.g. ``"speed [rpm]"``) -> 1-D values.
Tables = Mapping[str, Mapping[str, Any]]


# -- controls ----------------------------------------------------------------------------------------------------
#: The widget of each kind of form field; a field takes the entry of the nearest class in its type's MRO (an
#: Integer is a Number, but gets an integer slider).
WIDGETS: dict[type[param.Parameter[Any]], type[Any]] = {
    param.Number: pmui.FloatSlider,
    param.Integer: pmui.IntSlider,
    param.Range: pmui.EditableRangeSlider,
    param.Boolean: pmui.Switch,
    param.Selector: pmui.Select,
}


#: The sliders' thumb, track and value label move to a new value at once. Material UI animates them for 150 ms,
#: and on this 2-core machine with software rendering every frame of that animation re-composited the whole
#: page (15-30 ms a frame with every card open, in a Chromium trace), while the step's new plot data were on
#: their way: the de Laval forced-response card's modal views, key press to painted, 128-130 ms -> 107-119 ms
#: (two alternating runs of 10 crack-depth presses each).
SLIDER_SX = {
    "& .MuiSlider-thumb": {"transition": "none"},
    "& .MuiSlider-track": {"transition": "none"},
    "& .MuiSlider-valueLabel": {"transition": "none"},
}


def control(live: param.Parameterized, name: str, settled: param.Parameterized, kind: type[Any] | None = None) -> Any:
    """The widget of field ``name`` of the form ``live``; its released value also sets that field of ``settled``.

    ``live`` follows every value a slider sends while it is dragged (the cheap views); ``settled`` follows the
    release (``value_throttled``; every change for a widget without one, a switch or a selector) and drives
    the expensive views. ``kind`` overrides the widget class of :data:`WIDGETS`. The widget is
    :func:`app.updates.prompt` (acted on after 5 ms, not Panel's 50 ms); its tooltip says what the field does
    and its range. A slider moves without animation (:data:`SLIDER_SX`).
    """
    parameter = live.param[name]
    if kind is None:
        kind = next(WIDGETS[cls] for cls in type(parameter).__mro__ if cls in WIDGETS)
    widget = prompt(kind.from_param(parameter, sizing_mode="stretch_width"))
    if isinstance(widget, (pmui.FloatSlider, pmui.IntSlider, pmui.RangeSlider)):
        widget.sx = {**(widget.sx or {}), **SLIDER_SX}
    widget.description = f"{parameter.doc or ''} {bounds_text(parameter)}".strip()
    event = "value_throttled" if "value_throttled" in widget.param else "value"

    discrete = isinstance(widget, pmui.DiscreteSlider)

    def settle(change: param.parameterized.Event) -> None:
        # a DiscreteSlider's value_throttled is the option's *index*: its value is the option
        setattr(settled, name, widget.value if discrete else change.new)

    widget.param.watch(settle, event)
    return widget


# -- layout --------------------------------------------------------------------------------------------------------
class Gate(pn.viewable.Viewer, Deferrable):
    """A card's body whose drawing its page defers while the card is closed or off the screen.

    For a page whose views are drawn by the page itself (the FE rotor's and the Cardan rotor's cards, drawn from
    one result): pass the gate to :func:`sections` as the card's body and draw through :meth:`draw`. While the gate is
    held, a drawing is kept (the newest per key) and done once when the card is shown again: only what the
    browser would draw and nobody would see is deferred. A page may also leave out what only a held card
    shows from its computation, and draw through the gate a request for it (:func:`shown_or_requested`: the FE
    run-up and stability map, the Cardan synchrosqueezing; the FE live views by parts, ``app.fe.live.PARTS``);
    the exports compute what they need themselves.
    """

    def __init__(self, body: Any = None, **params: Any) -> None:
        super().__init__(**params)
        self.body = body  # or later, with :meth:`around`
        self._make: Callable[[], Any] | None = None
        self._pending: dict[str, Callable[[], None]] = {}

    def around(self, body: Any = None, *, make: Callable[[], Any] | None = None) -> Gate:
        """This gate with ``body`` as the card's content (a page builds its layouts after its gates), or with
        the content ``make()`` returns, made once, when the card is first drawn: a card closed at the start
        then costs its page nothing until it is opened (its figures are made then, from the page's results of
        that moment)."""
        if (body is None) == (make is None):
            raise TypeError("give the card's content or the function that makes it, not both or neither")
        self.body, self._make = body, make
        return self

    @property
    def held(self) -> bool:
        """Whether the card is closed or off the screen."""
        return self._held

    def draw(self, key: str, fn: Callable[[], None]) -> None:
        """``fn()`` now, or (held) when the card is shown, replacing a drawing of the same ``key`` kept before."""
        if self._held:
            self._pending[key] = fn
            self._due = True
            return
        self.cancel(key)
        fn()

    def cancel(self, key: str) -> None:
        """Forget the drawing of ``key`` kept while held, if any (it has been done another way)."""
        self._pending.pop(key, None)

    def catch_up(self) -> None:
        pending, self._pending = self._pending, {}
        for fn in pending.values():
            fn()

    def __panel__(self) -> pn.viewable.Viewable:
        if self._make is not None:
            self.body, self._make = self._make(), None
        return self.body


def shown_or_requested(gates: Sequence[Gate], key: str, request: Callable[[], None]) -> bool:
    """Whether a computation that only the cards of ``gates`` show can be made now: True if one of them is on
    the screen (the requests of ``key`` kept before are then forgotten: this one serves them); else False, and
    ``request`` is drawn through each gate as ``key``, to be made when the first of them is shown."""
    if all(gate.held for gate in gates):
        for gate in gates:
            gate.draw(key, request)
        return False
    for gate in gates:
        gate.cancel(key)
    return True


def sections(*items: tuple[str, Deferrable], open_at_start: Sequence[int] = (0,)) -> pmui.Column:
    """A page's views as collapsible cards (title, body); a view is drawn and updated only where a person can see it.

    * A card closed at the start holds an empty column; opening it puts the body in (once: closing it again only
      hides it), so the browser lays out and draws its plots then, from the data the view holds at that moment.
      Each card shown at the start costs the browser its layout and first drawing: on this 2-core machine the
      de Laval page was fully rendered 7.5 s after the request with its four view cards shown, 4.1 s with only
      the Campbell card open (``benchmarks/bench_app_latency.py``, medians of three warm visits).
    * A body is an :class:`app.updates.Deferrable` (a view, or a :class:`Gate` around a card's content; anything
      else is a TypeError). It is held while its card is closed or scrolled out of the browser's viewport (an
      :class:`InView` in the card's column reports it): it skips its updates, and catches up once when it is
      shown again. A slider step then costs the browser the drawing of the views on the screen only, not of
      every open card's (the README's latency table has the numbers).

    The column is Bokeh's, not pmui's: in panel-material-ui 0.16 a Bokeh figure put into a pmui column after the
    page is drawn fails to lay out ("Cannot read properties of undefined (reading 'top_panel')"); so does
    ``pmui.Accordion(dynamic=True)``, which would otherwise do this.
    """
    cards = []
    for index, (title, body) in enumerate(items):
        if not isinstance(body, Deferrable):
            raise TypeError(
                f"the body of the card {title!r} must be an app.updates.Deferrable (a view, or a Gate around the "
                f"card's content), got {type(body).__name__}"
            )
        shown = index in open_at_start
        probe = InView(height=0, width=0, margin=0, sizing_mode="fixed")
        box = pn.Column(probe, *([body] if shown else []), sizing_mode="stretch_width", margin=0)
        card = pmui.Card(box, title=title, collapsible=True, collapsed=not shown, sizing_mode="stretch_width",
                         margin=(5, 5), title_variant="h6")  # fmt: skip
        if not shown:
            body.hold()  # not drawn: no need to compute it at every change until it is
        follow = _follower(card, box, probe, body)
        card.param.watch(follow, "collapsed")
        probe.param.watch(follow, "in_view")
        cards.append(card)
    # plotly.js for the 3-D views of the cards, fetched once the page is drawn (app.plotly_loader); before the
    # cards, BokehJS's stylesheets rewritten only when their text changes (app.stylesheets)
    loader = PlotlyLoader(height=0, width=0, margin=0, sizing_mode="fixed")
    guard = StyleSheetGuard(height=0, width=0, margin=0, sizing_mode="fixed")
    return pmui.Column(guard, *cards, loader, sizing_mode="stretch_width", margin=0)


def _follower(
    card: pmui.Card, box: pn.Column, probe: InView, body: Deferrable
) -> Callable[[param.parameterized.Event], None]:
    """The watcher of a card's ``collapsed`` and its probe's ``in_view``: fills the box when the card is first
    opened, holds the body while it is hidden and reveals it when it is shown."""

    def follow(event: param.parameterized.Event) -> None:
        if event.name == "collapsed" and not event.new:
            probe.in_view = True  # its header was just clicked, so the card is on the screen
        if card.collapsed or not probe.in_view:
            body.hold()
            return
        try:
            batched(body.reveal)()  # its figures catch up with the controls (in one message) before they are drawn
        finally:
            if len(box.objects) == 1:
                box.objects = [probe, body]  # drawn even if the catch-up failed (the view reports why)

    return follow


# -- 3-D figures ---------------------------------------------------------------------------------------------------
#: What every Plotly figure of the app asks of its layout: no side margins (the 3-D scene fills its pane) and the
#: legend inside the scene, at its top left.
PLOTLY_LAYOUT: dict[str, dict[str, Any]] = {
    "margin": {"l": 0, "r": 0, "t": 40, "b": 0},
    "legend": {"x": 0.0, "y": 1.0, "xanchor": "left"},
}
_KEEP_PLOTLY_LAYOUT = """
const layout = cb_obj.layout || {};
const margin = layout.margin || {};
const legend = layout.legend || {};
const kept = (part, want) => Object.entries(want).every(([key, value]) => part[key] === value);
if (!kept(margin, wanted.margin) || !kept(legend, wanted.legend)) {
  cb_obj.layout = {...layout, margin: {...margin, ...wanted.margin}, legend: {...legend, ...wanted.legend}};
}
"""


#: The configuration of every Plotly pane: no Plotly logo, and the 3-D scenes drawn at one pixel per CSS pixel.
#: Plotly draws WebGL at ``plotGlPixelRatio`` = 2 whatever the screen (4 pixels per CSS pixel on a projector or
#: an ordinary monitor); at 1 a high-density screen shows the scene a little softer, and every display draws a
#: quarter of the pixels at each update and each frame of a rotation.
PLOTLY_CONFIG: dict[str, Any] = {"displaylogo": False, "plotGlPixelRatio": 1}


def with_plotly_layout(layout: dict[str, Any]) -> dict[str, Any]:
    """``layout`` with :data:`PLOTLY_LAYOUT`'s margins and legend position merged in (a new dict)."""
    merged = dict(layout)
    for part, wanted in PLOTLY_LAYOUT.items():
        merged[part] = {**(merged.get(part) or {}), **wanted}
    return merged


class _FigureParts:
    """A figure's traces and layout where Panel's Plotly pane reads them from a Plotly figure."""

    __slots__ = ("_data", "_layout")

    def __init__(self, data: list[dict[str, Any]], layout: dict[str, Any]) -> None:
        self._data, self._layout = data, layout


def _copied(value: Any) -> Any:
    """``value`` with its dictionaries and lists copied, its arrays not: Panel pops a trace's arrays, nested ones
    too (``line.color``), out of the dictionaries it is given, and the pane's object must keep them."""
    if isinstance(value, dict):
        return {key: _copied(item) for key, item in value.items()}
    if isinstance(value, list):
        return [_copied(item) for item in value]
    return value


class _KeptLayoutPlotly(pn.pane.Plotly):
    """A Plotly pane whose Bokeh model carries :data:`_KEEP_PLOTLY_LAYOUT` as a callback on its ``layout``, and
    whose figures are sent with :data:`PLOTLY_LAYOUT` merged in already.

    The callback is put on the model directly: with ``pane.jscallback`` (Panel's link machinery, set up again for
    every session's model) the load test's cheap-view p95 rose from 0.78 to 1.02-1.03 s
    (``benchmarks/bench_load.py``, 20 de Laval sessions).

    The merge on the server makes the callback a no-op for the figures the server sends, so that it acts only on
    the theme's changes. Without it, each new figure reached the browser without the legend's position, the
    callback set it, and the browser sent the whole layout back (10 kB per FE 3-D figure and step; 7-25 ms of
    the server's event loop). Panel then saw the next figure's layout differ from the model's (the kept one) and
    sent it again; and the browser drew each 3-D scene a second time, 250 ms after the first (Panel's
    ``_render_count`` timer on a layout change).
    """

    def _to_figure(self, obj: Any) -> Any:
        """A figure dictionary as it is (copied), not through ``plotly.graph_objects.Figure``.

        Panel builds a validated Plotly figure for every new object, only to read its traces and layout back,
        with Python Plotly's default template added to the layout. For the FE mode shape, a change with its patch
        message took 8.4 ms of the server's event loop and 12.5 kB of JSON that way, 2.4 ms and 3.0 kB this way
        (in-process, warm). Without the template, plotly.js draws with its own defaults (a white scene with grey
        grid lines, as the Bokeh views), which the material theme styles. The app's figures are checked against
        Plotly's schema in the tests instead (``tests/app/_figures.py``).
        """
        if isinstance(obj, dict) and set(obj) <= {"data", "layout"}:
            data = obj.get("data") or []
            return _FigureParts(_copied(data if isinstance(data, list) else [data]), _copied(obj.get("layout") or {}))
        return super()._to_figure(obj)

    def _update_data_sources(self, cds: Any, trace: dict[str, Any]) -> bool:
        """Put the trace's arrays into its data source: only those that changed, in one event.

        Panel compares each array with ``!=``, so an array holding a NaN (a gap, :func:`app.plots.gapped`) always
        differed and was sent again (the mode shape's positions along the shaft with every new mode), and it
        set each array as an event of its own.
        """
        arrays: dict[str, list[Any]] = {}
        pn.pane.Plotly._get_sources_for_trace(trace, arrays)
        if set(cds.data) != set(arrays):
            cds.data = arrays
            return True
        changed = {key: column for key, column in arrays.items() if not same_column(cds.data[key], column)}
        if changed:
            cds.data.update(changed)
        return bool(changed)

    @classmethod
    def _plotly_json_wrapper(cls, fig: Any) -> dict[str, Any]:
        json: dict[str, Any] = super()._plotly_json_wrapper(fig)
        json["layout"] = with_plotly_layout(json.get("layout") or {})
        return json

    def _get_model(self, doc: Any, root: Any = None, parent: Any = None, comm: Any = None) -> Any:
        model = super()._get_model(doc, root, parent, comm)
        model.js_on_change("layout", CustomJS(args={"wanted": PLOTLY_LAYOUT}, code=_KEEP_PLOTLY_LAYOUT))
        return model


def plotly_pane(figure: Any, **kwargs: Any) -> pn.pane.Plotly:
    """A Plotly pane (configured with :data:`PLOTLY_CONFIG`) whose figures keep :data:`PLOTLY_LAYOUT`'s margins
    and legend position.

    panel-material-ui 0.16 themes a Plotly model in the browser by merging its own layout over the figure's
    (``apply_plotly_theme``: margins of 64 px, the legend outside the plot at x = 1.02), when the page is drawn
    and whenever the model is put into a layout, e.g. when its card is opened. The legend outside then took its
    width from the plot area: in a 414 px pane the FE rotor's deflected shaft was drawn 122 px wide, its mode
    shape 247 px. A JavaScript callback on the model's ``layout`` puts the app's values back after each change.
    The pane has no side margins (default ``margin=(5, 0)``): Panel draws the figure as wide as the pane's box with
    its margins, so that the figure's last 20 px were hidden.
    """
    config = {**PLOTLY_CONFIG, **kwargs.pop("config", {})}
    return _KeptLayoutPlotly(figure, **{"margin": (5, 0), **kwargs, "config": config})


# -- URL state ---------------------------------------------------------------------------------------------------
def _parse_scalar(parameter: param.Parameter, raw: str) -> Any:
    """``raw`` as a Boolean, Integer or Number value; raises ValueError if it is not one."""
    if isinstance(parameter, param.Boolean):
        text = raw.strip().lower()
        if text not in ("true", "1", "yes", "on", "false", "0", "no", "off"):
            raise ValueError("expected true or false")
        return text in ("true", "1", "yes", "on")
    value = float(raw)
    if not math.isfinite(value):
        raise ValueError("expected a finite number")
    if isinstance(parameter, param.Integer):
        if not value.is_integer():
            raise ValueError("expected an integer")
        return int(value)
    return value


def _parse(parameter: param.Parameter, raw: str) -> Any:
    """``raw`` (a query-string value) as a value of ``parameter``; raises ValueError if it is not one."""
    if isinstance(parameter, param.Boolean | param.Number):  # param.Integer is a Number
        return _parse_scalar(parameter, raw)
    if isinstance(parameter, param.Range):
        pair = json.loads(raw)
        if not (isinstance(pair, list) and len(pair) == 2):
            raise ValueError("expected [low, high]")
        low, high = (float(v) for v in pair)
        if not (math.isfinite(low) and math.isfinite(high) and low <= high):
            raise ValueError("expected finite low <= high")
        return (low, high)
    if isinstance(parameter, param.Selector):
        options = parameter.objects
        values = list(options.values()) if isinstance(options, Mapping) else list(options)
        names = [str(v) for v in values]
        if raw not in names:
            raise ValueError(f"expected one of {', '.join(names)}")
        return values[names.index(raw)]
    raise ValueError(f"{type(parameter).__name__} parameters are not read from the URL")


def apply_query(form: param.Parameterized, fields: Sequence[str], query: Mapping[str, Any]) -> list[str]:
    """Set ``form``'s ``fields`` from the ``query`` strings, each validated by its parameter.

    Returns one message per rejected value (the field keeps its value); unknown keys are ignored.
    """
    problems: list[str] = []
    for name in fields:
        if name not in query:
            continue
        raw = query[name]
        raw = raw[0] if isinstance(raw, list | tuple) and raw else raw
        raw = raw.decode() if isinstance(raw, bytes) else str(raw)
        parameter = form.param[name]
        try:
            setattr(form, name, _parse(parameter, raw))
        except Exception as exc:  # the parameter's own check (bounds, type): report, keep the default
            label = parameter.label or name
            problems.append(f"`{name}={raw[:40]}` ignored ({label}): {str(exc)[:160]}")
    return problems


def mirror(
    state_type: type[param.Parameterized],
    prefix: str,
    fields: Sequence[str],
    form: param.Parameterized,
    *followers: param.Parameterized,
) -> param.Parameterized:
    """A new ``state_type`` (a page's URL fields: each of ``fields`` of ``form`` under ``prefix``) kept equal to
    ``form`` both ways; a value set in the state (from the link) also goes to each of ``followers``.

    A page mirrors its settled form, followed by the live one: a slider's value reaches the link when it is
    released, not at every step of a drag. A value of ``form`` the state refuses (the FE page's uploaded rotor,
    whose preset key is not shareable by link) stays out of it.
    """
    state = state_type()

    def to_form(*events: param.parameterized.Event) -> None:
        values = {e.name[len(prefix) :]: e.new for e in events}
        for target in (form, *followers):
            target.param.update(**values)

    def to_state(*events: param.parameterized.Event) -> None:
        _put(state, {prefix + e.name: e.new for e in events})

    _put(state, {prefix + n: getattr(form, n) for n in fields})
    state.param.watch(to_form, [prefix + n for n in fields])
    form.param.watch(to_state, list(fields))
    return state


def _put(target: param.Parameterized, values: dict[str, Any]) -> None:
    """Set ``values`` in ``target`` as one change; if it refuses one, set the others one by one."""
    try:
        target.param.update(**values)  # one change of the link for a preset's many fields
    except ValueError:
        for name, value in values.items():
            with contextlib.suppress(ValueError):
                setattr(target, name, value)


#: How long the URL waits after the last change of its fields before it follows them [s]. Rewriting the query
#: string costs a round trip that the views' updates would otherwise wait behind: the server sends the new
#: query, the browser rewrites its address and sends the new ``href`` back, and the server parses it. Timed on
#: the de Laval page (a crack-depth key press with the Campbell card on the screen, the browser's and server's
#: clocks): the modal views were painted 169-232 ms after the key with the URL written at once, 129-138 ms
#: without it. A second later the views of a step, the transient ones included, have been drawn; a link
#: copied after that is the current one.
URL_DELAY = 1.0


#: Significant digits of a number in the link: a slider's value comes from the browser's arithmetic on its step
#: (0.45999999999999996 for 0.46), which a shared link should not show.
URL_DIGITS = 12


def _link_value(value: Any) -> Any:
    """``value`` as the link shows it: floats (also in a range) rounded to :data:`URL_DIGITS` digits."""
    if isinstance(value, float):
        return float(f"{value:.{URL_DIGITS}g}")
    if isinstance(value, tuple):
        return tuple(_link_value(v) for v in value)
    return value


def clone_parameter(parameter: param.Parameter) -> param.Parameter:
    """A new parameter of the same type with the default, bounds, step, options, label and doc of ``parameter``,
    for another class (param cannot share one). Not a deep copy: a parameter read from a form instance is owned
    by that instance, so a deep copy copies the form with its watchers and the page objects they are bound to
    (it failed on the study page)."""
    kw: dict[str, Any] = {"default": parameter.default, "label": parameter.label, "doc": parameter.doc}
    if isinstance(parameter, param.Number | param.Range):  # param.Integer is a Number
        kw.update(bounds=parameter.bounds, softbounds=parameter.softbounds, step=parameter.step,
                  inclusive_bounds=parameter.inclusive_bounds)  # fmt: skip
    if isinstance(parameter, param.Selector):
        kw.update(objects=dict(parameter.names) if parameter.names else list(parameter.objects))
    return type(parameter)(**kw)


def _lagging(form: param.Parameterized, fields: Sequence[str], delay: float) -> param.Parameterized:
    """A copy of ``fields`` of ``form`` (the same parameters) that follows ``form`` ``delay`` seconds after its
    last change, with the newest values (rounded: :func:`_link_value`), and passes a change made in it (from the
    browser's address) to ``form`` at once. Outside a server session it follows at once."""
    copy_type = type(
        f"{type(form).__name__}Link", (param.Parameterized,), {n: clone_parameter(form.param[n]) for n in fields}
    )
    link = copy_type(**{n: _link_value(getattr(form, n)) for n in fields})
    pending: dict[str, Any] = {}
    timer: list[asyncio.TimerHandle] = []

    def flush() -> None:
        values = {name: _link_value(value) for name, value in pending.items()}
        pending.clear()
        _put(link, values)

    def follow(*events: param.parameterized.Event) -> None:
        pending.update({e.name: e.new for e in events})
        doc = pn.state.curdoc
        try:
            loop = asyncio.get_running_loop()
        except RuntimeError:  # not on the server's event loop (tests, notebooks)
            loop = None
        if loop is None or doc is None or doc.session_context is None:
            flush()
            return
        for handle in timer:
            handle.cancel()
        # on the session's tick, with its document lock and as Panel's current document; dropped if it closed
        timer[:] = [loop.call_later(delay, apply_to_session, doc, flush)]

    def back(*events: param.parameterized.Event) -> None:
        # the form's own value rounded is not a change (the views would compute again for 4e-17)
        changed = {e.name: e.new for e in events if _link_value(getattr(form, e.name)) != e.new}
        if changed:
            _put(form, changed)

    form.param.watch(follow, list(fields))
    link.param.watch(back, list(fields))
    return link


def link_url(form: param.Parameterized, fields: Sequence[str]) -> pmui.Alert:
    """Keep ``fields`` of ``form`` in the URL query string, reading the validated values on load.

    The URL follows a change :data:`URL_DELAY` seconds after the last one, so that the views of a step are
    drawn first. Returns an alert that is visible only when a value of the URL was rejected
    (a page shows it at the top). Outside a server session (tests, notebooks) nothing is linked and the alert
    stays hidden.
    """
    alert = pmui.Alert(
        "", title="Some values in the link were not valid and were ignored", severity="warning",
        visible=False, sizing_mode="stretch_width",
    )  # fmt: skip
    location = pn.state.location
    if location is None or pn.state.curdoc is None or pn.state.curdoc.session_context is None:
        return alert
    problems = apply_query(form, fields, location.query_params)
    if problems:
        alert.object = "\n".join(f"- {p}" for p in problems)
        alert.visible = True
    # The rejected values are still in the query string: Panel's own sync would try them again and fail;
    # they were reported above, and sync then writes the valid current values back to the URL.
    link = _lagging(form, fields, URL_DELAY)
    location.sync(link, {name: name for name in fields}, on_error=lambda _rejected: None)
    return alert


# -- downloads ---------------------------------------------------------------------------------------------------
def _column(values: Any) -> list[Any]:
    array = np.asarray(values)
    if array.dtype.kind == "c":
        raise TypeError("complex columns: export magnitude and phase as separate real columns")
    return array.ravel().tolist()


def tables_to_csv(table: Mapping[str, Any]) -> str:
    """One table as CSV text: a header of the column names, then one row per index (columns of equal length)."""
    columns = {name: _column(values) for name, values in table.items()}
    lengths = {len(v) for v in columns.values()}
    if len(lengths) > 1:
        raise ValueError(f"columns of one table need equal lengths, got {sorted(lengths)}")
    out = io.StringIO()
    out.write(",".join(_csv_field(name) for name in columns) + "\n")
    for row in zip(*columns.values(), strict=True):
        out.write(",".join(repr(float(v)) if isinstance(v, float) else _csv_field(str(v)) for v in row) + "\n")
    return out.getvalue()


def _csv_field(text: str) -> str:
    return '"' + text.replace('"', '""') + '"' if any(c in text for c in ',"\n') else text


def _json_default(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"cannot write {type(value).__name__} as JSON")


def to_json(parameters: Mapping[str, Any], tables: Tables) -> str:
    """The parameters and every table as one JSON document (non-finite numbers written as null)."""
    doc = {"parameters": parameters, "tables": {k: {c: _column(v) for c, v in t.items()} for k, t in tables.items()}}
    text = json.dumps(doc, default=_json_default, allow_nan=True, indent=1)
    return text.replace("NaN", "null").replace("-Infinity", "null").replace("Infinity", "null")


def csv_payload(stem: str, tables: Tables) -> tuple[bytes, str]:
    """(content, filename): a CSV for one table, a zip of ``<stem>_<table>.csv`` files for several."""
    if len(tables) == 1:
        (table,) = tables.values()
        return tables_to_csv(table).encode(), f"{stem}.csv"
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, table in tables.items():
            archive.writestr(f"{stem}_{name}.csv", tables_to_csv(table))
    return buffer.getvalue(), f"{stem}_csv.zip"


def download_buttons(
    stem: str,
    tables: Callable[[], Tables],
    parameters: Callable[[], Mapping[str, Any]],
) -> pmui.Row:
    """CSV, JSON and TOML download buttons; each calls ``tables`` / ``parameters`` when pressed."""

    def _csv() -> io.BytesIO:
        content, filename = csv_payload(stem, tables())
        csv_button.filename = filename
        return io.BytesIO(content)

    def _json() -> io.BytesIO:
        return io.BytesIO(to_json(parameters(), tables()).encode())

    def _toml() -> io.BytesIO:
        return io.BytesIO(to_toml(parameters()).encode())

    common = {"embed": False, "sizing_mode": "stretch_width"}
    csv_button = pmui.FileDownload(callback=_csv, filename=f"{stem}.csv", label="CSV", **common)
    buttons = [
        csv_button,
        pmui.FileDownload(callback=_json, filename=f"{stem}.json", label="JSON", **common),
        pmui.FileDownload(callback=_toml, filename=f"{stem}.toml", label="TOML (parameters)", **common),
    ]
    for button, what in zip(buttons, ("the plotted data as CSV", "parameters and data as JSON", "the inputs"),
                            strict=True):  # fmt: skip
        button.description = f"Download {what}."
        # set after construction: Panel 1.9 warns (PendingDeprecationWarning) on any style argument
        button.variant = "outlined"
    return pmui.Row(*buttons, sizing_mode="stretch_width")


# -- TOML ----------------------------------------------------------------------------------------------------------
def _toml_key(key: str) -> str:
    return key if key and all(c.isalnum() or c in "_-" for c in key) else json.dumps(key)


def _toml_value(value: Any) -> str:
    if isinstance(value, bool | np.bool_):
        return "true" if value else "false"
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        number = float(value)
        if math.isnan(number):
            return "nan"
        if math.isinf(number):
            return "inf" if number > 0 else "-inf"
        return repr(number)
    if isinstance(value, str):
        return json.dumps(value)  # a JSON string is a valid TOML basic string
    if isinstance(value, np.ndarray):
        return _toml_value(value.tolist())
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} as a TOML value")


def _is_table_array(value: Any) -> bool:
    return isinstance(value, list | tuple) and bool(value) and all(isinstance(v, Mapping) for v in value)


def to_toml(data: Mapping[str, Any], _prefix: str = "") -> str:
    """``data`` (nested mappings, lists of mappings as arrays of tables, scalars and lists) as TOML text."""
    lines: list[str] = []
    nested: list[tuple[str, Any]] = []
    for key, value in data.items():
        if value is None:
            continue  # TOML has no null: an absent key means "not given"
        if isinstance(value, Mapping) or _is_table_array(value):
            nested.append((key, value))
        else:
            lines.append(f"{_toml_key(key)} = {_toml_value(value)}")
    for key, value in nested:
        path = f"{_prefix}{_toml_key(key)}"
        if isinstance(value, Mapping):
            lines += ["", f"[{path}]", to_toml(value, path + ".").rstrip("\n")]
        else:
            for item in value:
                lines += ["", f"[[{path}]]", to_toml(item, path + ".").rstrip("\n")]
    text = "\n".join(line for line in lines if line is not None)
    return text.lstrip("\n") + "\n"
