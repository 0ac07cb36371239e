"""app.server (the one way to serve) and app.limits: configuration checks, the command, and the served app.

The configuration tests are pure. The served tests start ``python -m app.server`` on a free loopback port
(once for the module) and check what a visitor can reach: the app and /liveness, nothing else (no admin page,
no REST endpoint, no file outside the static folders), and, with ROTORLAB_MAX_SESSIONS=1, the second visitor
gets the "laboratory full" notice instead of the app. The websocket client is the load test's
(benchmarks/bench_load.py): it speaks Bokeh's protocol as a browser does.
"""

from __future__ import annotations

import asyncio
import math
import os
import sys
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import pytest
import requests

from app import limits, server

ROOT = Path(__file__).resolve().parents[2]


# ----------------------------------------------------------------------------------------------- config
def test_defaults() -> None:
    config = server.config_from_env({})
    assert config == server.ServerConfig(allow_websocket_origin=("localhost:5006", "127.0.0.1:5006"))
    assert config.session_budget == limits.DEFAULT_SESSION_BUDGET and config.max_sessions is None


def test_every_variable_is_read() -> None:
    env = {
        "ROTORLAB_ADDRESS": "0.0.0.0",
        "ROTORLAB_PORT": "8080",
        "ROTORLAB_ALLOW_WEBSOCKET_ORIGIN": "lab.example.org, *.example.org:443 ,lab.example.org",
        "ROTORLAB_NUM_PROCS": "2",
        "ROTORLAB_NUM_THREADS": "8",
        "ROTORLAB_SESSION_BUDGET": "12.5",
        "ROTORLAB_MAX_SESSIONS": "40",
    }
    config = server.config_from_env(env)
    assert config == server.ServerConfig(
        address="0.0.0.0", port=8080, allow_websocket_origin=("lab.example.org", "*.example.org:443"),
        num_procs=2, num_threads=8, session_budget=12.5, max_sessions=40,
    )  # fmt: skip
    cmd = server.panel_command(config)
    assert cmd[cmd.index("--port") + 1] == "8080" and cmd[cmd.index("--num-procs") + 1] == "2"
    assert [cmd[i + 1] for i, a in enumerate(cmd) if a == "--allow-websocket-origin"] == list(
        config.allow_websocket_origin
    )
    assert "--liveness" in cmd and "--admin" not in cmd and "--num-threads" not in cmd
    assert cmd[cmd.index("--setup") + 1] == str(ROOT / "app" / "server.py")
    for flag in (
        "--check-unused-sessions",
        "--unused-session-lifetime",
        "--keep-alive",
        "--websocket-max-message-size",
    ):
        assert int(cmd[cmd.index(flag) + 1]) > 0
    child = server.server_environment(config, {**env, "BOKEH_ALLOW_WS_ORIGIN": "*"})
    assert "BOKEH_ALLOW_WS_ORIGIN" not in child and child["ROTORLAB_MAX_SESSIONS"] == "40"


def test_legacy_bokeh_origin_variable_is_read_when_ours_is_unset() -> None:
    config = server.config_from_env({"BOKEH_ALLOW_WS_ORIGIN": "old.example.org"})
    assert config.allow_websocket_origin == ("old.example.org",)


@pytest.mark.parametrize(
    ("name", "value", "message"),
    [
        ("ROTORLAB_PORT", "http", r"ROTORLAB_PORT must be an integer in \[1, 65535\], got 'http'"),
        ("ROTORLAB_PORT", "70000", r"ROTORLAB_PORT must be an integer in \[1, 65535\]"),
        ("ROTORLAB_PORT", "-1", r"ROTORLAB_PORT must be an integer"),
        ("ROTORLAB_ADDRESS", "my host", r"ROTORLAB_ADDRESS must be an IP address or a host name"),
        ("ROTORLAB_ALLOW_WEBSOCKET_ORIGIN", "*", r"'\*' is refused"),
        ("ROTORLAB_ALLOW_WEBSOCKET_ORIGIN", "https://lab.example.org", r"without scheme or path"),
        ("ROTORLAB_ALLOW_WEBSOCKET_ORIGIN", "lab.example.org/app", r"without scheme or path"),
        ("ROTORLAB_ALLOW_WEBSOCKET_ORIGIN", "lab.example.org:99999", r"host\[:port\]"),
        ("ROTORLAB_NUM_PROCS", "0", r"ROTORLAB_NUM_PROCS must be an integer in \[1, 32\]"),
        ("ROTORLAB_NUM_PROCS", "2.5", r"ROTORLAB_NUM_PROCS must be an integer"),
        ("ROTORLAB_NUM_THREADS", "100", r"ROTORLAB_NUM_THREADS must be an integer in \[0, 64\]"),
        ("ROTORLAB_SESSION_BUDGET", "nan", r"ROTORLAB_SESSION_BUDGET must be a number of seconds in \[0.5, 600\]"),
        ("ROTORLAB_SESSION_BUDGET", "1e9", r"ROTORLAB_SESSION_BUDGET must be a number of seconds"),
        ("ROTORLAB_SESSION_BUDGET", "soon", r"got 'soon'"),
        ("ROTORLAB_MAX_SESSIONS", "0", r"ROTORLAB_MAX_SESSIONS must be an integer in \[1, 10000\]"),
    ],
)
def test_bad_values_are_named(name: str, value: str, message: str) -> None:
    with pytest.raises(server.ConfigError, match=message):
        server.config_from_env({name: value})


