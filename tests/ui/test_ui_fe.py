"""The FE rotor page served alone (``create_fe_app``) in Debian's chromium: one step of the support-stiffness
slider changes the Campbell diagram's data in the page, uploads and downloads work, the link state is applied,
with no error shown, logged by the server, or reported by the browser console (two page loads in all).
Browser fixtures come from tests/ui/conftest.py; the server fixture is this module's."""

import logging
import re
import zipfile
from collections.abc import Iterator

import pytest
from _cards import open_cards, show_card
from _serving import serve
from app.updates import BUSY_SELECTOR
from playwright.sync_api import ConsoleMessage, Error, Page, expect

pytestmark = pytest.mark.ui

#: Longest wait for the first render and for an update to reach the page [ms]: 2-5 s measured on 2 cores with
#: software WebGL; generous because the browser and the server share those cores with other work.
RENDER_TIMEOUT_MS = 60_000
SLIDER = "support stiffness log₁₀(k / 1 N/m) [-]"

_MODELS = "[...Bokeh.documents[0].all_models]"
_FLAT = "(col => Array.from(col.length === 1 && col[0] && col[0].length !== undefined ? col[0] : col))"
#: Checksum of every FE Campbell source in the page: the sum of its finite frequencies, one number per source.
CAMPBELL = f"""() => {_MODELS}
    .filter(m => m.type === 'ColumnDataSource' && 'fe_campbell_frequency' in m.data)
    .map(s => {_FLAT}(s.data.fe_campbell_frequency).filter(Number.isFinite).reduce((a, b) => a + b, 0))"""
READY = f"() => window.Bokeh && Bokeh.documents.length > 0 && ({CAMPBELL})().length >= 3"


@pytest.fixture(scope="module")
def served_fe() -> Iterator[str]:
    """URL of ``create_fe_app`` served in this process (threaded, like tests/ui/conftest.py serves main.py)."""
    import panel as pn
    from app.fe.page import create_fe_app

    pn.extension()  # as app/main.py: plotly.js comes later (app.plotly_loader)
    with serve({"fe": create_fe_app}, "fe", "FE page") as url:
        yield url


class _Errors(logging.Handler):
    def __init__(self) -> None:
        super().__init__(level=logging.ERROR)
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        # A previous test's page closing while its last update is written: tornado's write on the closed
        # socket is logged by asyncio; it is not an error of the page under test.
        if "WebSocketClosedError" not in record.getMessage():
            self.records.append(record)


def _watch(page: Page) -> tuple[list[ConsoleMessage], list[Error]]:
    console: list[ConsoleMessage] = []
    page_errors: list[Error] = []
    page.on("console", lambda message: console.append(message))
    page.on("pageerror", lambda error: page_errors.append(error))
    return console, page_errors


def _no_errors(page: Page, console: list[ConsoleMessage], page_errors: list[Error]) -> None:
    body = page.inner_text("body")
    assert "Traceback" not in body
    errors = [m for m in console if m.type == "error"]
    assert not errors, [f"{m.type}: {m.text}" for m in errors]
    assert not page_errors, [str(e) for e in page_errors]


#: Checksum of the order-tracked amplitude sources (1X/2X/3X Bode): their finite amplitudes summed.
ORDERS = f"""() => {_MODELS}
    .filter(m => m.type === 'ColumnDataSource' && 'fe_order_amplitude' in m.data)
    .map(s => {_FLAT}(s.data.fe_order_amplitude).filter(Number.isFinite).reduce((a, b) => a + b, 0))"""


def test_url_state_is_applied_and_a_bad_value_shows_the_alert(page: Page, served_fe: str) -> None:
    console, page_errors = _watch(page)
    # a faster ramp (300 rad/s^2 instead of 100) is a third of the simulated time: the smaller run-up
    link = "?fe_crack_depth=0.2&fe_support_damping=9999&fe_orbit_filter=2X&fe_acceleration=300"
    page.goto(served_fe + link, timeout=RENDER_TIMEOUT_MS)
    page.wait_for_function(READY, timeout=RENDER_TIMEOUT_MS)
    open_cards(page, "Run-up analysis")
    depth = page.get_by_role("slider", name="crack depth a/D [-]")
    expect(depth).to_have_attribute("aria-valuetext", re.compile(r"^0\.20?$"), timeout=RENDER_TIMEOUT_MS)
    alert = page.get_by_text("Some values in the link were not valid")
    expect(alert).to_be_visible(timeout=RENDER_TIMEOUT_MS)
    expect(page.get_by_text("fe_support_damping=9999", exact=False)).to_be_visible()
    damping = page.get_by_role("slider", name="support damping c [N s/m]")
    expect(damping).to_have_attribute("aria-valuetext", re.compile(r"^20(\.00?)?$"))  # the default kept
    # the crack from the link reaches the run-up analysis: 2X is tracked; a deeper crack changes it. The card is
    # scrolled to first: a card pushed below the screen while the page draws is not updated
    show_card(page, "Run-up analysis")
    page.wait_for_function(f"() => ({ORDERS})().length >= 3", timeout=RENDER_TIMEOUT_MS)
    expect(page.locator(f".pn-loading, {BUSY_SELECTOR}")).to_have_count(0, timeout=RENDER_TIMEOUT_MS)
    before = page.evaluate(ORDERS)
    depth.focus()
    depth.press("ArrowRight")
    page.wait_for_function(
        f"before => JSON.stringify(({ORDERS})()) !== JSON.stringify(before)", arg=before, timeout=RENDER_TIMEOUT_MS
    )
    # the mode shape (in the run-up card, still closed) is not computed at a step; opened, it shows the new speed
    speed = page.get_by_role("slider", name="mode-shape speed Ω [rpm]")
    speed.focus()
    speed.press("ArrowRight")  # 1000 -> 1050 rpm
    expect(speed).to_have_attribute("aria-valuetext", re.compile(r"^1,?050"), timeout=RENDER_TIMEOUT_MS)
    open_cards(page, "Run-up through the critical speed")
    expect(page.get_by_text(re.compile(r"at 1,050 rpm$"))).to_be_visible(timeout=RENDER_TIMEOUT_MS)
    _no_errors(page, console, page_errors)


