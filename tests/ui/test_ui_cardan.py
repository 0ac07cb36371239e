"""The Cardan page (paper 002) served alone in Debian's chromium: a slider, a figure preset and a link's
query string change the plotted data; a bad value in the link is reported and ignored; the CSV export
downloads; no error text, no server error and no browser console error in any of them.
"""

import logging
import time
from collections.abc import Iterator

import pytest
from _serving import serve
from playwright.sync_api import ConsoleMessage, Error, Page, expect

pytestmark = pytest.mark.ui

#: Longest wait for the first render and for an update [ms]: browser and server share 2 busy cores.
RENDER_TIMEOUT_MS = 60_000

_MODELS = "[...Bokeh.documents[0].all_models]"
_FLAT = "(col => Array.from(col.length === 1 && col[0] && col[0].length !== undefined ? col[0] : col))"
#: Checksum of every spectrum source in the page (app.cardan.plots names them cardan_spec_*): the sum of its
#: finite y values, one number per source.
SPECTRUM = f"""() => {_MODELS}
    .filter(m => m.type === 'ColumnDataSource' && (m.name || '').startsWith('cardan_spec_') && 'y' in m.data)
    .map(s => {_FLAT}(s.data.y).filter(Number.isFinite).reduce((a, b) => a + b, 0))"""
READY = f"() => window.Bokeh && Bokeh.documents.length > 0 && ({SPECTRUM})().length >= 3"


class _Errors(logging.Handler):
    def __init__(self) -> None:
        super().__init__(level=logging.ERROR)
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.records.append(record)


@pytest.fixture(scope="module")
def cardan_url() -> Iterator[str]:
    """URL of create_cardan_app() served in this process (threaded), stopped after the module's tests."""
    from app.cardan.page import create_cardan_app

    with serve({"cardan": create_cardan_app}, "cardan", "Cardan") as url:
        yield url


@pytest.fixture
def server_errors() -> Iterator[list[logging.LogRecord]]:
    handler = _Errors()
    logging.getLogger().addHandler(handler)
    yield handler.records
    logging.getLogger().removeHandler(handler)


def _watch(page: Page) -> tuple[list[ConsoleMessage], list[Error]]:
    console: list[ConsoleMessage] = []
    page_errors: list[Error] = []
    page.on("console", lambda message: console.append(message))
    page.on("pageerror", lambda error: page_errors.append(error))
    return console, page_errors


def _no_errors(page: Page, console: list[ConsoleMessage], page_errors: list[Error],
               server_errors: list[logging.LogRecord]) -> None:  # fmt: skip
    body = page.inner_text("body")
    for marker in ("Traceback", "Exception"):
        assert marker not in body
    errors = [m for m in console if m.type == "error"]
    assert not errors, [f"{m.type}: {m.text}" for m in errors]
    assert not page_errors, [str(e) for e in page_errors]
    # A previous test's page closing while its last update is sent: tornado's write on the closed socket is
    # logged by asyncio; it is not an error of this page.
    real = [r for r in server_errors if "WebSocketClosedError" not in r.getMessage()]
    assert not real, [r.getMessage() for r in real]


def _changed(page: Page, before: list[float]) -> None:
    page.wait_for_function(
        f"before => JSON.stringify(({SPECTRUM})()) !== JSON.stringify(before)", arg=before, timeout=RENDER_TIMEOUT_MS
    )


def test_link_slider_preset_and_download(page: Page, cardan_url: str, server_errors: list[logging.LogRecord]) -> None:
    """One page load (the machine is shared): link values applied and a bad one reported, a slider and a figure
    preset change the spectrum data, the CSV export downloads."""
    console, page_errors = _watch(page)
    page.goto(cardan_url + "?cd_speed=1200&cd_viscosity=7&cd_crack=true")
    page.wait_for_function(READY, timeout=RENDER_TIMEOUT_MS)
    speed = page.get_by_role("slider", name="motor speed Ω [rpm]")
    expect(speed).to_have_attribute("aria-valuenow", "1200", timeout=RENDER_TIMEOUT_MS)
    expect(page.get_by_text("cd_viscosity=7").first).to_be_visible(timeout=RENDER_TIMEOUT_MS)
    expect(page.get_by_text("Against the healthy rotor").first).to_be_visible(timeout=RENDER_TIMEOUT_MS)  # crack on
    expect(page.get_by_text("IF-oscillation index R =").first).to_be_visible()

    slider = page.get_by_role("slider", name="viscosity μ [Pa s]")
    latencies = []
    for key in ("ArrowRight", "ArrowLeft"):  # 0.5 -> 1 -> 0.5 Pa s (the second cached)
        before = page.evaluate(SPECTRUM)
        slider.focus()
        start = time.perf_counter()
        slider.press(key)
        _changed(page, before)
        latencies.append(time.perf_counter() - start)
        after = page.evaluate(SPECTRUM)
        assert len(after) == len(before) and after != before
    print(f"key -> spectrum data changed: {', '.join(f'{1e3 * t:.0f} ms' for t in latencies)}")

    before = page.evaluate(SPECTRUM)
    page.get_by_role("combobox", name="paper 002 figure").click()
    page.locator("li", has_text="Fig. 6: cracked drive shaft in air").first.click()
    _changed(page, before)
    expect(page.get_by_text("Paper 002, Fig. 6").first).to_be_visible(timeout=RENDER_TIMEOUT_MS)
    expect(speed).to_have_attribute("aria-valuenow", "1447.74", timeout=RENDER_TIMEOUT_MS)

    with page.expect_download(timeout=RENDER_TIMEOUT_MS) as download:
        page.get_by_role("button", name="CSV").click()
    assert download.value.suggested_filename == "cardan_csv.zip"
    _no_errors(page, console, page_errors, server_errors)