def test_main_reports_a_bad_value_without_traceback(capsys: pytest.CaptureFixture[str]) -> None:
    assert server.main([], {"ROTORLAB_PORT": "x"}) == 2
    err = capsys.readouterr().err
    assert "configuration error: ROTORLAB_PORT" in err and "Traceback" not in err
    assert server.main(["--check"], {}) == 0
    assert "panel serve" in capsys.readouterr().out
    assert server.main(["--verbose"], {}) == 2


# ----------------------------------------------------------------------------------------------- limits
def test_budget_and_sizes() -> None:
    assert limits.session_budget({}) == limits.DEFAULT_SESSION_BUDGET
    assert limits.session_budget({limits.BUDGET_ENV: "3"}) == 3.0
    with pytest.raises(limits.LimitError, match=r"\[0.5, 600\]"):
        limits.session_budget({limits.BUDGET_ENV: "inf"})
    assert limits.compute_threads({limits.COMPUTE_THREADS_ENV: "0"}) == limits.DEFAULT_COMPUTE_THREADS
    assert limits.check_size("speeds", 40, limits.MAX_SPEEDS) == 40
    for bad in (0, limits.MAX_SPEEDS + 1, 2.0, True, math.nan):
        with pytest.raises(limits.SizeLimitError, match=rf"speeds must be an integer in \[1, {limits.MAX_SPEEDS}\]"):
            limits.check_size("speeds", bad, limits.MAX_SPEEDS)  # type: ignore[arg-type]


def _in_thread(coroutine: Any) -> Any:
    """Run a coroutine on its own loop in a worker thread (a browser test may leave a loop in this one)."""
    with ThreadPoolExecutor(max_workers=1) as pool:
        return pool.submit(asyncio.run, coroutine).result(timeout=60)


def test_run_within_budget_returns_or_tells_the_user() -> None:
    import time

    async def scenario() -> tuple[int, str]:
        quick = await limits.run_within_budget(sum, [1, 2, 3], budget=5.0)
        try:
            await limits.run_within_budget(time.sleep, 1.0, budget=0.1)
        except limits.BudgetExceeded as exc:
            return quick, str(exc)
        return quick, ""

    quick, message = _in_thread(scenario())
    assert quick == 6
    assert "longer than the server's budget of 0.1 s" in message and "Traceback" not in message


def test_compute_processes_setting() -> None:
    assert limits.compute_processes({}) == limits.DEFAULT_COMPUTE_PROCESSES >= 1
    assert limits.compute_processes({limits.COMPUTE_PROCESSES_ENV: "0"}) == 0  # threads only
    assert limits.compute_processes({limits.COMPUTE_PROCESSES_ENV: "3"}) == 3
    for bad in ("-1", "1.5", "17", "many", "nan"):
        with pytest.raises(limits.LimitError, match=r"ROTORLAB_COMPUTE_PROCESSES must be .* in \[0, 16\]"):
            limits.compute_processes({limits.COMPUTE_PROCESSES_ENV: bad})
    with pytest.raises(server.ConfigError, match="ROTORLAB_COMPUTE_PROCESSES"):
        server.config_from_env({limits.COMPUTE_PROCESSES_ENV: "many"})  # refused at start, not at the first job


