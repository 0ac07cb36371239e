"""The Study page served alone (``create_study_app``) in Debian's chromium: a tiny 2-D study set through the URL
runs off the event loop, the progress reaches 100 %, the heat map's data appear in the page, and a click on a
cell opens that case (the ``on_open`` hook gets its values, the page shows it), with no error shown, logged by
the server, or reported by the browser console. Browser fixtures come from tests/ui/conftest.py."""

import logging
import re
from collections.abc import Iterator

import pytest
from _serving import serve
from app.updates import BUSY_SELECTOR
from playwright.sync_api import ConsoleMessage, Error, Page, expect

pytestmark = pytest.mark.ui

#: Longest wait for the page, the study and the click to reach the page [ms]: the 6-case study takes ~1-4 s on
#: 2 shared cores (first run-up of a process included); generous because the machine is shared.
RENDER_TIMEOUT_MS = 40_000
#: A 3 x 2 steady-unbalance study (0.15 s a case): stiffness 5e4, 2.24e5, 1e6 N/m x damping 5, 500 N s/m.
QUERY = "?study_metric=steady_peak&study_x_points=3&study_y_points=2&study_workers=0"
STIFFNESS = [5e4, 223606.79775, 1e6]  # [N/m] geomspace(5e4, 1e6, 3), rounded to 12 digits as the page does
DAMPING = [5.0, 500.0]  # [N s/m]

_MODELS = "[...Bokeh.documents[0].all_models]"
#: The heat map's cell values (finite ones) in the page.
CELLS = f"""() => {_MODELS}.filter(m => m.type === 'ColumnDataSource' && 'study_value' in m.data)
    .map(s => Array.from(s.data.study_value).filter(Number.isFinite))"""
#: Page coordinates of a data point (x, y) of the study figure: its frame's scales and the canvas position.
POINT = """([x, y]) => {
    const plot = [...Bokeh.index.all_views()].find(v => v.model.renderers !== undefined
        && v.model.renderers.some(r => r.data_source !== undefined && 'study_value' in r.data_source.data));
    const rect = plot.canvas.el.getBoundingClientRect();
    return [rect.left + plot.frame.x_scale.compute(x), rect.top + plot.frame.y_scale.compute(y)];
}"""


@pytest.fixture(scope="module")
def served_study() -> Iterator[tuple[str, list[dict[str, float]]]]:
    """URL of ``create_study_app`` served in this process, and the list its ``on_open`` hook appends to."""
    from app.study.page import create_study_app

    opened: list[dict[str, float]] = []
    with serve({"study": lambda: create_study_app(on_open=opened.append)}, "study", "Study page") as url:
        yield url, opened


class _Errors(logging.Handler):
    def __init__(self) -> None:
        super().__init__(level=logging.ERROR)
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.records.append(record)


def test_a_tiny_study_runs_plots_and_opens_a_clicked_case(
    page: Page, served_study: tuple[str, list[dict[str, float]]]
) -> None:
    url, opened = served_study
    handler = _Errors()
    logging.getLogger().addHandler(handler)
    console: list[ConsoleMessage] = []
    page_errors: list[Error] = []
    page.on("console", lambda message: console.append(message))
    page.on("pageerror", lambda error: page_errors.append(error))
    try:
        page.goto(url + QUERY)
        expect(page.get_by_text("6 cases", exact=False).first).to_be_visible(timeout=RENDER_TIMEOUT_MS)
        page.get_by_role("button", name="Run study").click(timeout=RENDER_TIMEOUT_MS)
        expect(page.get_by_text("6 of 6 cases finished (100 %)", exact=True)).to_be_visible(timeout=RENDER_TIMEOUT_MS)
        bar = page.get_by_role("progressbar").last  # the template's busy bar comes first, in the header
        expect(bar).to_have_attribute("aria-valuenow", "100")
        page.wait_for_function(f"() => ({CELLS})().some(v => v.length === 6)", timeout=RENDER_TIMEOUT_MS)
        expect(page.locator(f".pn-loading, {BUSY_SELECTOR}")).to_have_count(0, timeout=RENDER_TIMEOUT_MS)
        x, y = page.evaluate(POINT, [STIFFNESS[1], DAMPING[1]])
        page.mouse.click(x, y)
        readout = page.locator("p", has_text=re.compile(r"^Case:"))
        expect(readout).to_contain_text("support stiffness k = 2.236e+05 N/m", timeout=RENDER_TIMEOUT_MS)
        expect(readout).to_contain_text("support damping c = 500 N s/m")
        assert opened[-1] == {"support_stiffness": pytest.approx(STIFFNESS[1]), "support_damping": DAMPING[1]}
        body = page.inner_text("body")
        for marker in ("Traceback", "Exception", "Error", "Cannot run"):
            assert marker not in body
    finally:
        logging.getLogger().removeHandler(handler)
    errors = [m for m in console if m.type == "error"]
    assert not errors, [f"{m.type}: {m.text}" for m in errors]
    assert not page_errors, [str(e) for e in page_errors]
    assert not handler.records, [r.getMessage() for r in handler.records]
