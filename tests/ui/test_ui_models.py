"""The served dashboard switches between the three models: the selector in the sidebar builds the chosen page, the
URL query ``?model=`` opens a model directly (shareable links), and neither shows an error."""

from typing import Any

import numpy as np
import pytest
from _cards import open_cards
from app.fe.analysis import WATERFALL_SPECTRA
from app.fe.plots import MODE_ORBIT_POINTS, MODE_PHASES
from playwright.sync_api import ConsoleMessage, Error, Page

pytestmark = pytest.mark.ui

#: Longest wait for a page's first render [ms]: the FE page's first run-up takes a few seconds on 2 shared cores.
RENDER_TIMEOUT_MS = 90_000
_MODELS = "[...Bokeh.documents[0].all_models]"
#: Every drawn Plotly figure: its plot area as a share of its width, its legend's x (Plotly's _fullLayout), and
#: its width as a share of the element it is drawn in (more than 1: the right of the figure is hidden).
PLOTLY_AREAS = """() => {
  const out = [];
  const walk = (root) => {
    for (const el of root.querySelectorAll('*')) {
      if (el.shadowRoot) walk(el.shadowRoot);
      const full = el.classList.contains('js-plotly-plot') ? el._fullLayout : null;
      if (full && full._size) {
        out.push([full._size.w / full.width, full.legend ? full.legend.x : 0, full.width / el.clientWidth]);
      }
    }
  };
  walk(document);
  return out;
}"""


def _has_source(column: str) -> str:
    """JS predicate: the page holds a Bokeh data source with ``column``, or named ``column*`` (a view of that
    model was drawn)."""
    return (
        "() => window.Bokeh && Bokeh.documents.length > 0 && "
        f"{_MODELS}.some(m => m.type === 'ColumnDataSource' && ('{column}' in m.data || "
        f"(m.name || '').startsWith('{column}')))"
    )


def _watch(page: Page) -> tuple[list[ConsoleMessage], list[Error]]:
    console: list[ConsoleMessage] = []
    errors: list[Error] = []
    page.on("console", lambda message: console.append(message))
    page.on("pageerror", lambda error: errors.append(error))
    return console, errors


def _assert_clean(page: Page, console: list[ConsoleMessage], errors: list[Error]) -> None:
    body = page.inner_text("body")
    for marker in ("Traceback", "Exception"):
        assert marker not in body
    assert [m.text for m in console if m.type == "error"] == []
    assert errors == []


def test_selector_switches_to_the_fe_and_cardan_pages(page: Page, served_app: str) -> None:
    console, errors = _watch(page)
    page.goto(served_app)
    page.wait_for_function(_has_source("campbell_frequency"), timeout=RENDER_TIMEOUT_MS)
    page.get_by_role("button", name="FE rotor on flexible supports (paper 001)").click()
    page.wait_for_function(_has_source("fe_campbell_frequency"), timeout=RENDER_TIMEOUT_MS)
    page.get_by_role("button", name="Cardan twin-rotor in fluid (paper 002)").click()
    page.wait_for_function(_has_source("cardan_"), timeout=RENDER_TIMEOUT_MS)
    # the choice is in the URL (a shareable link), among the pages' own fields
    page.wait_for_url(lambda url: "model=cardan" in url, timeout=RENDER_TIMEOUT_MS)
    _assert_clean(page, console, errors)


def test_url_query_opens_a_model_directly(page: Page, served_app: str) -> None:
    console, errors = _watch(page)
    page.goto(f"{served_app}?model=fe")
    page.wait_for_function(_has_source("fe_campbell_frequency"), timeout=RENDER_TIMEOUT_MS)
    assert not page.evaluate(_has_source("campbell_frequency"))  # the de Laval page was never built
    _assert_clean(page, console, errors)


