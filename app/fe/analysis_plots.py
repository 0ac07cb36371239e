"""Pure functions from :class:`app.fe.analysis.RunUpAnalysis` (SI) to the run-up analysis plots (rpm, Hz, mm).

Spectrogram with order lines, order-tracked Bode (amplitude and phase) and polar plots of 1X/2X/3X, waterfall
(a Plotly 3D figure dictionary), full spectrum and the orbit with keyphasor marks. The healthy rotor's
analysis, when given, is overlaid faint or dashed. Dimension names start with ``fe_`` (no axis linking with
other pages' plots).
"""

from __future__ import annotations

from typing import Any

import holoviews as hv
import numpy as np
import numpy.typing as npt

from app.fe.analysis import ORDERS, Orbit, RunUpAnalysis, order_columns
from app.fe.plots import HARMONIC_COLOURS, PLOT_HEIGHT, SHAFT_HEIGHT
from app.plots import thousands
from app.units import m_to_mm, rad_s_to_rpm

FloatArray = npt.NDArray[np.float64]

if "bokeh" not in hv.Store.renderers:
    hv.extension("bokeh", logo=False)

SG_TIME = hv.Dimension("fe_sg_time", label="time t [s]")
SG_FREQUENCY = hv.Dimension("fe_sg_frequency", label="frequency f [Hz]")
SG_LEVEL = hv.Dimension("fe_sg_level", label="amplitude of X [dB re 1 µm]")
ORDER_SPEED = hv.Dimension("fe_order_speed", label="spin speed Ω [rpm]")
ORDER_AMPLITUDE = hv.Dimension("fe_order_amplitude", label="order amplitude of X [mm]")
ORDER_PHASE = hv.Dimension("fe_order_phase", label="order phase of X [deg]")
POLAR_RE = hv.Dimension("fe_polar_re", label="Re P (in phase with the keyphasor) [mm]")
POLAR_IM = hv.Dimension("fe_polar_im", label="Im P [mm]")
FULL_FREQUENCY = hv.Dimension("fe_full_frequency", label="whirl frequency [Hz] (< 0 backward, > 0 forward)")
FULL_RADIUS = hv.Dimension("fe_full_radius", label="whirl radius [mm]")
KP_Y = hv.Dimension("fe_kp_orbit_y", label="Y, horizontal [mm]")
KP_X = hv.Dimension("fe_kp_orbit_x", label="X, vertical (gravity down) [mm]")
#: Dynamic range of the spectrogram's colour scale below its largest cell [dB].
SPECTROGRAM_RANGE_DB = 60.0
#: Highest frequency drawn, as a multiple of the top 1X frequency [-]: 3X and a margin.
MAX_ORDER_SHOWN = 3.5
#: Order amplitudes below this share of the largest 1X amplitude are not drawn on the log axis [-].
AMPLITUDE_FLOOR = 1.0e-4
#: Side of the square plot frames [px].
SQUARE = 300
HEALTHY_STYLE = {"alpha": 0.45, "line_dash": "dashed", "line_width": 1.5}


def _top_frequency(an: RunUpAnalysis) -> float:
    return MAX_ORDER_SHOWN * float(np.max(an.spectrogram.order_lines[0])) if an.spectrogram.orders.size else 1.0


def spectrogram_plot(an: RunUpAnalysis) -> hv.Overlay:
    """STFT of X [dB re 1 um] over time [s] and frequency [Hz] with the 1X/2X/3X order lines h Ω(t) / 2π."""
    sg = an.spectrogram
    band = np.asarray(sg.frequency <= _top_frequency(an))
    level = np.asarray(sg.magnitude[band])
    top = float(level.max()) if level.size else 0.0
    image = hv.Image((np.asarray(sg.time), np.asarray(sg.frequency[band]), level), [SG_TIME, SG_FREQUENCY], SG_LEVEL)
    lines = [
        hv.Curve((np.asarray(sg.time), np.asarray(sg.order_lines[i])), SG_TIME, SG_FREQUENCY, label=f"{order:g}X")
        .opts(color=HARMONIC_COLOURS.get(int(order), "white"), line_dash="dashed", line_width=2)
        for i, order in enumerate(sg.orders)
    ]  # fmt: skip
    return hv.Overlay([image.opts(cmap="viridis", colorbar=True, clim=(top - SPECTROGRAM_RANGE_DB, top)), *lines]).opts(
        hv.opts.Image(framewise=True, tools=["hover"]),
        hv.opts.Curve(framewise=True),
        hv.opts.Overlay(responsive=True, height=PLOT_HEIGHT, framewise=True, legend_position="top_left",
                        title=f"Spectrogram of X at node {an.node} (z = {an.position:.3g} m) with order lines"),
    )  # fmt: skip


