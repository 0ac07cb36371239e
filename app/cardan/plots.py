"""Pure functions from the Cardan page's results (SI) to HoloViews elements in display units.

Lateral displacements are drawn in mm, torsional deflections in rad, frequencies in Hz, times in s. Each plot
has its own dimension names (prefixed ``cardan_``) and axis labels (Panel links axes of equal label): the two
waveforms share their time axis; the time-frequency views have their own, over the analysed half only.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import holoviews as hv
import numpy as np
import numpy.typing as npt

from app.cardan.compute import ORDERS, OrbitAnalysis, SignalAnalysis, SqueezeAnalysis, steady_window
from app.cardan.forms import SIGNALS
from app.units import m_to_mm
from rotorlab.analyses.cardan import CardanResult

FloatArray = npt.NDArray[np.float64]

if "bokeh" not in hv.Store.renderers:  # options below are validated against the Bokeh backend
    hv.extension("bokeh", logo=False)

TIME = hv.Dimension("cardan_time", label="time t [s]")
LATERAL = hv.Dimension("cardan_lateral", label="disc displacement [mm]")
TORSION = hv.Dimension("cardan_torsion", label="torsional deflection [rad]")
FREQUENCY = hv.Dimension("cardan_frequency", label="frequency f [Hz]")
TF_TIME = hv.Dimension("cardan_tf_time", label="time t, analysed half [s]")
TF_FREQUENCY = hv.Dimension("cardan_tf_frequency", label="frequency f [Hz]")
ORBIT_Y = hv.Dimension("cardan_orbit_y", label="Y, horizontal [mm]")
ORBIT_X = hv.Dimension("cardan_orbit_x", label="X, vertical (gravity down) [mm]")
#: Highest order shown by the spectrum and the time-frequency views [-]: 1X-3X with room around 3X.
MAX_ORDER_SHOWN = 4.0
#: Most time columns of a time-frequency image sent to the browser [-]: 5 ms apart over 1 s (a revolution: 40 ms).
MAX_TF_COLUMNS = 200
#: Rows of the synchrosqueezed image on its uniform display grid [-]: 0.5 Hz apart at 1500 rpm (0-100 Hz).
TF_DISPLAY_ROWS = 200
#: Floor of the log amplitude axis relative to the largest line [-]: 1e-6 (120 dB) hides round-off.
LOG_FLOOR = 1.0e-6
#: Dynamic range of the spectrogram colour scale [dB].
STFT_RANGE_DB = 80.0
#: Side of the orbit's square frame [px]: equal scales on both axes, fits beside its note at 1280 px.
ORBIT_FRAME = 420
ORDER_COLOURS = ("#d62728", "#2ca02c", "#9467bd")
#: Height of a plot [px] (the page's own, so it does not follow the de Laval page's layout).
PLOT_HEIGHT = 360
#: Most points of a trace sent to the browser [-].
MAX_TRACE_POINTS = 4000
WHIRL = hv.Dimension("cardan_whirl", label="whirl frequency f (− backward, + forward) [Hz]")
RADIUS = hv.Dimension("cardan_radius", label="whirl radius [mm]")
#: Most points of the 3D trajectory sent to the browser [-] (plotly's WebGL-free 3D is slow beyond a few k).
MAX_3D_POINTS = 1500


def _decimated(*series: FloatArray) -> list[FloatArray]:
    """Every k-th sample of each series, k chosen so that at most MAX_TRACE_POINTS remain."""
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


def is_lateral(signal: str) -> bool:
    """Lateral displacement (drawn in mm) rather than torsion (drawn in rad)."""
    return signal in ("x1", "y1")


def to_display(signal: str) -> Callable[[FloatArray], FloatArray]:
    """Converter of a signal's SI values to its display unit (m -> mm; rad unchanged)."""
    if is_lateral(signal):
        return m_to_mm
    return lambda values: values


def waveform_plots(result: CardanResult) -> tuple[hv.Overlay, hv.Overlay]:
    """Lateral (drive disc X, Y in mm) and torsional (phi1, phi2 in rad) time waveforms of the whole record."""
    t, x1, y1, p1, p2 = _decimated(
        result.t, m_to_mm(result.x1), m_to_mm(result.y1), result.torsion_drive, result.torsion_driven
    )
    lateral = hv.Curve((t, x1), TIME, LATERAL, label="drive disc X") * hv.Curve(
        (t, y1), TIME, LATERAL, label="drive disc Y"
    )
    torsion = hv.Curve((t, p1), TIME, TORSION, label="drive shaft φ₁") * hv.Curve(
        (t, p2), TIME, TORSION, label="driven shaft φ₂"
    )
    style = {"responsive": True, "height": PLOT_HEIGHT - 100, "show_grid": True, "legend_position": "top_right"}
    return (
        lateral.opts(hv.opts.Curve(framewise=True), hv.opts.Overlay(title="Lateral waveforms", **style)),
        torsion.opts(hv.opts.Curve(framewise=True), hv.opts.Overlay(title="Torsional waveforms", **style)),
    )


