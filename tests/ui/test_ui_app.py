"""The served app in Debian's chromium: moving the crack-depth slider updates the eigenvalue diagram and the
3D trajectory in the page, with no error shown, logged by the server, or reported by the browser console.
It also saves a screenshot as a test artefact (artifacts/screenshot.png); with ROTORLAB_UPDATE_SCREENSHOT=1
(`make screenshot`) it refreshes the README's picture, assets/screenshot.png, so that a plain test run leaves the
working tree clean.
"""

import logging
import os
import shutil
from collections.abc import Iterator
from pathlib import Path

import pytest
from _cards import open_cards, show_card
from app.updates import BUSY_SELECTOR
from playwright.sync_api import Browser, ConsoleMessage, Error, FloatRect, Locator, Page, ViewportSize, expect

pytestmark = pytest.mark.ui

ROOT = Path(__file__).resolve().parents[2]
# Not test-results/: pytest-playwright empties that folder when a session starts.
SCREENSHOT = ROOT / "artifacts" / "screenshot.png"
README_SCREENSHOT = ROOT / "assets" / "screenshot.png"
#: README image budget [bytes] (the brief: keep it under 300 kB).
SCREENSHOT_MAX_BYTES = 300_000
#: Layout size of the README picture [CSS px] and its pixel ratio [-] (tall enough for all three cards).
SCREENSHOT_VIEWPORT: ViewportSize = {"width": 1280, "height": 1950}
SCREENSHOT_PIXEL_RATIO = 0.65
#: Longest wait for the first render and for an update to reach the page [ms]: measured 2-5 s on 2 cores
#: with software WebGL; generous because the browser and the server share those cores with other work.
RENDER_TIMEOUT_MS = 60_000

_MODELS = "[...Bokeh.documents[0].all_models]"
_FLAT = "(col => Array.from(col.length === 1 && col[0] && col[0].length !== undefined ? col[0] : col))"
#: Checksum of every Campbell curve in the page: the sum of its finite frequencies, one number per source.
CAMPBELL = f"""() => {_MODELS}
    .filter(m => m.type === 'ColumnDataSource' && 'campbell_frequency' in m.data)
    .map(s => {_FLAT}(s.data.campbell_frequency).filter(Number.isFinite).reduce((a, b) => a + b, 0))"""
#: The 3D trajectory's axial coordinates as the Plotly pane holds them (its trace arrays live in a CDS).
TRAJECTORY_Z = f"""() => {{
    const plot = {_MODELS}.find(m => m.type === 'panel.models.plotly.PlotlyPlot');
    return plot && plot.data_sources.length ? {_FLAT}(plot.data_sources[0].data.z) : [] }}"""
#: The card of the time response (orbit, 3D trajectory, spectrum): closed at the start.
TIME_CARD = "Time response at the operating speed"
#: Ready: the data are in the page and every view has finished drawing (Bokeh's document is idle): a mouse drag
#: sent while the browser is still busy drawing the first page can be lost.
READY = f"""() => window.Bokeh && Bokeh.documents.length > 0
    && ({CAMPBELL})().length >= 3 && ({TRAJECTORY_Z})().length > 100 && Bokeh.documents[0].is_idle"""


#: How long a view below the screen is watched for an update that should not come [ms]: a time response of a
#: view on the screen reaches the page 0.2-0.7 s after the Campbell diagram here (benchmarks/bench_app_latency.py).
HELD_WATCH_MS = 2_000
#: A screen tall enough for the Campbell card and the time response's card at once [CSS px].
TALL: ViewportSize = {"width": 1400, "height": 2400}
#: The issue's laptop and projector size [CSS px].
LAPTOP: ViewportSize = {"width": 1280, "height": 720}


class _Errors(logging.Handler):
    def __init__(self) -> None:
        super().__init__(level=logging.ERROR)
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.records.append(record)


