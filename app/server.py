"""Serve the dashboard: the one way to start it (``make run``, the Dockerfile and ``rotorlab serve`` use it).

``python -m app.server`` (from the repository root) reads its configuration from the environment, checks
every value (a bad one stops it with a message naming the variable, exit status 2), then replaces itself with
``panel serve app/main.py`` with:

* ``/liveness`` on (the container's HEALTHCHECK), the admin page and every REST endpoint off;
* the websocket origins allowed explicitly (Bokeh refuses any other ``Origin``);
* sessions whose browser went away destroyed after :data:`UNUSED_SESSION_LIFETIME_MS` (checked every
  :data:`CHECK_UNUSED_SESSIONS_MS`), a websocket ping every :data:`KEEP_ALIVE_MS` (proxies drop idle
  connections after about a minute), and client messages capped at :data:`WEBSOCKET_MAX_MESSAGE_BYTES`;
* this file as Panel's ``--setup`` script, run in every server process before it serves: it registers the
  panel-material-ui extension bundle (with ``--num-procs`` a page rendered by one process would otherwise get
  404s for its assets from another; a documented Panel gotcha), releases what a session holds
  when it is destroyed, and refuses sessions beyond ``ROTORLAB_MAX_SESSIONS`` with a notice.

``python -m app.server --compile`` builds every page once with the server's environment and exits: numba
compiles (or loads) every kernel a first session uses into its cache. The image does it at build time, so that
a new container does not spend its first start compiling (~40 s on 2 cores).

Environment variables
---------------------
ROTORLAB_ADDRESS
    Interface to listen on (default ``localhost``; ``0.0.0.0`` in the container).
ROTORLAB_PORT
    TCP port, 1-65535 (default 5006).
ROTORLAB_ALLOW_WEBSOCKET_ORIGIN
    Comma-separated ``host[:port]`` the browser uses to reach the app, e.g. the public name behind a reverse
    proxy (default ``localhost:PORT,127.0.0.1:PORT``; the older ``BOKEH_ALLOW_WS_ORIGIN`` is read if this is
    unset). A bare ``*`` is refused: it would let any web page drive the sessions.
ROTORLAB_NUM_PROCS
    Server processes, 1-32 (default 1). Each has its own caches and sessions; Tornado does not balance them.
ROTORLAB_NUM_THREADS
    Threads of the compute pool of :mod:`app.limits` shared by all sessions of a process, 0-64 (default 1;
    0: the default). Panel's callbacks stay on the event loop (see ``DEFAULT_NUM_THREADS``).
ROTORLAB_COMPUTE_PROCESSES
    Worker processes for the expensive computations, shared by all sessions of a server process, 0-16 (default:
    the number of cores minus one, at least 1), plus one live process for the views that follow every slider
    step; 0: all of it runs in the threads. See :func:`app.limits.process_pool` and :func:`app.limits.live_pool`.
ROTORLAB_SESSION_BUDGET
    Wall-time budget of one computation [s], 0.5-600 (default 20), see :func:`app.limits.session_budget`.
ROTORLAB_MAX_SESSIONS
    Optional: most live sessions per process; a further visitor sees a "laboratory full" notice instead of the
    app (no computation is started for it).
"""

import contextlib
import gc
import ipaddress
import os
import re
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:  # run as a file (Panel's --setup) or with -m from elsewhere
    sys.path.insert(0, str(ROOT))

from app import limits  # noqa: E402  (light: no panel, no numerics)

APP = ROOT / "app" / "main.py"
SERVER_SCRIPT = Path(__file__).resolve()

