"""Pure functions from analysis results (SI) to plots (display units: rpm, mm).

Nothing here needs a server: each function takes a result of ``rotorlab.analyses.delaval`` and returns a
HoloViews element (Bokeh backend) or a Plotly figure dictionary, so tests can check that the plotted data is
the computed data. Every plot has its own dimension names, so Panel does not link the axes of unrelated plots.
"""

from __future__ import annotations

from typing import Any

import holoviews as hv
import numpy as np
import numpy.typing as npt
from bokeh.models import NumeralTickFormatter

from app.units import m_to_mm, rad_s_to_rpm
from rotorlab.analyses.delaval import DeLavalEigenResult, DeLavalForcedResult, DeLavalTimeResult

FloatArray = npt.NDArray[np.float64]

if "bokeh" not in hv.Store.renderers:  # options below are validated against the Bokeh backend
    hv.extension("bokeh", logo=False)

CAMPBELL_SPEED = hv.Dimension("campbell_speed", label="spin speed Ω [rpm]")
CAMPBELL_FREQUENCY = hv.Dimension("campbell_frequency", label="frequency λ, stationary frame [cpm]")
FORCED_SPEED = hv.Dimension("forced_speed", label="spin speed Ω [rpm]")
#: Rotating-frame coordinates of the forced response: (dimension name, axis label).
FORCED_COMPONENTS: tuple[tuple[str, str], ...] = (
    ("forced_xi", "ξ amplitude, normal to the crack edge [mm]"),
    ("forced_eta", "η amplitude, along the crack edge [mm]"),
    ("forced_u", "u amplitude, axial [mm]"),
)
ORBIT_Y = hv.Dimension("orbit_y", label="Y, horizontal [mm]")
ORBIT_X = hv.Dimension("orbit_x", label="X, vertical (gravity down) [mm]")
#: Tick labels of speed and frequency axes in rpm: 43,500 rather than 4.350e+4.
THOUSANDS = NumeralTickFormatter(format="0,0")
#: Most points drawn for one time trace [-]: keeps the page update small (16 bytes a point per column).
MAX_TRACE_POINTS = 4000
#: Share of the Campbell y-range above the highest plotted frequency or speed [-].
HEADROOM = 1.15
PLOT_HEIGHT = 360
TRAJECTORY_HEIGHT = 520
#: Revolutions at the end of a time response drawn as its steady orbit [-].
STEADY_REVOLUTIONS = 2


