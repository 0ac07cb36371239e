"""Benchmark: dashboard latency in headless chromium (issue #8 targets).

Run: ``.venv/bin/python benchmarks/bench_app_latency.py [--reps 7] [--models delaval,fe,cardan]``.

It serves the app as ``make run`` does (``python -m app.server`` in a process of its own, on a free port;
``--in-process``: ``pn.serve`` in a thread of this process, as ``tests/ui/conftest.py`` does), opens
``?model=<key>`` for each model in Debian's chromium (Playwright, the browser tests' headless flags) and
measures

* **first page**: from ``page.goto`` to the page fully rendered: every plot's data in the page, no busy
  indicator, the Bokeh document idle (all views report they finished drawing), and nothing changed for a
  quiet window. The first visit of each model in the server process is *cold* (its page module imported, its
  caches empty); the later visits are reported apart, as *warm*;
* **open every card**: the pages draw only their first view card at the start; from the clicks that open
  the others to the page fully rendered again (the presses below are measured with every card open);
* **scrolled into view**: each view card (:data:`VIEW_CARDS`) is scrolled to the top of the page's view in
  turn, as a person looking at it would; a view is updated only while it is on the screen
  (``app.common.sections``), so a card that missed changes catches up: from the scroll to its plots drawn
  (the next card was mostly on the screen already; at the end the page is scrolled back to the first card);
* **slider -> plots updated**: with each view card in view in turn, a key press on a slider's thumb
  (Playwright ``press``: key down, then release) until the last data change of the plots has been painted
  (the plots the page updated: those on the screen), split into the *modal / steady* views
  (eigenvalues, Campbell, forced / Bode response), the *stability maps* (speed x crack depth, in rows of their
  own) and the *transient* views (the rest, computed from a time integration: waveforms, spectra, spectrograms,
  orbits, run-ups, 3D trajectories), per slider (``group: slider``) and per card at the top of the view
  (``group @ card``). Every press moves the slider one step further in the same direction, so every value is
  new (no cache hit).

How a change is seen: an init script polls, once per animation frame while the page is not settled (it sleeps
from then until the Bokeh document reports a change or a key is pressed), a checksum (length, finite sum, ends)
of every ColumnDataSource in ``Bokeh.documents[0]`` (HoloViews plots and the Plotly pane's traces both keep
their arrays there) and stamps the time of the frame after the one in which the checksum changed (the frame
in which Bokeh draws it). An update is finished when no busy indicator shows (Panel's ``pn-loading`` class or the
badge of ``app.updates``) and no checksum has changed for a
quiet window (longer than the slowest step of the warm-up press, so a late transient view is not missed).
The rows "(data in page)" stop at the frame in which the last new data were found, before they are drawn:
the difference to the row above is the browser's drawing. A view group none of whose sources changed for a
slider has no row for it.

Targets (issue #8): median <= 150 ms (modal / steady), <= 400 ms (transient), first page <= 5 s; the ratio
column is measured / target (<= 1 meets it). The browser and the server share the machine's cores with any
other work, so run it on a quiet machine, or repeat and report the spread. Bounded: every wait has a timeout
and the whole run stops at ``--budget`` seconds (default 1800).
"""

from __future__ import annotations

import os

# As the served app (app/server.py): one BLAS thread per solve. On 2 cores a multi-threaded OpenBLAS makes the
# small eigen-solves of a slider step 3-5x slower (the Campbell step of the FE page: 0.26-0.47 s -> 45-48 ms).
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
os.environ.setdefault("SSQ_PARALLEL", "0")  # ssqueezepy's parallel mode competes for both cores as well

import argparse  # noqa: E402
import math  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass, field  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
for _path in (ROOT, ROOT / "tests" / "ui", ROOT / "benchmarks"):  # the app package (app.updates names the busy
    if str(_path) not in sys.path:  # indicator); the browser tests' way of opening the cards; bench_load's server
        sys.path.insert(0, str(_path))