def test_the_fe_3d_figures_keep_their_layout_under_the_theme(page: Page, served_app: str) -> None:
    """The material theme merges its Plotly layout over each figure's in the browser (margins of 64 px, the
    legend outside at the right); app.common.plotly_pane puts the figure's own back. Without it the deflected
    shaft's scene was 28 % of its figure's width, the mode shape's 57 %; and each figure was 20 px wider than
    its element (Panel sizes it to the pane's box with its margins)."""
    console, errors = _watch(page)
    page.goto(f"{served_app}?model=fe&fe_crack_depth=0.2")
    page.wait_for_function(_has_source("fe_campbell_frequency"), timeout=RENDER_TIMEOUT_MS)
    open_cards(page, "Run-up through the critical speed", "Run-up analysis")
    # the mode shape, the deflected shaft and the waterfall
    page.wait_for_function(f"() => ({PLOTLY_AREAS})().length >= 3", timeout=RENDER_TIMEOUT_MS)
    page.wait_for_timeout(500)  # the theme is applied after the figure is drawn (a React effect)
    areas = page.evaluate(PLOTLY_AREAS)
    assert all(share > 0.95 and x == 0 and overflow <= 1.0 for share, x, overflow in areas), areas
    _assert_clean(page, console, errors)


#: Every drawn Plotly trace with gaps: its name, whether its x is a typed array (a binary column, not JSON), its
#: length and the indices of its NaNs in x, y and z.
PLOTLY_GAPS = """() => {
  const out = [];
  const nans = (a) => Array.from(a || [], (v, i) => (Number.isNaN(v) ? i : -1)).filter(i => i >= 0);
  const walk = (root) => {
    for (const el of root.querySelectorAll('*')) {
      if (el.shadowRoot) walk(el.shadowRoot);
      if (!el.classList.contains('js-plotly-plot') || !el.data) continue;
      for (const t of el.data) {
        const gaps = nans(t.x);
        if (gaps.length) out.push({name: t.name, typed: ArrayBuffer.isView(t.x), n: t.x.length,
                                   x: gaps, y: nans(t.y), z: nans(t.z)});
      }
    }
  };
  walk(document);
  return out;
}"""


def test_the_3d_figures_arrive_as_binary_arrays_with_their_gaps(page: Page, served_app: str) -> None:
    """The FE page's 3-D figures draw many lines per trace, each ended by a NaN (app.plots.gapped): sent as binary
    columns, they arrive in plotly.js as typed arrays with the NaNs in place, x, y and z alike (plotly.js breaks
    a line at a NaN: a line is not drawn across the gap)."""
    console, errors = _watch(page)
    page.goto(f"{served_app}?model=fe&fe_crack_depth=0.2")
    page.wait_for_function(_has_source("fe_campbell_frequency"), timeout=RENDER_TIMEOUT_MS)
    open_cards(page, "Run-up through the critical speed", "Run-up analysis")
    # the mode shape's later phases and node orbits, and the waterfall's spectra
    page.wait_for_function(f"() => ({PLOTLY_GAPS})().length >= 3", timeout=RENDER_TIMEOUT_MS)
    traces = {t["name"]: t for t in page.evaluate(PLOTLY_GAPS)}
    for trace in traces.values():
        assert trace["typed"] and trace["x"] == trace["y"] == trace["z"], trace["name"]
        assert trace["x"][-1] == trace["n"] - 1  # every line ended by a gap
        lengths = set(np.diff([-1, *trace["x"]]))
        assert len(lengths) == 1, trace["name"]  # lines of one length: no gap lost or added
    orbits = traces["node orbits"]
    assert orbits["n"] == len(orbits["x"]) * (MODE_ORBIT_POINTS + 1)
    (phases,) = [t for name, t in traces.items() if name.startswith("ωt = ")]
    assert len(phases["x"]) == MODE_PHASES - 1
    (spectra,) = [t for name, t in traces.items() if name.startswith("spectra at ")]
    assert len(spectra["x"]) == WATERFALL_SPECTRA
    _assert_clean(page, console, errors)


