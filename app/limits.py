"""The served app's compute budget in one place: bounded sizes and a wall-time budget per request.

A class of 20-50 people shares one small server, so every computation a page starts has a bounded size and a
bounded wall time, and runs in a shared, bounded pool of worker threads (never on the event loop, never more
threads than the pool holds, whatever the number of sessions):

* sizes: :data:`MAX_SPEEDS`, :data:`MAX_SAMPLES`, :data:`MAX_STEPS`, :data:`MAX_ELEMENTS` and
  :data:`MAX_UPLOAD_BYTES`, checked with :func:`check_size` (raises :class:`SizeLimitError`, a ``ValueError``);
* time: :func:`session_budget` reads ``ROTORLAB_SESSION_BUDGET`` [s] (default :data:`DEFAULT_SESSION_BUDGET`),
  and :func:`run_within_budget` awaits a computation in the pool for at most that long, then raises
  :class:`BudgetExceeded` with a message for the user. A request still queued is cancelled; one already running
  cannot be interrupted (Python threads cannot be killed), but the size bounds make it finish in bounded time
  and its result is dropped, while the server keeps serving the others.
* processes: ``run_within_budget(..., process=True)`` runs a picklable, module-level computation in a shared
  pool of worker *processes* (:func:`process_pool`, ``ROTORLAB_COMPUTE_PROCESSES``) instead. Threads share the
  interpreter lock with the event loop: the Python between the LAPACK calls of a few threads computing made
  the loop wait for the lock (measured in the load test: the loop ran a 50 ms timer 5-6 times a second
  instead of 20, with the main thread only ~60 % busy), and every slider of every session waited with it.
  Worker processes take the expensive jobs of all sessions off the lock; their results come back pickled.
* the live process: ``run_within_budget(..., live=True)`` runs the cheap, frequent computations of the views
  that follow every slider step (the de Laval eigenvalues and forced responses through
  :func:`app.updates.offloaded`, the FE and Cardan live views) in one more worker process of their own
  (:func:`live_pool`), so that they neither wait for the interpreter lock nor queue behind another session's
  run-up. In the compute thread they spent half their
  wall time waiting for the lock (load test: 37 ms per round for 20 ms of CPU), and that thread was busy two
  thirds of the time.

Typical use in a page (the generation counter keeps the newest request)::

    try:
        result = await run_within_budget(runups, settings, compare)
    except BudgetExceeded as exc:
        self.message.object = str(exc)       # shown in the page, never a traceback
        return

A result that arrives after its session was closed must not touch the session's document (Bokeh has torn it
down: ``add_next_tick_callback`` on it raises ``AttributeError ... '_change_callbacks'``). Jobs therefore hand
their result to :func:`apply_to_session` with the document captured when the request was made::

    doc = pn.state.curdoc                      # at request time, on the event loop
    ...
    result = await run_within_budget(fn, settings)
    apply_to_session(doc, self._show, result)  # _show runs with the document lock, or not at all

This module imports neither panel nor the numerics, so :mod:`app.server` can use it before Panel starts.
"""

from __future__ import annotations

import asyncio
import contextlib
import functools
import importlib
import math
import multiprocessing
import os
import threading
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import Any, TypeVar

__all__ = [
    "BUDGET_ENV",
    "BudgetExceeded",
    "COMPUTE_PROCESSES_ENV",
    "COMPUTE_THREADS_ENV",
    "DEFAULT_COMPUTE_PROCESSES",
    "DEFAULT_COMPUTE_THREADS",
    "DEFAULT_SESSION_BUDGET",
    "LimitError",
    "MAX_ELEMENTS",
    "MAX_SAMPLES",
    "MAX_SESSION_BUDGET",
    "MAX_SPEEDS",
    "MAX_STEPS",
    "MAX_UPLOAD_BYTES",
    "MIN_SESSION_BUDGET",
    "SizeLimitError",
    "apply_to_session",
    "check_size",
    "compute_pool",
    "compute_processes",
    "compute_threads",
    "live_pool",
    "process_pool",
    "run_within_budget",
    "session_alive",
    "session_budget",
    "warm_process_pool",
]