@pytest.mark.parametrize("where", ["process", "live"])
def test_run_within_budget_in_a_worker_process(where: str) -> None:
    import time

    pool = {where: True}  # the expensive jobs' pool, or the live process of the views that follow every step

    async def scenario() -> tuple[int, str, str, int]:
        worker = await limits.run_within_budget(os.getpid, budget=60.0, **pool)
        try:
            await limits.run_within_budget(time.sleep, 2.0, budget=0.2, **pool)
            over = ""
        except limits.BudgetExceeded as exc:
            over = str(exc)
        try:  # a worker that dies (e.g. killed for memory): an error for this request, a new pool for the next
            await limits.run_within_budget(os._exit, 3, budget=60.0, **pool)
            died = ""
        except RuntimeError as exc:
            died = str(exc)
        again = await limits.run_within_budget(os.getpid, budget=60.0, **pool)
        return worker, over, died, again

    worker, over, died, again = _in_thread(scenario())
    assert worker != os.getpid() and again not in (worker, os.getpid())
    assert "longer than the server's budget of 0.2 s" in over
    assert "compute process stopped" in died


def test_the_live_process_is_not_the_expensive_pool() -> None:
    async def scenario() -> tuple[int, int]:
        live = await limits.run_within_budget(os.getpid, live=True, budget=60.0)
        expensive = await limits.run_within_budget(os.getpid, process=True, budget=60.0)
        return live, expensive

    live, expensive = _in_thread(scenario())
    assert len({live, expensive, os.getpid()}) == 3
    assert limits.live_pool() is not limits.process_pool()


def test_the_server_imports_every_page_module_before_it_serves() -> None:
    # app/main.py's page builders import their page's module on first use; the server imports them at start
    # (a cold first visit otherwise paid 1.5 s of imports on the event loop), so a new page must be listed.
    import ast

    tree = ast.parse((Path(server.__file__).parent / "main.py").read_text())
    lazy = {
        node.module
        for fn in ast.walk(tree)
        if isinstance(fn, ast.FunctionDef) and fn.name.startswith("_build_")
        for node in ast.walk(fn)
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("app.")
    }
    assert lazy and lazy <= set(server.SERVER_MODULES), lazy - set(server.SERVER_MODULES)
    server.warm_server_process()
    assert all(name in sys.modules for name in server.SERVER_MODULES)