def _order_curves(an: RunUpAnalysis, *, healthy: bool, phase: bool) -> list[hv.Curve]:
    track, cols = an.orders, order_columns(an.orders)
    speed = rad_s_to_rpm(np.asarray(track.speed))
    floor = AMPLITUDE_FLOOR * float(np.max(track.amplitude[:, cols[1.0]]))
    curves = []
    for order in ORDERS:
        col = cols[order]
        if phase:
            values, dim = np.degrees(track.phase_unwrapped[:, col]), ORDER_PHASE
        else:
            amp = m_to_mm(track.amplitude[:, col])
            values, dim = np.where(amp > m_to_mm(floor), amp, np.nan), ORDER_AMPLITUDE
        label = f"{'healthy ' if healthy else ''}{order:g}X"
        style = {"color": HARMONIC_COLOURS[int(order)], "line_width": 2.5, **(HEALTHY_STYLE if healthy else {})}
        curves.append(hv.Curve((speed, values), ORDER_SPEED, dim, label=label).opts(**style))
    return curves


def order_bode_plots(an: RunUpAnalysis, healthy: RunUpAnalysis | None = None) -> tuple[hv.Overlay, hv.Overlay]:
    """Order-tracked amplitude [mm] (log) and unwrapped phase [deg] of 1X/2X/3X vs spin speed [rpm]."""
    plots = []
    for phase in (False, True):
        faint = _order_curves(healthy, healthy=True, phase=phase) if healthy is not None else []
        title = "Order-tracked phase (x ≈ Σ |P_h| cos(hΦ + φ_h))" if phase else (
            f"Order-tracked amplitude of X at node {an.node} (Bode)")  # fmt: skip
        plots.append(hv.Overlay([*faint, *_order_curves(an, healthy=False, phase=phase)]).opts(
            hv.opts.Curve(framewise=True),
            hv.opts.Overlay(logy=not phase, xformatter=thousands(), responsive=True, framewise=True, show_grid=True,
                            height=PLOT_HEIGHT - (100 if phase else 40), legend_position="top_left", title=title),
        ))  # fmt: skip
    return plots[0], plots[1]


def polar_plot(an: RunUpAnalysis, healthy: RunUpAnalysis | None = None) -> hv.Overlay:
    """Polar (Nyquist) plot of the 1X and 2X phasors P [mm] along the run-up, start of each marked."""
    cols = order_columns(an.orders)
    items: list[hv.Element] = []
    for source, is_healthy in ((healthy, True), (an, False)):
        if source is None:
            continue
        for order in (1.0, 2.0):
            p = m_to_mm(np.asarray(source.orders.phasor[:, cols[order]]))
            label = f"{'healthy ' if is_healthy else ''}{order:g}X"
            style = {"color": HARMONIC_COLOURS[int(order)], "line_width": 2, **(HEALTHY_STYLE if is_healthy else {})}
            items.append(hv.Curve((p.real, p.imag), POLAR_RE, POLAR_IM, label=label).opts(**style))
    p1 = m_to_mm(np.asarray(an.orders.phasor[:, cols[1.0]]))
    half = 1.1 * max(float(np.max(np.abs(p1))), 1e-12)
    items.append(hv.Scatter(([0.0], [0.0]), POLAR_RE, POLAR_IM, label="origin").opts(color="black", marker="cross",
                                                                                    size=10))  # fmt: skip
    return hv.Overlay(items).redim.range(**{POLAR_RE.name: (-half, half), POLAR_IM.name: (-half, half)}).opts(
        hv.opts.Curve(framewise=True),
        hv.opts.Overlay(frame_width=SQUARE, frame_height=SQUARE, framewise=True, show_grid=True,
                        legend_position="top_right", title="Polar plot of 1X and 2X"),
    )  # fmt: skip


def waterfall_figure(an: RunUpAnalysis) -> dict[str, Any]:
    """Plotly figure (dict): amplitude spectra of X [mm] vs frequency [Hz], one line per speed [rpm]."""
    wf = an.waterfall
    band = np.asarray(wf.frequency <= _top_frequency(an))
    freq = np.asarray(wf.frequency[band])
    traces: list[dict[str, Any]] = []
    for k, speed in enumerate(rad_s_to_rpm(np.asarray(wf.speed))):
        traces.append({
            "type": "scatter3d", "mode": "lines", "name": f"{speed:,.0f} rpm", "showlegend": False,
            "x": freq.tolist(), "y": [float(speed)] * freq.size, "z": m_to_mm(wf.amplitude[k, band]).tolist(),
            "line": {"color": "#1f77b4", "width": 3},
            "hovertemplate": "f %{x:.1f} Hz<br>Ω %{y:,.0f} rpm<br>|X| %{z:.4f} mm<extra></extra>",
        })  # fmt: skip
    speeds = rad_s_to_rpm(np.asarray(wf.speed))
    for order in ORDERS:
        traces.append({
            "type": "scatter3d", "mode": "lines", "name": f"{order:g}X", "x": (order * speeds / 60.0).tolist(),
            "y": speeds.tolist(), "z": [0.0] * speeds.size, "hoverinfo": "skip",
            "line": {"color": HARMONIC_COLOURS[int(order)], "width": 4, "dash": "dash"},
        })  # fmt: skip
    return {
        "data": traces,
        "layout": {
            "uirevision": "fe-waterfall", "height": SHAFT_HEIGHT, "margin": {"l": 0, "r": 0, "t": 40, "b": 0},
            "title": {"text": f"Waterfall of X at node {an.node}: spectra at {speeds.size} speeds"},
            "legend": {"x": 0.0, "y": 1.0},
            "scene": {
                "aspectmode": "manual", "aspectratio": {"x": 1.6, "y": 1.2, "z": 0.7},
                "camera": {"eye": {"x": 1.2, "y": -1.6, "z": 1.0}},
                "xaxis": {"title": {"text": "frequency f [Hz]"}},
                "yaxis": {"title": {"text": "spin speed Ω [rpm]"}},
                "zaxis": {"title": {"text": "amplitude |X| [mm]"}},
            },
        },
    }  # fmt: skip