T = TypeVar("T")

#: Environment variable of the wall-time budget of one request [s].
BUDGET_ENV = "ROTORLAB_SESSION_BUDGET"
#: Default budget [s]: the slowest run-up the FE form allows (6000 rpm at 20 rad/s^2, ~190 000 steps) takes
#: about 5 s on the 2-core development machine alone; 20 s leaves room for a few of them queued at once.
DEFAULT_SESSION_BUDGET = 20.0
#: Accepted range of the budget [s]: below 0.5 s even the de Laval time response (~50 ms alone, several
#: times that under load) would be refused; above 10 min one request could hold a worker for a whole lesson.
MIN_SESSION_BUDGET, MAX_SESSION_BUDGET = 0.5, 600.0

#: Environment variable of the number of compute worker threads shared by all sessions of a process [-].
COMPUTE_THREADS_ENV = "ROTORLAB_NUM_THREADS"
#: Default number of compute threads [-]: one. The numerics release the GIL only inside LAPACK and the numba
#: kernels; the Python between those calls (FE Campbell tracking, Floquet maps, run-up analysis, the Cardan
#: spectra) holds it, and every runnable compute thread takes it from the event loop's own work (a GIL convoy:
#: every session's slider handling and plot patches wait). Measured with benchmarks/bench_load.py (with
#: app.updates.Lane), cheap-view latency p50 / p95 of a mixed class (20 sessions: de Laval, FE, Cardan):
#: 1 thread 0.64 / 2.5 s, 2 threads 2.9 / 4.7 s; 7 FE sessions (release to the last plot of the live views and
#: the run-up): 1 thread 0.69 / 1.45 s, 2 threads 0.64 / 1.37 s, 4 threads 0.99 / 1.70 s. The price: the FE and
#: Cardan jobs of all sessions of a process take turns, so one long run-up delays the others' by its length.
#: More cores are used by more server processes (ROTORLAB_NUM_PROCS) and compute processes, not threads.
#: With worker processes (the default) the pages send every job to a process (the live one or the pool), and the
#: threads only serve ``ROTORLAB_COMPUTE_PROCESSES=0``.
DEFAULT_COMPUTE_THREADS = 1
#: Environment variable of the number of compute worker processes shared by all sessions of a process [-]
#: (0: none, ``process=True`` jobs run in the threads).
COMPUTE_PROCESSES_ENV = "ROTORLAB_COMPUTE_PROCESSES"
#: Default number of worker processes [-]: one core per worker beside the one the event loop needs (1 on the
#: 2-core development machine), so that the loop is never short of a core to serialise the live views.
DEFAULT_COMPUTE_PROCESSES = max(1, (os.cpu_count() or 2) - 1)
#: Most worker processes [-] (each holds a copy of the app's imports, ~200 MB).
MAX_COMPUTE_PROCESSES = 16

#: Most speeds in one sweep (Campbell, eigenvalue, forced or unbalance response) [-]. The pages use 40-400;
#: 2000 keeps the largest sweep (de Laval eigenvalues, 6x6 per speed) well under a second.
MAX_SPEEDS = 2_000
#: Most output samples of one time response [-] (de Laval orbit: at most 20 001; Cardan: 1 kHz for <= 5 s).
#: 100 000 samples of three signals are 2.4 MB of float64, already more than a browser plots smoothly.
MAX_SAMPLES = 100_000
#: Most integrator steps of one run-up or transient [-]: the FE form's slowest run-up (0-6000 rpm at 20 rad/s^2
#: plus 10 held revolutions, dt = 1.7e-4 s) needs about 190 000 steps.
MAX_STEPS = 250_000
#: Most shaft finite elements of a rotor computed for a request [-]: the presets have 12-24; 60 elements
#: (366 DOF) keep a 40-speed Campbell diagram and a 12-mode run-up within the default budget.
MAX_ELEMENTS = 60
#: Largest rotor file accepted from a browser upload [bytes]: the presets are 1-3 kB.
MAX_UPLOAD_BYTES = 64 * 1024


