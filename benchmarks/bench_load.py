"""Load test of the served dashboard: N concurrent sessions moving sliders, then 100 sessions opened and closed.

    python benchmarks/bench_load.py                    # 20 sessions x 60 s, then 100 open/close (make loadtest)
    python benchmarks/bench_load.py --sessions 5 --duration 10 --cycles 20   # a quick look

What it does (loopback only, bounded in count and time, stops by itself):

1. Serves the app through ``app/server.py`` (the one way to serve: same options as the container) in a
   subprocess on a free port of 127.0.0.1, in its own process group, stopped at the end whatever happens.
2. Opens ``--sessions`` sessions at once, opens every card of each page (the pages draw only their first card at
   the start) and waits until the server has put their views in, acknowledged that and sent nothing for 1 s;
   then, in each, lets a simulated student work for ``--duration`` seconds (the load model below). Per change it
   records the latency from the release of the slider to the last plot-data patch of each view group: *cheap*
   views (those that follow every slider step: eigenvalues, forced response, the Cardan live views) and
   *expensive* ones (those that follow the release, ``value_throttled``, or a slower worker job: stability map,
   time response, synchrosqueezing, the 3D views, the FE run-up analyses), and to the first patch.
3. Opens and closes ``--cycles`` sessions (10 at a time), waits until the server has destroyed them, and
   compares the server's resident memory with its value before those cycles: within 10 % means no leak.
4. Prints p50/p95/max latency, updates, errors (client: a failed connection or an update that never came;
   server: any ERROR or Traceback line in its log) and the server's RSS over time; exits 1 if a target of
   issue 9 is missed (p95 <= 1 s, zero errors, memory within 10 %).

Load model (what one simulated student does): drag a random slider to a random value, that is
:data:`DRAG_STEPS` intermediate values :data:`DRAG_INTERVAL` apart (``value`` only, as Bokeh sends them during
a mouse drag) and the release (``value`` and ``value_throttled``), then look at the plots and think for
:data:`THINK` (2-5 s, uniform) before the next drag. So each student causes about one expensive computation
every 3.5 s and four cheap ones per drag: a lab session where people try a value and look at what it did, not a
stress test of continuous dragging (the earlier model, a change every 0.2-1 s waiting only for the plots, made
20 students send ~30 changes a second, several times what a class does). The next drag does not wait for an
expensive view: if it has not updated by then, its result is superseded (the pages keep the newest request,
older results are dropped) and the change counts as *shed* for that group, not as an error. The cheap views
must answer every drag: one that has not updated within :data:`UPDATE_TIMEOUT` is an error.

Client: a minimal Bokeh protocol client (Tornado websocket + ``bokeh.protocol``, as ``bokeh.client`` does but
with every session on one event loop) rather than Playwright pages. The latency measured is the server's
real update latency: the change goes over the websocket exactly as a browser sends it, and the clock stops
when the patched plot data arrives back, so the Python callbacks, the computation, serialisation and the
websocket round trip are all inside. Rendering is not (each browser renders on its own machine in a class);
20 headless Chromium pages with WebGL in software would need several cores of their own and measure the
client machine, not the server, on this 2-core host. tests/ui and bench_app_latency.py measure the browser.
"""

from __future__ import annotations

