"""Pure functions from FE results (SI) to plots (display units: rpm, Hz, mm, degrees).

Each function takes results of :mod:`app.fe.compute` and returns a HoloViews element (Bokeh backend) or a
Plotly figure dictionary, so tests can check that the plotted data is the computed data (the live Campbell and
Bode views are patched Bokeh figures: :mod:`app.fe.live`). Dimension names start with ``fe_`` so that Panel
links no axis with the de Laval page's plots.
"""

from __future__ import annotations

import math
from typing import Any

import holoviews as hv
import numpy as np
import numpy.typing as npt

from app.fe.compute import RunUp
from app.plots import thousands
from app.units import m_to_mm, rad_s_to_rpm
from rotorlab.analyses.campbell import CampbellResult, CriticalSpeed
from rotorlab.analyses.modal import ModalResult
from rotorlab.analyses.stability import StabilityMapResult

FloatArray = npt.NDArray[np.float64]

if "bokeh" not in hv.Store.renderers:  # options below are validated against the Bokeh backend
    hv.extension("bokeh", logo=False)

RUNUP_SPEED = hv.Dimension("fe_runup_speed", label="spin speed Ω [rpm]")
RUNUP_AMPLITUDE = hv.Dimension("fe_runup_amplitude", label="orbit radius at the output node [mm]")
TIME = hv.Dimension("fe_time", label="time t [s]")
DISPLACEMENT = hv.Dimension("fe_displacement", label="displacement at the output node [mm]")
DRIVE_TIME = hv.Dimension("fe_drive_time", label="time t [s]")
DRIVE_SPEED = hv.Dimension("fe_drive_speed", label="spin speed Ω [rpm]")
#: Most points drawn for one time trace [-]: keeps the page update small (16 bytes a point per column).
MAX_TRACE_POINTS = 4000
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