class LimitError(ValueError):
    """A request or a server setting outside the served app's limits; the message names the bound."""


class SizeLimitError(LimitError):
    """A computation larger than the bounded sizes of this module."""


class BudgetExceeded(TimeoutError):
    """A computation that did not finish within the session budget; ``str()`` is the message for the user."""


def _float_env(environ: Mapping[str, str], name: str, default: float, low: float, high: float, unit: str) -> float:
    raw = environ.get(name, "").strip()
    if not raw:
        return default
    try:
        value = float(raw)
    except ValueError:
        raise LimitError(f"{name} must be a number of {unit} in [{low:g}, {high:g}], got {raw!r}") from None
    if not (math.isfinite(value) and low <= value <= high):
        raise LimitError(f"{name} must be a number of {unit} in [{low:g}, {high:g}], got {raw!r}")
    return value


def session_budget(environ: Mapping[str, str] | None = None) -> float:
    """The wall-time budget of one request [s], from ``ROTORLAB_SESSION_BUDGET`` (default 20 s).

    Raises
    ------
    LimitError
        If the variable is set to something other than a number in [0.5, 600] s.
    """
    env = os.environ if environ is None else environ
    return _float_env(env, BUDGET_ENV, DEFAULT_SESSION_BUDGET, MIN_SESSION_BUDGET, MAX_SESSION_BUDGET, "seconds")


def _count_env(environ: Mapping[str, str] | None, name: str, default: int, high: int, unit: str) -> int:
    """An integer count in [0, ``high``] from the variable ``name`` of ``environ`` (default ``os.environ``)."""
    env = os.environ if environ is None else environ
    value = _float_env(env, name, default, 0, high, unit)
    if value != int(value):
        raise LimitError(f"{name} must be an integer in [0, {high}], got {env[name]!r}")
    return int(value)


def compute_threads(environ: Mapping[str, str] | None = None) -> int:
    """Size of the shared compute pool [-], from ``ROTORLAB_NUM_THREADS`` (0 or unset: the default, 1)."""
    return _count_env(environ, COMPUTE_THREADS_ENV, DEFAULT_COMPUTE_THREADS, 64, "threads") or DEFAULT_COMPUTE_THREADS


def compute_processes(environ: Mapping[str, str] | None = None) -> int:
    """Worker processes of :func:`process_pool` [-], from ``ROTORLAB_COMPUTE_PROCESSES`` (unset: the default;
    0: none)."""
    return _count_env(environ, COMPUTE_PROCESSES_ENV, DEFAULT_COMPUTE_PROCESSES, MAX_COMPUTE_PROCESSES, "processes")


def check_size(name: str, value: int, maximum: int) -> int:
    """``value`` if it is an integer in [1, ``maximum``], else :class:`SizeLimitError` naming the bound.

    Parameters
    ----------
    name : str
        What is counted, for the message (e.g. ``"time steps"``).
    value : int
        The requested count [-].
    maximum : int
        Its bound, one of this module's ``MAX_*`` constants [-].
    """
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= maximum:
        raise SizeLimitError(f"{name} must be an integer in [1, {maximum}] on this server, got {value!r}")
    return value


_POOL: ThreadPoolExecutor | None = None
_POOL_LOCK = threading.Lock()


def compute_pool() -> ThreadPoolExecutor:
    """The process-wide pool of compute threads (created on first use with :func:`compute_threads` workers)."""
    global _POOL
    with _POOL_LOCK:
        if _POOL is None:
            _POOL = ThreadPoolExecutor(max_workers=compute_threads(), thread_name_prefix="rotorlab-compute")
        return _POOL


_PROCESSES: ProcessPoolExecutor | None = None
_LIVE: ProcessPoolExecutor | None = None


def _import(modules: Sequence[str]) -> None:
    """In a worker process: import ``modules`` (its first job pays for the imports, not a user's request)."""
    for name in modules:
        importlib.import_module(name)


