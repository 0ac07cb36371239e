"""Pure functions from the Cardan page's results (SI) to plot data in display units, and the Bokeh figures.

Every view is a Bokeh figure built once over named ``ColumnDataSource`` objects; an update replaces the
sources' data (computed off the event loop by the ``*_data`` functions below), so the browser patches the data
of the existing figures instead of rebuilding them. Lateral displacements are drawn in mm, torsional
deflections in rad, frequencies in Hz, times in s. The ``*_data`` functions return ``{source name: {column:
array}}``; the figures take the dictionary of sources. Every toolbar keeps Bokeh's save (PNG) tool.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import numpy.typing as npt
from bokeh.models import ColorBar, ColumnDataSource, LinearColorMapper, Range1d
from bokeh.plotting import figure

from app import plots as app_plots
from app.cardan.compute import ORDERS, LiveViews, OrbitAnalysis, SignalAnalysis, SqueezeAnalysis, steady_window
from app.cardan.forms import SIGNALS
from app.plots import browser_ranges, decimated
from app.units import m_to_mm
from rotorlab.analyses.cardan import CardanResult

FloatArray = npt.NDArray[np.float64]
#: Plot data: source name -> column name -> values.
Data = dict[str, dict[str, Any]]
Sources = Mapping[str, ColumnDataSource]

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
#: Height of a plot [px].
PLOT_HEIGHT = 360
#: Most points of the 3D trajectory sent to the browser [-] (plotly's 3D is slow beyond a few thousand).
MAX_3D_POINTS = 1500
TOOLS = "pan,wheel_zoom,box_zoom,reset,save"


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


def _xy(x: Any, y: Any) -> dict[str, Any]:
    return {"x": np.asarray(x, dtype=float), "y": np.asarray(y, dtype=float)}


# -- data (pure, computed off the event loop) --------------------------------------------------------------------
def waveform_data(result: CardanResult) -> Data:
    """Lateral (drive disc X, Y in mm) and torsional (phi1, phi2 in rad) waveforms of the whole record."""
    t, x1, y1, p1, p2 = decimated(
        result.t, m_to_mm(np.asarray(result.x1)), m_to_mm(np.asarray(result.y1)), result.torsion_drive,
        result.torsion_driven,
    )  # fmt: skip
    return {"wave_x": _xy(t, x1), "wave_y": _xy(t, y1), "tors_1": _xy(t, p1), "tors_2": _xy(t, p2)}


def _shown_band(frequency: FloatArray, shaft: float) -> npt.NDArray[np.bool_]:
    return np.asarray((frequency > 0.0) & (frequency <= MAX_ORDER_SHOWN * shaft))


def spectrum_data(
    analysis: SignalAnalysis, healthy: SignalAnalysis | None = None, other: SignalAnalysis | None = None
) -> Data:
    """Amplitude spectra (flat-top window) 0-4X in the signal's display unit, floored for the log axis.

    Sources ``spec_this``, ``spec_healthy`` (no crack), ``spec_other`` (fluid switched), ``spec_orders`` (the
    1X/2X/3X peaks) and ``spec_lines`` (dotted order lines).
    """
    convert = to_display(analysis.signal)
    spec = analysis.spectrum
    band = _shown_band(spec.frequency, analysis.shaft_frequency)
    amp = convert(np.asarray(spec.amplitude[band]))
    top = float(np.nanmax(amp)) if amp.size and np.nanmax(amp) > 0 else 1.0
    floor = LOG_FLOOR * top

    def line(a: SignalAnalysis | None) -> dict[str, Any]:
        if a is None:
            return _xy([], [])
        b = _shown_band(a.spectrum.frequency, a.shaft_frequency)
        return _xy(a.spectrum.frequency[b], np.maximum(convert(np.asarray(a.spectrum.amplitude[b])), floor))

    orders = np.array([k * analysis.shaft_frequency for k in ORDERS])
    return {
        "spec_this": _xy(spec.frequency[band], np.maximum(amp, floor)),
        "spec_healthy": line(healthy),
        "spec_other": line(other),
        "spec_orders": _xy(orders, np.maximum(convert(analysis.order_amplitudes), floor)),
        "spec_lines": {"x0": orders, "x1": orders, "y0": np.full(orders.size, floor), "y1": np.full(orders.size, top)},
    }


def _columns(n: int) -> slice:
    return slice(None, None, max(1, int(np.ceil(n / MAX_TF_COLUMNS))))


def _image(t: FloatArray, f: FloatArray, values: FloatArray) -> dict[str, Any]:
    """One Bokeh image (rows = ascending frequency) spanning its cell centres' extent."""
    dt = float(t[1] - t[0]) if t.size > 1 else 1.0
    df = float(f[1] - f[0]) if f.size > 1 else 1.0
    return {
        "image": [np.ascontiguousarray(values, dtype=float)],
        "x": [float(t[0]) - dt / 2],
        "y": [float(f[0]) - df / 2],
        "dw": [float(t[-1] - t[0]) + dt],
        "dh": [float(f[-1] - f[0]) + df],
    }


