"""Forced response to unbalance and to the disc weight (paper 000, Figures 5 and 6)."""

from __future__ import annotations

from typing import Any

import holoviews as hv
import panel as pn
import panel_material_ui as pmui

from app import compute, plots
from app.forms import DeLavalForm, RunForm, RunSettings
from rotorlab.models.delaval import DeLavalRotor

EXPLANATION = """
**What it shows.** Steady-state amplitudes of the disc in the rotating frame (ξ normal to the crack edge,
η along it, u axial) against the spin speed, for the unbalance (equations 3.7-3.8, Figure 5) and for the
disc weight (equations 3.9-3.12, Figure 6). The unbalance is a constant load in the rotating frame and peaks
at the two bending critical speeds; the weight rotates at −Ω in that frame and peaks at the sub-critical
speed near half the first critical speed (equation 3.13; a 2X vibration in the stationary frame) and again at
the longitudinal eigenvalue. **What the crack changes.** Without a crack the axial amplitude u is exactly
zero and the weight gives no resonance: the sub-critical peak, the split of the critical speeds and any axial
motion are signatures of the crack, growing with its depth.
"""


class ForcedResponseView(pn.viewable.Viewer):
    """Forced-response curves (xi, eta, u) over the sweep; cheap, so it follows every slider step."""

    def __init__(self, *, rotor: DeLavalForm, run: RunForm, **params: Any) -> None:
        super().__init__(**params)
        #: Rotor form (live).
        self.rotor = rotor
        #: Run form (live).
        self.run = run

    @staticmethod
    def _plot(rotor: DeLavalRotor, run: RunSettings, component: int) -> hv.Overlay:
        return plots.forced_response_plot(compute.forced(rotor, run), component, legend=component == 0)

    def plot(self, component: int) -> hv.Overlay:
        """Amplitude curves of one coordinate (0 = xi, 1 = eta, 2 = u) for the forms' current values."""
        return self._plot(self.rotor.to_params(), self.run.current_settings(), component)

    def __panel__(self) -> pn.viewable.Viewable:
        refs = (self.rotor.param.rotor, self.run.param.settings)
        maps = [hv.DynamicMap(pn.bind(self._plot, *refs, i)) for i in range(len(plots.FORCED_COMPONENTS))]
        layout = hv.Layout(maps).cols(len(maps)).opts(shared_axes=True)
        return pmui.Column(
            pn.pane.HoloViews(layout, sizing_mode="stretch_width", name="forced"),
            pn.pane.Markdown(EXPLANATION, sizing_mode="stretch_width"),
            sizing_mode="stretch_width",
        )
