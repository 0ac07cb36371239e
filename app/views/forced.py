"""Forced response to unbalance and to the disc weight (paper 000, Figures 5 and 6), live."""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

import panel as pn
import panel_material_ui as pmui

from app import compute, plots
from app.forms import DeLavalForm, RunForm, RunSettings
from app.updates import Deferrable, batched, coalesced, deferred_while_hidden, made, offloaded
from app.views.status import StatusArea
from rotorlab.analyses.delaval import DeLavalForcedResult
from rotorlab.models.delaval import DeLavalRotor

EXPLANATION = r"""
**What to look for.** Steady amplitudes of the disc in the rotating frame (ξ normal to the crack edge, η along
it, u axial) against the spin speed, solving (−Ω²M + iΩ(C + ΩG) + K) q = F for the unbalance
F = mεΩ² (eqs. 3.7-3.8, Figure 5) and for the disc weight, which rotates at −Ω in that frame (eqs. 3.9-3.12,
Figure 6). The unbalance peaks at the two bending critical speeds; the weight peaks at the sub-critical speed
Ω_s = ω_ξω_η/[2(ω_ξ² + ω_η²)]^½ ≈ half the first critical (eq. 3.13, a 2X vibration) and again at the
longitudinal eigenvalue. **What the crack changes.** Without a crack u is exactly zero and the weight gives no
resonance (dashed grey: the healthy rotor): the sub-critical peak, the split of the critical speeds and any
axial motion are signatures of the crack. Log scale; undamped resonances are unbounded and drawn as gaps.
"""


#: The forced response of a rotor and of its healthy reference (None when not compared).
ForcedPair = tuple[DeLavalForcedResult, DeLavalForcedResult | None]


def forced_pair(rotor: DeLavalRotor, run: RunSettings) -> ForcedPair:
    """The forced response of ``rotor`` and, when ``run.compare`` and cracked, of the healthy rotor (cached)."""
    healthy = compute.forced(compute.healthy(rotor), run) if run.compare and rotor.crack_depth > 0.0 else None
    return compute.forced(rotor, run), healthy


class ForcedResponseView(pn.viewable.Viewer, Deferrable):
    """Forced-response curves (xi, eta, u) over the sweep; cheap, so it follows every slider step."""

    def __init__(self, *, rotor: DeLavalForm, run: RunForm, status: StatusArea | None = None, **params: Any) -> None:
        super().__init__(**params)
        self.rotor, self.run = rotor, run
        self.status = status or StatusArea()
        self._latest = self.results()  # what the figures are made from when first needed (app.updates.made)
        rotor.param.watch(self.update, "rotor")
        run.param.watch(self.update, "settings")

    @functools.cached_property
    def _plots(self) -> tuple[list[dict[str, Any]], list[Any]]:
        fr, healthy = self._latest
        sources = [plots.sources(plots.forced_data(fr, i, healthy)) for i in range(3)]
        figures = [plots.forced_figure(src, i, legend=i == 0) for i, src in enumerate(sources)]
        for fig in figures[1:]:
            fig.x_range = figures[0].x_range  # one speed axis: zoom one, all follow
        return sources, figures

    @property
    def sources(self) -> list[dict[str, Any]]:
        """The data sources of the three plots (xi, eta, u)."""
        return self._plots[0]

    @property
    def figures(self) -> list[Any]:
        """The three plots (xi, eta, u), sharing their speed axis."""
        return self._plots[1]

    def results(self) -> ForcedPair:
        """The forced-response results for the forms' current values (cracked, healthy or None)."""
        return self._prepare()()

    def data(self, component: int) -> plots.Data:
        """The plotted columns of one coordinate (0 = xi, 1 = eta, 2 = u) for the current values."""
        fr, healthy = self.results()
        return plots.forced_data(fr, component, healthy)

    def _prepare(self) -> Callable[[], ForcedPair]:
        """The forced responses of the forms' current values, to compute off the event loop."""
        return functools.partial(forced_pair, self.rotor.to_params(), self.run.current_settings())

    def _show(self, outcome: ForcedPair | Exception) -> None:
        """Patch the three plots (a message instead if the computation failed)."""
        if isinstance(outcome, Exception):
            self.status.report("Forced response", f"not computed: {outcome}")
            return
        fr, healthy = self._latest = outcome
        self.status.clear("Forced response")
        if made(self, "_plots"):
            for i, src in enumerate(self.sources):
                plots.update(src, plots.forced_data(fr, i, healthy))

    #: Recompute and patch (here, at once; in a session, :func:`app.updates.coalesced` computes it off the loop).
    _refresh = offloaded(_prepare, _show)
    update = deferred_while_hidden(coalesced(batched(_refresh)))

    def __panel__(self) -> pn.viewable.Viewable:
        row = pmui.Row(*[pn.pane.Bokeh(f, sizing_mode="stretch_width") for f in self.figures],
                       sizing_mode="stretch_width", name="forced")  # fmt: skip
        return pmui.Column(row, pn.pane.Markdown(EXPLANATION, sizing_mode="stretch_width"), sizing_mode="stretch_width")