#: Capacity asked for the pipe that brings a pool's results back [bytes] (Linux caps it for unprivileged users
#: at /proc/sys/fs/pipe-max-size, 1 MiB by default).
RESULT_PIPE_BYTES = 1 << 20


def _spawned(workers: int) -> ProcessPoolExecutor:
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))
    widen_result_pipe(pool)
    return pool


def widen_result_pipe(pool: ProcessPoolExecutor, size: int = RESULT_PIPE_BYTES) -> int:
    """Give the pipe that carries ``pool``'s pickled results ``size`` bytes of capacity, if the system allows
    and it has less.

    The server reads a result in a thread of its own, one ``os.read`` per pipe-full, and takes the interpreter
    lock back after each. While the event loop's Python holds the lock, each of those waits up to the switch
    interval (5 ms). With Linux's default 64 KiB pipe, an FE run-up (8.4 MB pickled) took 627 ms to arrive
    with a busy thread in the server, against 33 ms without; with 1 MiB it took 81 ms (1 MB: 85 ms -> 22 ms;
    ``benchmarks/bench_pipe.py``).

    Returns the pipe's capacity afterwards [bytes], or 0 where it cannot be read (no ``F_SETPIPE_SZ``, another
    kind of queue): the pool then works as it is.
    """
    reader = getattr(getattr(pool, "_result_queue", None), "_reader", None)  # CPython's SimpleQueue of a pipe
    try:
        import fcntl

        fd = reader.fileno()  # type: ignore[union-attr]
        if fcntl.fcntl(fd, fcntl.F_GETPIPE_SZ) < size:  # never narrowed
            with contextlib.suppress(OSError):  # over the system's limit for this user: keep what it has
                fcntl.fcntl(fd, fcntl.F_SETPIPE_SZ, size)
        return int(fcntl.fcntl(fd, fcntl.F_GETPIPE_SZ))
    except (ImportError, AttributeError, OSError, ValueError):
        return 0


def process_pool() -> ProcessPoolExecutor | None:
    """The process-wide pool of :func:`compute_processes` worker processes (None if 0), created on first use.

    Workers are *spawned* (a fresh interpreter each, with this process's ``sys.path`` and environment), not
    forked: the server process runs threads (the event loop's, the compute pool's), and a fork copies their
    locks in whatever state they are. They run at the server's own priority: at niceness +10 they got about a
    tenth of a core wherever other work shared the machine (with three busy processes on this 2-core machine,
    ``tests/ui/test_ui_delaval_features.py`` passed in 34-48 s at the same priority and timed out waiting for
    the time response at +10, twice), and the load test was no faster with it.
    """
    global _PROCESSES
    with _POOL_LOCK:
        if _PROCESSES is None:
            workers = compute_processes()
            if workers == 0:
                return None
            _PROCESSES = _spawned(workers)
        return _PROCESSES


def live_pool() -> ProcessPoolExecutor | None:
    """The process-wide live worker (one spawned process, created on first use; None when
    :func:`compute_processes` is 0, and the live jobs run in the compute threads).

    One process, not one per core: a round of a session's live views is a few tens of milliseconds, and the
    rounds of all sessions take turns in it, as they did in the compute thread, but without the lock.
    """
    global _LIVE
    with _POOL_LOCK:
        if _LIVE is None:
            if compute_processes() == 0:
                return None
            _LIVE = _spawned(1)
        return _LIVE


def _discard_process_pool(pool: ProcessPoolExecutor) -> None:
    """Forget a broken pool (a worker died, e.g. killed for memory); the next job starts a new one."""
    global _PROCESSES, _LIVE
    with _POOL_LOCK:
        if _PROCESSES is pool:
            _PROCESSES = None
        if _LIVE is pool:
            _LIVE = None
    pool.shutdown(wait=False, cancel_futures=True)