@pytest.fixture
def server_errors() -> Iterator[list[logging.LogRecord]]:
    """ERROR records logged in this process (the in-process server's callbacks report exceptions so)."""
    handler = _Errors()
    logging.getLogger().addHandler(handler)
    yield handler.records
    logging.getLogger().removeHandler(handler)


def test_crack_slider_updates_campbell_and_trajectory(
    page: Page, browser: Browser, served_app: str, server_errors: list[logging.LogRecord]
) -> None:
    console: list[ConsoleMessage] = []
    page_errors: list[Error] = []
    page.on("console", lambda message: console.append(message))
    page.on("pageerror", lambda error: page_errors.append(error))

    page.goto(served_app)
    open_cards(page, TIME_CARD)
    page.wait_for_function(READY, timeout=RENDER_TIMEOUT_MS)
    slider = page.get_by_role("slider", name="crack depth a/D [-]")
    expect(slider).to_have_attribute("aria-valuetext", "0.50", timeout=RENDER_TIMEOUT_MS)
    campbell_before = page.evaluate(CAMPBELL)
    trajectory_before = page.evaluate(TRAJECTORY_Z)

    # the laptop screen, scrolled to the top: the Campbell card is on it, the time response's card below
    page.set_viewport_size(LAPTOP)
    show_card(page, "About")
    slider.focus()
    slider.press("ArrowLeft")  # one step (0.01); a/D = 0.5 is the top of the range
    expect(slider).to_have_attribute("aria-valuetext", "0.49", timeout=RENDER_TIMEOUT_MS)
    page.wait_for_function(  # the Campbell card is on the screen: it follows the slider
        f"before => JSON.stringify(({CAMPBELL})()) !== JSON.stringify(before)",
        arg=campbell_before,
        timeout=RENDER_TIMEOUT_MS,
    )
    # the time response's card is below the screen: its view waits until a person scrolls to it, then catches up
    page.wait_for_timeout(HELD_WATCH_MS)
    assert page.evaluate(TRAJECTORY_Z) == trajectory_before
    show_card(page, TIME_CARD)
    page.wait_for_function(
        f"before => JSON.stringify(({TRAJECTORY_Z})()) !== JSON.stringify(before)",
        arg=trajectory_before,
        timeout=RENDER_TIMEOUT_MS,
    )
    campbell_after, trajectory_after = page.evaluate(CAMPBELL), page.evaluate(TRAJECTORY_Z)
    assert len(campbell_after) == len(campbell_before)  # same curves, new data
    assert campbell_after != campbell_before
    assert len(trajectory_after) == len(trajectory_before) and trajectory_after != trajectory_before

    body = page.inner_text("body")
    for marker in ("Traceback", "Exception", "Error"):
        assert marker not in body
    errors = [m for m in console if m.type == "error"]
    assert not errors, [f"{m.type}: {m.text}" for m in errors]
    assert not page_errors, [str(e) for e in page_errors]
    assert not server_errors, [r.getMessage() for r in server_errors]

    _save_screenshot(browser, served_app)
    assert 0 < SCREENSHOT.stat().st_size < SCREENSHOT_MAX_BYTES


def _settled_box(locator: Locator) -> FloatRect:
    """The element's box once it has stopped moving (the sidebar slides in, plots resize after loading)."""
    previous = None
    for _ in range(100):
        box = locator.bounding_box()
        if box is not None and box == previous:
            return box
        previous = box
        locator.page.wait_for_timeout(250)
    pytest.fail(f"{locator} kept moving")


#: Time given to a wrongly bound view to update during a drag [ms]: the live views take ~0.4 s here.
DRAG_SETTLE_MS = 2000


