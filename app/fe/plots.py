"""Pure helpers from FE results (SI) to display units (rpm, Hz, mm, degrees): the run envelope, decimation,
critical speeds and unstable ranges of a Campbell diagram, and the Plotly figure dictionaries of the deflected
shaft and of the mode shapes (tests check that the plotted data is the computed data). The Bokeh views are
patched in place: :mod:`app.fe.live` (Campbell, Bode) and :mod:`app.fe.runup_views` (run-up, analysis, map).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from app.fe.compute import RunUp
from app.plots import gapped
from app.units import m_to_mm, rad_s_to_rpm
from rotorlab.analyses.campbell import CampbellResult, CriticalSpeed
from rotorlab.analyses.modal import ModalResult

FloatArray = npt.NDArray[np.float64]


#: Share of the Campbell y-range above the highest 1X line or tracked frequency in range [-].
HEADROOM = 1.1
PLOT_HEIGHT = 360
SHAFT_HEIGHT = 480
HARMONIC_COLOURS = {1: "#2ca02c", 2: "#9467bd", 3: "#8c564b"}
WHIRL_STYLES = (
    (1, "forward whirl", {"color": "#1f77b4", "line_width": 2.5}),
    (-1, "backward whirl", {"color": "#ff7f0e", "line_width": 2.5, "line_dash": "dashed"}),
    (0, "axial / torsional / mixed", {"color": "#7f7f7f", "line_width": 1.5, "line_dash": "dotted"}),
)


def hz(omega: FloatArray | float) -> Any:
    """Angular frequency [rad/s] -> frequency [Hz] (a plotting unit: cycles per second)."""
    return np.asarray(omega, dtype=float) / (2.0 * math.pi)


def unstable_ranges(cr: CampbellResult) -> list[tuple[float, float]]:
    """Contiguous speed ranges [rad/s] of the grid where a tracked mode is unstable (neighbour midpoints)."""
    flags, speeds = cr.unstable.any(axis=1), np.asarray(cr.speeds, dtype=float)
    ranges: list[tuple[float, float]] = []
    edges = np.diff(np.concatenate([[0], flags.astype(int), [0]]))
    for start, stop in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True):
        lo = speeds[start] if start == 0 else 0.5 * (speeds[start - 1] + speeds[start])
        hi = speeds[stop - 1] if stop == speeds.size else 0.5 * (speeds[stop - 1] + speeds[stop])
        ranges.append((float(lo), float(hi)))
    return ranges


def forward_criticals(cr: CampbellResult, harmonic: int = 1) -> list[CriticalSpeed]:
    """The forward-whirl crossings with the ``harmonic`` line, ascending speed."""
    return [c for c in cr.critical_speeds if c.harmonic == harmonic and c.whirl == 1]


def envelope(run: RunUp) -> tuple[FloatArray, FloatArray]:
    """Run envelope at the output node: per shaft revolution, the mean speed [rad/s] and the largest distance [m]
    of the node from its mean position over that revolution (the orbit radius, the static sag removed)."""
    tr, j = run.result, run.node
    revolution = np.floor(np.asarray(tr.angle) / (2.0 * math.pi)).astype(int)
    edges = np.flatnonzero(np.diff(revolution)) + 1
    starts, stops = np.concatenate([[0], edges]), np.concatenate([edges, [revolution.size]])
    speeds, radii = [], []
    for a, b in zip(starts, stops, strict=True):
        if b - a < 2:
            continue
        x, y = tr.x[a:b, j], tr.y[a:b, j]
        speeds.append(float(np.mean(tr.speed[a:b])))
        radii.append(float(np.max(np.hypot(x - x.mean(), y - y.mean()))))
    return np.asarray(speeds), np.asarray(radii)


def peak_index(run: RunUp) -> int:
    """Time index of the largest output-node displacement from the rest position (the first sample)."""
    tr, j = run.result, run.node
    return int(np.argmax(np.hypot(tr.x[:, j] - tr.x[0, j], tr.y[:, j] - tr.y[0, j])))


def _shaft_trace(run: RunUp, name: str, colour: str) -> dict[str, Any]:
    tr, i = run.result, peak_index(run)
    z = m_to_mm(np.asarray(tr.node_positions, dtype=float))
    return {
        "type": "scatter3d", "mode": "lines+markers", "name": name,
        "x": z, "y": m_to_mm(np.asarray(tr.y[i], dtype=float)), "z": m_to_mm(np.asarray(tr.x[i], dtype=float)),
        "line": {"color": colour, "width": 6}, "marker": {"size": 3, "color": colour},
        "hovertemplate": "z %{x:.0f} mm<br>Y %{y:.4f} mm<br>X %{z:.4f} mm<extra>" + name + "</extra>",
    }  # fmt: skip


def shaft_figure(run: RunUp, healthy: RunUp | None = None) -> dict[str, Any]:
    """Plotly figure (a dict) of the deflected shaft at the time of the peak: X and Y [mm] along z [mm].

    X (vertical, gravity +X) is drawn downwards; ``uirevision`` keeps a camera the user has rotated.
    """
    tr, i = run.result, peak_index(run)
    z = m_to_mm(np.asarray(tr.node_positions, dtype=float))
    axis = {"type": "scatter3d", "mode": "lines", "name": "undeflected axis", "x": z[[0, -1]], "y": np.zeros(2),
            "z": np.zeros(2), "line": {"color": "gray", "width": 2, "dash": "dash"}, "hoverinfo": "skip"}  # fmt: skip
    traces = [axis, _shaft_trace(run, f"this rotor, t = {tr.t[i]:.3f} s, Ω = {rad_s_to_rpm(tr.speed[i]):,.0f} rpm",
                                 "#1f77b4")]  # fmt: skip
    if healthy is not None:
        traces.append(_shaft_trace(healthy, "healthy rotor at its peak", "#7f7f7f"))
    return {
        "data": traces,
        "layout": {
            "uirevision": "fe-shaft",
            "title": {"text": "Deflected shaft at the peak of the run-up"},
            "margin": {"l": 0, "r": 0, "t": 40, "b": 0},
            "height": SHAFT_HEIGHT,
            "legend": {"x": 0.0, "y": 1.0},
            "scene": {
                "aspectmode": "manual", "aspectratio": {"x": 2.0, "y": 0.8, "z": 0.8},
                "camera": {"eye": {"x": 0.9, "y": -2.0, "z": 0.9}},
                "xaxis": {"title": {"text": "z, along the shaft [mm]"}},
                "yaxis": {"title": {"text": "Y, horizontal [mm]"}},
                "zaxis": {"title": {"text": "X, vertical [mm]"}, "autorange": "reversed"},
            },
        },
    }  # fmt: skip


#: Phases of one period drawn in the mode-shape view [-], and points per node orbit [-].
MODE_PHASES = 8
MODE_ORBIT_POINTS = 49


def mode_label(modal: ModalResult, index: int) -> str:
    """``mode 2: 26.4 Hz, forward, ζ = 0.011`` for mode ``index`` (0-based) of ``modal``."""
    return (f"mode {index + 1}: {float(hz(modal.natural_frequencies[index])):.2f} Hz, {modal.whirl_names[index]}, "
            f"ζ = {modal.damping_ratios[index]:.3g}")  # fmt: skip


def mode_figure(modal: ModalResult, index: int) -> dict[str, Any]:
    """Plotly figure (dict) of mode ``index`` (0-based): Re(φ e^{iθ}) along the shaft at MODE_PHASES phases θ
    and every node's whirl orbit, lateral displacements normalised to a largest amplitude of 1 [-]."""
    shape = np.asarray(modal.mode_shapes[index])
    ux, uy = shape[0::6], shape[1::6]
    scale = max(float(np.max(np.abs(ux))), float(np.max(np.abs(uy))), 1e-300)
    ux, uy = ux / scale, uy / scale
    z = m_to_mm(np.asarray(modal.node_positions, dtype=float))
    # the shape at ωt = 0 (drawn thick), then the other phases as one trace, each line ended by a gap (NaN), as
    # the node orbits below: a WebGL scene draws each trace as an object of its own (9 traces before, 3 now)
    turns = np.exp(2j * math.pi * np.arange(1, MODE_PHASES) / MODE_PHASES)[:, None]
    later = {"x": gapped(np.broadcast_to(z, (MODE_PHASES - 1, z.size))), "y": gapped(np.real(uy * turns)),
             "z": gapped(np.real(ux * turns))}  # fmt: skip
    phase = {"type": "scatter3d", "mode": "lines+markers", "legendgroup": "phases", "marker": {"size": 2},
             "hoverinfo": "skip"}  # fmt: skip
    traces: list[dict[str, Any]] = [
        {**phase, "name": "ωt = 0°", "x": z, "y": np.ascontiguousarray(uy.real), "z": np.ascontiguousarray(ux.real),
         "line": {"color": "#d62728", "width": 5}},
        {**phase, "name": f"ωt = {360 // MODE_PHASES}° … {360 * (MODE_PHASES - 1) // MODE_PHASES}°",
         "showlegend": False, **later, "connectgaps": False, "line": {"color": "#1f77b4", "width": 2}},
    ]  # fmt: skip
    theta = np.exp(2j * math.pi * np.linspace(0.0, 1.0, MODE_ORBIT_POINTS))[None, :]  # one orbit per node (row)
    traces.append({"type": "scatter3d", "mode": "lines", "name": "node orbits",
                   "x": gapped(np.broadcast_to(z[:, None], (z.size, theta.size))),
                   "y": gapped(np.real(uy[:, None] * theta)), "z": gapped(np.real(ux[:, None] * theta)),
                   "line": {"color": "#7f7f7f", "width": 2}, "hoverinfo": "skip"})  # fmt: skip
    return {
        "data": traces,
        "layout": {
            "uirevision": "fe-mode", "height": SHAFT_HEIGHT, "margin": {"l": 0, "r": 0, "t": 40, "b": 0},
            "title": {"text": f"{mode_label(modal, index)} at {rad_s_to_rpm(modal.speed):,.0f} rpm"},
            "legend": {"x": 0.0, "y": 1.0},
            "scene": {
                "aspectmode": "manual", "aspectratio": {"x": 2.0, "y": 0.8, "z": 0.8},
                "camera": {"eye": {"x": 0.9, "y": -2.0, "z": 0.9}},
                "xaxis": {"title": {"text": "z, along the shaft [mm]"}},
                "yaxis": {"title": {"text": "Y, horizontal [-]"}, "range": [-1.1, 1.1]},
                "zaxis": {"title": {"text": "X, vertical [-]"}, "range": [1.1, -1.1]},
            },
        },
    }  # fmt: skip