APP = ROOT / "app" / "main.py"
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
#: The issue's laptop/projector size is 1280x720; the pages are measured at that viewport [CSS px].
VIEWPORT = {"width": 1280, "height": 720}
#: Targets of issue #8 [s].
TARGETS = {"modal/steady": 0.150, "stability map": 0.150, "transient": 0.400, "first page": 5.0}
#: Sliders moved per model, by the start of their aria label (the widget's label; units may be reworded).
SLIDERS: dict[str, list[str]] = {
    "delaval": ["crack depth", "damping ratio", "operating speed"],
    "fe": ["crack depth", "support stiffness", "angular acceleration"],
    "cardan": ["viscosity", "motor speed", "misalignment angle"],
}
#: The view cards of each page, by the start of their titles; the slider presses are measured with each of them
#: scrolled to the top of the page's view in turn (``--as-loaded``: none, the page as it is first drawn).
VIEW_CARDS: dict[str, list[str]] = {
    "delaval": ["Eigenvalues", "Stability map", "Forced response", "Time response"],
    "fe": ["Campbell diagram", "Unbalance response", "Run-up through", "Run-up analysis", "Floquet"],
    "cardan": ["Spectrum", "Time waveforms", "Time-frequency", "Orbit", "Full spectrum"],
}
#: Column-name prefixes of the data sources of the modal / steady-state views (all other plots are transient).
STEADY_PREFIXES = ("campbell_", "forced_", "fe_campbell_", "fe_bode_")
#: Column-name prefixes of the stability maps (speed x depth; reported apart): the de Laval map (one
#: eigen-analysis per depth) and the FE rotor's Floquet map (one monodromy matrix per speed and depth). The FE
#: map's columns also start with ``fe_``: until 2026-12-17 they were counted as transient.
MAP_PREFIXES = ("stability_", "fe_stab_")
#: Longest wait for a page or an update [s], and the quiet windows [s]: an update is over when nothing has
#: changed for QUIET (at least; see --quiet), the first page when nothing has changed for FIRST_QUIET.
PAGE_TIMEOUT, UPDATE_TIMEOUT = 120.0, 60.0
QUIET, FIRST_QUIET = 0.8, 2.0
#: How long after its key a press waits for a view group that the warm-up press changed and this one has not
#: yet [s]: a late update (e.g. a run-up queued behind the stability map's job on the two cores) is measured,
#: where the quiet window alone ended the press before it and dropped it from the medians.
LATE_WAIT = 5.0
#: How many presses had an expected group after the quiet window ("late") or not within LATE_WAIT ("missing").
LATE: dict[str, int] = {}
SERVER_START_TIMEOUT = 60.0

