"""plotly.js fetched once the first page is drawn, not before it (:class:`PlotlyLoader`).

The 3-D views (the de Laval trajectory, the FE mode shape, deflected shaft and waterfall, the Cardan trajectory)
are Plotly figures, and every one of them is in a card that is closed at the start (``app.common.sections``).
With ``pn.extension("plotly")`` the page's head loads plotly.js (4.8 MB) before anything is drawn: on this
2-core machine its evaluation was one task of 1.1-1.2 s before the page's first layout. Fetched after the page
is drawn, the first pages were fully rendered in 4.1-6.6 s against 4.7-8.2 s before, two alternating runs of
``benchmarks/bench_app_latency.py --as-loaded`` each (2026-12-18; per model in the README).

So no page declares the extension. One :class:`PlotlyLoader` per page (``sections`` puts it in) fetches the
file Panel bundles for its Plotly model once the browser has drawn the page (its ``load`` event, then an idle
moment), and Panel's Plotly view waits for it: a Plotly view drawn before the file has arrived (a card opened
at once) shows its figure when it arrives. A module of its own, with Panel only, like ``app.viewport``.
"""

from __future__ import annotations

import param
from panel.custom import JSComponent
from panel.models.plotly import PlotlyPlot

#: The plotly.js that Panel serves for its Plotly model (relative to the page, as in the page's head).
PLOTLY_JS = PlotlyPlot.__javascript__[0]
#: Longest wait for an idle moment after the page's load event before the file is fetched anyway [ms].
IDLE_TIMEOUT_MS = 2000


class PlotlyLoader(JSComponent):
    """Fetches plotly.js after the page is drawn and makes Panel's Plotly views wait for it (draws nothing).

    In the browser, the first loader of the page (a page built later in the session finds it done):

    * wraps the ``render`` of Panel's ``PlotlyPlot`` view: without ``window.Plotly`` the view draws only its
      (empty) box and is drawn again, figure and all, when the file has been evaluated. The view's other
      methods already do nothing without Plotly (``plot``) or before their first drawing (``resize_layout``);
    * adds the file's ``<script>`` after the page's ``load`` event, at the next idle moment (at most
      :data:`IDLE_TIMEOUT_MS` later), or at once when a Plotly view is drawn before then. A failed fetch is
      logged to the console, as Panel logs a missing resource, and the 3-D views stay empty; the rest of the
      page is unaffected.

    The cost moves, it does not vanish: the evaluation (1-2 s on this machine) now comes after the page is
    drawn, at an idle moment, or when the first 3-D card is opened if that is sooner. The benchmark opens every
    card right after the first page: on the de Laval page that took 5.6-7.4 s against 2.1-3.6 s with
    plotly.js in the head (three runs against two, 2026-12-18).
    """

    src = param.String(default=PLOTLY_JS, constant=True, doc="URL of plotly.js, relative to the page.")

    _esm = f"""
export function render({{ model, el }}) {{
  el.style.display = "none";
  if (window.Plotly || window.__rotorlabPlotly) return;
  let ready;
  window.__rotorlabPlotly = new Promise((resolve) => {{ ready = resolve; }});
  const View = window.Bokeh.Models.get("panel.models.plotly.PlotlyPlot").prototype.default_view;
  const draw = View.prototype.render;
  let started = false;
  const fetch = () => {{
    if (started) return;
    started = true;
    const script = document.createElement("script");
    script.src = model.src;
    script.onload = () => ready();
    script.onerror = () => console.error(`plotly.js could not be loaded from ${{model.src}}: the 3-D views stay empty`);
    document.head.appendChild(script);
  }};
  View.prototype.render = function () {{
    if (window.Plotly) return draw.call(this);
    Object.getPrototypeOf(View.prototype).render.call(this);  // the box only: the figure once Plotly is here
    fetch();  // a 3-D view is shown: at once, not at the next idle moment
    window.__rotorlabPlotly.then(() => {{ if (!this.__rotorlabRemoved) this.rerender(); }});
  }};
  const remove = View.prototype.remove;
  View.prototype.remove = function () {{ this.__rotorlabRemoved = true; return remove.call(this); }};
  const soon = () => window.requestIdleCallback ? requestIdleCallback(fetch, {{ timeout: {IDLE_TIMEOUT_MS} }})
                                                : setTimeout(fetch, 0);
  if (document.readyState === "complete") soon(); else window.addEventListener("load", soon, {{ once: true }});
}}
"""