import argparse
import asyncio
import os
import random
import re
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
#: Sliders moved per model: (aria label, low, high, step); the label is the widget's, as a screen reader says it.
SLIDERS = {
    "delaval": [("crack depth a/D [-]", 0.0, 0.5, 0.01), ("damping ratio ζ [-]", 0.0, 0.2, 0.005)],
    "fe": [("crack depth a/D [-]", 0.0, 0.5, 0.01), ("support damping c [N s/m]", 0.0, 500.0, 1.0)],
    "cardan": [("crack depth a/D [-]", 0.05, 0.5, 0.01)],
}
#: An update of a view group is complete when no further plot data of it arrives for this long [s] (Panel
#: sends each plot's patch as soon as it is computed; the slowest de Laval view follows the fastest by ~0.1-0.3 s).
QUIET = 0.4
#: Intermediate values of one drag before the release [-], and the time between two of them [s] (a short
#: mouse drag; Bokeh's slider sends ``value`` on every move, ``value_throttled`` once on release).
DRAG_STEPS, DRAG_INTERVAL = 3, 0.1
#: Time a student looks and thinks between two drags [s] (uniform): one try every few seconds.
THINK = (2.0, 5.0)
#: Figures of the expensive group (title, by model; plotly figures always count as expensive): views that
#: follow the release or run a slower job. Every other figure with plot data is cheap.
EXPENSIVE = {
    "delaval": r"Stability map|Orbit|Spectrum of the response|Spectrogram",
    # the run-up's views (waveform, envelope, drive speed, order tracks) follow the release, like its analysis
    "fe": r"Spectrogram|Full spectrum|Orbit|Polar|Floquet|[Oo]rder|[Rr]un-up|transient|Time waveform|Run envelope"
    r"|Spin speed of the run",
    "cardan": r"Synchrosqueezed",
}
GROUPS = ("cheap", "expensive")
#: Longest wait for the server to acknowledge the client's messages before it closes [s] (see Session.close).
CLOSE_ACK_TIMEOUT = 10.0
#: Longest wait for the data of one change [s]; beyond it the update counts as an error.
UPDATE_TIMEOUT = 20.0
#: Longest wait for the server's /liveness [s] (first import of the app on a busy 2-core machine: ~10 s).
START_TIMEOUT = 120.0
#: Hard stop of the whole benchmark [s], whatever the options: it never runs unattended for long.
HARD_LIMIT = 900.0
#: Sessions opened at once in the open/close phase [-].
CYCLE_BATCH = 10
#: Allowed growth of the server's memory over the open/close cycles [-] (issue 9: within 10 %).
MEMORY_TOLERANCE = 0.10
#: Latency target [s] (issue 9: p95 <= 1 s).
P95_TARGET = 1.0


# ---------------------------------------------------------------------------------------------- server
def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def rss_bytes(pid: int) -> int:
    """Resident memory of ``pid`` and its children (``--num-procs`` workers) [bytes], from /proc."""
    total = 0
    pids = [pid]
    try:
        children = Path(f"/proc/{pid}/task/{pid}/children").read_text().split()
        pids += [int(c) for c in children]
    except OSError:
        pass
    for p in pids:
        try:
            for line in Path(f"/proc/{p}/status").read_text().splitlines():
                if line.startswith("VmRSS:"):
                    total += int(line.split()[1]) * 1024
        except OSError:
            continue
    return total


