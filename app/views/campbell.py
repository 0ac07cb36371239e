"""The Campbell-type eigenvalue diagram (paper 000, Figure 4), updated live as the crack deepens."""

from __future__ import annotations

from typing import Any

import holoviews as hv
import panel as pn
import panel_material_ui as pmui

from app import compute, plots
from app.forms import DeLavalForm, RunForm, RunSettings
from app.units import rad_s_to_rpm
from rotorlab.analyses.delaval import DeLavalEigenResult
from rotorlab.models.delaval import DeLavalRotor

EXPLANATION = """
**What it shows.** The natural frequencies λ of the rotor seen from the stationary frame (λ = Im λ₀ + Ω,
with λ₀ the eigenvalues of equations 3.2 in the rotating frame) against the spin speed Ω, in the form of
Tondl and Dimentberg used in Figure 4 of Papadopoulos & Dimarogonas (1987). Where a branch crosses λ = Ω the
rotor runs at a critical speed of forward whirl; λ = −Ω marks backward whirl. Shaded: speeds at which an
eigenvalue has a positive real part, i.e. the free vibration grows. **What the crack changes.** An open crack
makes the shaft weaker normal to the crack edge (ξ) than along it (η), like a shaft with unequal moments of
inertia: the single critical speed of the healthy shaft splits into two, and between them the rotor is
unstable (instability of the second kind). The crack also couples bending with extension, so the
longitudinal eigenvalue (near 43 600 rpm) gets a narrow unstable band of its own (first kind). Damping
narrows or removes the bands.
"""


def campbell_readout(eig: DeLavalEigenResult) -> str:
    """One Markdown line listing the critical speeds and unstable bands of an eigenvalue result, in rpm."""
    critical = ", ".join(f"{rad_s_to_rpm(float(c)):,.0f} rpm" for c in eig.critical_speeds)
    bands = ", ".join(f"{rad_s_to_rpm(float(lo)):,.0f}–{rad_s_to_rpm(float(hi)):,.0f} rpm" for lo, hi in eig.bands)
    return (
        f"**Forward critical speeds:** {critical or 'none in range'} · "
        f"**unstable:** {bands or 'nowhere in range'} · "
        f"**longitudinal eigenvalue at rest:** {rad_s_to_rpm(eig.longitudinal_frequency):,.0f} rpm"
    )


class CampbellView(pn.viewable.Viewer):
    """Eigenvalues vs speed for the rotor and sweep of two forms; cheap, so it follows every slider step."""

    def __init__(self, *, rotor: DeLavalForm, run: RunForm, **params: Any) -> None:
        super().__init__(**params)
        #: Rotor form (live).
        self.rotor = rotor
        #: Run form (live).
        self.run = run

    @staticmethod
    def _plot(rotor: DeLavalRotor, run: RunSettings) -> hv.Overlay:
        return plots.campbell_plot(compute.eigen(rotor, run))

    @staticmethod
    def _readout(rotor: DeLavalRotor, run: RunSettings) -> str:
        return campbell_readout(compute.eigen(rotor, run))

    def plot(self) -> hv.Overlay:
        """The diagram for the forms' current values."""
        return self._plot(self.rotor.to_params(), self.run.current_settings())

    def readout(self) -> str:
        """The critical-speed and band summary for the forms' current values."""
        return self._readout(self.rotor.to_params(), self.run.current_settings())

    def __panel__(self) -> pn.viewable.Viewable:
        refs = (self.rotor.param.rotor, self.run.param.settings)
        dmap = hv.DynamicMap(pn.bind(self._plot, *refs))
        return pmui.Column(
            pn.pane.HoloViews(dmap, sizing_mode="stretch_width", name="campbell"),
            pn.pane.Markdown(pn.bind(self._readout, *refs), sizing_mode="stretch_width"),
            pn.pane.Markdown(EXPLANATION, sizing_mode="stretch_width"),
            sizing_mode="stretch_width",
        )