def _full_curves(an: RunUpAnalysis, *, healthy: bool, top: float) -> list[hv.Curve]:
    full = an.full
    band = np.asarray(full.frequency <= top)
    f = np.asarray(full.frequency[band])
    prefix, extra = ("healthy ", HEALTHY_STYLE) if healthy else ("", {})
    return [
        hv.Curve((f, m_to_mm(full.forward[band])), FULL_FREQUENCY, FULL_RADIUS, label=f"{prefix}forward")
        .opts(**{"color": "#1f77b4", "line_width": 2, **extra}),
        hv.Curve((-f, m_to_mm(full.backward[band])), FULL_FREQUENCY, FULL_RADIUS, label=f"{prefix}backward")
        .opts(**{"color": "#ff7f0e", "line_width": 2, **extra}),
    ]  # fmt: skip


def full_spectrum_plot(an: RunUpAnalysis, healthy: RunUpAnalysis | None = None) -> hv.Overlay:
    """Full spectrum of the orbit at the end speed: forward (f > 0) and backward (f < 0) whirl radii [mm]."""
    top = _top_frequency(an)
    faint = _full_curves(healthy, healthy=True, top=top) if healthy is not None else []
    return hv.Overlay([*faint, *_full_curves(an, healthy=False, top=top)]).opts(
        hv.opts.Curve(framewise=True),
        hv.opts.Overlay(responsive=True, height=PLOT_HEIGHT - 40, framewise=True, show_grid=True,
                        legend_position="top_left", title=f"Full spectrum of the orbit at node {an.node}, end speed"),
    )  # fmt: skip


def _orbit_items(orbit: Orbit, label: str, *, healthy: bool) -> list[hv.Element]:
    x, y = m_to_mm(orbit.x), m_to_mm(orbit.y)
    style = {"color": "black", **HEALTHY_STYLE} if healthy else {"color": "#08519c", "line_width": 2}
    items: list[hv.Element] = [hv.Curve((y, x), KP_Y, KP_X, label=label).opts(**style)]
    if not healthy:
        items.append(hv.Scatter((m_to_mm(orbit.mark_y), m_to_mm(orbit.mark_x)), KP_Y, KP_X, label="keyphasor (Φ = 0)")
                     .opts(color="#d62728", size=9, marker="circle"))  # fmt: skip
    return items


def keyphasor_orbit_plot(an: RunUpAnalysis, which: str, healthy: RunUpAnalysis | None = None) -> hv.Overlay:
    """Orbit (Y horizontal, X vertical drawn downwards) [mm] over the last revolutions, raw or filtered to one
    order (``which``, a key of ``ORBIT_FILTERS``), with the keyphasor marks."""
    orbit = an.orbits[which]
    items = _orbit_items(healthy.orbits[which], f"healthy, {which}", healthy=True) if healthy is not None else []
    items += _orbit_items(orbit, f"{which}, last revolutions", healthy=False)
    x, y = m_to_mm(orbit.x), m_to_mm(orbit.y)
    half = 0.55 * max(float(np.ptp(x)) if x.size else 0.0, float(np.ptp(y)) if y.size else 0.0, 1e-9)
    xmid, ymid = (0.5 * (x.min() + x.max()), 0.5 * (y.min() + y.max())) if x.size else (0.0, 0.0)
    ranges = {KP_Y.name: (ymid - half, ymid + half), KP_X.name: (xmid - half, xmid + half)}
    return hv.Overlay(items).redim.range(**ranges).opts(
        hv.opts.Curve(framewise=True), hv.opts.Scatter(framewise=True),
        hv.opts.Overlay(invert_yaxis=True, frame_width=SQUARE, frame_height=SQUARE, framewise=True, show_grid=True,
                        legend_position="top_right", title=f"Orbit at node {an.node} ({which}), keyphasor marks"),
    )  # fmt: skip
