"""Browser-test fixtures: Debian's chromium through pytest-playwright, and the app served in-process.

The server is started exactly as ``panel serve app/main.py`` would start it (``pn.serve`` on the script
path), on a free port, and the fixture waits until its ``/liveness`` endpoint answers. No browser is
downloaded: pytest-playwright's launch arguments are pointed at /usr/bin/chromium.
"""

import os
import socket
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import requests

ROOT = Path(__file__).resolve().parents[2]
APP = ROOT / "app" / "main.py"
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")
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
#: Longest wait for the server to answer /liveness [s]: the first app import builds numba/holoviews state.
SERVER_START_TIMEOUT = 60.0
VIEWPORT = {"width": 1400, "height": 1000}


@pytest.fixture(scope="session")
def browser_type_launch_args(browser_type_launch_args: dict[str, Any]) -> dict[str, Any]:
    """pytest-playwright's own fixture, pointed at Debian's chromium (no `playwright install` here)."""
    if not Path(CHROMIUM).exists():
        pytest.fail(f"{CHROMIUM} is missing: `apt-get install chromium` (make test does it)")
    return {**browser_type_launch_args, "executable_path": CHROMIUM, "args": CHROMIUM_ARGS}


@pytest.fixture(scope="session")
def browser_context_args(browser_context_args: dict[str, Any]) -> dict[str, Any]:
    return {**browser_context_args, "viewport": VIEWPORT}


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port: int = sock.getsockname()[1]
        return port


def _alive(url: str) -> bool:
    try:
        return requests.get(url, timeout=1).ok
    except requests.RequestException:
        return False


@pytest.fixture(scope="module")
def served_app() -> Iterator[str]:
    """URL of app/main.py served in this process (threaded), stopped after the module's tests."""
    import time

    import panel as pn

    port = _free_port()
    server = pn.serve(
        {"main": str(APP)},
        port=port,
        address="127.0.0.1",
        threaded=True,
        show=False,
        liveness=True,
        verbose=False,
    )
    deadline = time.monotonic() + SERVER_START_TIMEOUT
    while not _alive(f"http://127.0.0.1:{port}/liveness"):
        if time.monotonic() > deadline:
            server.stop()
            pytest.fail(f"the app server did not answer /liveness within {SERVER_START_TIMEOUT} s")
        time.sleep(0.2)
    yield f"http://127.0.0.1:{port}/main"
    server.stop()  # asynchronous: wait for the thread, or reset() would ask it to stop a second time
    server.join(timeout=SERVER_START_TIMEOUT)
    pn.state.reset()