PROBE = r"""
(() => {
  const P = window.__probe = {key: null, changes: {}, seen: {}, groups: {}, last: 0, idleAt: null, busy: false};
  const seen = new Map();
  const now = () => performance.timeOrigin + performance.now();
  const sumOf = (a, acc) => {
    if (a == null) return acc;
    if (typeof a === 'number') { if (Number.isFinite(a)) { acc.s += a; } acc.n += 1; return acc; }
    if (typeof a === 'string' || typeof a === 'boolean') { acc.n += 1; acc.t += String(a).length; return acc; }
    if (a.length !== undefined) {
      for (let i = 0; i < a.length; i++) {
        const v = a[i];
        if (typeof v === 'number') { if (Number.isFinite(v)) acc.s += v; acc.n += 1; } else sumOf(v, acc);
      }
    }
    return acc;
  };
  // A column's checksum, kept per array: BokehJS replaces a changed column with the array decoded from the
  // message (ColumnDataChanged and the Plotly pane's sources; the app neither patches nor streams), so an array
  // seen before holds what it held. Summing every column at each frame, the probe's JavaScript was 390 ms of a
  // JS profile of two FE steps (a tenth of the page's busy main thread), 254-268 ms with this cache.
  const sums = new WeakMap();
  const columnSig = (v) => {
    const cacheable = v !== null && typeof v === 'object';
    let text = cacheable ? sums.get(v) : undefined;
    if (text === undefined) {
      const acc = sumOf(v, {s: 0, n: 0, t: 0});
      text = acc.n + ':' + acc.s.toPrecision(12) + ':' + acc.t;
      if (cacheable) sums.set(v, text);
    }
    return text;
  };
  const sig = (m) => {
    const parts = [];
    for (const [k, v] of Object.entries(m.data)) parts.push(k + ':' + columnSig(v));
    return parts.join('|');
  };
  const groupOf = (m, plotly) => {
    if (plotly.has(m.id)) return 'transient';
    const keys = Object.keys(m.data).concat(m.name ? [m.name] : []);  // column names, or the source's name
    if (keys.some(k => MAPS.some(p => k.startsWith(p)))) return 'stability map';
    if (keys.some(k => STEADY.some(p => k.startsWith(p)))) return 'modal/steady';
    if (keys.some(k => k.startsWith('fe_') || k.startsWith('cardan_') || k.startsWith('orbit_')
        || k.startsWith('spectrum_') || k.startsWith('spectrogram_') || k.startsWith('time_')
        || k.startsWith('keyphasor_'))) return 'transient';
    return null;  // tools, selections, glyphs without data of a view
  };
  // The probe scans at every animation frame only until the page has settled (nothing changed, nothing busy,
  // the document idle); then it sleeps until the document reports a change or a key is pressed. Scanning
  // every frame for ever, it took 9-11 % of a core of this 2-core machine with only the first card open
  // (2026-12-18), a load that the server's computations and the browser's drawing then shared the cores with.
  let scheduled = false;
  const wake = () => { if (!scheduled) { scheduled = true; requestAnimationFrame(tick); } };
  const watched = new WeakSet();
  const tick = () => {
    scheduled = false;
    let settled = false;
    try {
      if (window.Bokeh && Bokeh.documents.length) {
        const doc = Bokeh.documents[0];
        if (!watched.has(doc)) { watched.add(doc); doc.on_change(wake, true); }
        const t = now();
        const plotly = new Set();
        const sources = [];
        let busy = false;
        // BokehJS's all_models builds a new Set of every model at each call (thousands with every card open):
        // its Map's values are read instead where it has one
        const models = doc._all_models instanceof Map ? doc._all_models.values() : doc.all_models;
        for (const m of models) {
          if (m.type === 'ColumnDataSource') sources.push(m);
          if (m.type === 'panel.models.plotly.PlotlyPlot') for (const s of m.data_sources) plotly.add(s.id);
          const css = m.css_classes;
          if (css && css.includes && css.includes('pn-loading')) busy = true;
          const st = m.styles;  // the busy badge of app.updates: an inline custom property (a Map or an object)
          if (st && (st instanceof Map ? st.get(BUSY_PROP) : st[BUSY_PROP]) === '1') busy = true;
        }
        let changed = false;
        for (const m of sources) {
          const s = sig(m);
          if (seen.get(m.id) === s) continue;
          seen.set(m.id, s);
          const g = groupOf(m, plotly);
          if (g !== null) {
            changed = true;
            P.seen[m.id] = t;  // the frame in which the new data were found (arrived, not yet drawn)
            requestAnimationFrame(() => {
              const p = now();  // the frame after the change: Bokeh has drawn it
              P.changes[m.id] = p;
              P.groups[m.id] = g;
              P.last = Math.max(P.last, p);
            });
          }
        }
        P.busy = busy;
        if (changed || busy || !doc.is_idle) P.idleAt = null;
        else if (P.idleAt === null) P.idleAt = t;
        settled = P.idleAt !== null;
      }
    } catch (e) { P.error = String(e); }
    if (!settled) wake();
  };
  document.addEventListener('keydown', () => {
    P.key = now(); P.changes = {}; P.seen = {}; P.groups = {}; wake();
  }, true);
  wake();
})();
"""


@dataclass
class Samples:
    """Seconds per (model, measure)."""

    rows: dict[tuple[str, str], list[float]] = field(default_factory=dict)

    def add(self, model: str, what: str, value: float) -> None:
        self.rows.setdefault((model, what), []).append(value)


class _InProcess:
    """The app served by ``pn.serve`` in a thread of this process (``--in-process``): as the browser tests do."""

    def __enter__(self) -> str:
        self.server, url = _serve()
        import app.limits
        import app.server

        app.limits.warm_process_pool(app.server.WORKER_MODULES, app.server.LIVE_MODULES)  # as app/server.py
        app.server.warm_server_process()  # does, and the pages' modules imported before serving
        return url

    def __exit__(self, *_: Any) -> None:
        self.server.stop()
        self.server.join(timeout=SERVER_START_TIMEOUT)