class Server:
    """``python -m app.server`` on a free loopback port, in its own process group; a context manager."""

    def __init__(self, env: dict[str, str] | None = None) -> None:
        self.port = free_port()
        self.log_path = Path(tempfile.mkstemp(prefix="rotorlab-load-", suffix=".log")[1])
        self.env = {
            **os.environ,
            "ROTORLAB_ADDRESS": "127.0.0.1",
            "ROTORLAB_PORT": str(self.port),
            "ROTORLAB_ALLOW_WEBSOCKET_ORIGIN": f"127.0.0.1:{self.port}",
            **(env or {}),
        }
        self.process: subprocess.Popen[bytes] | None = None

    @property
    def base(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def __enter__(self) -> Server:
        log = self.log_path.open("wb")
        self.process = subprocess.Popen(
            [sys.executable, "-m", "app.server"], cwd=ROOT, env=self.env, stdout=log, stderr=subprocess.STDOUT,
            start_new_session=True,
        )  # fmt: skip
        log.close()
        deadline = time.monotonic() + START_TIMEOUT
        import urllib.request

        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                raise RuntimeError(f"server exited: {self.log_path.read_text(errors='replace')[-2000:]}")
            try:
                with urllib.request.urlopen(f"{self.base}/liveness", timeout=2) as reply:
                    if reply.status == 200:
                        return self
            except OSError:
                time.sleep(0.5)
        self.__exit__()
        raise RuntimeError("server did not answer /liveness in time")

    def __exit__(self, *_: Any) -> None:
        if self.process is None or self.process.poll() is not None:
            return
        os.killpg(self.process.pid, signal.SIGTERM)  # the server and any --num-procs workers
        try:
            self.process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(self.process.pid, signal.SIGKILL)
            self.process.wait()

    def rss(self) -> int:
        assert self.process is not None
        return rss_bytes(self.process.pid)

    def errors(self) -> list[str]:
        lines = self.log_path.read_text(errors="replace").splitlines()
        return [line for line in lines if re.search(r"\bERROR\b|Traceback|Exception", line)]


# ---------------------------------------------------------------------------------------------- client
#: Kinds of the document events that carry plot data, as they appear in a PATCH-DOC message.
DATA_EVENTS = ("ColumnDataChanged", "ColumnsStreamed", "ColumnsPatched")


def _register_models() -> None:
    """Import the Bokeh models of the page (Panel's, its ESM and plotly ones, panel-material-ui's), so that the
    client's document can be built from the server's; the numerics are not imported. ``app.viewport`` and
    ``app.plotly_loader`` define the data models of the app's own ESM components (``InView``, ``PlotlyLoader``),
    named as the server names them."""
    import app.plotly_loader  # noqa: F401
    import app.viewport  # noqa: F401
    import panel.models  # noqa: F401
    import panel.models.esm  # noqa: F401
    import panel.models.plotly  # noqa: F401
    import panel_material_ui  # noqa: F401


@dataclass(eq=False)
class Session:
    """One Bokeh session driven over its websocket, with a mirror of the server's document."""

    base: str
    model: str
    doc: Any = None
    ws: Any = None
    wrapper: Any = None
    data_times: list[float] = field(default_factory=list)
    #: Time of the last plot-data patch of each view group since the last change [s] (perf_counter).
    group_times: dict[str, list[float]] = field(default_factory=dict)
    reader: asyncio.Task[None] | None = None
    closed: bool = False
    #: Ids of the client's messages the server has not acknowledged yet (it replies OK to each PATCH-DOC).
    unacked: set[str] = field(default_factory=set)
    #: When the last PATCH-DOC arrived [s] (perf_counter).
    last_patch: float = 0.0
    sliders: dict[str, Any] = field(default_factory=dict)
    groups: dict[str, str] = field(default_factory=dict)
    #: The cards :meth:`open_cards` opened (models of the mirror document).
    opened: list[Any] = field(default_factory=list)

    async def open(self) -> None:
        _register_models()
        from bokeh.client.websocket import WebSocketClientConnectionWrapper
        from bokeh.document import Document
        from bokeh.protocol import Protocol
        from bokeh.protocol.receiver import Receiver
        from tornado.httpclient import AsyncHTTPClient, HTTPRequest
        from tornado.websocket import websocket_connect

        client = AsyncHTTPClient(max_clients=64)  # Tornado's default of 10 would queue the 11th session
        html = (await client.fetch(f"{self.base}/main?model={self.model}", request_timeout=120)).body
        match = re.search(rb'"token":\s*"([^"]+)"', html)
        if match is None:
            raise RuntimeError("no session token in the page")
        url = self.base.replace("http", "ws", 1) + "/main/ws"
        request = HTTPRequest(url, headers={"Origin": self.base}, request_timeout=60)
        self.ws = await websocket_connect(
            request, subprotocols=["bokeh", match.group(1).decode()], max_message_size=256 * 1024 * 1024
        )
        self.wrapper = WebSocketClientConnectionWrapper(self.ws)
        self.protocol, self.receiver = Protocol(), Receiver(Protocol())
        await self._expect("ACK")
        await self.protocol.create("PULL-DOC-REQ").send(self.wrapper)
        reply = await self._expect("PULL-DOC-REPLY")
        self.doc = Document()
        reply.push_to_document(self.doc)
        self.doc.callbacks.on_change_dispatch_to(self)
        self._index_models()
        self.reader = asyncio.create_task(self._read())
        from bokeh.document.events import MessageSentEvent
        from bokeh.events import DocumentReady

        await self._send(MessageSentEvent(self.doc, "bokeh_event", DocumentReady()))  # as BokehJS after render

    def _index_models(self) -> None:
        """Find the sliders once (by label) and the view group of every data source and plotly figure.

        Looking a slider up with ``getattr(model, "label")`` on every model at every move made Bokeh build a
        did-you-mean message (difflib) for each model without one: half the client's time, measured.
        """
        import re as _re

        expensive = _re.compile(EXPENSIVE.get(self.model, r"$^"))
        for model in self.doc.models:
            props = model.properties()
            if "label" in props and "value" in props and isinstance(model.label, str):
                self.sliders.setdefault(model.label, model)
            if type(model).__name__ == "PlotlyPlot":  # its traces' arrays travel in sources of its own
                self.groups[model.id] = "expensive"
                for source in model.data_sources:
                    self.groups[source.id] = "expensive"
            if "renderers" in props and "title" in props:
                title = model.title
                text = getattr(title, "text", title) if title is not None else ""
                group = "expensive" if isinstance(text, str) and expensive.search(text) else "cheap"
                for renderer in model.renderers:
                    source = getattr(renderer, "data_source", None)
                    if source is not None:
                        self.groups.setdefault(source.id, group)

    async def _message(self) -> Any:
        while True:
            fragment = await self.ws.read_message()
            if fragment is None:
                raise ConnectionError("websocket closed by the server")
            message = await self.receiver.consume(fragment)
            if message is not None:
                return message

    async def _expect(self, msgtype: str) -> Any:
        while True:
            message = await self._message()
            if message.msgtype == msgtype:
                return message
            if message.msgtype == "ERROR":
                raise RuntimeError(f"server error: {message.content}")

    async def _read(self) -> None:
        try:
            while True:
                message = await self._message()
                if message.msgtype == "PATCH-DOC":
                    self.last_patch = time.perf_counter()
                    self._patch(message)
                elif message.msgtype == "OK":
                    self.unacked.discard(message.header.get("reqid", ""))
                elif message.msgtype == "ERROR":
                    print(f"  server ERROR message: {str(message.content)[:200]}", file=sys.stderr)
        except (ConnectionError, asyncio.CancelledError):
            self.closed = True

    def _patch(self, message: Any) -> None:
        """Record the plot data of a server patch and apply the rest of it to the mirror document.

        The data columns are only timed, not decoded into the mirror: decoding them (Bokeh's property
        validation of every array) took ~0.4 of a core for 20 sessions, on the same 2 cores as the server it
        measures. The mirror still gets every other change (new models included), which keeps the sliders and
        the view groups of the data sources right.
        """
        events = message.content.get("events", [])
        now = time.perf_counter()
        kept = []
        for event in events:
            kind, attr = event.get("kind"), event.get("attr")
            if kind in DATA_EVENTS or (kind == "ModelChanged" and attr == "data"):
                self._record(str(event["model"]["id"]), now)
            else:
                kept.append(event)
        if kept:
            message.content["events"] = kept
            message.apply_to_document(self.doc, self)

    def _record(self, model_id: str, now: float) -> None:
        if model_id not in self.groups:  # a source created after the page was indexed (e.g. new plotly traces)
            self._index_models()
        group = self.groups.setdefault(model_id, "cheap")  # not in a figure of the expensive group
        self.data_times.append(now)
        self.group_times.setdefault(group, []).append(now)

    def _document_patched(self, event: Any) -> None:  # dispatch target of the document's own changes
        if event.setter is self:
            return
        asyncio.get_running_loop().create_task(self._send(event))

    async def _send(self, event: Any) -> None:
        message = self.protocol.create("PATCH-DOC", [event])
        self.unacked.add(message.header["msgid"])
        await message.send(self.wrapper)

    def open_cards(self) -> int:
        """Open every closed card of the page, as a student exploring it would; returns how many.

        The pages draw only their first view card at the start (``app.common.sections``); the server puts a
        card's views in when the card's ``collapsed`` turns False (sent by ``_document_patched``).
        """
        cards = [m for m in self.doc.models if "collapsed" in m.properties() and m.collapsed is True]
        for card in cards:
            card.collapsed = False
        self.opened.extend(cards)
        return len(cards)

    def _cards_filled(self) -> bool:
        """Whether every card opened by :meth:`open_cards` holds its views in the mirror document."""
        return all(card_filled(card) for card in self.opened)

    async def settle(self, quiet: float = 1.0, timeout: float = 120.0) -> None:
        """Wait until the server has put the views into every opened card, acknowledged every message and sent
        nothing for ``quiet`` seconds.

        The acknowledgement alone does not do: the server replies to a message before Panel's callbacks run
        (they are scheduled on a later tick), and with 20 sessions opening their cards at once a card's fill
        could come more than ``quiet`` seconds after it; the load would then start with fills still queued.
        """
        deadline = time.perf_counter() + timeout
        await asyncio.sleep(quiet)  # the changes just made are still on their way out
        while time.perf_counter() < deadline and not self.closed:
            if self._cards_filled() and not self.unacked and time.perf_counter() - self.last_patch > quiet:
                return
            await asyncio.sleep(0.05)
        raise TimeoutError(f"the {self.model} page did not settle within {timeout:.0f} s")

    def slider(self, label: str) -> Any:
        try:
            return self.sliders[label]
        except KeyError:
            raise LookupError(f"no slider labelled {label!r} in the {self.model} page") from None

    async def drag(self, rng: random.Random, think: float) -> Drag:
        """Drag a random slider to a new random value, then wait ``think`` seconds (and for the cheap views).

        Returns the latencies [s] from the release to the first plot data and to the last data of each view
        group that updated within the think time (a group that did not is in ``shed``); ``cheap`` is None if
        the cheap views did not update within UPDATE_TIMEOUT.
        """
        label, low, high, step = rng.choice(SLIDERS[self.model])
        widget = self.slider(label)
        choices = [round(low + k * step, 6) for k in range(round((high - low) / step) + 1)]
        current = float(widget.value)
        value = rng.choice([c for c in choices if abs(c - current) > step / 2])
        for k in range(1, DRAG_STEPS + 1):  # the thumb on its way: value only
            widget.value = round(current + (value - current) * k / (DRAG_STEPS + 1), 6)
            await asyncio.sleep(DRAG_INTERVAL)
        self.data_times.clear()
        self.group_times.clear()
        start = time.perf_counter()
        widget.value = value  # the release: value and value_throttled
        if "value_throttled" in widget.properties():
            widget.value_throttled = value
        done = start + think
        while not self.closed:
            await asyncio.sleep(0.02)
            now = time.perf_counter()
            cheap = self.group_times.get("cheap")
            cheap_done = bool(cheap) and now - cheap[-1] > QUIET
            if (now >= done and cheap_done) or now - start > UPDATE_TIMEOUT:
                break
        result = Drag(first=self.data_times[0] - start if self.data_times else None)
        for group in GROUPS:
            times = self.group_times.get(group)
            if times and time.perf_counter() - times[-1] > QUIET:
                setattr(result, group, times[-1] - start)
            elif group == "expensive" and self.groups and "expensive" in self.groups.values():
                result.shed = True
        return result

    async def close(self) -> None:
        """Close once the server has acknowledged every message sent (at most CLOSE_ACK_TIMEOUT).

        Closing with messages still queued at the server makes Bokeh handle them for a connection it has
        already detached: ``assert self._session is not None`` in bokeh/server/connection.py, logged as a
        server error (issue 9: 57 of them, from this client closing right after its last change while the
        server was still behind). A browser tab closed in the middle of a drag can do the same; it is
        harmless (the session is being discarded anyway) but it is not what a class does at the end of a
        lesson, and it would hide real server errors in this count.
        """
        deadline = time.perf_counter() + CLOSE_ACK_TIMEOUT
        while self.unacked and not self.closed and time.perf_counter() < deadline:
            await asyncio.sleep(0.05)
        if self.ws is not None:
            self.ws.close()
        if self.reader is not None:
            self.reader.cancel()
            await asyncio.gather(self.reader, return_exceptions=True)


def card_filled(card: Any) -> bool:
    """Whether a card's Bokeh model holds its views.

    The (Bokeh) column that ``app.common.sections`` puts in a view's card holds only the card's viewport probe
    (``app.viewport.InView``) until the server fills it, then the probe and the view; the other cards (presets,
    export, about), made elsewhere, hold their widgets and text directly, no such column. (Until 2026-12-24 this
    asked only for a non-empty column, which the probe alone made true since the probe came, 2026-12-17: the
    load then started while the server was still filling the cards of 20 pages, and the first drags waited 2-6 s
    behind that.)
    """
    return all(len(box.children) > 1 for box in card.objects if type(box).__name__ == "Column")


@dataclass
class Drag:
    """Latencies of one drag [s] from its release (None: no data of that group came)."""

    first: float | None = None
    cheap: float | None = None
    expensive: float | None = None
    shed: bool = False


# ------------------------------------------------------------------------------------------------ phases
@dataclass
class LoadResult:
    first: list[float] = field(default_factory=list)
    #: (model, seconds since the load started, cheap-view latency [s]) of every drag: which page of a mixed
    #: class is slow, and is it the start or all along?
    cheap_drags: list[tuple[str, float, float]] = field(default_factory=list)
    expensive: list[float] = field(default_factory=list)
    started: float = field(default_factory=time.perf_counter)
    shed: int = 0
    drags: int = 0
    errors: list[str] = field(default_factory=list)
    rss: list[tuple[float, int]] = field(default_factory=list)

    @property
    def cheap(self) -> list[float]:
        """Cheap-view latency of every drag [s]."""
        return [latency for _, _, latency in self.cheap_drags]


async def _user(
    index: int, base: str, model: str, opened: asyncio.Barrier, duration: float, result: LoadResult, rng: random.Random
) -> None:
    session = Session(base, model)
    try:
        try:
            await session.open()
            if not session.open_cards():  # all views drawn, as before the pages drew their cards lazily...
                result.errors.append(f"session {index}: no closed card found to open")
            await session.settle()  # ...and in place before the fixed time starts, as the first page was
        finally:
            if await opened.wait() == 0:  # the fixed time starts when every session is open (or failed to)
                result.started = time.perf_counter()
        await asyncio.sleep(2.0 + rng.random())  # the first page's own computations
        stop = time.perf_counter() + duration
        while time.perf_counter() < stop and not session.closed:
            drag = await session.drag(rng, rng.uniform(*THINK))
            result.drags += 1
            if drag.cheap is None:
                result.errors.append(f"session {index}: no cheap plot update within {UPDATE_TIMEOUT} s")
            else:
                result.cheap_drags.append((model, time.perf_counter() - result.started, drag.cheap))
            if drag.first is not None:
                result.first.append(drag.first)
            if drag.expensive is not None:
                result.expensive.append(drag.expensive)
            result.shed += drag.shed
        if session.closed:
            result.errors.append(f"session {index}: websocket closed by the server")
    except Exception as exc:  # a failed connection or protocol error is a measured error, not a crash
        result.errors.append(f"session {index}: {type(exc).__name__}: {exc}")
    finally:
        await session.close()


async def _sample_rss(server: Server, result: LoadResult, stop: asyncio.Event) -> None:
    t0 = time.perf_counter()
    while not stop.is_set():
        result.rss.append((time.perf_counter() - t0, server.rss()))
        await asyncio.sleep(1.0)


async def load_phase(server: Server, sessions: int, duration: float, models: list[str], seed: int) -> LoadResult:
    result = LoadResult()
    stop_rss = asyncio.Event()
    sampler = asyncio.create_task(_sample_rss(server, result, stop_rss))
    opened = asyncio.Barrier(sessions)
    rngs = [random.Random(seed + i) for i in range(sessions)]
    users = [_user(i, server.base, models[i % len(models)], opened, duration, result, rngs[i]) for i in range(sessions)]
    await asyncio.gather(*users)
    stop_rss.set()
    await sampler
    return result


async def open_close(server: Server, count: int, model: str) -> list[str]:
    errors: list[str] = []

    async def one(i: int) -> None:
        session = Session(server.base, model)
        try:
            await session.open()
            session.open_cards()  # every view's models made and released too
            await asyncio.sleep(1.0)
        except Exception as exc:
            errors.append(f"cycle {i}: {type(exc).__name__}: {exc}")
        finally:
            await session.close()

    for start in range(0, count, CYCLE_BATCH):
        await asyncio.gather(*(one(i) for i in range(start, min(count, start + CYCLE_BATCH))))
    return errors


async def settled_rss(server: Server, wait: float) -> int:
    """RSS once the closed sessions are destroyed (unused lifetime + check interval + collection) [bytes]."""
    await asyncio.sleep(wait)
    samples = []
    for _ in range(5):
        samples.append(server.rss())
        await asyncio.sleep(1.0)
    return int(statistics.median(samples))


def _pct(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q * (len(ordered) - 1))))] if ordered else float("nan")