def test_slider_upload_and_download_on_one_page(page: Page, served_fe: str) -> None:
    """One page load (each load costs ~10-20 s here): a slider step changes the Campbell data and, on release,
    the run-up; a bad rotor file is refused with its key named, a good one becomes the rotor; the Campbell CSV
    holds the frequencies; no error in the page, the console or the server log."""
    from app.fe.forms import PRESET_DIR

    handler = _Errors()
    logging.getLogger().addHandler(handler)
    console, page_errors = _watch(page)
    try:
        page.goto(served_fe, timeout=RENDER_TIMEOUT_MS)
        page.wait_for_function(READY, timeout=RENDER_TIMEOUT_MS)
        open_cards(page, "Run-up through the critical speed")
        slider = page.get_by_role("slider", name=SLIDER)
        expect(slider).to_have_attribute("aria-valuetext", re.compile(r"^5(\.00?)?$"), timeout=RENDER_TIMEOUT_MS)
        before = page.evaluate(CAMPBELL)
        readout = page.locator("p", has_text="Run peak at the output node")
        runup_before = readout.inner_text(timeout=RENDER_TIMEOUT_MS)
        slider.focus()
        slider.press("ArrowRight")  # one step: log10 k from 5.0 to 5.1
        # MUI formats the text from the value ("5" at first, "5.10" after a step): match the number
        expect(slider).to_have_attribute("aria-valuetext", re.compile(r"^5\.10?$"), timeout=RENDER_TIMEOUT_MS)
        page.wait_for_function(
            f"before => JSON.stringify(({CAMPBELL})()) !== JSON.stringify(before)", arg=before,
            timeout=RENDER_TIMEOUT_MS,
        )  # fmt: skip
        after = page.evaluate(CAMPBELL)
        assert len(after) == len(before) and after != before  # same curves, new data
        # the run-up follows on release (a key press sets value_throttled too), computed off the event loop while
        # its card is on the screen: opened below the Campbell card, it may be just under the fold (its probe
        # then reports it hidden, and it waits), so look at it as a person does
        show_card(page, "Run-up through the critical speed")
        expect(readout).not_to_have_text(runup_before, timeout=RENDER_TIMEOUT_MS)
        expect(page.locator(f".pn-loading, {BUSY_SELECTOR}")).to_have_count(0, timeout=RENDER_TIMEOUT_MS)
        body = page.inner_text("body")
        for marker in ("Traceback", "Exception", "Error"):
            assert marker not in body

        show_card(page, "Campbell diagram")  # back to the first card: the uploaded rotor's Campbell data
        good = (PRESET_DIR / "two_disk_rotor.toml").read_bytes()
        upload = page.locator("input[type=file]")
        upload.set_input_files(files=[{"name": "bad.toml", "mimeType": "text/plain",
                                       "buffer": good.replace(b"density", b"densty", 1)}])  # fmt: skip
        expect(page.get_by_text("The rotor file was not accepted")).to_be_visible(timeout=RENDER_TIMEOUT_MS)
        expect(page.get_by_text("densty", exact=False).first).to_be_visible()
        before = page.evaluate(CAMPBELL)
        upload.set_input_files(files=[{"name": "mine.toml", "mimeType": "text/plain", "buffer": good}])
        expect(page.get_by_text("Rotor: uploaded file mine.toml")).to_be_visible(timeout=RENDER_TIMEOUT_MS)
        expect(page.get_by_text("The rotor file was not accepted")).to_be_hidden()
        page.wait_for_function(
            f"before => JSON.stringify(({CAMPBELL})()) !== JSON.stringify(before)", arg=before,
            timeout=RENDER_TIMEOUT_MS,
        )  # fmt: skip
        with page.expect_download(timeout=RENDER_TIMEOUT_MS) as info:
            page.get_by_role("button", name="CSV").first.click()
        path = info.value.path()
        assert info.value.suggested_filename == "fe_campbell_csv.zip" and path is not None
        with zipfile.ZipFile(path) as archive:
            text = archive.read("fe_campbell_frequencies.csv").decode()
        assert text.startswith("speed [rpm],mode 1 [Hz]") and len(text.splitlines()) > 10
        _no_errors(page, console, page_errors)
    finally:
        logging.getLogger().removeHandler(handler)
    assert not handler.records, [r.getMessage() for r in handler.records]