def _shown_band(frequency: FloatArray, shaft: float) -> npt.NDArray[np.bool_]:
    return np.asarray((frequency > 0.0) & (frequency <= MAX_ORDER_SHOWN * shaft))


def spectrum_plot(
    analysis: SignalAnalysis,
    healthy: SignalAnalysis | None = None,
    other_fluid: tuple[SignalAnalysis, str] | None = None,
) -> hv.Overlay:
    """Amplitude spectrum of the steady window (flat-top window), 1X/2X/3X marked, healthy rotor overlaid.

    Amplitudes in the signal's display unit (mm or rad), log scale, frequencies 0 to 4X. ``other_fluid`` is the
    same rotor with the fluid switched and its legend label ("in air" or "in fluid").
    """
    convert, label = to_display(analysis.signal), SIGNALS[analysis.signal]
    amplitude = hv.Dimension("cardan_amplitude", label=f"amplitude of {label}")
    spec = analysis.spectrum
    band = _shown_band(spec.frequency, analysis.shaft_frequency)
    amp = convert(np.asarray(spec.amplitude[band]))
    floor = LOG_FLOOR * float(np.nanmax(amp)) if amp.size and np.nanmax(amp) > 0 else LOG_FLOOR
    elements: list[hv.Element] = []
    if healthy is not None:
        hband = _shown_band(healthy.spectrum.frequency, healthy.shaft_frequency)
        hamp = np.maximum(convert(np.asarray(healthy.spectrum.amplitude[hband])), floor)
        elements.append(
            hv.Curve((healthy.spectrum.frequency[hband], hamp), FREQUENCY, amplitude, label="healthy rotor").opts(
                color="gray", line_dash="dashed", line_width=1.5
            )
        )
    if other_fluid is not None:
        other, other_label = other_fluid
        oband = _shown_band(other.spectrum.frequency, other.shaft_frequency)
        oamp = np.maximum(convert(np.asarray(other.spectrum.amplitude[oband])), floor)
        elements.append(
            hv.Curve((other.spectrum.frequency[oband], oamp), FREQUENCY, amplitude, label=other_label).opts(
                color="#ff7f0e", line_dash="dotted", line_width=1.5
            )
        )
    elements.append(
        hv.Curve((spec.frequency[band], np.maximum(amp, floor)), FREQUENCY, amplitude, label="this rotor").opts(
            color="#1f77b4", line_width=2
        )
    )
    orders = np.array([k * analysis.shaft_frequency for k in ORDERS])
    marks = np.maximum(convert(analysis.order_amplitudes), floor)
    elements.append(hv.Scatter((orders, marks), FREQUENCY, amplitude, label="1X, 2X, 3X").opts(size=9, color="black"))
    lines = hv.VLines(list(orders), kdims=[FREQUENCY]).opts(color="gray", alpha=0.5, line_dash="dotted")
    return hv.Overlay([lines, *elements]).opts(
        hv.opts.Curve(framewise=True),
        hv.opts.Overlay(
            logy=True,
            responsive=True,
            height=PLOT_HEIGHT,
            show_grid=True,
            framewise=True,
            legend_position="top_right",
            title=f"Spectrum of {label.split(' [')[0]}",
        ),
    )


def _columns(n: int) -> slice:
    return slice(None, None, max(1, int(np.ceil(n / MAX_TF_COLUMNS))))