async def main_async(ns: argparse.Namespace) -> int:
    from app import server as app_server

    # destroyed after UNUSED_SESSION_LIFETIME, found within CHECK_UNUSED_SESSIONS, collected within GC_INTERVAL
    settle = (app_server.UNUSED_SESSION_LIFETIME_MS + app_server.CHECK_UNUSED_SESSIONS_MS) / 1000 + 2 * 5.0
    env = {"ROTORLAB_NUM_PROCS": str(ns.num_procs), "ROTORLAB_NUM_THREADS": str(ns.num_threads)}
    models = ns.models.split(",")
    with Server(env) as server:
        mib = 1024 * 1024
        print(f"server {server.base} (log {server.log_path}); RSS at start {server.rss() / mib:.0f} MiB")
        warm_errors: list[str] = []
        for model in models:  # each page's imports, compiled kernels and first caches, as a served app has them
            warm_errors += await open_close(server, CYCLE_BATCH, model)  # the first visits of a class
        print(f"warm-up: {CYCLE_BATCH} sessions of each model opened and closed, RSS {server.rss() / mib:.0f} MiB")
        t0 = time.perf_counter()
        load = await load_phase(server, ns.sessions, ns.duration, models, ns.seed)
        wall = time.perf_counter() - t0
        n = len(load.cheap)
        peak = max((r for _, r in load.rss), default=0)
        print(f"\nload: {ns.sessions} sessions ({','.join(models)}) x {ns.duration:.0f} s; {load.drags} drags in "
              f"{t0 + wall - load.started:.0f} s (think {THINK[0]:g}-{THINK[1]:g} s), after "
              f"{load.started - t0:.0f} s opening the sessions and their cards")  # fmt: skip
        groups = (("cheap views", load.cheap), ("expensive views", load.expensive), ("first plot data", load.first))
        for name, values in groups:
            print(
                f"  {name:18s} p50 {_pct(values, 0.5) * 1e3:6.0f} ms  p95 {_pct(values, 0.95) * 1e3:6.0f} ms  "
                f"max {max(values, default=float('nan')) * 1e3:6.0f} ms"
            )
        if len(models) > 1:
            for model in sorted(set(models)):
                values = [v for m, _, v in load.cheap_drags if m == model]
                print(f"  cheap views, {model:7s} p50 {_pct(values, 0.5) * 1e3:6.0f} ms  p95 "
                      f"{_pct(values, 0.95) * 1e3:6.0f} ms  ({len(values)} drags)")  # fmt: skip
        if load.cheap_drags:
            span = max(t for _, t, _ in load.cheap_drags)
            windows: list[list[float]] = [[] for _ in range(6)]
            for _, t, v in load.cheap_drags:
                windows[min(5, int(6 * t / span))].append(v)
            p50s = " ".join(f"{_pct(w, 0.5) * 1e3:.0f}" if w else "-" for w in windows)
            print(f"  cheap views p50 in sixths of the load [ms]: {p50s}")
        print(f"  expensive views shed (superseded by the next drag): {load.shed} of {load.drags}")
        print(f"  client errors {len(load.errors)}; server RSS peak {peak / mib:.0f} MiB")
        for line in load.errors[:10]:
            print(f"    {line}")
        before = await settled_rss(server, settle)
        print(f"\nafter the load sessions closed: RSS {before / mib:.0f} MiB")
        cycle_errors = await open_close(server, ns.cycles, models[0])
        during = server.rss()
        after = await settled_rss(server, settle)
        growth = after / before - 1.0
        print(
            f"open/close: {ns.cycles} sessions ({CYCLE_BATCH} at a time); RSS {before / mib:.0f} -> "
            f"{during / mib:.0f} (just closed) -> {after / mib:.0f} MiB (destroyed), {growth * 100:+.1f} %"
        )
        server_errors = server.errors()
    errors = warm_errors + load.errors + cycle_errors
    print(f"\nserver log errors: {len(server_errors)}; client errors: {len(errors)}")
    for line in server_errors[:10]:
        print(f"  {line[:200]}")
    p95 = _pct(load.cheap, 0.95)
    ok = n > 0 and p95 <= P95_TARGET and not errors and not server_errors and growth <= MEMORY_TOLERANCE
    print(
        f"\ntargets (issue 9): cheap views p95 {p95:.2f} s <= {P95_TARGET} s: {p95 <= P95_TARGET}; zero errors: "
        f"{not errors and not server_errors}; memory {growth * 100:+.1f} % <= {MEMORY_TOLERANCE * 100:.0f} %: "
        f"{growth <= MEMORY_TOLERANCE} -> {'PASS' if ok else 'FAIL'}"
    )
    return 0 if ok else 1


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sessions", type=int, default=20, help="concurrent sessions (1-50)")
    parser.add_argument("--duration", type=float, default=60.0, help="seconds of slider moves (5-300)")
    parser.add_argument("--cycles", type=int, default=100, help="sessions opened and closed (0-200)")
    parser.add_argument("--models", default="delaval", help="comma list of delaval, fe, cardan (round robin)")
    parser.add_argument("--num-procs", type=int, default=1, help="ROTORLAB_NUM_PROCS of the server")
    parser.add_argument("--num-threads", type=int, default=0, help="ROTORLAB_NUM_THREADS (0: the server's default)")
    parser.add_argument("--seed", type=int, default=9)
    ns = parser.parse_args(argv)
    if not (1 <= ns.sessions <= 50 and 5 <= ns.duration <= 300 and 0 <= ns.cycles <= 200):
        parser.error("bounded on purpose: --sessions 1-50, --duration 5-300 s, --cycles 0-200")
    if any(m not in SLIDERS for m in ns.models.split(",")):
        parser.error(f"--models: choose from {', '.join(SLIDERS)}")
    sys.path.insert(0, str(ROOT))
    return asyncio.run(asyncio.wait_for(main_async(ns), timeout=HARD_LIMIT))


if __name__ == "__main__":
    raise SystemExit(main())
