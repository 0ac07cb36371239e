"""Damped time response at the operating speed: x-y orbit and rotatable x-y-z trajectory (paper 000, Fig. 7)."""

from __future__ import annotations

from typing import Any

import holoviews as hv
import numpy as np
import panel as pn
import panel_material_ui as pmui

from app import compute, plots
from app.forms import DeLavalForm, RunForm, RunSettings
from app.units import m_to_mm, rad_s_to_rpm
from rotorlab.analyses.delaval import DeLavalTimeResult
from rotorlab.models.delaval import DeLavalRotor

ORBIT_EXPLANATION = """
**What it shows.** The path of the disc centre in the stationary X-Y plane at the operating speed, starting
at rest. Equations 4.1-4.4 are linear with constant coefficients in the rotating frame, so they are
propagated exactly with the matrix exponential (the paper used Runge-Kutta). X is vertical, with the weight
pointing down. The faint path is the start-up transient, which the damping removes; the bold loop is the
last two revolutions, the steady orbit. **What the crack changes.** Under its weight alone an uncracked shaft
just sags to a point (the unbalance adds a circle at 1X); the crack's rotating stiffness turns the sag into
an orbit at twice the spin frequency (an inner loop), largest near the sub-critical speed (about 720 rpm for
a/D = 0.5). It recomputes when a slider is released.
"""

TRAJECTORY_EXPLANATION = """
**What it shows.** The same motion in X-Y-Z space, Z along the shaft axis (Figure 7b); drag to rotate, the
view is kept while the parameters change, and the colour gives the time. **What the crack changes.** An
uncracked shaft does not move axially; the open crack couples bending with extension (the stiffness term
k₁₅), so the lateral orbit drags an axial oscillation with it, which is the crack's most specific signature.
"""


def time_readout(tr: DeLavalTimeResult) -> str:
    """One Markdown line: the speed, the peak axial and lateral motion, and a warning if the rotor is unstable."""
    lateral = m_to_mm(float(np.max(np.hypot(tr.x, tr.y))))
    axial = m_to_mm(float(np.max(np.abs(tr.z))))
    line = (
        f"**At {rad_s_to_rpm(tr.speed):,.0f} rpm:** largest lateral displacement {lateral:.3g} mm, "
        f"largest axial displacement {axial:.3g} mm."
    )
    if tr.unstable:
        line += " **Unstable at this speed:** the free vibration grows without bound."
    return line


class TimeResponseView(pn.viewable.Viewer):
    """Orbit and 3D trajectory; a time integration, so bind it to the *settled* forms (slider release)."""

    def __init__(self, *, rotor: DeLavalForm, run: RunForm, **params: Any) -> None:
        super().__init__(**params)
        #: Rotor form (settled, updated on release).
        self.rotor = rotor
        #: Run form (settled, updated on release).
        self.run = run

    @staticmethod
    def _orbit(rotor: DeLavalRotor, run: RunSettings) -> hv.Overlay:
        return plots.orbit_plot(compute.time_response(rotor, run))

    @staticmethod
    def _trajectory(rotor: DeLavalRotor, run: RunSettings) -> dict[str, Any]:
        return plots.trajectory_figure(compute.time_response(rotor, run))

    @staticmethod
    def _readout(rotor: DeLavalRotor, run: RunSettings) -> str:
        return time_readout(compute.time_response(rotor, run))

    def readout(self) -> str:
        """The summary line for the forms' current values."""
        return self._readout(self.rotor.to_params(), self.run.current_settings())

    def orbit(self) -> hv.Overlay:
        """The orbit for the forms' current values."""
        return self._orbit(self.rotor.to_params(), self.run.current_settings())

    def trajectory(self) -> dict[str, Any]:
        """The Plotly trajectory figure for the forms' current values."""
        return self._trajectory(self.rotor.to_params(), self.run.current_settings())

    def __panel__(self) -> pn.viewable.Viewable:
        refs = (self.rotor.param.rotor, self.run.param.settings)
        orbit = pn.pane.HoloViews(hv.DynamicMap(pn.bind(self._orbit, *refs)), sizing_mode="stretch_width")
        trajectory = pn.pane.Plotly(pn.bind(self._trajectory, *refs), sizing_mode="stretch_width", name="trajectory")
        row = pmui.Row(
            pmui.Column(orbit, pn.pane.Markdown(ORBIT_EXPLANATION), sizing_mode="stretch_width"),
            pmui.Column(trajectory, pn.pane.Markdown(TRAJECTORY_EXPLANATION), sizing_mode="stretch_width"),
            sizing_mode="stretch_width",
        )
        readout = pn.pane.Markdown(pn.bind(self._readout, *refs), sizing_mode="stretch_width")
        return pmui.Column(readout, row, sizing_mode="stretch_width")