DEFAULT_ADDRESS = "localhost"
DEFAULT_PORT = 5006
DEFAULT_NUM_PROCS = 1
#: Threads of the shared compute pool of app.limits [-]. Panel's own ``--num-threads`` (callbacks dispatched
#: to a thread pool) is not used: the pages already compute off the event loop, and with it the load test
#: (benchmarks/bench_load.py) saw Bokeh's "_pending_writes should be non-None when we have a document lock"
#: RuntimeError on the first slider move of a session, that move's plots never updating.
DEFAULT_NUM_THREADS = limits.DEFAULT_COMPUTE_THREADS
MAX_NUM_PROCS = 32
MAX_NUM_THREADS = 64
MAX_SESSIONS_LIMIT = 10_000
#: How often sessions without a connection are looked for [ms] (Bokeh's default: 17 s).
CHECK_UNUSED_SESSIONS_MS = 5_000
#: How long a session may stay without a connection before it is destroyed [ms]. It also covers the time
#: between the page's HTTP request and its websocket connection, which is well under a second on a LAN but can
#: take seconds on a loaded class Wi-Fi (Bokeh's default: 15 s).
UNUSED_SESSION_LIFETIME_MS = 15_000
#: Websocket ping interval [ms]: below the usual 60 s idle timeout of reverse proxies (nginx proxy_read_timeout).
KEEP_ALIVE_MS = 20_000
#: Largest message a browser may send [bytes]. Widget changes are a few hundred bytes; a file upload arrives
#: base64-encoded (4/3) in one message, so this is the upload limit of app.limits with margin for the framing.
#: Bokeh's default is 20 MiB.
WEBSOCKET_MAX_MESSAGE_BYTES = 1024 * 1024
#: Minimum time between two garbage collections after destroyed sessions [s]: one visits every open page (0.6-1.0
#: s with 20 de Laval pages open, during which the event loop serves nobody), so a class leaving at once
#: triggers a few, not fifty.
GC_INTERVAL = 5.0
#: Frozen objects below which a doubling does not call for a collection [-] (the imported modules alone are
#: ~250 000; each open de Laval page adds ~45 000).
FROZEN_FLOOR = 500_000