def spectrogram_data(analysis: SignalAnalysis) -> Data:
    """STFT magnitude (dB re the largest cell, 0-4X) in simulation time, and the 1X/2X/3X order lines."""
    stft = analysis.stft
    band = np.asarray(stft.frequency <= MAX_ORDER_SHOWN * analysis.shaft_frequency)
    mag = np.asarray(stft.magnitude[band])
    ref = float(mag.max()) if mag.size and mag.max() > 0 else 1.0
    db = 20.0 * np.log10(np.maximum(mag / ref, 10.0 ** (-STFT_RANGE_DB / 20.0)))
    time = np.asarray(stft.time) + float(analysis.t[0])  # slice centres from the window start -> simulation time
    out: Data = {"stft_image": _image(time, np.asarray(stft.frequency[band]), db)}
    for i, _order in enumerate(ORDERS):
        line = stft.order_lines[i] if i < len(stft.orders) else np.zeros(0)
        out[f"stft_{i + 1}X"] = _xy(time[: len(line)], line)
    return out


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


def squeeze_data(sq: SqueezeAnalysis) -> Data:
    """Synchrosqueezed |T| / max (0-4X, uniform display rows, decimated columns), its ridge and the band IF."""
    band = np.asarray((sq.frequency > 0.0) & (sq.frequency <= MAX_ORDER_SHOWN * sq.shaft_frequency))
    cols = _columns(sq.time.size)
    freq, rows = uniform_rows(np.asarray(sq.frequency[band]))
    mag = sq.magnitude[band][rows][:, cols]
    ref = float(mag.max()) if mag.size and mag.max() > 0 else 1.0
    t, f = decimated(sq.ridge.time, sq.ridge.frequency)
    inst = decimated(sq.if_index.time, sq.if_index.frequency) if sq.if_index is not None else [[], []]
    return {
        "ssq_image": _image(np.asarray(sq.time[cols]), freq, mag / ref),
        "ssq_ridge": _xy(t, f),
        "ssq_if": _xy(*inst),
    }


def orbit_data(result: CardanResult, orbit: OrbitAnalysis | None = None) -> Data:
    """Drive-disc orbit in mm (Y across, X up): the whole record, the steady half, the keyphasor marks.

    ``orbit_frame`` holds the square limits of the steady half (``y0, y1`` across, ``x0, x1`` up).
    """
    x_mm, y_mm = m_to_mm(np.asarray(result.x1)), m_to_mm(np.asarray(result.y1))
    window = steady_window(result)
    x, y = decimated(x_mm, y_mm)
    xs, ys = decimated(x_mm[window], y_mm[window])
    ylim, xlim = _square_limits(ys, xs)  # framed on the steady orbit; the start-up transient may leave it
    marks = orbit.marks if orbit is not None else None
    mx, my = (m_to_mm(np.asarray(marks.x)), m_to_mm(np.asarray(marks.y))) if marks is not None else ([], [])
    return {
        "orbit_all": _xy(y, x),
        "orbit_steady": _xy(ys, xs),
        "orbit_marks": _xy(my, mx),
        "orbit_frame": {"y0": [ylim[0]], "y1": [ylim[1]], "x0": [xlim[0]], "x1": [xlim[1]]},
    }