def test_drag_updates_live_views_and_time_response_on_release(page: Page, served_app: str) -> None:
    page.set_viewport_size(TALL)  # the Campbell card and the time response's card both on the screen
    page.goto(served_app)
    open_cards(page, TIME_CARD)
    page.wait_for_function(READY, timeout=RENDER_TIMEOUT_MS)
    slider = page.get_by_role("slider", name="crack depth a/D [-]")
    expect(slider).to_have_attribute("aria-valuetext", "0.50", timeout=RENDER_TIMEOUT_MS)
    box = _settled_box(slider.locator("xpath=.."))  # the MUI thumb that holds the range input
    campbell_before, trajectory_before = page.evaluate(CAMPBELL), page.evaluate(TRAJECTORY_Z)
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    for step in range(1, 11):
        page.mouse.move(x - 6 * step, y)
    page.wait_for_function(
        f"before => JSON.stringify(({CAMPBELL})()) !== JSON.stringify(before)",
        arg=campbell_before,
        timeout=RENDER_TIMEOUT_MS,
    )  # the eigenvalues follow the drag (bound to value)...
    page.wait_for_timeout(DRAG_SETTLE_MS)
    assert page.evaluate(TRAJECTORY_Z) == trajectory_before  # ...the time integration does not yet
    assert "crack_depth" not in page.url  # nor the link (the defaults' bare URL): it holds the settled values
    page.mouse.up()
    page.wait_for_function(
        f"before => JSON.stringify(({TRAJECTORY_Z})()) !== JSON.stringify(before)",
        arg=trajectory_before,
        timeout=RENDER_TIMEOUT_MS,
    )  # released (value_throttled): now it does
    released = slider.get_attribute("aria-valuetext")
    assert released != "0.50"
    page.wait_for_url(f"**crack_depth={float(released):g}**", timeout=RENDER_TIMEOUT_MS)  # the link, too


_EYE = "gd => gd._fullLayout.scene.camera.eye"
#: Smallest camera move a 160 px drag must produce [-] (plotly's eye coordinates; measured ~1.5 here).
MIN_ROTATION = 0.1


def test_rotated_3d_camera_survives_a_data_update(page: Page, served_app: str) -> None:
    page.goto(served_app)
    open_cards(page, TIME_CARD)
    page.wait_for_function(READY, timeout=RENDER_TIMEOUT_MS)
    plot = page.locator(".js-plotly-plot").first  # Plotly's graph div, inside Panel's shadow root
    plot.scroll_into_view_if_needed()
    expect(plot.locator(".gl-container canvas").first).to_be_visible(timeout=RENDER_TIMEOUT_MS)
    initial = plot.evaluate(_EYE)
    box = _settled_box(plot)
    x, y = box["x"] + 0.45 * box["width"], box["y"] + 0.55 * box["height"]
    page.mouse.move(x, y)
    page.mouse.down()
    for step in range(1, 21):  # a user's drag: rotates the scene (plotly's default drag mode in 3D)
        page.mouse.move(x + 8 * step, y + 3 * step)
    page.mouse.up()
    rotated = plot.evaluate(_EYE)
    assert max(abs(rotated[k] - initial[k]) for k in "xyz") > MIN_ROTATION

    trajectory_before = page.evaluate(TRAJECTORY_Z)
    slider = page.get_by_role("slider", name="crack depth a/D [-]")
    slider.focus()
    slider.press("ArrowLeft")
    page.wait_for_function(
        f"before => JSON.stringify(({TRAJECTORY_Z})()) !== JSON.stringify(before)",
        arg=trajectory_before,
        timeout=RENDER_TIMEOUT_MS,
    )
    page.wait_for_timeout(500)  # the new trace is drawn after its data arrive
    assert plot.evaluate(_EYE) == rotated  # uirevision: the user's camera is kept, not reset


