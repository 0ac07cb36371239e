"""Where the browser shows a layout: :class:`InView` reports whether its parent layout is on the screen.

A module of its own, with Panel only: the load test's client (``benchmarks/bench_load.py``) imports it to know
the component's Bokeh data model, without the app's numerics.
"""

from __future__ import annotations

import param
from panel.custom import JSComponent


class InView(JSComponent):
    """Reports whether the layout it is a child of is on the screen (``in_view``), as the browser sees it.

    Put in a Bokeh layout (a ``pn.Column``), it draws nothing; in the browser an ``IntersectionObserver`` watches
    that layout's element against the viewport and sets ``in_view`` when the layout comes into view or leaves it
    (and once when it is first drawn). A collapsed card's body has no area, so it is not in view.
    """

    in_view = param.Boolean(default=True, doc="Whether any part of the parent layout is inside the viewport.")

    _esm = """
export function render({ model, el }) {
  el.style.display = "none";
  let observer = null, removed = false;
  const watch = () => {
    if (removed) return;
    // el is in this component's shadow root, whose host is in the parent layout's: that layout's element
    let host = el, levels = 0;
    for (; levels < 2 && host.getRootNode().host; levels++) host = host.getRootNode().host;
    if (levels < 2 || !host.isConnected) {  // not in the page yet: look again at the next frame
      requestAnimationFrame(watch);
      return;
    }
    observer = new IntersectionObserver((entries) => {
      const entry = entries[entries.length - 1];
      if (!entry.target.isConnected) return;  // a layout drawn anew: its new probe reports
      if (model.in_view !== entry.isIntersecting) model.in_view = entry.isIntersecting;
    });
    observer.observe(host);
  };
  watch();
  model.on("remove", () => { removed = true; if (observer) observer.disconnect(); });
}
"""