def full_data(orbit: OrbitAnalysis) -> Data:
    """Full spectrum of the drive-disc orbit: forward (+f) and backward (-f) whirl radii in mm, +-4X, floored."""
    full = orbit.full
    f, r = np.asarray(full.signed_frequency), m_to_mm(np.asarray(full.signed_amplitude))
    band = np.abs(f) <= MAX_ORDER_SHOWN * orbit.shaft_frequency
    f, r = f[band], r[band]
    top = float(r.max()) if r.size and r.max() > 0 else 1.0
    r = np.maximum(r, LOG_FLOOR * top)
    orders = np.array([s * k * orbit.shaft_frequency for k in ORDERS for s in (-1, 1)])
    lines = {"x0": orders, "x1": orders, "y0": np.full(orders.size, LOG_FLOOR * top), "y1": np.full(orders.size, top)}
    return {"full_fwd": _xy(f[f >= 0], r[f >= 0]), "full_bwd": _xy(f[f <= 0], r[f <= 0]), "full_lines": lines}


def live_data(views: LiveViews) -> Data:
    """Every live view's data for one computed settings value."""
    return {
        **spectrum_data(views.analysis, views.healthy, views.other_fluid),
        **waveform_data(views.result),
        **spectrogram_data(views.analysis),
        **orbit_data(views.result, views.orbit),
        **full_data(views.orbit),
    }


def live_labels(views: LiveViews) -> dict[str, str]:
    """Texts that follow the settings: the spectrum's amplitude axis and title, the other-fluid legend."""
    label = SIGNALS[views.analysis.signal]
    return {
        "spectrum_axis": f"amplitude of {label}",
        "spectrum_title": f"Spectrum of {label.split(' [')[0]}",
        "other": "same rotor in air" if views.settings.fluid else "same rotor in fluid",
    }


# -- figures (built once per page over its sources) -------------------------------------------------------------
def empty_sources(data: Data) -> dict[str, ColumnDataSource]:
    """One ColumnDataSource per source name of ``data``, holding that data (Bokeh name ``cardan_<name>``)."""
    return app_plots.sources(data, prefix="cardan_")


def _figure(title: str, x_label: str, y_label: str, **kwargs: Any) -> Any:
    kw: dict[str, Any] = {"height": PLOT_HEIGHT, "sizing_mode": "stretch_width", "tools": TOOLS}
    kw.update(kwargs)
    kw = {k: v for k, v in kw.items() if v is not None}
    fig = figure(title=title, x_axis_label=x_label, y_axis_label=y_label, **kw)
    fig.toolbar.logo = None
    return browser_ranges(fig)


def spectrum_figure(src: Sources) -> Any:
    """Log amplitude spectrum with the healthy and the other-fluid rotors, order marks and lines."""
    fig = _figure("Spectrum", "frequency f [Hz]", "amplitude", y_axis_type="log")
    fig.segment("x0", "y0", "x1", "y1", source=src["spec_lines"], color="gray", alpha=0.5, line_dash="dotted")
    fig.line("x", "y", source=src["spec_healthy"], color="gray", line_dash="dashed", line_width=1.5,
             legend_label="healthy rotor")  # fmt: skip
    fig.line("x", "y", source=src["spec_other"], color="#ff7f0e", line_dash="dotted", line_width=1.5,
             legend_label="same rotor, fluid switched")  # fmt: skip
    fig.line("x", "y", source=src["spec_this"], color="#1f77b4", line_width=2, legend_label="this rotor")
    fig.scatter("x", "y", source=src["spec_orders"], size=9, color="black", legend_label="1X, 2X, 3X")
    app_plots.clickable_legend(fig, "top_right")
    return fig


def waveform_figures(src: Sources) -> tuple[Any, Any]:
    """Lateral and torsional waveforms on one shared time axis."""
    lateral = _figure("Lateral waveforms", "time t [s]", "disc displacement [mm]", height=PLOT_HEIGHT - 100)
    lateral.line("x", "y", source=src["wave_x"], color="#1f77b4", legend_label="drive disc X")
    lateral.line("x", "y", source=src["wave_y"], color="#ff7f0e", legend_label="drive disc Y")
    torsion = _figure("Torsional waveforms", "time t [s]", "torsional deflection [rad]", height=PLOT_HEIGHT - 100,
                      x_range=lateral.x_range)  # fmt: skip
    torsion.line("x", "y", source=src["tors_1"], color="#2ca02c", legend_label="drive shaft φ₁")
    torsion.line("x", "y", source=src["tors_2"], color="#9467bd", legend_label="driven shaft φ₂")
    for fig in (lateral, torsion):
        app_plots.clickable_legend(fig, "top_right")
    return lateral, torsion