class _Served:
    """The app as ``make run`` serves it (``python -m app.server``, ``benchmarks/bench_load.Server``), in a
    process of its own: the default, so that the server has its own interpreter lock. In this process the
    Playwright client's Python (the probe polled every 50 ms) shares it with the server's event loop: py-spy
    counted the client's thread busy 60 % of the time during de Laval presses (2026-12-17). The medians of the
    two ways differed by less than their spread between runs (de Laval, two runs each)."""

    def __enter__(self) -> str:
        from bench_load import Server

        self.server = Server().__enter__()
        return f"{self.server.base}/main"

    def __exit__(self, *_: Any) -> None:
        self.server.__exit__()
        errors = self.server.errors()
        if errors:  # the log is kept to be read
            print(f"server log {self.server.log_path}: {len(errors)} error lines, first: {errors[0][:200]}",
                  file=sys.stderr)  # fmt: skip
        else:
            self.server.log_path.unlink(missing_ok=True)


def _serve() -> tuple[Any, str]:
    import panel as pn
    import requests

    from bench_load import free_port

    port = free_port()
    server = pn.serve(
        {"main": str(APP)}, port=port, address="127.0.0.1", threaded=True, show=False, liveness=True, verbose=False
    )
    deadline = time.monotonic() + SERVER_START_TIMEOUT
    while True:
        try:
            if requests.get(f"http://127.0.0.1:{port}/liveness", timeout=1).ok:
                break
        except requests.RequestException:
            pass
        if time.monotonic() > deadline:
            server.stop()
            raise SystemExit(f"the server did not answer /liveness within {SERVER_START_TIMEOUT} s")
        time.sleep(0.1)
    return server, f"http://127.0.0.1:{port}/main"


def _state(page: Any) -> dict[str, Any]:
    state: dict[str, Any] = page.evaluate(
        """() => { const P = window.__probe || {}; return {now: performance.timeOrigin + performance.now(),
        key: P.key, changes: P.changes || {}, seen: P.seen || {}, groups: P.groups || {}, last: P.last || 0,
        idleAt: P.idleAt, busy: !!P.busy, error: P.error || null, n: Object.keys(P.changes || {}).length} }"""
    )
    return state


def first_page(page: Any, url: str) -> float:
    """Seconds from goto to fully rendered (see the module docstring)."""
    start = time.time() * 1e3
    page.goto(url, timeout=PAGE_TIMEOUT * 1e3)
    return _rendered(page, start, url)


def open_cards(page: Any) -> float:
    """Open every closed card, as a person exploring the page would; seconds until it is fully rendered again.

    The pages draw only their first view card at the start (``app.common.sections``); the slider presses are
    measured with every card open, as before the cards were drawn lazily.
    """
    from _cards import open_every_card  # tests/ui: clicked bottom-up, a lost click repeated

    start = time.time() * 1e3
    open_every_card(page)
    # the clicks' end is the floor: opened cards whose plots bring no new data (their sources already in the
    # page) change no checksum, and the last change seen would be the first page's (a negative time)
    return _rendered(page, start, "the opened cards", not_before=time.time() * 1e3)


def scroll_to(page: Any, title: str) -> float:
    """Scroll the card whose title starts with ``title`` to the top of the page's view; seconds until the page
    is fully rendered again (its views caught up with the changes made while they were off the screen)."""
    from _cards import show_card  # tests/ui: the browser tests scroll to a card the same way

    start = time.time() * 1e3
    show_card(page, title)
    return _rendered(page, start, f"the card {title!r}", not_before=start)


def _rendered(page: Any, start: float, what: str, not_before: float = 0.0) -> float:
    deadline = time.monotonic() + PAGE_TIMEOUT
    while time.monotonic() < deadline:
        s = _state(page)
        if s["error"]:
            raise RuntimeError(f"probe: {s['error']}")
        # quiet since the last change, and since ``not_before``: changes still to come (a catch-up after a scroll)
        # are waited for even when the page was quiet before
        quiet = s["last"] > 0 and s["now"] - max(s["last"], not_before) > FIRST_QUIET * 1e3
        if quiet and s["idleAt"] is not None and not s["busy"]:
            return (max(s["last"], s["idleAt"], not_before) - start) / 1e3
        page.wait_for_timeout(100)
    raise TimeoutError(f"{what} was not fully rendered within {PAGE_TIMEOUT} s")