def _save_screenshot(browser: Browser, url: str) -> None:
    """The whole page (all three cards) in a tall window at a reduced pixel ratio, within the PNG budget."""
    context = browser.new_context(viewport=SCREENSHOT_VIEWPORT, device_scale_factor=SCREENSHOT_PIXEL_RATIO)
    try:
        page = context.new_page()
        page.goto(url)
        open_cards(page, TIME_CARD)
        page.wait_for_function(READY, timeout=RENDER_TIMEOUT_MS)
        # Playwright's CSS locators pierce Panel's shadow roots: wait for the drawn 3D scene and no spinner.
        expect(page.locator(".js-plotly-plot .gl-container canvas").first).to_be_visible(timeout=RENDER_TIMEOUT_MS)
        spinners = page.locator(f".MuiCircularProgress-root, .pn-loading, {BUSY_SELECTOR}")
        expect(spinners).to_have_count(0, timeout=RENDER_TIMEOUT_MS)
        page.wait_for_timeout(1000)  # one more second for WebGL to paint
        SCREENSHOT.parent.mkdir(exist_ok=True)
        page.screenshot(path=str(SCREENSHOT))
        if os.environ.get("ROTORLAB_UPDATE_SCREENSHOT") == "1":
            shutil.copyfile(SCREENSHOT, README_SCREENSHOT)
    finally:
        context.close()


@pytest.mark.console_errors_expected  # else conftest's no_console_errors fails it (which was checked)
def test_console_handler_records_errors(page: Page) -> None:
    """The console checks can fail: an error logged by a page is caught by the same kind of handler."""
    console: list[ConsoleMessage] = []
    page.on("console", lambda message: console.append(message))
    page.set_content("<script>console.error('deliberate')</script>")
    page.wait_for_function("() => document.readyState === 'complete'")
    assert [m.text for m in console if m.type == "error"] == ["deliberate"]


#: Every ``<style>`` element of the page, in the shadow roots too, with its text node: ``keep`` notes each one's
#: current node, ``rewritten`` counts the elements given a new node since (with the same or another text).
_STYLES = """() => {
  const all = [];
  const walk = (root) => {
    for (const el of root.querySelectorAll('*')) {
      if (el.tagName === 'STYLE') all.push(el);
      if (el.shadowRoot) walk(el.shadowRoot);
    }
  };
  walk(document);
  return all;
}"""
_KEEP_STYLES = f"""() => {{
  window.__styleNodes = new WeakMap();
  for (const el of ({_STYLES})()) window.__styleNodes.set(el, el.firstChild);
}}"""
_REWRITTEN_STYLES = f"""() => {{
  let same = 0, changed = 0;
  for (const el of ({_STYLES})()) {{
    if (!window.__styleNodes.has(el) || window.__styleNodes.get(el) === el.firstChild) continue;
    if (el.__rotorlabText === el.textContent) same += 1; else changed += 1;
  }}
  return {{same, changed}};
}}"""


def test_a_repaint_rewrites_no_stylesheet_with_the_text_it_holds(page: Page, served_app: str) -> None:
    """app.stylesheets: BokehJS positions every renderer of a plot by rewriting a stylesheet at each paint, mostly
    with the text it holds, and each rewrite made the paint's next style read recalculate the page's style. With
    the guard a press repaints the plots (their data change) and leaves every such stylesheet's text node alone;
    a stylesheet given a new text is still written, and BokehJS's own ways of writing one still work (no console
    error: conftest's no_console_errors)."""
    page.set_viewport_size(LAPTOP)
    page.goto(served_app)
    page.wait_for_function(READY.replace(f" && ({TRAJECTORY_Z})().length > 100", ""), timeout=RENDER_TIMEOUT_MS)
    page.wait_for_function("() => Bokeh.require('core/dom').InlineStyleSheet.prototype.__rotorlabGuarded === true",
                           timeout=RENDER_TIMEOUT_MS)  # fmt: skip
    page.wait_for_timeout(500)  # the first page's paints are over
    # each element's text as it is now, to tell a rewrite with the same text from one with another
    page.evaluate(f"() => {{ for (const el of ({_STYLES})()) el.__rotorlabText = el.textContent; }}")
    page.evaluate(_KEEP_STYLES)
    campbell_before = page.evaluate(CAMPBELL)
    slider = page.get_by_role("slider", name="crack depth a/D [-]")
    slider.focus()
    slider.press("ArrowLeft")
    page.wait_for_function(f"before => JSON.stringify(({CAMPBELL})()) !== JSON.stringify(before)",
                           arg=campbell_before, timeout=RENDER_TIMEOUT_MS)  # fmt: skip
    page.wait_for_function("() => Bokeh.documents[0].is_idle", timeout=RENDER_TIMEOUT_MS)
    page.wait_for_timeout(500)  # painted (BokehJS paints at the next animation frame)
    rewritten = page.evaluate(_REWRITTEN_STYLES)
    assert rewritten["same"] == 0, rewritten  # 15 such stylesheets rewritten without the guard (2026-12-24)
    # the guard writes a new text and keeps BokehJS's replace / append / prepend / clear working
    written = page.evaluate("""() => {
      const sheet = new (Bokeh.require('core/dom').InlineStyleSheet)(':host { left: 1px; }');
      const node = sheet.el.firstChild;
      sheet.replace(':host { left: 1px; }');
      const kept = sheet.el.firstChild === node;
      sheet.replace(':host', {left: '2px'});
      const replaced = sheet.css;
      sheet.append('a { top: 0; }');
      const appended = sheet.css;
      sheet.clear();
      return {kept, replaced, appended, cleared: sheet.css};
    }""")
    assert written["kept"]
    assert "left: 2px" in written["replaced"] and "left: 1px" not in written["replaced"]
    assert written["appended"].endswith("a { top: 0; }") and "left: 2px" in written["appended"]
    assert written["cleared"] == ""