def _image_figure(title: str, source: ColumnDataSource, mapper: LinearColorMapper, bar_title: str) -> Any:
    fig = _figure(title, "time t, analysed half [s]", "frequency f [Hz]")
    fig.image(image="image", x="x", y="y", dw="dw", dh="dh", source=source, color_mapper=mapper)
    fig.add_layout(ColorBar(color_mapper=mapper, title=bar_title, width=10), "right")
    return fig


def spectrogram_figure(src: Sources) -> Any:
    """STFT image in dB with the dashed 1X/2X/3X order lines."""
    mapper = LinearColorMapper(palette="Viridis256", low=-STFT_RANGE_DB, high=0.0)
    fig = _image_figure("Spectrogram (STFT) with order lines", src["stft_image"], mapper, "dB re max")
    for i, _order in enumerate(ORDERS):
        fig.line("x", "y", source=src[f"stft_{i + 1}X"], color=ORDER_COLOURS[i], line_dash="dashed", line_width=2,
                 legend_label=f"{i + 1}X")  # fmt: skip
    app_plots.clickable_legend(fig, "top_right")
    return fig


def squeeze_figure(src: Sources) -> Any:
    """Synchrosqueezed image with its ridge and the band-passed IF."""
    mapper = LinearColorMapper(palette="Magma256", low=0.0, high=1.0)
    fig = _image_figure("Synchrosqueezed wavelet transform and its ridge", src["ssq_image"], mapper, "|T| / max")
    fig.line("x", "y", source=src["ssq_ridge"], color="cyan", line_width=2, legend_label="IF ridge")
    fig.line("x", "y", source=src["ssq_if"], color="white", line_width=1, legend_label="IF, 0.5X-3.5X band")
    app_plots.clickable_legend(fig, "top_right")
    return fig


def orbit_figure(src: Sources) -> Any:
    """Square-framed orbit (X up, gravity down the page) with the keyphasor marks."""
    frame = src["orbit_frame"].data
    fig = _figure(
        "Orbit of the drive disc",
        "Y, horizontal [mm]",
        "X, vertical (gravity down) [mm]",
        height=None,
        sizing_mode="fixed",
        frame_width=ORBIT_FRAME,
        frame_height=ORBIT_FRAME,
        x_range=Range1d(frame["y0"][0], frame["y1"][0]),
        y_range=Range1d(frame["x1"][0], frame["x0"][0]),
    )  # fmt: skip  (inverted: gravity down)
    fig.line("x", "y", source=src["orbit_all"], color="#9ecae1", line_width=1, legend_label="from start")
    fig.line("x", "y", source=src["orbit_steady"], color="#08519c", line_width=2, legend_label="steady half")
    fig.scatter("x", "y", source=src["orbit_marks"], color="#d62728", size=7, legend_label="keyphasor (θ₁ = 0)")
    app_plots.clickable_legend(fig, "top_right")
    return fig


def set_orbit_frame(fig: Any, frame: Mapping[str, Any]) -> None:
    """Square limits of a new orbit (X inverted so that gravity points down the page)."""
    fig.x_range.update(start=frame["y0"][0], end=frame["y1"][0])
    fig.y_range.update(start=frame["x1"][0], end=frame["x0"][0])


def full_figure(src: Sources) -> Any:
    """Log full spectrum: forward and backward whirl radii, order lines at +-1X, 2X, 3X."""
    fig = _figure("Full spectrum of the drive-disc orbit", "whirl frequency f (− backward, + forward) [Hz]",
                  "whirl radius [mm]", y_axis_type="log")  # fmt: skip
    fig.segment("x0", "y0", "x1", "y1", source=src["full_lines"], color="gray", alpha=0.5, line_dash="dotted")
    fig.line("x", "y", source=src["full_fwd"], color="#1f77b4", line_width=2, legend_label="forward whirl")
    fig.line("x", "y", source=src["full_bwd"], color="#ff7f0e", line_width=2, legend_label="backward whirl")
    app_plots.clickable_legend(fig, "top_right")
    return fig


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
        "x": t,
        "y": y,
        "z": x,
        "line": {"color": "#08519c", "width": 4},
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
