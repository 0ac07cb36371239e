"""BokehJS rewrites a stylesheet only when its text changes (:class:`StyleSheetGuard`).

A module of its own, with Panel only, like ``app.viewport`` and ``app.plotly_loader``.
"""

from __future__ import annotations

from panel.custom import JSComponent


class StyleSheetGuard(JSComponent):
    """Makes BokehJS leave a ``<style>`` element alone when it is given the text it already holds (draws nothing).

    At every paint of a plot, BokehJS 3.9 positions each of its renderers (glyphs, axes, legend, colour bar)
    by replacing the text of a stylesheet in the renderer's shadow root (``update_position`` ->
    ``InlineStyleSheet.replace``), mostly with the same text as at the paint before. The browser takes each
    replacement as a new stylesheet, so the paint's next read of a computed style (BokehJS reads one for each
    visual property and for the base font size) recalculates the style of the page first. The de Laval page
    with every card open then spent a frame of 54-67 ms painting the four plots that a damping step changes,
    4-8 ms of each plot's 11-21 ms in forced style recalculations (the long-animation-frame entries of the
    browser, 2026-12-24).

    The first guard of the page wraps the ``_update`` of BokehJS's ``core/dom`` ``InlineStyleSheet``, which
    ``replace``, ``prepend``, ``append`` and ``clear`` all go through, so that a text equal to the element's
    is not written. A stylesheet then changes exactly when its text does, as before; only the no-op writes go.
    Paired presses in one page (the guard switched on and off between them, 10 each):
    the modal views' drawing after their data arrived 67 -> 51 ms, the press to the plots painted 132 -> 109 ms.
    """

    _esm = """
export function render({ el }) {
  el.style.display = "none";
  const sheet = window.Bokeh.require("core/dom").InlineStyleSheet.prototype;
  if (sheet.__rotorlabGuarded) return;
  const write = sheet._update;
  sheet._update = function (css) {
    if (this.el.textContent !== css) write.call(this, css);
  };
  sheet.__rotorlabGuarded = true;
}
"""