#: Records the text messages the page sends the server (Bokeh's protocol: header, metadata, content frames).
_SENT = """(() => {
  window.__sent = [];
  const send = WebSocket.prototype.send;
  WebSocket.prototype.send = function (data) {
    if (typeof data === 'string') window.__sent.push(data);
    return send.call(this, data);
  };
})();"""


def test_the_automatic_ranges_fitted_in_the_browser_are_not_sent_back(page: Page, served_app: str) -> None:
    """app.plots.browser_ranges: the forced response's figures fit their automatic ranges to every new curve;
    BokehJS sent each figure's new ends to the server after its paint (three messages a damping step, which the
    server applied while the step's stability map waited to go out). Now the step sends the slider's value only."""
    page.add_init_script(_SENT)
    page.set_viewport_size(LAPTOP)
    page.goto(served_app)
    page.wait_for_function(READY.replace(f" && ({TRAJECTORY_Z})().length > 100", ""), timeout=RENDER_TIMEOUT_MS)
    open_cards(page, "Forced response")
    show_card(page, "Forced response")
    forced = f"() => {_MODELS}.filter(m => m.type === 'ColumnDataSource' && 'forced_amplitude' in m.data).length"
    page.wait_for_function(f"() => ({forced})() >= 3", timeout=RENDER_TIMEOUT_MS)
    amplitude = f"""() => {_MODELS}.filter(m => m.type === 'ColumnDataSource' && 'forced_amplitude' in m.data)
        .map(s => {_FLAT}(s.data.forced_amplitude).filter(Number.isFinite).reduce((a, b) => a + b, 0))"""
    page.wait_for_timeout(1000)  # the card's first paints are over
    before = page.evaluate(amplitude)
    page.evaluate("() => { window.__sent = []; }")
    slider = page.get_by_role("slider", name="damping ratio")
    slider.focus()
    slider.press("ArrowRight")
    page.wait_for_function(f"before => JSON.stringify(({amplitude})()) !== JSON.stringify(before)", arg=before,
                           timeout=RENDER_TIMEOUT_MS)  # fmt: skip
    page.wait_for_function("() => Bokeh.documents[0].is_idle", timeout=RENDER_TIMEOUT_MS)
    page.wait_for_timeout(1000)  # painted, and any message after the paint sent
    sent = page.evaluate("() => window.__sent")
    assert any('"value"' in m for m in sent), sent  # the step itself went out...
    ends = [m for m in sent if '"attr":"start"' in m or '"attr":"end"' in m]
    assert ends == []  # ...and no range's ends after the paints