#: Environment of the served processes for the numerical libraries: ssqueezepy's parallel kernels
#: (``SSQ_PARALLEL``, numba ``prange`` over every core) compete for both cores with the other sessions' work;
#: serial, one synchrosqueezing of the Cardan page takes 50 ms against 222 ms parallel on the 2-core machine
#: under load (benchmarks/bench_signal.py), and the compute pool of app.limits is the one source of parallelism.
#: The same holds for OpenBLAS's threads: the small eigen-solves of a slider step (the FE page's Campbell diagram
#: over 40 speeds) take 45-48 ms on one thread against 0.26-0.47 s multi-threaded on 2 shared cores.
SERIAL_KERNELS = {"SSQ_PARALLEL": "0", "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
#: Bokeh's settings of the served processes. Its error diagnostics (on by default) check the signature of every
#: Python callback a session's models register (~900 ``inspect.signature`` calls for a de Laval page: 14 % of the
#: server's time to make a session's models) and look for close matches of every attribute missing on a model
#: (Panel looks some up at each property change: ~1 ms of a slider step). They are aids for writing code; the
#: tests, which build pages without this environment, keep them.
BOKEH_SETTINGS = {"BOKEH_PERFORM_ERROR_DIAGNOSTICS": "false"}

ENV_VARIABLES = (
    "ROTORLAB_ADDRESS",
    "ROTORLAB_PORT",
    "ROTORLAB_ALLOW_WEBSOCKET_ORIGIN",
    "ROTORLAB_NUM_PROCS",
    "ROTORLAB_NUM_THREADS",
    "ROTORLAB_COMPUTE_PROCESSES",
    "ROTORLAB_SESSION_BUDGET",
    "ROTORLAB_MAX_SESSIONS",
)
_LABEL = r"[A-Za-z0-9_]([A-Za-z0-9_-]{0,61}[A-Za-z0-9])?"
_HOSTNAME = re.compile(rf"(?=.{{1,253}}$){_LABEL}(\.{_LABEL})*\.?")
_ORIGIN_HOST = re.compile(r"(\*\.)?" + _HOSTNAME.pattern)


class ConfigError(ValueError):
    """A bad server setting; the message names the environment variable, what it must be and what it got."""


@dataclass(frozen=True, slots=True, kw_only=True)
class ServerConfig:
    """The validated settings of one server (see the module docstring for their meaning).

    Parameters
    ----------
    address : str
        Interface to listen on.
    port : int
        TCP port [-].
    allow_websocket_origin : tuple of str
        ``host[:port]`` entries a websocket ``Origin`` may name.
    num_procs, num_threads : int
        Server processes and callback threads [-].
    session_budget : float
        Wall-time budget of one computation [s].
    max_sessions : int or None
        Most live sessions per process [-] (None: no limit).
    """

    address: str = DEFAULT_ADDRESS
    port: int = DEFAULT_PORT
    allow_websocket_origin: tuple[str, ...] = ()
    num_procs: int = DEFAULT_NUM_PROCS
    num_threads: int = DEFAULT_NUM_THREADS
    session_budget: float = limits.DEFAULT_SESSION_BUDGET
    max_sessions: int | None = None


def _integer(environ: Mapping[str, str], name: str, default: int | None, low: int, high: int) -> int | None:
    raw = environ.get(name, "").strip()
    if not raw:
        return default
    if not re.fullmatch(r"[+]?\d{1,9}", raw) or not low <= int(raw) <= high:
        raise ConfigError(f"{name} must be an integer in [{low}, {high}], got {raw!r}")
    return int(raw)


def _address(environ: Mapping[str, str]) -> str:
    raw = environ.get("ROTORLAB_ADDRESS", "").strip() or DEFAULT_ADDRESS
    try:
        return str(ipaddress.ip_address(raw))
    except ValueError:
        pass
    if not _HOSTNAME.fullmatch(raw):
        raise ConfigError(f"ROTORLAB_ADDRESS must be an IP address or a host name (e.g. 0.0.0.0), got {raw!r}")
    return raw


def _origins(environ: Mapping[str, str], port: int) -> tuple[str, ...]:
    name = "ROTORLAB_ALLOW_WEBSOCKET_ORIGIN"
    raw = environ.get(name, "").strip()
    if not raw and environ.get("BOKEH_ALLOW_WS_ORIGIN", "").strip():
        name, raw = "BOKEH_ALLOW_WS_ORIGIN", environ["BOKEH_ALLOW_WS_ORIGIN"].strip()
    if not raw:
        return (f"localhost:{port}", f"127.0.0.1:{port}")
    origins = []
    for item in (part.strip() for part in raw.split(",")):
        host, _, origin_port = item.rpartition(":") if ":" in item else (item, "", "")
        valid_port = not origin_port or (origin_port.isdigit() and 1 <= int(origin_port) <= 65535)
        if item == "*" or not host or not _ORIGIN_HOST.fullmatch(host) or not valid_port:
            raise ConfigError(
                f"{name} must be a comma-separated list of host[:port] without scheme or path "
                f"(e.g. rotorlab.example.org or localhost:5006; '*' is refused), got {item!r} in {raw!r}"
            )
        origins.append(item)
    return tuple(dict.fromkeys(origins))


def config_from_env(environ: Mapping[str, str] | None = None) -> ServerConfig:
    """The :class:`ServerConfig` described by ``environ`` (default ``os.environ``).

    Raises
    ------
    ConfigError
        (a ``ValueError``) naming the first bad variable, its allowed values and what it got.
    """
    env = os.environ if environ is None else environ
    port = _integer(env, "ROTORLAB_PORT", DEFAULT_PORT, 1, 65535)
    assert port is not None
    try:
        budget = limits.session_budget(env)
        limits.compute_processes(env)  # read again by the server process itself (app.limits.process_pool)
    except limits.LimitError as exc:
        raise ConfigError(str(exc)) from None
    return ServerConfig(
        address=_address(env),
        port=port,
        allow_websocket_origin=_origins(env, port),
        num_procs=_integer(env, "ROTORLAB_NUM_PROCS", DEFAULT_NUM_PROCS, 1, MAX_NUM_PROCS) or DEFAULT_NUM_PROCS,
        num_threads=_integer(env, "ROTORLAB_NUM_THREADS", DEFAULT_NUM_THREADS, 0, MAX_NUM_THREADS) or 0,
        session_budget=budget,
        max_sessions=_integer(env, "ROTORLAB_MAX_SESSIONS", None, 1, MAX_SESSIONS_LIMIT),
    )


def panel_command(config: ServerConfig) -> list[str]:
    """The ``panel serve`` command line for ``config`` (run with this interpreter: ``python -m panel``)."""
    cmd = [sys.executable, "-m", "panel", "serve", str(APP), "--index", "main"]
    cmd += ["--address", config.address, "--port", str(config.port)]
    for origin in config.allow_websocket_origin:
        cmd += ["--allow-websocket-origin", origin]
    cmd += ["--num-procs", str(config.num_procs)]  # no --num-threads: see DEFAULT_NUM_THREADS
    cmd += ["--liveness", "--setup", str(SERVER_SCRIPT)]
    cmd += ["--check-unused-sessions", str(CHECK_UNUSED_SESSIONS_MS)]
    cmd += ["--unused-session-lifetime", str(UNUSED_SESSION_LIFETIME_MS)]
    cmd += ["--keep-alive", str(KEEP_ALIVE_MS)]
    cmd += ["--websocket-max-message-size", str(WEBSOCKET_MAX_MESSAGE_BYTES)]
    return cmd


def server_environment(config: ServerConfig, environ: Mapping[str, str] | None = None) -> dict[str, str]:
    """The environment of the server: the validated values written back, Bokeh's own origin list removed.

    ``BOKEH_ALLOW_WS_ORIGIN`` is dropped because Bokeh would add it to the origins given on the command line;
    the command line is the one list. :data:`SERIAL_KERNELS` and :data:`BOKEH_SETTINGS` are set (whatever the
    caller's environment says): the served process starts with them, before anything imports ssqueezepy.
    """
    env = dict(os.environ if environ is None else environ)
    env.pop("BOKEH_ALLOW_WS_ORIGIN", None)
    env.update(
        ROTORLAB_NUM_THREADS=str(config.num_threads),
        ROTORLAB_SESSION_BUDGET=repr(config.session_budget),
        **SERIAL_KERNELS,
        **BOKEH_SETTINGS,
    )
    if config.max_sessions is None:
        env.pop("ROTORLAB_MAX_SESSIONS", None)
    else:
        env["ROTORLAB_MAX_SESSIONS"] = str(config.max_sessions)
    return env


def main(argv: Sequence[str] | None = None, environ: Mapping[str, str] | None = None) -> int:
    """Check the configuration and become the server (``os.execve``); returns 2 on a bad configuration.

    ``--check`` only prints the command that would run; ``--compile`` runs :func:`compile_kernels`.
    """
    args = list(sys.argv[1:] if argv is None else argv)
    if args not in ([], ["--check"], ["--compile"]):
        print(f"usage: python -m app.server [--check | --compile]; configure with {', '.join(ENV_VARIABLES)}",
              file=sys.stderr)  # fmt: skip
        return 2
    try:
        config = config_from_env(environ)
    except ConfigError as exc:
        print(f"rotorlab server: configuration error: {exc}", file=sys.stderr)
        return 2
    cmd = panel_command(config)
    if args == ["--check"]:
        print(" ".join(cmd))
        return 0
    if args == ["--compile"]:
        return compile_kernels(config, environ)
    os.execve(sys.executable, cmd, server_environment(config, environ))
    return 0  # pragma: no cover  (execve does not return)


def compile_kernels(config: ServerConfig, environ: Mapping[str, str] | None = None) -> int:
    """Build every page once (:func:`warm_pages`) in a fresh interpreter with the server's environment; its exit
    status.

    numba compiles every kernel a first session uses on the way, into its cache (``NUMBA_CACHE_DIR``, or the
    user's cache when the installed sources are read-only), where the server and its worker processes find them.
    The server's environment, because ``SERIAL_KERNELS`` decides which kernels are used (ssqueezepy's serial or
    parallel ones). Run from the folder that holds ``app`` (the image's working directory).
    """
    import subprocess

    code = "import app.server; app.server.warm_pages()"
    return subprocess.run([sys.executable, "-c", code], env=server_environment(config, environ), check=False).returncode


# ------------------------------------------------------------------------- inside the server (--setup)
#: Ids of this process's sessions that were shown the "full" notice (they do not count as live).
_REFUSED: set[str] = set()
#: Monotonic time of the last garbage collection after a destroyed session [s], whether one is scheduled, and the
#: objects it left frozen [-].
_GC_STATE: dict[str, Any] = {"last": 0.0, "scheduled": False, "frozen": 0}


def _register_extensions() -> None:
    """Register panel-material-ui's Bokeh extension bundle in this process (the --num-procs 404 fix)."""
    import panel_material_ui  # noqa: F401  (registers the MUI Bokeh models)
    from bokeh.embed.bundle import _bundle_extensions  # private, Bokeh 3.9: fills extension_dirs
    from bokeh.resources import Resources

    _bundle_extensions(None, Resources(mode="server"))


def live_sessions(session_context: Any) -> int:
    """Sessions of this process's app that show the app, the one being created included [-]."""
    app_context = session_context.server_context.application_context
    ids = {s.id for s in app_context.sessions} | set(getattr(app_context, "_pending_sessions", {}))
    return len(ids - _REFUSED)


def _refuse_if_full(session_context: Any) -> None:
    """Session-created hook: beyond ROTORLAB_MAX_SESSIONS the document gets a notice instead of the app."""
    raw = os.environ.get("ROTORLAB_MAX_SESSIONS", "").strip()
    if not raw or live_sessions(session_context) <= int(raw):
        return
    import panel as pn

    _REFUSED.add(session_context.id)
    doc = session_context._document
    notice = pn.pane.Alert(
        f"The laboratory is full: this server takes {int(raw)} people at a time. Please try again in a minute.",
        alert_type="warning",
    )

    def replace() -> None:  # runs after the app script: its page is dropped before anything is computed
        doc.clear()
        notice.server_doc(doc, title="rotorlab: full")

    doc.add_next_tick_callback(replace)


def _freeze_survivors(phase: str, info: dict[str, Any]) -> None:
    """``gc.callbacks`` hook: after a full collection, move what survived it to the permanent generation.

    Python's full collections visit every tracked object. With 20 de Laval pages open that was ~1.1 million
    objects, 0.6-1.0 s during which the event loop served nobody, every 10-15 s under the load test
    (``benchmarks/bench_load.py``; a ``gc.callbacks`` probe in the server). Nearly all of them are the open
    pages' models and the imported modules, which live until their session closes. Frozen, they are not
    visited again: the full collections under the same load took 3-45 ms, and the frozen count stayed flat
    (1.49 million over the 60 s), so little of what was frozen became garbage while its page was open.
    What a closed session leaves is collected by :func:`_collect`, which unfreezes first. (``gc`` is imported
    with the module: an import here failed in every collection of the interpreter's shutdown, when
    ``sys.modules["gc"]`` is None, and filled the server's log with tracebacks after each stop.)
    """
    if phase == "stop" and info.get("generation") == 2:
        gc.freeze()


def _collect() -> None:
    """A collection of everything, the frozen survivors included (the pages' param watchers form reference
    cycles, and a closed page's objects were frozen with the open ones: :func:`_freeze_survivors`), then a heap
    trim. The survivors are frozen again by the collection's own callback."""
    import time

    _GC_STATE.update(last=time.monotonic(), scheduled=False)
    gc.unfreeze()
    gc.collect()
    _GC_STATE["frozen"] = gc.get_freeze_count()
    _trim_heap()


def _collect_if_frozen_garbage_may_have_grown(_session_context: Any) -> None:
    """Session-created hook: a full collection (:func:`_collect`, at most every GC_INTERVAL) if the frozen
    objects have doubled since the last one. Objects frozen while alive that became garbage while their
    session stayed open are freed only by a collection after unfreezing; sessions closing schedule one, and
    this bounds what a server whose sessions never close could keep."""
    if gc.get_freeze_count() > 2 * max(_GC_STATE["frozen"], FROZEN_FLOOR):
        _schedule_collection()


def _release_session(session_context: Any) -> None:
    """Session-destroyed hook: forget the session here and collect its garbage (at most every GC_INTERVAL).

    Panel itself destroys the document, its models, callbacks and location; what remains of a session are
    the app's objects, freed by the cyclic collector. A collection is scheduled rather than run each time so
    that a class leaving at once costs a few collections, not fifty.
    """
    _REFUSED.discard(session_context.id)
    _schedule_collection()


def _schedule_collection() -> None:
    """Run :func:`_collect` on the event loop, GC_INTERVAL after the last one at the earliest (once if asked
    again meanwhile)."""
    import time

    from tornado.ioloop import IOLoop

    if _GC_STATE["scheduled"]:
        return
    _GC_STATE["scheduled"] = True
    wait = max(0.0, GC_INTERVAL - (time.monotonic() - _GC_STATE["last"]))
    IOLoop.current().call_later(wait, _collect)


def _trim_heap() -> None:
    """Give freed heap pages back to the OS (glibc ``malloc_trim``); a no-op elsewhere."""
    import ctypes
    import ctypes.util

    name = ctypes.util.find_library("c")
    if name is None:
        return
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(name).malloc_trim(0)


def _closed_socket_error(context: Mapping[str, Any]) -> bool:
    """Whether an asyncio error ``context`` is only a write to a websocket the browser has closed."""
    from tornado.iostream import StreamClosedError
    from tornado.websocket import WebSocketClosedError

    return isinstance(context.get("exception"), WebSocketClosedError | StreamClosedError)


def _ignore_closed_sockets(loop: Any, context: dict[str, Any]) -> None:
    """Event-loop exception handler: a late write to a closed websocket is normal, everything else is logged.

    A browser that closes its tab while an update is being sent leaves Tornado's write future failed with
    ``WebSocketClosedError``; nobody awaits it, so asyncio logs "Task exception was never retrieved" at ERROR
    level for each one (hundreds when a class leaves at once). The session is destroyed by Bokeh as usual.
    """
    if not _closed_socket_error(context):
        loop.default_exception_handler(context)


def _install_loop_handler(_session_context: Any) -> None:
    """Session-created hook (on the server's event loop): install :func:`_ignore_closed_sockets` once."""
    import asyncio

    loop = asyncio.get_running_loop()
    if loop.get_exception_handler() is not _ignore_closed_sockets:
        loop.set_exception_handler(_ignore_closed_sockets)


def _drop_messages_of_closed_connections() -> None:
    """Drop a browser message that arrives after its connection was detached from its session (and close
    such a connection without Bokeh's failing assertion).

    Messages the browser sent just before it closed the page are still read from the socket after Bokeh has
    detached the connection; Bokeh then fails an assertion (``self._session is not None``) and logs a
    traceback per message. There is no session left to apply them to, so they are dropped here (Bokeh 3.9's
    ``WSHandler.on_message``, wrapped once per process).
    """
    from bokeh.server.views.ws import WSHandler

    original = WSHandler.on_message
    if getattr(original, "_rotorlab", False):
        return

    async def on_message(self: Any, fragment: Any) -> Any:
        connection = getattr(self, "connection", None)
        if connection is None or getattr(connection, "_session", None) is None:
            return None
        return await original(self, fragment)

    def on_close(self: Any) -> None:
        """Bokeh's ``on_close``, for a connection whose session is already gone (destroyed while the socket
        was still open): only the connection is released."""
        connection = getattr(self, "connection", None)
        if connection is not None and getattr(connection, "_session", None) is None:
            self.application.client_lost(connection)
            return
        original_close(self)

    original_close = WSHandler.on_close
    on_message._rotorlab = True  # type: ignore[attr-defined]
    WSHandler.on_message = on_message  # type: ignore[method-assign]
    WSHandler.on_close = on_close  # type: ignore[method-assign]


def patch_doc_references_on_demand() -> None:
    """Build each ``PATCH-DOC`` message with the document's synced models looked up when the message refers to
    one, instead of a dictionary of all of them made first (Bokeh 3.9's ``patch_doc.create``, replaced once per
    process).

    Bokeh made, for every patch message, the set of the document's synced models and a ``Ref`` for each: a page
    with every card open holds a few thousand models, and a slider step sends several messages. In the mixed
    load test (``benchmarks/bench_load.py --models delaval,fe,cardan``) that was 18 % of the server's event loop
    (py-spy, 55 s of the load: ``Serializer.__init__`` and ``synced_references``). A model counts as synced, as
    in Bokeh, when it is one of the document's models and not a new one; a new model is sent in full, once.
    ``tests/unit/test_server.py`` checks that the messages are the ones Bokeh makes.
    """
    from bokeh.core.serialization import Serializer
    from bokeh.model import Model
    from bokeh.protocol.messages.patch_doc import PatchJson, patch_doc

    if getattr(patch_doc.create, "_rotorlab", False):
        return

    class SyncedReferences(Serializer):
        def __init__(self, models: Any) -> None:
            super().__init__()
            self._by_id, self._new = models._models, models._new_models

        def _synced(self, obj: Any) -> bool:
            return isinstance(obj, Model) and self._by_id.get(obj.id) is obj and obj not in self._new

        def has_ref(self, obj: Any) -> bool:
            return super().has_ref(obj) or self._synced(obj)

        def get_ref(self, obj: Any) -> Any:
            ref = super().get_ref(obj)
            return obj.ref if ref is None and self._synced(obj) else ref

    def create(cls: Any, events: list[Any], **metadata: Any) -> Any:
        if not events:
            raise ValueError("PATCH-DOC message requires at least one event")
        docs = {event.document for event in events}
        if len(docs) != 1:
            raise ValueError("PATCH-DOC message configured with events for more than one document")
        (doc,) = docs
        serializer = SyncedReferences(doc.models)
        patch_json = PatchJson(events=serializer.encode(events))
        doc.models.flush_synced(lambda model: not serializer.has_ref(model))
        msg = cls(cls.create_header(), metadata, patch_json)
        msg.add_buffers(*serializer.buffers)
        return msg

    create._rotorlab = True  # type: ignore[attr-defined]
    create._bokeh = patch_doc.__dict__["create"]  # type: ignore[attr-defined]  (Bokeh's, for the tests)
    patch_doc.create = classmethod(create)  # type: ignore[assignment,method-assign]


#: Modules the compute worker processes import before their first job (app.limits.warm_process_pool).
WORKER_MODULES = ("app.compute", "app.views.time_response")
#: Modules the live process imports before its first job: those of the views that follow every slider step.
LIVE_MODULES = ("app.views.campbell", "app.views.forced", "app.fe.live", "app.cardan.page")


#: Modules the server process imports at start, before it serves: the pages' own. Imported by the first visit
#: instead (app/main.py imports the de Laval page's; the FE, Cardan and study pages' builders import theirs),
#: they held that visit's event loop 1.5 s (py-spy of a cold first page: scipy.signal, panel_material_ui, the
#: views), and the first visit after a start took 5.2-6.1 s against 3.3-3.7 s for the later ones.
SERVER_MODULES = (
    "app.common", "app.views.campbell", "app.views.forced", "app.views.time_response", "app.views.sidebar",
    "app.views.status", "app.views.presets", "app.fe.page", "app.cardan.page", "app.study.page",
)  # fmt: skip


def warm_server_process() -> None:
    """Import :data:`SERVER_MODULES` in this process (a module already imported costs nothing)."""
    import importlib

    for name in SERVER_MODULES:
        importlib.import_module(name)


def warm_pages() -> None:
    """Build every page once in this process before it serves (:func:`app.main.warm_up`); timed in the log."""
    import time

    import app.main

    start = time.perf_counter()
    app.main.warm_up()
    print(f"rotorlab server: every page built once in {time.perf_counter() - start:.1f} s, before serving",
          file=sys.stderr, flush=True)  # fmt: skip


def install_session_hooks() -> None:
    """What the --setup run does in each server process."""
    import panel as pn

    os.environ.update(SERIAL_KERNELS)  # also when started as `panel serve --setup app/server.py` by hand
    os.environ.update(BOKEH_SETTINGS)
    _register_extensions()
    warm_server_process()
    _drop_messages_of_closed_connections()
    patch_doc_references_on_demand()
    pn.state.on_session_created(_install_loop_handler)
    # Each server process starts its own workers: with --num-procs, Panel runs this setup in every process
    # after the fork (a pool made before it would be shared by the forks, and broken).
    limits.warm_process_pool(WORKER_MODULES, LIVE_MODULES)
    warm_pages()
    pn.state.on_session_created(_refuse_if_full)
    pn.state.on_session_created(_collect_if_frozen_garbage_may_have_grown)
    pn.state.on_session_destroyed(_release_session)
    if _freeze_survivors not in gc.callbacks:  # full collections visit only what is new since the last one
        gc.callbacks.append(_freeze_survivors)


if __name__ == "__main__":
    raise SystemExit(main())
elif __name__ == "panel_setup_module":
    # `panel serve --setup app/server.py` executes this file in a module it does not register in sys.modules
    # (so this file has no `from __future__ import annotations`: dataclasses would look the module up). The
    # hooks are taken from the imported module, so that one copy of their state exists per process.
    import app.server

    app.server.install_session_hooks()
