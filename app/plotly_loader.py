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
#: How long the 3-D scenes keep their frame loops running after the pointer's last event over a 3-D view (or
#: of a drag from one) [ms]; then they are parked until the next one (see :class:`PlotlyLoader`).
SCENE_AWAKE_MS = 1500
#: The same after a call to Plotly (a new figure or layout, a resize) or a window resize [ms]: the loops draw
#: what changed at their next frame; a few frames' margin.
SCENE_DRAW_MS = 500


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

    * parks the frame loops of the 3-D scenes while nothing can change them. Each Plotly 3-D scene (gl-plot3d)
      asks for a new animation frame at every frame for as long as it exists, on the screen or not, to apply
      camera moves and draw what changed. With the FE page's three scenes open that kept the browser busy
      when nothing happened: 290 ms of CPU every 1.7 s (17 % of a core of this 2-core machine, shared with
      the server), 27 ms with the loops stopped. The loader recognises a scene's loop among the
      ``requestAnimationFrame`` callbacks (by its source: it checks the scene's ``_stopped`` and
      ``contextLost`` flags and asks for the next frame; a Plotly that no longer matches is simply not
      parked) and holds it back from :data:`SCENE_AWAKE_MS` after the pointer's last event over a 3-D view
      (or of a drag started on one), or :data:`SCENE_DRAW_MS` after the last call to Plotly (a new figure, a
      resize) or window resize, to the next such event. The next frame then runs the loop again, as
      before. Plotly draws a new figure, and the end of a drag, without the loop (the browser test
      ``tests/ui/test_ui_models.py::test_the_3d_scenes_rest_while_idle_and_still_redraw_and_rotate``); the
      loop applies the camera's moves frame by frame during a drag, so it runs while the pointer is on a
      scene. A slider step elsewhere on the page wakes the loops only through the new figures it sends.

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
  parkSceneLoops();
}}

function parkSceneLoops() {{
  const loops = new WeakMap();  // callback -> whether it is a 3-D scene's frame loop
  const isSceneLoop = (fn) => {{
    let known = loops.get(fn);
    if (known === undefined) {{
      const source = Function.prototype.toString.call(fn);
      known = source.length < 400 && source.includes("_stopped") && source.includes("contextLost")
        && source.includes("requestAnimationFrame");
      loops.set(fn, known);
    }}
    return known;
  }};
  const frame = window.requestAnimationFrame.bind(window);
  const parked = new Set();
  let awakeUntil = 0;
  window.requestAnimationFrame = function (callback) {{
    if (typeof callback === "function" && performance.now() > awakeUntil && isSceneLoop(callback)) {{
      parked.add(callback);  // resumed by wake()
      return 0;
    }}
    return frame(callback);
  }};
  const wake = (ms = {SCENE_AWAKE_MS}) => {{
    awakeUntil = Math.max(awakeUntil, performance.now() + ms);
    for (const callback of parked) frame(callback);
    parked.clear();
  }};
  // the pointer over a 3-D view (hover, rotation, zoom), or dragging from one, wherever it has gone since
  let dragging = false;
  const onScene = (event) => event.composedPath().some((el) => el.classList && el.classList.contains("js-plotly-plot"));
  const pointer = (event) => {{
    if (event.type === "pointerdown") dragging = onScene(event);
    if (dragging || onScene(event)) wake();
  }};
  for (const type of ["pointerdown", "pointermove", "wheel", "touchstart"]) {{
    document.addEventListener(type, pointer, {{ capture: true, passive: true }});
  }}
  const release = () => {{ if (dragging) {{ dragging = false; wake(); }} }};
  document.addEventListener("pointerup", release, {{ capture: true }});
  window.addEventListener("resize", () => wake());
  window.__rotorlabPlotly.then(() => {{  // a new figure, a restyle or a resize from Panel's view
    const Plotly = window.Plotly;
    for (const name of ["newPlot", "react", "relayout", "restyle", "update", "addFrames", "animate"]) {{
      const call = Plotly[name];
      if (typeof call !== "function") continue;
      Plotly[name] = function (...args) {{
        wake({SCENE_DRAW_MS});
        const result = call.apply(this, args);
        const after = () => wake({SCENE_DRAW_MS});
        Promise.resolve(result).then(after, after);
        return result;
      }};
    }}
    const resize = Plotly.Plots && Plotly.Plots.resize;
    if (typeof resize === "function") {{
      Plotly.Plots.resize = function (...args) {{ wake({SCENE_DRAW_MS}); return resize.apply(this, args); }};
    }}
    window.__rotorlabScenes = {{ parked: () => parked.size, wake }};
  }});
}}
"""