def _joined(x: FloatArray, columns: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Concatenate the curves ``(x, columns[:, j])`` into one line broken by NaN between branches."""
    n, m = columns.shape
    xs = np.full((m, n + 1), np.nan)
    ys = np.full((m, n + 1), np.nan)
    xs[:, :n] = x
    ys[:, :n] = columns.T
    return xs.ravel(), ys.ravel()


def _campbell_ylim(speed: FloatArray, frequency: FloatArray, axial: npt.NDArray[np.bool_]) -> float:
    """Half-height of the diagram [rpm]: the bending curves and the diagonals, and the axial pair if reached."""
    top = float(speed.max())
    bending = np.abs(frequency[~axial])
    ymax = HEADROOM * max(top, float(bending.max()) if bending.size else 0.0, 1.0)
    lowest_axial = float(np.abs(frequency[axial]).min()) if axial.any() else np.inf
    if lowest_axial < ymax:
        ymax = HEADROOM * float(np.abs(frequency).max())
    return ymax


def _campbell_curves(speed: FloatArray, frequency: FloatArray, eig: DeLavalEigenResult) -> hv.Overlay:
    dims = {"kdims": [CAMPBELL_SPEED], "vdims": [CAMPBELL_FREQUENCY]}
    axial, physical = np.asarray(eig.axial_mode), np.asarray(eig.physical_branch)
    masks = (
        (~axial & physical, "bending whirl", {"color": "#1f77b4", "line_width": 2.5}),
        (~axial & ~physical, "bending, mirror branch", {"color": "#1f77b4", "alpha": 0.35, "line_width": 1}),
        (axial, "longitudinal", {"color": "#ff7f0e", "line_width": 2.5}),
    )
    curves = [
        hv.Curve(_joined(speed, np.where(mask, frequency, np.nan)), label=label, **dims).opts(**style)
        for mask, label, style in masks
    ]
    return hv.Overlay(curves)


def campbell_plot(eig: DeLavalEigenResult) -> hv.Overlay:
    """Campbell-type diagram of paper 000 Figure 4: stationary-frame frequencies vs spin speed.

    The six eigenvalue curves ``lambda = lambda_0 + Omega`` (bending whirls, their mirror branches drawn
    faint, and the longitudinal pair), the lines ``lambda = +-Omega`` (their crossings with the curves are the
    forward and backward critical speeds, marked), and the unstable speed bands shaded. Speeds and
    frequencies in rpm (cycles per minute), so the diagonals are at 45 degrees. The y-range shows the
    bending curves; it grows to the longitudinal pair when the speed range reaches it.
    """
    speed = rad_s_to_rpm(np.asarray(eig.speeds, dtype=float))
    frequency = rad_s_to_rpm(np.asarray(eig.stationary_frequencies, dtype=float))
    top, ymax = float(speed.max()), _campbell_ylim(speed, frequency, np.asarray(eig.axial_mode))
    dims = {"kdims": [CAMPBELL_SPEED], "vdims": [CAMPBELL_FREQUENCY]}
    diagonals = hv.Curve(([0.0, top, np.nan, 0.0, top], [0.0, top, np.nan, 0.0, -top]), label="λ = ±Ω", **dims).opts(
        color="gray", line_dash="dashed", line_width=1.5
    )
    bands = [(rad_s_to_rpm(lo), rad_s_to_rpm(hi)) for lo, hi in eig.bands]
    spans = hv.VSpans(bands, kdims=[CAMPBELL_SPEED, "campbell_band_end"], label="unstable")
    forward = rad_s_to_rpm(np.asarray(eig.critical_speeds, dtype=float))
    backward = rad_s_to_rpm(np.asarray(eig.backward_critical_speeds, dtype=float))
    marks = hv.Scatter(
        (np.concatenate([forward, backward]), np.concatenate([forward, -backward])),
        label="critical speeds",
        **dims,
    )
    overlay = spans * diagonals * _campbell_curves(speed, frequency, eig) * marks
    # Dimension ranges (not xlim/ylim plot options, which a DynamicMap fixes at its first frame) are
    # recomputed on every update with framewise=True, so the axes follow the sweep.
    ranges = {CAMPBELL_SPEED.name: (float(speed.min()), top), CAMPBELL_FREQUENCY.name: (-ymax, ymax)}
    return overlay.redim.range(**ranges).opts(
        hv.opts.VSpans(color="#d62728", alpha=0.18, framewise=True),
        hv.opts.Scatter(size=9, marker="diamond", color="black", framewise=True),
        hv.opts.Curve(framewise=True),
        hv.opts.Overlay(
            xformatter=THOUSANDS,
            yformatter=THOUSANDS,
            legend_position="right",
            responsive=True,
            height=PLOT_HEIGHT,
            framewise=True,
            show_grid=True,
            title="Eigenvalues vs spin speed (paper 000, Fig. 4)",
        ),
    )


def _positive(values: FloatArray) -> FloatArray:
    """Amplitudes in mm; zero and unbounded (undamped resonance) entries as NaN, not drawable on a log axis."""
    out = m_to_mm(np.asarray(values, dtype=float))
    return np.where(np.isfinite(out) & (out > 0.0), out, np.nan)


def forced_response_plot(fr: DeLavalForcedResult, component: int, *, legend: bool = True) -> hv.Overlay:
    """Amplitude of one rotating-frame coordinate (0 = xi, 1 = eta, 2 = u) vs spin speed, log scale.

    Unbalance response (paper 000 eqs. 3.7-3.8, Figure 5) and disc-weight response (eqs. 3.9-3.12,
    Figure 6), with the resonance speeds of the weight marked when in range: the sub-critical speed (eq. 3.13)
    and the longitudinal one.
    """
    name, label = FORCED_COMPONENTS[component]
    speed = rad_s_to_rpm(np.asarray(fr.speeds, dtype=float))
    dims = {"kdims": [FORCED_SPEED], "vdims": [hv.Dimension(name, label=label)]}
    unbalance = hv.Curve((speed, _positive(fr.unbalance[:, component])), label="unbalance", **dims)
    weight = hv.Curve((speed, _positive(fr.gravity[:, component])), label="disc weight", **dims)
    marks = [rad_s_to_rpm(float(fr.subcritical_speed)), rad_s_to_rpm(float(fr.longitudinal_speed))]
    shown = [m for m in marks if speed.size and speed.min() <= m <= speed.max()]
    lines = hv.VLines(shown, kdims=[FORCED_SPEED], label="resonance speeds")
    return (unbalance * weight * lines).opts(
        hv.opts.Curve(line_width=2, framewise=True),
        hv.opts.VLines(color="gray", line_dash="dashed", framewise=True),
        hv.opts.Overlay(
            xformatter=THOUSANDS,
            logy=True,
            responsive=True,
            height=PLOT_HEIGHT - 60,
            framewise=True,
            show_grid=True,
            legend_position="top_left",
            show_legend=legend,
            title=label.split(" [")[0],
        ),
    )


def _decimated(*series: FloatArray) -> list[FloatArray]:
    step = max(1, int(np.ceil(len(series[0]) / MAX_TRACE_POINTS)))
    return [np.asarray(s, dtype=float)[::step] for s in series]


def _square_limits(a: FloatArray, b: FloatArray) -> tuple[tuple[float, float], tuple[float, float]]:
    """Axis limits of equal span around the data, so a square frame draws both axes to the same scale."""
    if not (a.size and np.isfinite(a).any() and np.isfinite(b).any()):
        return (-1.0, 1.0), (-1.0, 1.0)
    lo_a, hi_a, lo_b, hi_b = np.nanmin(a), np.nanmax(a), np.nanmin(b), np.nanmax(b)
    half = 0.55 * max(hi_a - lo_a, hi_b - lo_b, 1e-9)
    mid_a, mid_b = 0.5 * (lo_a + hi_a), 0.5 * (lo_b + hi_b)
    return (mid_a - half, mid_a + half), (mid_b - half, mid_b + half)


def steady_mask(tr: DeLavalTimeResult) -> npt.NDArray[np.bool_]:
    """Samples of the last STEADY_REVOLUTIONS revolutions (all samples at zero speed or if shorter)."""
    t = np.asarray(tr.t, dtype=float)
    if tr.speed <= 0.0:
        return np.ones(t.shape, dtype=bool)
    return np.asarray(t >= t[-1] - STEADY_REVOLUTIONS * 2.0 * np.pi / tr.speed)


def orbit_plot(tr: DeLavalTimeResult) -> hv.Overlay:
    """The x-y orbit of the disc centre in the stationary frame (paper 000 Figure 7a), in mm.

    The whole path from the initial state is drawn faint, the last STEADY_REVOLUTIONS revolutions bold.
    Horizontal axis Y, vertical axis X drawn downwards, so that the weight (+X) points down on the screen;
    both axes to the same scale.
    """
    x_mm, y_mm = m_to_mm(np.asarray(tr.x)), m_to_mm(np.asarray(tr.y))
    last = steady_mask(tr)
    x, y = _decimated(x_mm, y_mm)
    ylim, xlim = _square_limits(y, x)
    dims = {"kdims": [ORBIT_Y], "vdims": [ORBIT_X]}
    path = hv.Curve((y, x), label="from rest", **dims).opts(color="#9ecae1", line_width=1)
    steady = hv.Curve((y_mm[last], x_mm[last]), label="last revolutions", **dims)
    orbit = (path * steady.opts(color="#08519c", line_width=2.5)).redim.range(orbit_y=ylim, orbit_x=xlim)
    return orbit.opts(
        hv.opts.Curve(framewise=True),
        hv.opts.Overlay(
            invert_yaxis=True,
            responsive=True,
            aspect=1,
            framewise=True,
            show_grid=True,
            legend_position="top_right",
            title="Orbit in the stationary X-Y plane (paper 000, Fig. 7a)",
        ),
    )


def trajectory_figure(tr: DeLavalTimeResult) -> dict[str, Any]:
    """Plotly figure (as a dict) of the x-y-z trajectory of the disc centre in mm (paper 000 Figure 7b).

    ``uirevision`` is constant, so a camera the user has rotated survives updates of the data; the cube
    aspect keeps the small axial motion visible next to the lateral one.
    """
    x, y, z, t = _decimated(m_to_mm(tr.x), m_to_mm(tr.y), m_to_mm(tr.z), tr.t)
    trace = {
        "type": "scatter3d",
        "mode": "lines",
        "name": "disc centre",
        "x": x,
        "y": y,
        "z": z,
        "line": {"color": t, "colorscale": "Viridis", "width": 4, "colorbar": {"title": {"text": "t [s]"}}},
        "hovertemplate": "X %{x:.4f} mm<br>Y %{y:.4f} mm<br>Z %{z:.5f} mm<extra></extra>",
    }
    axis = {"showspikes": False}
    return {
        "data": [trace],
        "layout": {
            "uirevision": "trajectory",
            "title": {"text": "Trajectory in X-Y-Z (paper 000, Fig. 7b)"},
            "margin": {"l": 0, "r": 0, "t": 40, "b": 0},
            "height": TRAJECTORY_HEIGHT,
            "scene": {
                "aspectmode": "cube",
                "xaxis": {**axis, "title": {"text": "X, vertical [mm]"}},
                "yaxis": {**axis, "title": {"text": "Y, horizontal [mm]"}},
                "zaxis": {**axis, "title": {"text": "Z, axial [mm]"}},
            },
        },
    }