def spectrogram_plot(analysis: SignalAnalysis) -> hv.Overlay:
    """STFT magnitude (dB re the largest cell) of the steady window with the 1X/2X/3X order lines."""
    stft = analysis.stft
    band = np.asarray(stft.frequency <= MAX_ORDER_SHOWN * analysis.shaft_frequency)
    mag = np.asarray(stft.magnitude[band])
    ref = float(mag.max()) if mag.size and mag.max() > 0 else 1.0
    db = 20.0 * np.log10(np.maximum(mag / ref, 10.0 ** (-STFT_RANGE_DB / 20.0)))
    level = hv.Dimension("cardan_stft_db", label="amplitude [dB re max]")
    time = np.asarray(stft.time) + float(analysis.t[0])  # slice centres from the window start -> simulation time
    image = hv.Image((time, stft.frequency[band], db), [TF_TIME, TF_FREQUENCY], level).opts(
        cmap="viridis", colorbar=True, clim=(-STFT_RANGE_DB, 0.0)
    )
    lines = [
        hv.Curve((time, stft.order_lines[i]), TF_TIME, TF_FREQUENCY, label=f"{order:g}X").opts(
            color=ORDER_COLOURS[i % len(ORDER_COLOURS)], line_dash="dashed", line_width=2
        )
        for i, order in enumerate(stft.orders)
    ]
    span = (float(analysis.t[0]), float(analysis.t[-1]))
    return (
        hv.Overlay([image, *lines])
        .redim.range(cardan_tf_time=span)
        .opts(
            hv.opts.Image(framewise=True),
            hv.opts.Curve(framewise=True),
            hv.opts.Overlay(
                responsive=True,
                height=PLOT_HEIGHT,
                framewise=True,
                legend_position="top_right",
                title="Spectrogram (STFT) with order lines",
            ),
        )
    )


def uniform_rows(frequency: FloatArray) -> tuple[FloatArray, npt.NDArray[np.intp]]:
    """A uniform frequency grid over ``frequency`` (ascending, log-spaced CWT rows) and the nearest row of each.

    Display only: an image on a uniform grid draws far faster in the browser than a mesh of log-spaced rows.
    """
    if frequency.size < 2:
        return frequency, np.arange(frequency.size)
    grid = np.linspace(frequency[0], frequency[-1], TF_DISPLAY_ROWS)
    upper = np.clip(np.searchsorted(frequency, grid), 1, frequency.size - 1)
    nearer_lower = grid - frequency[upper - 1] < frequency[upper] - grid
    return grid, np.where(nearer_lower, upper - 1, upper)


def squeeze_plot(sq: SqueezeAnalysis) -> hv.Overlay:
    """Synchrosqueezed CWT magnitude (0 to 4X, decimated in time, on a uniform display grid) with its IF ridge."""
    band = np.asarray((sq.frequency > 0.0) & (sq.frequency <= MAX_ORDER_SHOWN * sq.shaft_frequency))
    cols = _columns(sq.time.size)
    freq, rows = uniform_rows(np.asarray(sq.frequency[band]))
    mag = sq.magnitude[band][rows][:, cols]
    ref = float(mag.max()) if mag.size and mag.max() > 0 else 1.0
    level = hv.Dimension("cardan_ssq_level", label="|T| / max [-]")
    image = hv.Image((sq.time[cols], freq, mag / ref), [TF_TIME, TF_FREQUENCY], level).opts(
        cmap="magma", colorbar=True, clim=(0.0, 1.0)
    )
    t, f = _decimated(sq.ridge.time, sq.ridge.frequency)
    ridge = hv.Curve((t, f), TF_TIME, TF_FREQUENCY, label="IF ridge").opts(color="cyan", line_width=2)
    if sq.if_index is not None:
        ti, fi = _decimated(sq.if_index.time, sq.if_index.frequency)
    else:
        ti, fi = np.zeros(0), np.zeros(0)
    inst = hv.Curve((ti, fi), TF_TIME, TF_FREQUENCY, label="IF, 0.5X-3.5X band").opts(color="white", line_width=1)
    span = (float(sq.time[0]), float(sq.time[-1]))
    return (
        (image * ridge * inst)
        .redim.range(cardan_tf_time=span)
        .opts(
            hv.opts.Image(framewise=True),
            hv.opts.Curve(framewise=True),
            hv.opts.Overlay(
                responsive=True,
                height=PLOT_HEIGHT,
                framewise=True,
                legend_position="top_right",
                title="Synchrosqueezed wavelet transform and its ridge",
            ),
        )
    )