@pytest.mark.skipif(sys.platform != "linux", reason="F_SETPIPE_SZ is Linux's")
def test_the_pools_results_come_back_through_a_widened_pipe() -> None:
    # 64 KiB pipes made an 8.4 MB run-up take 626 ms to arrive while a thread of the server held the
    # interpreter lock (36 ms otherwise): one os.read, and one wait for the lock, per pipe-full.
    allowed = int(Path("/proc/sys/fs/pipe-max-size").read_text())
    for pool in (limits.process_pool(), limits.live_pool()):
        assert pool is not None
        assert limits.widen_result_pipe(pool, 4096) >= min(limits.RESULT_PIPE_BYTES, allowed)  # never narrowed
    big = _in_thread(limits.run_within_budget(_ramp, 3_000_000 // 8, process=True, budget=60.0))
    assert big.shape == (375_000,) and big[0] == 0.0 and big[-1] == 374_999.0


def _ramp(n: int) -> Any:
    import numpy as np

    return np.arange(n, dtype=float)


def test_served_processes_use_serial_ssqueezepy_kernels() -> None:
    # whatever the caller's environment says: parallel kernels fight the other sessions for both cores
    child = server.server_environment(server.config_from_env({}), {"SSQ_PARALLEL": "1", "HOME": "/h"})
    assert child["SSQ_PARALLEL"] == "0" and child["HOME"] == "/h"
    assert child["OPENBLAS_NUM_THREADS"] == child["OMP_NUM_THREADS"] == "1"


def test_served_processes_skip_bokehs_error_diagnostics() -> None:
    # whatever the caller's environment says; Bokeh reads the variable at each check, so a served process sees it
    child = server.server_environment(server.config_from_env({}), {"BOKEH_PERFORM_ERROR_DIAGNOSTICS": "1"})
    assert child["BOKEH_PERFORM_ERROR_DIAGNOSTICS"] == "false"
    from bokeh.settings import settings

    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("BOKEH_PERFORM_ERROR_DIAGNOSTICS", child["BOKEH_PERFORM_ERROR_DIAGNOSTICS"])
        assert settings.perform_error_diagnostics() is False
    assert settings.perform_error_diagnostics() is True  # the tests keep them


# ----------------------------------------------------------------------------------------------- served
@pytest.fixture(scope="module")
def served(bench_load: Any) -> Iterator[Any]:
    with bench_load.Server({"ROTORLAB_MAX_SESSIONS": "1"}) as running:
        yield bench_load, running
    running.log_path.unlink()  # its log (the load benchmark keeps its own to be read) is not left in /tmp


@pytest.mark.slow
@pytest.mark.parametrize(
    "path",
    ["/admin", "/admin/", "/rest", "/rest/session_info", "/api", "/metrics", "/docs", "/debug", "/main/admin",
     "/static/../pyproject.toml", "/static/%2e%2e/%2e%2e/pyproject.toml", "/app/server.py", "/assets/presets",
     "/panel-preview", "/components/app/server.py"],
)  # fmt: skip
def test_no_endpoint_beyond_the_app_and_liveness(served: Any, path: str) -> None:
    _, running = served
    reply = requests.get(running.base + path, timeout=30, allow_redirects=False)
    # 404; 403 where Tornado's static handler refuses a path outside its folder; 400 from Panel's /components/
    # handler (it serves registered components' resources only); never a file's content
    expected = {404} | ({403} if "%2e" in path else set()) | ({400} if path.startswith("/components/") else set())
    assert reply.status_code in expected, reply.status_code
    assert "[build-system]" not in reply.text and "def main" not in reply.text


@pytest.mark.slow
def test_the_app_and_liveness_answer(served: Any) -> None:
    _, running = served
    assert requests.get(running.base + "/liveness", timeout=30).status_code == 200
    assert requests.get(running.base + "/liveness", params={"endpoint": "/main"}, timeout=60).json() == {"/main": True}


@pytest.mark.slow
def test_the_server_process_starts_with_serial_kernels(served: Any) -> None:
    # the environment the process was exec'd with (app.server replaces itself with panel serve, same pid):
    # set before any module, ssqueezepy included, is imported
    _, running = served
    environ = Path(f"/proc/{running.process.pid}/environ").read_bytes().split(b"\0")
    assert b"SSQ_PARALLEL=0" in environ
    assert b"panel" in Path(f"/proc/{running.process.pid}/cmdline").read_bytes()  # the server itself, not a shell


@pytest.mark.slow
def test_the_server_builds_every_page_once_before_it_serves(served: Any) -> None:
    # app.main.warm_up, from the --setup run: its line comes before Bokeh's "running at", i.e. before serving
    _, running = served
    log = running.log_path.read_text(errors="replace")
    built, serving = log.find("every page built once"), log.find("Bokeh app running at")
    assert 0 <= built < serving, log[-2000:]


@pytest.mark.slow
def test_visitors_beyond_max_sessions_get_a_notice(served: Any) -> None:
    bench, running = served

    def texts(session: Any) -> str:
        values = []
        for model in session.doc.models:
            for name in ("text", "object"):
                value = getattr(model, name, None)
                if isinstance(value, str):
                    values.append(value)
        return "\n".join(values)

    async def scenario() -> tuple[str, str, int]:
        first, second = bench.Session(running.base, "delaval"), bench.Session(running.base, "delaval")
        await first.open()
        await second.open()
        await asyncio.sleep(2.0)  # the notice replaces the page on the next tick
        result = texts(first), texts(second), len(second.doc.roots) > 0
        await first.close()
        await second.close()
        return result

    first_text, second_text, second_roots = _in_thread(scenario())
    assert "laboratory is full" not in first_text and "crack" in first_text.lower()
    assert "The laboratory is full: this server takes 1 people at a time" in second_text
    assert "crack" not in second_text.lower()  # none of the app's widgets or notes: the page was replaced
    assert not [line for line in running.errors() if "full" in line]


class _Page:
    """A stand-in for an open page's objects: a reference cycle, freed only by the cyclic collector."""

    def __init__(self) -> None:
        self.me = self


def test_full_collections_freeze_their_survivors_and_a_closed_page_is_still_collected(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import gc
    import weakref

    monkeypatch.setattr(server, "_trim_heap", lambda: None)
    gc.callbacks.append(server._freeze_survivors)  # as install_session_hooks does (the list gc itself holds)
    try:
        page = _Page()
        alive = weakref.ref(page)
        gc.collect(1)  # a young collection freezes nothing
        assert gc.get_freeze_count() == 0
        gc.collect()  # a full one: the open page survives it and is frozen with the rest
        frozen = gc.get_freeze_count()
        assert frozen > 0
        gc.collect()  # the next full collection no longer visits it
        assert gc.get_freeze_count() >= frozen
        del page  # the session closes: its page is garbage, but frozen
        gc.collect()
        assert alive() is not None  # a plain collection cannot free it...
        server._collect()  # ...the one after destroyed sessions unfreezes first
        assert alive() is None
        assert gc.get_freeze_count() > 0 and server._GC_STATE["frozen"] == gc.get_freeze_count()  # again frozen
    finally:
        gc.callbacks.remove(server._freeze_survivors)
        gc.unfreeze()


def test_the_freeze_hook_works_during_the_interpreters_shutdown(monkeypatch: pytest.MonkeyPatch) -> None:
    # At shutdown sys.modules["gc"] is None and an import inside the hook raised in every collection: the
    # server's log ended with one traceback per collection after each stop (seen in bench_app_latency's log).
    import gc

    monkeypatch.setattr(gc, "freeze", lambda: frozen.append(1))
    frozen: list[int] = []
    monkeypatch.setitem(sys.modules, "gc", None)
    server._freeze_survivors("stop", {"generation": 2})
    server._freeze_survivors("stop", {"generation": 0})
    assert frozen == [1]


def test_a_collection_is_scheduled_when_the_frozen_objects_have_doubled(monkeypatch: pytest.MonkeyPatch) -> None:
    import gc

    scheduled: list[int] = []
    monkeypatch.setattr(server, "_schedule_collection", lambda: scheduled.append(1))
    monkeypatch.setitem(server._GC_STATE, "frozen", server.FROZEN_FLOOR)
    monkeypatch.setattr(gc, "get_freeze_count", lambda: 2 * server.FROZEN_FLOOR)
    server._collect_if_frozen_garbage_may_have_grown(None)
    assert scheduled == []  # twice is not yet more than twice
    monkeypatch.setattr(gc, "get_freeze_count", lambda: 2 * server.FROZEN_FLOOR + 1)
    server._collect_if_frozen_garbage_may_have_grown(None)
    assert scheduled == [1]


def test_patch_messages_refer_to_synced_models_as_bokeh_does() -> None:
    """app.server.patch_doc_references_on_demand looks the synced models up as the message refers to them:
    the message is the one Bokeh makes (a data change, a new model put into a layout, a property change)."""
    import numpy as np
    from bokeh.core.serialization import Buffer
    from bokeh.document import Document
    from bokeh.document.events import DocumentPatchedEvent
    from bokeh.models import Column, ColumnDataSource, Div
    from bokeh.protocol.messages.patch_doc import patch_doc

    doc = Document()
    source = ColumnDataSource({"x": np.arange(4.0)})
    column = Column(children=[Div(text="a")])
    doc.add_root(column)
    doc.add_root(source)
    doc.models.flush_synced()  # as after the page went out
    events: list[DocumentPatchedEvent] = []
    doc.on_change(events.append)
    source.data = {"x": np.array([1.0, np.nan, 2.0])}
    column.children = [*column.children, Div(text="new", styles={"color": "red"})]
    column.children[0].text = "b"
    new = set(doc.models._new_models)
    assert len(events) == 3 and len(new) == 1

    def plain(value: object) -> object:  # a buffer by its bytes (each message numbers its buffers anew)
        if isinstance(value, Buffer):
            return bytes(value.data)
        if isinstance(value, dict):
            return {k: plain(v) for k, v in value.items()}
        if isinstance(value, list | tuple):
            return [plain(v) for v in value]
        return value

    def message() -> object:
        doc.models._new_models = set(new)
        msg = patch_doc.create(events)
        return plain([msg.content, msg.buffers])

    installed = patch_doc.__dict__["create"]  # Bokeh's, or ours if a served app of this test run installed it
    bokeh = getattr(installed.__func__, "_bokeh", installed)
    try:
        patch_doc.create = bokeh  # type: ignore[method-assign]
        bokehs = message()
        server.patch_doc_references_on_demand()
        assert patch_doc.__dict__["create"] is not bokeh
        ours = message()
        server.patch_doc_references_on_demand()  # once per process
        assert message() == ours
    finally:
        patch_doc.create = installed  # type: ignore[method-assign]
    assert ours == bokehs
    assert doc.models._new_models == set()  # the new model was sent in full: synced from now on
