"""The de Laval page's features in Debian's chromium: URL state (a good and a bad value), the new views (stability
map, spectrum with the axial line only when cracked, spectrogram, keyphasor marks), a preset with its caption,
a CSV download, and no error in the page, the console or the server log.

One page is opened for the whole module (each first render costs seconds on 2 shared cores); the tests run in
file order and each leaves the page in the state the next one starts from.
"""

import csv
import io
import logging
from collections.abc import Iterator

import pytest
from _cards import ALL, open_cards, show_card
from playwright.sync_api import Browser, ConsoleMessage, Error, Page, expect

pytestmark = pytest.mark.ui

#: Longest wait for the first render and for an update [ms]: a few seconds on 2 cores with software WebGL,
#: generous because the browser and the server share those cores with other work.
TIMEOUT_MS = 90_000
#: The link under test: a valid crack depth, an out-of-range damping ratio (bounds 0-0.2), a valid speed.
QUERY = "?crack_depth=0.3&damping_ratio=7&operating_speed=900"

_MODELS = "[...Bokeh.documents[0].all_models]"
_FLAT = "(col => Array.from(col.length === 1 && col[0] && col[0].length !== undefined ? col[0] : col))"


def _column(column: str) -> str:
    """JS: the finite values of ``column`` in every data source holding it, one list per source."""
    return f"""() => {_MODELS}.filter(m => m.type === 'ColumnDataSource' && '{column}' in m.data)
        .map(s => {_FLAT}(s.data['{column}']).flat().filter(Number.isFinite))"""


READY = f"""() => window.Bokeh && Bokeh.documents.length > 0 && Bokeh.documents[0].is_idle
    && ({_column("stability_growth")})().length > 0 && ({_column("spectrum_amplitude")})().some(v => v.length > 0)"""


class _Errors(logging.Handler):
    def __init__(self) -> None:
        super().__init__(level=logging.ERROR)
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.records.append(record)


@pytest.fixture(scope="module")
def watched(browser: Browser, served_app: str) -> Iterator[tuple[Page, list[str], _Errors]]:
    """One page on the link under test, its console errors, and the server's ERROR log records."""
    handler = _Errors()
    logging.getLogger().addHandler(handler)
    context = browser.new_context(viewport={"width": 1280, "height": 720}, accept_downloads=True)
    page = context.new_page()
    problems: list[str] = []
    page.on("console", lambda m: problems.append(f"console: {m.text}") if m.type == "error" else None)
    page.on("pageerror", lambda e: problems.append(f"page: {e}"))
    page.goto(served_app + QUERY)
    open_cards(page, ALL)
    page.wait_for_function(READY, timeout=TIMEOUT_MS)
    yield page, problems, handler
    context.close()
    logging.getLogger().removeHandler(handler)


def test_link_values_are_validated_good_kept_bad_reported(watched: tuple[Page, list[str], _Errors]) -> None:
    page, _, _ = watched
    expect(page.get_by_role("slider", name="crack depth a/D [-]")).to_have_attribute("aria-valuetext", "0.30")
    expect(page.get_by_role("slider", name="operating speed Ω [rpm]")).to_have_attribute("aria-valuetext", "900")
    # 7 is outside 0-0.2: ignored, the default kept, and the page says so
    expect(page.get_by_role("slider", name="damping ratio ζ [-]")).to_have_attribute("aria-valuetext", "0.01")
    expect(page.get_by_text("damping_ratio=7", exact=False)).to_be_visible()
    assert "crack_depth=0.3" in page.url  # the valid state is written back: a shareable link


def test_new_views_hold_data_axial_spectrum_with_the_crack(watched: tuple[Page, list[str], _Errors]) -> None:
    page, _, _ = watched
    growth = page.evaluate(_column("stability_growth"))
    assert growth and len(growth[0]) > 1000  # the speed x depth map (21 x 120 cells)
    spectra = page.evaluate(_column("spectrum_amplitude"))
    assert sum(1 for s in spectra if s) >= 4  # X, Y, Z (cracked) and the healthy X
    assert page.evaluate(_column("spectrogram_db"))[0]
    lengths = f"() => {_MODELS}.filter(m => m.type === 'ColumnDataSource' && 'orbit_x' in m.data)"
    marks = page.evaluate(lengths + ".map(s => s.data.orbit_x.length)")
    # the keyphasor marks, one per steady revolution (2; 3 when a mark falls on the window's first sample)
    assert any(n in (2, 3) for n in marks), marks


