"""The Cardan page (paper 002) served alone in Debian's chromium: moving the viscosity slider changes the
spectrum data in the page, with no error text, no server error and no browser console error.
"""

import logging
import time
from collections.abc import Iterator

import pytest
import requests
from playwright.sync_api import ConsoleMessage, Error, Page, expect

pytestmark = pytest.mark.ui

#: Longest wait for the server to answer /liveness [s] (the first import compiles numba kernels).
SERVER_START_TIMEOUT = 60.0
#: Longest wait for the first render and for an update [ms]: browser and server share 2 busy cores.
RENDER_TIMEOUT_MS = 60_000

_MODELS = "[...Bokeh.documents[0].all_models]"
_FLAT = "(col => Array.from(col.length === 1 && col[0] && col[0].length !== undefined ? col[0] : col))"
#: Checksum of every spectrum source in the page: the sum of its finite amplitudes, one number per source.
SPECTRUM = f"""() => {_MODELS}
    .filter(m => m.type === 'ColumnDataSource' && 'cardan_amplitude' in m.data)
    .map(s => {_FLAT}(s.data.cardan_amplitude).filter(Number.isFinite).reduce((a, b) => a + b, 0))"""
READY = f"() => window.Bokeh && Bokeh.documents.length > 0 && ({SPECTRUM})().length >= 3"


class _Errors(logging.Handler):
    def __init__(self) -> None:
        super().__init__(level=logging.ERROR)
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.records.append(record)


def _alive(url: str) -> bool:
    try:
        return requests.get(url, timeout=1).ok
    except requests.RequestException:
        return False


@pytest.fixture(scope="module")
def cardan_url() -> Iterator[str]:
    """URL of create_cardan_app() served in this process (threaded), stopped after the module's tests."""
    import socket

    import panel as pn
    from app.cardan.page import create_cardan_app

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    server = pn.serve(
        {"cardan": create_cardan_app},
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
            pytest.fail(f"the Cardan server did not answer /liveness within {SERVER_START_TIMEOUT} s")
        time.sleep(0.2)
    yield f"http://127.0.0.1:{port}/cardan"
    server.stop()
    server.join(timeout=SERVER_START_TIMEOUT)
    pn.state.reset()


@pytest.fixture
def server_errors() -> Iterator[list[logging.LogRecord]]:
    handler = _Errors()
    logging.getLogger().addHandler(handler)
    yield handler.records
    logging.getLogger().removeHandler(handler)


def test_viscosity_slider_changes_the_spectrum(
    page: Page, cardan_url: str, server_errors: list[logging.LogRecord]
) -> None:
    console: list[ConsoleMessage] = []
    page_errors: list[Error] = []
    page.on("console", lambda message: console.append(message))
    page.on("pageerror", lambda error: page_errors.append(error))

    page.goto(cardan_url)
    page.wait_for_function(READY, timeout=RENDER_TIMEOUT_MS)
    slider = page.get_by_role("slider", name="viscosity μ [Pa s]")
    expect(slider).to_be_attached(timeout=RENDER_TIMEOUT_MS)
    before = page.evaluate(SPECTRUM)
    slider.focus()
    slider.press("ArrowRight")  # the next viscosity of the 1-2-5 series: 0.5 -> 1 Pa s
    page.wait_for_function(
        f"before => JSON.stringify(({SPECTRUM})()) !== JSON.stringify(before)",
        arg=before,
        timeout=RENDER_TIMEOUT_MS,
    )
    after = page.evaluate(SPECTRUM)
    assert len(after) == len(before) and after != before

    body = page.inner_text("body")
    for marker in ("Traceback", "Exception", "Error"):
        assert marker not in body
    errors = [m for m in console if m.type == "error"]
    assert not errors, [f"{m.type}: {m.text}" for m in errors]
    assert not page_errors, [str(e) for e in page_errors]
    assert not server_errors, [r.getMessage() for r in server_errors]