def test_a_3d_view_opened_before_plotly_js_arrives_is_drawn_when_it_does(page: Page, served_app: str) -> None:
    """plotly.js is fetched once the page is drawn (app.plotly_loader): the request is held here while the run-up
    card, with its two 3-D figures, is opened; they are drawn once it is let through, with no console error."""
    console, errors = _watch(page)
    held: list[Any] = []
    page.route("**/plotly-*.min.js", lambda route: held.append(route))
    page.goto(f"{served_app}?model=fe")
    page.wait_for_function(_has_source("fe_campbell_frequency"), timeout=RENDER_TIMEOUT_MS)
    for _ in range(RENDER_TIMEOUT_MS // 100):  # the loader asks for it after the page's load event
        if held:
            break
        page.wait_for_timeout(100)
    assert len(held) == 1, "the page did not ask for plotly.js once drawn"
    open_cards(page, "Run-up through the critical speed")
    page.wait_for_timeout(1000)  # the cards' views are drawn, the 3-D ones without their figures
    assert page.evaluate(PLOTLY_AREAS) == [] and page.evaluate("() => window.Plotly === undefined")
    held[0].continue_()
    # the mode shape and the deflected shaft
    page.wait_for_function(f"() => ({PLOTLY_AREAS})().length >= 2", timeout=RENDER_TIMEOUT_MS)
    _assert_clean(page, console, errors)


#: Longer than app.plotly_loader's SCENE_AWAKE_MS and SCENE_DRAW_MS: the 3-D scenes' frame loops are parked [ms].
PARKED_AFTER_MS = 2500
#: The mode shape's figure (its title ends with the speed, "... at N rpm"): its box on the page and its title.
MODE_FIGURE = """() => {
  const found = [];
  const walk = (root) => {
    for (const el of root.querySelectorAll('*')) {
      if (el.shadowRoot) walk(el.shadowRoot);
      const title = el.classList.contains('js-plotly-plot') && el._fullLayout && el._fullLayout.title;
      if (title && / rpm$/.test(title.text || '')) {
        const r = el.getBoundingClientRect();
        found.push({x: r.x, y: r.y, width: r.width, height: r.height, title: title.text});
      }
    }
  };
  walk(document);
  return found[0] || null;
}"""


def test_the_3d_scenes_rest_while_idle_and_still_redraw_and_rotate(page: Page, served_app: str) -> None:
    """app.plotly_loader parks the frame loops of the 3-D scenes while nothing can change them (each asked for a
    frame at every frame, on the screen or not: 17 % of a core with the FE page's three). A parked scene is
    still drawn anew when a slider sends it a new figure, and follows a drag of the mouse."""
    console, errors = _watch(page)
    page.set_viewport_size({"width": 1280, "height": 900})
    page.goto(f"{served_app}?model=fe&fe_crack_depth=0.2")
    page.wait_for_function(_has_source("fe_campbell_frequency"), timeout=RENDER_TIMEOUT_MS)
    open_cards(page, "Run-up through the critical speed")
    page.wait_for_function(f"() => ({PLOTLY_AREAS})().length >= 2", timeout=RENDER_TIMEOUT_MS)
    page.wait_for_function(f"() => ({MODE_FIGURE})() !== null", timeout=RENDER_TIMEOUT_MS)
    page.locator(".js-plotly-plot").first.scroll_into_view_if_needed()
    page.wait_for_timeout(PARKED_AFTER_MS)

    def shot() -> tuple[bytes, str]:
        box = page.evaluate(MODE_FIGURE)
        assert box is not None and box["width"] > 100 and box["height"] > 100, box
        clip = {k: box[k] for k in ("x", "y", "width", "height")}
        return page.screenshot(clip=clip), str(box["title"])

    assert page.evaluate("() => window.__rotorlabScenes.parked()") >= 2  # the mode shape and the deflected shaft
    before, title = shot()
    slider = page.get_by_role("slider", name="mode number")
    slider.focus()
    slider.press("ArrowRight")  # the next mode: a new figure for the parked scene
    page.wait_for_function(f"() => {{ const f = ({MODE_FIGURE})(); return f && f.title !== {title!r}; }}",
                           timeout=RENDER_TIMEOUT_MS)  # fmt: skip
    page.wait_for_timeout(1000)
    page.mouse.move(5, 5)
    drawn, _ = shot()
    assert drawn != before, "the new mode shape was not drawn"
    page.wait_for_timeout(PARKED_AFTER_MS)
    assert page.evaluate("() => window.__rotorlabScenes.parked()") >= 2
    box = page.evaluate(MODE_FIGURE)
    x, y = box["x"] + 0.5 * box["width"], box["y"] + 0.6 * box["height"]
    page.mouse.move(x, y)
    page.mouse.down()
    for step in range(1, 11):  # a drag across the scene rotates it
        page.mouse.move(x + 12 * step, y + 4 * step)
        page.wait_for_timeout(30)
    page.mouse.up()
    page.mouse.move(5, 5)  # away: no hover label over the scene in the picture
    page.wait_for_timeout(800)
    rotated, _ = shot()
    assert rotated != drawn, "the scene did not follow the drag"
    _assert_clean(page, console, errors)