def warm_process_pool(modules: Sequence[str], live_modules: Sequence[str] = ()) -> None:
    """Create :func:`process_pool` and :func:`live_pool` now, if they do not exist yet, and import ``modules``
    in each worker and ``live_modules`` in the live one (when the server starts: the first requests would
    otherwise wait a few seconds for fresh interpreters and their imports). Does nothing for a pool that
    exists."""
    with _POOL_LOCK:
        exists, live_exists = _PROCESSES is not None, _LIVE is not None
    pool = None if exists else process_pool()
    if pool is not None:
        for _ in range(compute_processes()):
            pool.submit(_import, tuple(modules))
    live = None if live_exists else live_pool()
    if live is not None:
        live.submit(_import, tuple(live_modules))


async def run_within_budget(
    fn: Callable[..., T],
    /,
    *args: Any,
    budget: float | None = None,
    process: bool = False,
    live: bool = False,
    **kwargs: Any,
) -> T:
    """``fn(*args, **kwargs)`` in the shared compute pool, awaited for at most ``budget`` seconds.

    Parameters
    ----------
    fn : callable
        The computation (a pure function of its arguments, e.g. a cached ``app.*.compute`` call).
    *args, **kwargs
        Its arguments.
    budget : float, optional
        Wall-time limit [s], queueing included; default :func:`session_budget`.
    process : bool
        Run it in a worker process of :func:`process_pool` (threads if that pool has no workers). ``fn`` must
        then be a module-level function and its arguments and result picklable; caches such as ``pn.cache``
        are those of the worker that runs it.
    live : bool
        Run it in the live process (:func:`live_pool`; threads if there is none), with the same conditions as
        ``process``: for the cheap computations that follow every slider step.

    Raises
    ------
    BudgetExceeded
        After ``budget`` seconds; the message says so in words a user can act on.
    RuntimeError
        If the worker process running it died (the pool is replaced for the next request).
    """
    limit = session_budget() if budget is None else budget
    loop = asyncio.get_running_loop()
    pool = live_pool() if live else process_pool() if process else None
    future = loop.run_in_executor(pool or compute_pool(), functools.partial(fn, *args, **kwargs))
    try:
        return await asyncio.wait_for(future, timeout=limit)
    except TimeoutError:
        raise BudgetExceeded(
            f"This computation took longer than the server's budget of {limit:g} s and was stopped. "
            "Choose a smaller case (fewer speeds, a shorter or faster run-up) or try again when fewer people "
            "are computing."
        ) from None
    except BrokenProcessPool:
        assert pool is not None
        _discard_process_pool(pool)
        raise RuntimeError("the server's compute process stopped during this computation; try again") from None


def session_alive(doc: Any) -> bool:
    """Whether ``doc`` is the document of a server session that has not been destroyed.

    Bokeh's ``Document.destroy`` sets the document's ``session_context`` to None and deletes its callback
    tables; before that, ``ServerSession.destroy`` marks the session ``destroyed``. Either means: gone.
    """
    context = getattr(doc, "session_context", None)
    return context is not None and not context.destroyed


def apply_to_session(doc: Any, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> bool:
    """Run ``fn(*args, **kwargs)`` on the next tick of ``doc``'s session, holding its document lock.

    The safe way for a job that finished off the event loop (or after an ``await``) to change a session's
    views: Bokeh's ``add_next_tick_callback`` takes the document lock and makes ``doc`` Panel's ``curdoc``
    while ``fn`` runs, so the changes are sent to that browser as one patch. A result for a session that has
    been closed meanwhile is dropped, never an error: the check is made when the callback is added and again
    when it runs (both on the event loop, so nothing can destroy the session in between).

    Parameters
    ----------
    doc : bokeh.document.Document
        The session's document, captured when the request was made (``pn.state.curdoc`` at that time): after
        an ``await`` Panel's ``curdoc`` may be another session's or None.
    fn : callable
        What to do with the result; its return value is ignored.
    *args, **kwargs
        Its arguments.

    Returns
    -------
    bool
        True if ``fn`` was scheduled, False if the session is gone and the result was dropped.
    """
    if not session_alive(doc):
        return False

    def apply() -> None:
        if session_alive(doc):
            fn(*args, **kwargs)

    try:
        doc.add_next_tick_callback(apply)
    except (AttributeError, RuntimeError):  # destroyed between the check and here (another thread)
        return False
    return True