def _direction(slider: Any, preferred: str, steps: int) -> str:
    low = float(slider.get_attribute("aria-valuemin") or "nan")
    high = float(slider.get_attribute("aria-valuemax") or "nan")
    value = float(slider.get_attribute("aria-valuenow") or "nan")
    if math.isnan(low + high + value):
        return preferred
    room_up, room_down = high - value, value - low
    return "ArrowRight" if room_up >= room_down else "ArrowLeft"


def press(page: Any, slider: Any, key: str, quiet: float, expected: frozenset[str] = frozenset()) -> dict[str, float]:
    """Seconds from the key press to the last painted change, per view group (absent: nothing changed).

    The update is waited for until it is quiet and, for at most LATE_WAIT after the key, until every group of
    ``expected`` (those the warm-up press changed) has changed: a group later than the quiet window is then
    measured, not dropped (and :data:`LATE` counts it)."""
    slider.press(key)
    deadline = time.monotonic() + UPDATE_TIMEOUT
    waited = False  # for an expected group after the quiet window
    while time.monotonic() < deadline:
        page.wait_for_timeout(50)
        s = _state(page)
        if s["key"] is None:
            continue
        since = s["now"] - max(s["last"] if s["n"] else 0.0, s["key"])
        if since > quiet * 1e3 and not s["busy"]:
            missing = expected - {s["groups"][model_id] for model_id in s["changes"]}
            if missing and s["now"] - s["key"] < LATE_WAIT * 1e3:
                waited = True
                continue
            if missing:
                LATE["missing"] = LATE.get("missing", 0) + 1
                print(f"  a press changed no {', '.join(sorted(missing))} within {LATE_WAIT:g} s", file=sys.stderr)
            elif waited:
                LATE["late"] = LATE.get("late", 0) + 1
            out: dict[str, float] = {}
            for model_id, stamp in s["changes"].items():
                group = s["groups"][model_id]
                out[group] = max(out.get(group, 0.0), (stamp - s["key"]) / 1e3)
                arrived = f"{group} (data in page)"
                out[arrived] = max(out.get(arrived, 0.0), (s["seen"].get(model_id, stamp) - s["key"]) / 1e3)
            return out
    raise TimeoutError(f"no quiet window within {UPDATE_TIMEOUT} s after {key}")


def probe() -> str:
    """The init script with the column-name prefixes of the view groups filled in."""
    from app.updates import BUSY_PROPERTY

    return (
        PROBE.replace("MAPS", repr(list(MAP_PREFIXES)))
        .replace("STEADY", repr(list(STEADY_PREFIXES)))
        .replace("BUSY_PROP", repr(BUSY_PROPERTY))
    )


def _open(browser: Any, url: str, model: str, errors: list[str]) -> tuple[Any, Any, float]:
    """A new browser context on ``?model=``: (context, page, seconds to the first page fully rendered)."""
    context = browser.new_context(viewport=VIEWPORT)
    context.add_init_script(probe())
    page = context.new_page()
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    return context, page, first_page(page, f"{url}?model={model}")