def test_healthy_preset_shows_its_caption_and_drops_the_axial_line(watched: tuple[Page, list[str], _Errors]) -> None:
    page, _, _ = watched
    before = sum(1 for s in page.evaluate(_column("spectrum_amplitude")) if s)
    page.get_by_role("button", name="Healthy shaft").click()
    expect(page.get_by_text("Reference: the uncracked shaft.", exact=False)).to_be_visible(timeout=TIMEOUT_MS)
    expect(page.get_by_role("slider", name="crack depth a/D [-]")).to_have_attribute("aria-valuetext", "0")
    # no crack: no axial line, and no healthy overlay (the rotor is the healthy one); the spectrum is drawn when
    # its card is on the screen
    show_card(page, "Time response")
    page.wait_for_function(
        f"n => ({_column('spectrum_amplitude')})().filter(s => s.length).length < n", arg=before, timeout=TIMEOUT_MS
    )
    assert sum(1 for s in page.evaluate(_column("spectrum_amplitude")) if s) == 2  # X and Y only
    page.wait_for_url("**crack_depth=0.0**", timeout=TIMEOUT_MS)


def test_csv_download_holds_the_plotted_tables(watched: tuple[Page, list[str], _Errors]) -> None:
    page, _, _ = watched
    button = page.get_by_role("button", name="Download the plotted data as CSV")  # the tooltip names it
    button.scroll_into_view_if_needed()
    with page.expect_download(timeout=TIMEOUT_MS) as info:
        button.click()
    download = info.value
    assert download.suggested_filename.endswith(".zip")  # three tables: one CSV each
    import zipfile

    with zipfile.ZipFile(download.path()) as archive:
        names = archive.namelist()
        assert sorted(names) == sorted(f"rotorlab_delaval_{t}.csv" for t in ("eigenvalues", "forced_response",
                                                                            "time_response"))  # fmt: skip
        rows = list(csv.reader(io.StringIO(archive.read("rotorlab_delaval_time_response.csv").decode())))
    assert rows[0] == ["t [s]", "x [mm]", "y [mm]", "z [mm]"] and len(rows) > 1000


#: JS: the ``visible`` of the renderers drawing the legend entry "bending whirl" (those sharing the glyph of the
#: entry's stand-in, the stand-in excepted).
_WHIRL_SHOWN = f"""() => {{
    const item = {_MODELS}.filter(m => m.type === 'LegendItem').find(i => i.label.value === 'bending whirl');
    const standIn = item.renderers[0];
    return {_MODELS}.filter(m => m.type === 'GlyphRenderer' && m.glyph === standIn.glyph && m !== standIn)
        .map(r => r.visible);
}}"""


def test_a_legend_entry_hides_its_curve_and_new_data_keep_the_legend(watched: tuple[Page, list[str], _Errors]) -> None:
    # The legends draw their entries from stand-ins (app.plots.legend_of_stand_ins): a click on an entry must
    # still hide the curve, and a slider step must not rebuild the legend (BokehJS rebuilt every entry's DOM
    # and canvas whenever a source reachable from the legend changed).
    page, _, _ = watched
    show_card(page, "Eigenvalues")
    assert page.evaluate(_WHIRL_SHOWN) == [True]
    entry = page.get_by_text("bending whirl", exact=True)
    element = entry.element_handle()
    before = page.evaluate(_column("campbell_frequency"))
    slider = page.get_by_role("slider", name="crack depth a/D [-]")
    slider.focus()
    slider.press("ArrowRight")  # a new depth: new eigenvalues in the sources the legend's curves draw
    changed = f"b => JSON.stringify(({_column('campbell_frequency')})()) !== JSON.stringify(b)"
    page.wait_for_function(changed, arg=before, timeout=TIMEOUT_MS)
    assert element.evaluate("e => e.isConnected")  # the same entry: the legend was not rebuilt
    entry.click()
    page.wait_for_function(f"() => ({_WHIRL_SHOWN})().every(v => !v)", timeout=TIMEOUT_MS)
    entry.click()
    page.wait_for_function(f"() => ({_WHIRL_SHOWN})().every(v => v)", timeout=TIMEOUT_MS)


def test_no_error_anywhere(watched: tuple[Page, list[str], _Errors]) -> None:
    page, problems, server = watched
    body = page.inner_text("body")
    for marker in ("Traceback", "Exception", "not computed"):
        assert marker not in body
    assert problems == []
    assert [r.getMessage() for r in server.records] == []


@pytest.mark.console_errors_expected  # on purpose (conftest's no_console_errors)
def test_the_error_check_can_fail(page: Page) -> None:
    """The console handler above records a page's console error (so the check is not vacuous)."""
    console: list[ConsoleMessage] = []
    errors: list[Error] = []
    page.on("console", lambda message: console.append(message))
    page.on("pageerror", lambda error: errors.append(error))
    page.set_content("<script>console.error('deliberate'); throw new Error('thrown')</script>")
    page.wait_for_function("() => document.readyState === 'complete'")
    assert [m.text for m in console if m.type == "error"] == ["deliberate"] and len(errors) == 1