def orbit_plot(result: CardanResult, orbit: OrbitAnalysis | None = None) -> hv.Overlay:
    """Orbit of the drive disc centre in mm: the whole record faint, the steady (analysed) half bold and framed.

    ``orbit`` adds the keyphasor marks (the disc position once per revolution, at theta1 = 0 mod 2 pi).
    """
    x_mm, y_mm = m_to_mm(np.asarray(result.x1)), m_to_mm(np.asarray(result.y1))
    window = steady_window(result)
    x, y = _decimated(x_mm, y_mm)
    xs, ys = _decimated(x_mm[window], y_mm[window])
    ylim, xlim = _square_limits(ys, xs)  # framed on the steady orbit; the start-up transient may leave it
    path = hv.Curve((y, x), ORBIT_Y, ORBIT_X, label="from start").opts(color="#9ecae1", line_width=1)
    steady = hv.Curve((ys, xs), ORBIT_Y, ORBIT_X, label="steady half").opts(color="#08519c", line_width=2)
    marks = orbit.marks if orbit is not None else None
    mx, my = (m_to_mm(np.asarray(marks.x)), m_to_mm(np.asarray(marks.y))) if marks is not None else ([], [])
    keys = hv.Scatter((my, mx), ORBIT_Y, ORBIT_X, label="keyphasor (θ₁ = 0)").opts(
        color="#d62728", size=7, marker="circle"
    )
    return (
        (path * steady * keys)
        .redim.range(cardan_orbit_y=ylim, cardan_orbit_x=xlim)
        .opts(
            hv.opts.Curve(framewise=True),
            hv.opts.Overlay(
                invert_yaxis=True,
                frame_width=ORBIT_FRAME,
                frame_height=ORBIT_FRAME,
                framewise=True,
                show_grid=True,
                legend_position="top_right",
                title="Orbit of the drive disc",
            ),
        )
    )


def full_spectrum_plot(orbit: OrbitAnalysis) -> hv.Overlay:
    """Full spectrum of the drive-disc orbit: forward (+f) and backward (−f) whirl radii in mm, ±4X, log scale."""
    full = orbit.full
    f, r = np.asarray(full.signed_frequency), m_to_mm(np.asarray(full.signed_amplitude))
    band = np.abs(f) <= MAX_ORDER_SHOWN * orbit.shaft_frequency
    f, r = f[band], r[band]
    floor = LOG_FLOOR * float(r.max()) if r.size and r.max() > 0 else LOG_FLOOR
    forward = hv.Curve((f[f >= 0], np.maximum(r[f >= 0], floor)), WHIRL, RADIUS, label="forward whirl")
    backward = hv.Curve((f[f <= 0], np.maximum(r[f <= 0], floor)), WHIRL, RADIUS, label="backward whirl")
    orders = [s * k * orbit.shaft_frequency for k in ORDERS for s in (-1, 1)]
    lines = hv.VLines(orders, kdims=[WHIRL]).opts(color="gray", alpha=0.5, line_dash="dotted")
    return hv.Overlay(
        [lines, forward.opts(color="#1f77b4", line_width=2), backward.opts(color="#ff7f0e", line_width=2)]
    ).opts(
        hv.opts.Curve(framewise=True),
        hv.opts.Overlay(
            logy=True,
            responsive=True,
            height=PLOT_HEIGHT,
            show_grid=True,
            framewise=True,
            legend_position="top_right",
            title="Full spectrum of the drive-disc orbit",
        ),
    )


def trajectory_figure(result: CardanResult) -> dict[str, Any]:
    """Plotly figure (dict) of the drive-disc centre over time, (t, Y, X) in (s, mm, mm), steady half.

    ``uirevision`` keeps the user's camera across updates; the modebar keeps plotly's PNG button.
    """
    window = steady_window(result)
    step = max(1, int(np.ceil(result.t[window].size / MAX_3D_POINTS)))
    t = np.asarray(result.t[window])[::step]
    x = m_to_mm(np.asarray(result.x1[window]))[::step]
    y = m_to_mm(np.asarray(result.y1[window]))[::step]
    trace = {
        "type": "scatter3d",
        "mode": "lines",
        "x": t.tolist(),
        "y": y.tolist(),
        "z": x.tolist(),
        "line": {"color": t.tolist(), "colorscale": "Viridis", "width": 4},
        "name": "drive disc centre",
        "showlegend": True,
    }
    layout = {
        "title": {"text": "Drive-disc centre in time (x-y-t trajectory)"},
        "uirevision": "cardan-trajectory",
        "height": PLOT_HEIGHT + 60,
        "margin": {"l": 0, "r": 0, "t": 40, "b": 0},
        "scene": {
            "xaxis": {"title": {"text": "time t [s]"}},
            "yaxis": {"title": {"text": "Y, horizontal [mm]"}},
            "zaxis": {"title": {"text": "X, vertical [mm]"}},
            "aspectmode": "manual",
            "aspectratio": {"x": 2.0, "y": 1.0, "z": 1.0},
        },
        "legend": {"x": 0.0, "y": 1.0},
    }
    return {"data": [trace], "layout": layout}