def measure_model(
    browser: Any, url: str, model: str, reps: int, quiet: float, samples: Samples, as_loaded: bool = False
) -> None:
    """Cold first page and the slider presses, then a second (warm) first page, into ``samples``."""
    errors: list[str] = []
    context, page, seconds = _open(browser, url, model, errors)  # the first visit in this server process
    samples.add(model, "first page (cold)", seconds)
    if not as_loaded:
        samples.add(model, "open every card", open_cards(page))
    for card in [None] if as_loaded else VIEW_CARDS[model]:
        if card is not None:  # the next card is mostly below the one before: already (partly) on the screen
            samples.add(model, "scrolled to the next card (catch-up)", scroll_to(page, card))
        for label in SLIDERS[model]:
            slider = page.get_by_role("slider", name=label)  # a case-insensitive substring of the label
            if slider.count() != 1:
                print(f"  {model}: {slider.count()} sliders named '{label}*': skipped", file=sys.stderr)
                continue
            slider.focus()
            key = _direction(slider, "ArrowRight", reps + 1)
            warm = press(page, slider, key, max(quiet, 2.0))  # warm-up: calibrates the quiet window
            window = max(quiet, 1.5 * max(warm.values(), default=0.0))
            expected = frozenset(group for group in warm if "data in page" not in group)
            for _ in range(reps):
                for group, seconds in press(page, slider, key, window, expected).items():
                    if "data in page" not in group:
                        samples.add(model, f"{group}: {label}", seconds)
                        if card is not None:  # which card on the screen costs what
                            samples.add(model, f"{group} @ {card}", seconds)
                    samples.add(model, group, seconds)
    if not as_loaded:  # its views were off the screen during the presses at the cards below
        samples.add(model, "scrolled back to the first card (catch-up)", scroll_to(page, VIEW_CARDS[model][0]))
    context.close()
    context, page, seconds = _open(browser, url, model, errors)  # caches filled, modules imported
    samples.add(model, "first page (warm)", seconds)
    context.close()
    if errors:
        print(f"  {model}: {len(errors)} console errors, first: {errors[0][:200]}", file=sys.stderr)


def _p90(values: list[float]) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, math.ceil(0.9 * len(ordered)) - 1)]


def report(samples: Samples) -> None:
    print(f"{'model':8s} {'measure':58s} {'n':>3s} {'median':>8s} {'p90':>8s} {'target':>7s} {'ratio':>6s}")

    def order(item: tuple[tuple[str, str], list[float]]) -> tuple[int, int]:
        (model, what), _ = item
        return (
            list(SLIDERS).index(model) if model in SLIDERS else 99,
            0 if "page" in what or "scrolled" in what else 1 if ":" not in what and "@" not in what else 2,
        )

    for (model, what), values in sorted(samples.rows.items(), key=order):
        target = next((v for k, v in TARGETS.items() if what.startswith(k)), None)
        med, p90 = statistics.median(values), _p90(values)
        ratio = f"{med / target:6.2f}" if target else "      "
        tgt = f"{target * 1e3:5.0f}ms" if target and target < 1 else f"{target:6.1f}s" if target else "       "
        print(f"{model:8s} {what:58s} {len(values):3d} {med * 1e3:6.0f}ms {p90 * 1e3:6.0f}ms {tgt} {ratio}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--reps", type=int, default=7, help="measured presses per slider (after one warm-up)")
    parser.add_argument("--models", default="delaval,fe,cardan", help="comma-separated model keys")
    parser.add_argument("--quiet", type=float, default=QUIET, help="shortest quiet window after an update [s]")
    parser.add_argument(
        "--as-loaded",
        action="store_true",
        help="move the sliders with only the cards open at the start (default: every card open)",
    )
    parser.add_argument("--budget", type=float, default=1800.0, help="stop after this many seconds [s]")
    parser.add_argument(
        "--in-process",
        action="store_true",
        help="serve the app in a thread of this process (as the browser tests do) instead of python -m app.server",
    )
    args = parser.parse_args()
    from playwright.sync_api import Error as PlaywrightError
    from playwright.sync_api import sync_playwright

    started = time.monotonic()
    serving = _InProcess() if args.in_process else _Served()
    url = serving.__enter__()
    print(f"server ready after {time.monotonic() - started:.1f} s at {url}", flush=True)
    samples = Samples()
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
            for model in args.models.split(","):
                if time.monotonic() - started > args.budget:
                    print(f"budget of {args.budget:.0f} s spent: {model} skipped", file=sys.stderr)
                    continue
                t0 = time.monotonic()
                try:
                    measure_model(browser, url, model, args.reps, args.quiet, samples, args.as_loaded)
                except (TimeoutError, PlaywrightError) as exc:  # reported; the other models are still measured
                    print(f"  {model}: {exc}", file=sys.stderr, flush=True)
                    continue
                print(f"  {model}: measured in {time.monotonic() - t0:.0f} s", flush=True)
            browser.close()
    finally:
        serving.__exit__()
    report(samples)
    print(f"presses with a view group later than the quiet window: {LATE.get('late', 0)}; "
          f"with one that did not change within {LATE_WAIT:g} s: {LATE.get('missing', 0)}")  # fmt: skip


if __name__ == "__main__":
    main()