def _joined(x: FloatArray, columns: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Concatenate the curves ``(x, columns[:, j])`` into one line broken by NaN between them."""
    n, m = columns.shape
    xs, ys = np.full((m, n + 1), np.nan), np.full((m, n + 1), np.nan)
    xs[:, :n], ys[:, :n] = x, columns.T
    return xs.ravel(), ys.ravel()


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


def envelope_plot(run: RunUp, healthy: RunUp | None = None) -> hv.Overlay:
    """Run envelope (orbit radius per revolution [mm]) at the output node vs spin speed [rpm]; healthy overlaid."""
    curves = []
    for label, item, style in (
        ("healthy rotor", healthy, {"color": "black", "alpha": 0.45, "line_width": 1.5, "line_dash": "dashed"}),
        ("this rotor", run, {"color": "#1f77b4", "line_width": 2.5}),
    ):
        if item is None:
            continue
        speed, radius = envelope(item)
        curves.append(hv.Curve((rad_s_to_rpm(speed), m_to_mm(radius)), RUNUP_SPEED, RUNUP_AMPLITUDE, label=label)
                      .opts(**style))  # fmt: skip
    return hv.Overlay(curves).opts(
        hv.opts.Curve(framewise=True),
        hv.opts.Overlay(xformatter=thousands(), responsive=True, height=PLOT_HEIGHT - 40, framewise=True,
                        show_grid=True, legend_position="top_left", title="Run envelope at the output node"),
    )  # fmt: skip


def _decimated(*series: FloatArray) -> list[FloatArray]:
    step = max(1, int(np.ceil(len(series[0]) / MAX_TRACE_POINTS)))
    return [np.asarray(s, dtype=float)[::step] for s in series]


def waveform_plot(run: RunUp) -> hv.Overlay:
    """Time waveform of the X and Y displacements [mm] of the output node over the run."""
    tr, j = run.result, run.node
    t, x, y = _decimated(tr.t, m_to_mm(tr.x[:, j]), m_to_mm(tr.y[:, j]))
    return hv.Overlay([
        hv.Curve((t, x), TIME, DISPLACEMENT, label="X (vertical)").opts(color="#1f77b4"),
        hv.Curve((t, y), TIME, DISPLACEMENT, label="Y (horizontal)").opts(color="#ff7f0e", alpha=0.8),
    ]).opts(
        hv.opts.Curve(line_width=1, framewise=True),
        hv.opts.Overlay(responsive=True, height=PLOT_HEIGHT - 60, framewise=True, show_grid=True,
                        legend_position="top_left", title="Time waveform at the output node"),
    )  # fmt: skip


def speed_plot(run: RunUp, healthy: RunUp | None = None, critical: float | None = None) -> hv.Overlay:
    """Spin speed [rpm] vs time [s] of the run (the drive's output with a motor), the first forward 1X
    critical speed ``critical`` [rad/s] as a horizontal line."""
    items: list[hv.Element] = []
    for label, item, style in (
        ("healthy rotor", healthy, {"color": "black", "alpha": 0.45, "line_width": 1.5, "line_dash": "dashed"}),
        ("this rotor", run, {"color": "#1f77b4", "line_width": 2.5}),
    ):
        if item is not None:
            t, speed = _decimated(item.result.t, rad_s_to_rpm(np.asarray(item.result.speed, dtype=float)))
            items.append(hv.Curve((t, speed), DRIVE_TIME, DRIVE_SPEED, label=label).opts(**style))
    if critical is not None:
        items.append(hv.HLine(rad_s_to_rpm(critical), label="first 1X critical").opts(color="#d62728",
                                                                                      line_dash="dotted"))  # fmt: skip
    return hv.Overlay(items).opts(
        hv.opts.Curve(framewise=True),
        hv.opts.Overlay(responsive=True, height=PLOT_HEIGHT - 100, framewise=True, show_grid=True,
                        yformatter=thousands(), legend_position="bottom_right", title="Spin speed of the run (drive)"),
    )  # fmt: skip


def peak_index(run: RunUp) -> int:
    """Time index of the largest output-node displacement from the rest position (the first sample)."""
    tr, j = run.result, run.node
    return int(np.argmax(np.hypot(tr.x[:, j] - tr.x[0, j], tr.y[:, j] - tr.y[0, j])))


def _shaft_trace(run: RunUp, name: str, colour: str) -> dict[str, Any]:
    tr, i = run.result, peak_index(run)
    z = m_to_mm(np.asarray(tr.node_positions, dtype=float))
    return {
        "type": "scatter3d", "mode": "lines+markers", "name": name,
        "x": z.tolist(), "y": m_to_mm(tr.y[i]).tolist(), "z": m_to_mm(tr.x[i]).tolist(),
        "line": {"color": colour, "width": 6}, "marker": {"size": 3, "color": colour},
        "hovertemplate": "z %{x:.0f} mm<br>Y %{y:.4f} mm<br>X %{z:.4f} mm<extra>" + name + "</extra>",
    }  # fmt: skip


def shaft_figure(run: RunUp, healthy: RunUp | None = None) -> dict[str, Any]:
    """Plotly figure (a dict) of the deflected shaft at the time of the peak: X and Y [mm] along z [mm].

    X (vertical, gravity +X) is drawn downwards; ``uirevision`` keeps a camera the user has rotated.
    """
    tr, i = run.result, peak_index(run)
    z = m_to_mm(np.asarray(tr.node_positions, dtype=float))
    axis = {"type": "scatter3d", "mode": "lines", "name": "undeflected axis", "x": [z[0], z[-1]], "y": [0.0, 0.0],
            "z": [0.0, 0.0], "line": {"color": "gray", "width": 2, "dash": "dash"}, "hoverinfo": "skip"}  # fmt: skip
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
STAB_SPEED = hv.Dimension("fe_stab_speed", label="spin speed Ω [rpm]")
STAB_DEPTH = hv.Dimension("fe_stab_depth", label="crack depth a/D [-]")
STAB_GROWTH = hv.Dimension("fe_stab_growth", label="growth rate ln|μ|max / T [1/s] (> 0 unstable)")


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
    traces: list[dict[str, Any]] = []
    for k in range(MODE_PHASES):
        turn = np.exp(2j * math.pi * k / MODE_PHASES)
        traces.append({
            "type": "scatter3d", "mode": "lines+markers", "name": f"ωt = {360 * k // MODE_PHASES}°",
            "showlegend": k == 0, "legendgroup": "phases", "x": z.tolist(), "y": np.real(uy * turn).tolist(),
            "z": np.real(ux * turn).tolist(),
            "line": {"color": "#1f77b4" if k else "#d62728", "width": 2 if k else 5},
            "marker": {"size": 2}, "hoverinfo": "skip",
        })  # fmt: skip
    theta = np.exp(2j * math.pi * np.linspace(0.0, 1.0, MODE_ORBIT_POINTS))
    xs, ys, zs = [], [], []
    for j in range(z.size):
        xs += [*([z[j]] * theta.size), None]
        ys += [*np.real(uy[j] * theta).tolist(), None]
        zs += [*np.real(ux[j] * theta).tolist(), None]
    traces.append({"type": "scatter3d", "mode": "lines", "name": "node orbits", "x": xs, "y": ys, "z": zs,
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


def stability_plot(sm: StabilityMapResult, depth: float) -> hv.Overlay:
    """Floquet growth rate [1/s] over spin speed [rpm] x crack depth [-]; unstable cells marked, the current
    depth a horizontal line."""
    speed = rad_s_to_rpm(np.asarray(sm.speeds, dtype=float))
    depths = np.asarray(sm.depth_ratios, dtype=float)
    growth = np.asarray(sm.growth_rate, dtype=float)
    image = hv.Image((speed, depths, growth), [STAB_SPEED, STAB_DEPTH], STAB_GROWTH, label="growth rate")
    grid_speed, grid_depth = np.meshgrid(speed, depths)
    bad = np.asarray(sm.unstable)
    marks = hv.Scatter((grid_speed[bad], grid_depth[bad]), STAB_SPEED, STAB_DEPTH, label="unstable (|μ| > 1)")
    line = hv.HLine(depth, label="current depth").opts(color="white", line_dash="dashed", line_width=2)
    limit = float(np.max(np.abs(growth))) if growth.size else 1.0
    return hv.Overlay([image, marks, line]).opts(
        hv.opts.Image(cmap="RdBu_r", colorbar=True, clim=(-limit, limit), framewise=True, tools=["hover"]),
        hv.opts.Scatter(color="black", marker="x", size=10, framewise=True),
        hv.opts.Overlay(responsive=True, height=PLOT_HEIGHT - 40, framewise=True, xformatter=thousands(),
                        legend_position="top_left",
                        title=f"Floquet stability map ({sm.model} crack): growth rate of the least stable motion"),
    )  # fmt: skip
