"""Serving a Panel app in the test process for the browser tests (one helper for every ui test module).

``serve(apps, path, what)`` starts ``pn.serve`` threaded on a free loopback port, waits until ``/liveness``
answers, yields the page's URL and stops the server (waiting for its thread before ``pn.state.reset()``, which
would otherwise ask it to stop a second time). pytest imports this module by its folder (rootdir-prepend mode).
"""

from __future__ import annotations

import socket
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from typing import Any

import pytest
import requests

#: Longest wait for a server to answer /liveness [s]: the first app import builds numba/holoviews state.
SERVER_START_TIMEOUT = 60.0


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port: int = sock.getsockname()[1]
        return port


def alive(url: str) -> bool:
    try:
        return requests.get(url, timeout=1).ok
    except requests.RequestException:
        return False


@contextmanager
def serve(apps: Mapping[str, Any], path: str, what: str) -> Iterator[str]:
    """URL of ``apps[path]`` served in this process; ``what`` names the server in a start-up failure."""
    import app.server
    import panel as pn

    app.server.patch_doc_references_on_demand()  # as in the served processes: the browser tests run through it
    port = free_port()
    server = pn.serve(
        dict(apps), port=port, address="127.0.0.1", threaded=True, show=False, liveness=True, verbose=False
    )
    deadline = time.monotonic() + SERVER_START_TIMEOUT
    while not alive(f"http://127.0.0.1:{port}/liveness"):
        if time.monotonic() > deadline:
            server.stop()
            pytest.fail(f"the {what} server did not answer /liveness within {SERVER_START_TIMEOUT} s")
        time.sleep(0.2)
    try:
        yield f"http://127.0.0.1:{port}/{path}"
    finally:
        server.stop()
        server.join(timeout=SERVER_START_TIMEOUT)
        pn.state.reset()
