"""Pure functions from analysis results (SI) to plot data (display units: rpm, mm, Hz), and the Bokeh figures.

Each ``*_data`` function takes results of ``rotorlab`` and returns plain column data, ``{source name:
{column: 1-D array}}``; tests check that it is the computed data. Each ``*_figure`` function draws a figure
from ColumnDataSources holding that data; a view keeps the figure and, on a change, only assigns new data to
its sources (``source.data = ...``), which Bokeh sends as one small patch: no figure is rebuilt, the user's
zoom is kept. Column names are unique per view (``campbell_*``, ``forced_*``, ``orbit_*``...), so the
browser tests and the latency benchmark find a view's data in the page. Every figure keeps Bokeh's save tool
(PNG export) in its toolbar.

HoloViews was used here before: its update of one overlay cost 50-100 ms of server time per plot, four plots
per slider step (the Campbell-diagram target is 150 ms from key press to paint); a data assignment costs
about 1 ms.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt
from bokeh.models import (
    ColorBar,
    ColumnDataSource,
    CustomJS,
    DataRange1d,
    GlyphRenderer,
    LinearColorMapper,
    NumeralTickFormatter,
    Range1d,
)
from bokeh.plotting import figure

from app.units import m_to_mm, rad_s_to_rpm
from rotorlab.analyses.delaval import DeLavalEigenResult, DeLavalForcedResult, DeLavalTimeResult

FloatArray = npt.NDArray[np.float64]
Columns = dict[str, Any]
Data = dict[str, Columns]

#: Tick labels of speed and frequency axes in rpm: 43,500 rather than 4.350e+4 (the numeral format).
THOUSANDS_FORMAT = "0,0"


def thousands() -> NumeralTickFormatter:
    """A new rpm tick formatter for one plot: a Bokeh model belongs to one document, so a module-level instance
    shared by two sessions fails in the second ("Models must be owned by only a single document")."""
    return NumeralTickFormatter(format=THOUSANDS_FORMAT)


#: Most points drawn for one 2-D time trace [-] and for the 3-D trajectory (software WebGL redraws every
#: vertex, ~0.1 ms each here) [-].
MAX_TRACE_POINTS = 4000
MAX_3D_POINTS = 1500
#: Share of the Campbell y-range above the highest plotted frequency or speed [-].
HEADROOM = 1.15
PLOT_HEIGHT = 340
ORBIT_SIZE = 400
TRAJECTORY_HEIGHT = 420
#: Revolutions at the end of a time response drawn as its steady orbit [-].
STEADY_REVOLUTIONS = 2
TOOLS = "pan,wheel_zoom,box_zoom,reset,save,hover"
HEALTHY = {"color": "#7f7f7f", "line_dash": "dashed", "line_width": 1.5}
BLUE, ORANGE, GREEN, RED, PURPLE = "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd"
#: Forced-response coordinates in the rotating frame: (column suffix, axis label).
FORCED_COMPONENTS: tuple[tuple[str, str], ...] = (
    ("xi", "ξ amplitude, normal to the crack edge [mm]"),
    ("eta", "η amplitude, along the crack edge [mm]"),
    ("u", "u amplitude, axial [mm]"),
)


def _xy(prefix: str, x: Any, y: Any) -> Columns:
    return {f"{prefix}_x": np.asarray(x, dtype=float), f"{prefix}_y": np.asarray(y, dtype=float)}


def gapped(lines: Any) -> FloatArray:
    """The rows of ``lines`` (m lines of n points) as one array of m (n + 1) values, each line ended by a NaN:
    one Plotly trace of m lines (a NaN is a gap, ``connectgaps`` is off by default). A float array rather than
    a list with None gaps: Panel sends a trace's arrays as binary columns, while a list stays in the model's
    JSON, which Bokeh walks twice on every change (the FE mode shape: 19.6 -> 8.9 ms a change with its patch
    message, 53 -> 15 kB; in-process, warm)."""
    rows = np.atleast_2d(np.asarray(lines, dtype=float))
    return np.hstack([rows, np.full((rows.shape[0], 1), np.nan)]).ravel()


def joined(x: FloatArray, columns: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Concatenate the curves ``(x, columns[:, j])`` into one line broken by NaN between branches."""
    return gapped(np.broadcast_to(x, columns.T.shape)), gapped(columns.T)


def same_figure(a: Any, b: Any) -> bool:
    """Whether two Plotly figure dictionaries (or parts of them) are equal, their arrays by value, NaN equal to
    NaN (``==`` of two dictionaries holding arrays has no truth value)."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same_figure(a[k], b[k]) for k in a)
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and same_column(a, b)
    if isinstance(a, list | tuple) and isinstance(b, list | tuple):
        return len(a) == len(b) and all(same_figure(u, v) for u, v in zip(a, b, strict=True))
    return bool(a == b)


def finite(*arrays: Any) -> bool:
    """Whether every value of every array is finite (results with NaN or inf are never plotted)."""
    return all(bool(np.isfinite(np.asarray(a, dtype=complex if np.iscomplexobj(a) else float)).all()) for a in arrays)


# -- Campbell diagram ----------------------------------------------------------------------------------------------
def campbell_ylim(eig: DeLavalEigenResult) -> float:
    """Half-height of the diagram [rpm]: the bending curves and the diagonals, and the axial pair if reached."""
    speed = rad_s_to_rpm(np.asarray(eig.speeds, dtype=float))
    frequency = rad_s_to_rpm(np.asarray(eig.stationary_frequencies, dtype=float))
    axial = np.asarray(eig.axial_mode)
    bending = np.abs(frequency[~axial])
    ymax = HEADROOM * max(float(speed.max()), float(bending.max()) if bending.size else 0.0, 1.0)
    lowest_axial = float(np.abs(frequency[axial]).min()) if axial.any() else np.inf
    if lowest_axial < ymax:
        ymax = HEADROOM * float(np.abs(frequency).max())
    return ymax


def _campbell_lines(eig: DeLavalEigenResult, prefix: str = "campbell") -> Data:
    speed = rad_s_to_rpm(np.asarray(eig.speeds, dtype=float))
    frequency = rad_s_to_rpm(np.asarray(eig.stationary_frequencies, dtype=float))
    axial, physical = np.asarray(eig.axial_mode), np.asarray(eig.physical_branch)
    out: Data = {}
    for name, mask in (("whirl", ~axial & physical), ("mirror", ~axial & ~physical), ("axial", axial)):
        x, y = joined(speed, np.where(mask, frequency, np.nan))
        out[name] = {f"{prefix}_speed": x, f"{prefix}_frequency": y}
    return out


def campbell_data(eig: DeLavalEigenResult, healthy: DeLavalEigenResult | None = None) -> Data:
    """Columns of the Campbell-type diagram of paper 000 Figure 4, in rpm (cycles per minute).

    ``whirl``, ``mirror``, ``axial``: the six curves ``lambda = lambda_0 + Omega`` split into the physical
    bending whirls, their mirror branches and the longitudinal pair, each one line broken by NaN;
    ``diagonals``: ``lambda = +-Omega``; ``critical``: forward (on ``+Omega``) and backward (on ``-Omega``)
    critical speeds; ``bands``: unstable speed intervals; ``healthy``: the uncracked rotor's bending whirls
    (empty without ``healthy``).
    """
    speed = rad_s_to_rpm(np.asarray(eig.speeds, dtype=float))
    top = float(speed.max())
    out = _campbell_lines(eig)
    out["diagonals"] = {"campbell_speed": np.array([0.0, top, np.nan, 0.0, top]),
                        "campbell_frequency": np.array([0.0, top, np.nan, 0.0, -top])}  # fmt: skip
    forward = rad_s_to_rpm(np.asarray(eig.critical_speeds, dtype=float))
    backward = rad_s_to_rpm(np.asarray(eig.backward_critical_speeds, dtype=float))
    out["critical"] = {"campbell_speed": np.concatenate([forward, backward]),
                       "campbell_frequency": np.concatenate([forward, -backward])}  # fmt: skip
    bands = np.asarray([(rad_s_to_rpm(lo), rad_s_to_rpm(hi)) for lo, hi in eig.bands], dtype=float).reshape(-1, 2)
    out["bands"] = {"campbell_band_start": bands[:, 0], "campbell_band_end": bands[:, 1]}
    if healthy is None:
        out["healthy"] = {"campbell_speed": np.zeros(0), "campbell_frequency": np.zeros(0)}
    else:
        out["healthy"] = _campbell_lines(healthy)["whirl"]
    return out


def _figure(title: str, x_label: str, y_label: str, **kwargs: Any) -> Any:
    opts: dict[str, Any] = {"sizing_mode": "stretch_width", "height": PLOT_HEIGHT, "tools": TOOLS}
    opts.update(kwargs)
    fig = figure(title=title, x_axis_label=x_label, y_axis_label=y_label, **opts)
    fig.toolbar.logo = None
    return browser_ranges(fig)


def browser_ranges(fig: Any) -> Any:
    """``fig`` with its automatic ranges (``DataRange1d``) kept in the browser: not synced back to the server.

    BokehJS fits a ``DataRange1d`` to the new data at each paint and, the model being synced, sends the new
    ``start`` and ``end`` back: one message per figure and change, which the server applies to its copy of the
    document, on its event loop, while the step's slower views wait to go out. A damping step of the de Laval
    page sent three (the forced response's figures) while its stability map was ready to be sent. The server
    never reads or sets a ``DataRange1d``'s ends (those it sets are ``Range1d``), so it need not know them;
    the user's zoom and pan stay in the browser as before (a ``DataRange1d`` stops following the data once
    they are used, until the reset tool). Figures that share a range share its model, so this holds for both.
    """
    for axis_range in (fig.x_range, fig.y_range):
        if isinstance(axis_range, DataRange1d):
            axis_range.syncable = False
    return fig


def _legend(fig: Any, location: str = "top_left") -> None:
    clickable_legend(fig, location, font_size="11px")


def clickable_legend(fig: Any, location: str, *, background_alpha: float | None = 0.7,
                     font_size: str | None = None) -> None:  # fmt: skip
    """Finish ``fig``'s legends, once its curves are all added: at ``location``, an entry's click hides its curve,
    the background ``background_alpha`` opaque and the labels ``font_size`` (None: Bokeh's), and the entries drawn
    from stand-ins (:func:`legend_of_stand_ins`: new data do not rebuild the legend in the browser)."""
    fig.legend.location, fig.legend.click_policy = location, "hide"
    if background_alpha is not None:
        fig.legend.background_fill_alpha = background_alpha
    if font_size is not None:
        fig.legend.label_text_font_size = font_size
    legend_of_stand_ins(fig)


#: The tag of a legend's stand-in renderer (:func:`legend_of_stand_ins`); its second tag is the id of the renderer
#: it stands in for.
STAND_IN = "legend stand-in"
#: A stand-in's visibility, clicked in its legend, given to the renderer it stands in for (found by its id).
_FOLLOW_STAND_IN = """
const renderer = cb_obj.document?.get_model_by_id(cb_obj.tags[1]);
if (renderer != null && renderer.visible != cb_obj.visible) renderer.visible = cb_obj.visible;
"""


def legend_of_stand_ins(fig: Any) -> None:
    """Let ``fig``'s legends draw their entries from stand-ins, so that new data do not redraw the legends.

    BokehJS (3.9) rebuilds a legend's entries, a canvas and DOM elements each, whenever anything reachable from
    its items changes, the data sources of their renderers included: every slider step rebuilt every legend of
    the plots it updated (on the de Laval page 70 % of the time the browser took to apply a step's message).
    Each entry's renderers are replaced by stand-ins that share their glyphs (the same marks in the legend) but
    draw from one empty source of the figure's own, which never changes; the stand-ins are drawn (nothing) and
    ranged (no bounds) with the plot. Clicking an entry hides its stand-ins, and one callback of the figure
    gives their visibility to the renderers they stand in for, which it finds by id: a reference to them would
    make the legend reach their data again. (The app never sets a renderer's visibility itself: the legend
    shows the stand-ins'.) Call it once the legend's renderers are all added; a renderer added later enters
    the legend as usual.
    """
    originals = [
        renderer
        for legend in fig.legend
        for item in legend.items
        for renderer in item.renderers
        if isinstance(renderer, GlyphRenderer) and STAND_IN not in renderer.tags
    ]
    if not originals:
        return
    empty = ColumnDataSource({name: [] for r in originals for name in r.data_source.column_names})
    follow = CustomJS(code=_FOLLOW_STAND_IN)
    stand_ins: dict[str, GlyphRenderer] = {}
    for renderer in originals:
        stand_in = GlyphRenderer(glyph=renderer.glyph, data_source=empty, visible=renderer.visible,
                                 tags=[STAND_IN, renderer.id])  # fmt: skip
        stand_in.js_on_change("visible", follow)
        stand_ins[renderer.id] = stand_in
    fig.renderers.extend(stand_ins.values())
    for legend in fig.legend:
        for item in legend.items:
            item.renderers = [stand_ins.get(r.id, r) for r in item.renderers]


def campbell_figure(src: dict[str, ColumnDataSource]) -> Any:
    """The Campbell diagram drawn from the sources of :func:`campbell_data` (same keys)."""
    fig = _figure(
        "Eigenvalues vs spin speed (paper 000, Fig. 4)",
        "spin speed Ω [rpm]",
        "frequency λ, stationary frame [cpm]",
        x_range=Range1d(0.0, 1.0),
        y_range=Range1d(-1.0, 1.0),
    )
    xy = {"x": "campbell_speed", "y": "campbell_frequency"}
    fig.vstrip(x0="campbell_band_start", x1="campbell_band_end", source=src["bands"], color=RED, alpha=0.18,
               legend_label="unstable")  # fmt: skip
    fig.line(source=src["diagonals"], color="gray", line_dash="dashed", line_width=1.5, legend_label="λ = ±Ω", **xy)
    fig.line(source=src["healthy"], legend_label="healthy rotor", **HEALTHY, **xy)
    fig.line(source=src["mirror"], color=BLUE, alpha=0.35, line_width=1, legend_label="bending, mirror branch", **xy)
    fig.line(source=src["whirl"], color=BLUE, line_width=2.5, legend_label="bending whirl", **xy)
    fig.line(source=src["axial"], color=ORANGE, line_width=2.5, legend_label="longitudinal", **xy)
    fig.scatter(source=src["critical"], marker="diamond", size=11, color="black", legend_label="critical speeds", **xy)
    for axis in (fig.xaxis, fig.yaxis):
        axis.formatter = thousands()
    _legend(fig)
    fig.add_layout(fig.legend[0], "right")
    return fig


def set_campbell_ranges(fig: Any, eig: DeLavalEigenResult) -> None:
    """Axes of the Campbell figure for ``eig``: the sweep and the half-height of :func:`campbell_ylim`."""
    speed = rad_s_to_rpm(np.asarray(eig.speeds, dtype=float))
    ymax = campbell_ylim(eig)
    fig.x_range.update(start=float(speed.min()), end=float(speed.max()))
    fig.y_range.update(start=-ymax, end=ymax)


# -- stability map -------------------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True, kw_only=True)
class StabilityMap:
    """Largest eigenvalue real part over a grid of spin speed x crack depth.

    Attributes
    ----------
    speeds : ndarray, shape (n,)
        Spin speeds [rad/s].
    depths : ndarray, shape (m,)
        Crack depths a/D [-].
    growth : ndarray, shape (m, n)
        Largest real part of the eigenvalues at each depth and speed [1/s]; > 0 unstable.
    bands : ndarray, shape (k, 3)
        Unstable speed intervals with their edges refined by bisection: rows (depth [-], start, end [rad/s]);
        they stay visible where a band is narrower than the grid step.
    """

    speeds: FloatArray
    depths: FloatArray
    growth: FloatArray
    bands: FloatArray = field(default_factory=lambda: np.zeros((0, 3)))


def stability_data(smap: StabilityMap, depth: float) -> Data:
    """Columns of the stability map (image of the growth rate [1/s], speeds in rpm) and the current depth's line."""
    speed = rad_s_to_rpm(np.asarray(smap.speeds, dtype=float))
    depths = np.asarray(smap.depths, dtype=float)
    dx = float(speed[1] - speed[0]) if speed.size > 1 else 1.0
    dy = float(depths[1] - depths[0]) if depths.size > 1 else 0.01
    image = {
        "stability_growth": [np.asarray(smap.growth, dtype=float)],
        "stability_x": [float(speed[0]) - dx / 2],
        "stability_y": [float(depths[0]) - dy / 2],
        "stability_dw": [float(speed[-1] - speed[0]) + dx],
        "stability_dh": [float(depths[-1] - depths[0]) + dy],
    }
    line = {"stability_speed": np.array([speed[0], speed[-1]]), "stability_depth": np.array([depth, depth])}
    bands = np.asarray(smap.bands, dtype=float).reshape(-1, 3)
    quads = {
        "stability_band_start": rad_s_to_rpm(bands[:, 1]),
        "stability_band_end": rad_s_to_rpm(bands[:, 2]),
        "stability_band_bottom": bands[:, 0] - dy / 2,
        "stability_band_top": bands[:, 0] + dy / 2,
    }
    return {"map": image, "depth": line, "bands": quads}


#: Colour scale of the stability map: growth rates beyond this are saturated [1/s].
GROWTH_SCALE = 2.0


def stability_figure(src: dict[str, ColumnDataSource]) -> Any:
    """Growth rate over speed x depth: red where unstable (the open crack's bands), blue where it decays."""
    fig = _figure(
        "Stability map: largest Re λ over speed × crack depth",
        "spin speed Ω [rpm]",
        "crack depth a/D [-]",
        tools="pan,wheel_zoom,box_zoom,reset,save",
        x_range=Range1d(0.0, 1.0),
        y_range=Range1d(-0.0125, 0.5125),
    )
    palette = _diverging()
    mapper = LinearColorMapper(palette=palette, low=-GROWTH_SCALE, high=GROWTH_SCALE)
    fig.image(image="stability_growth", x="stability_x", y="stability_y", dw="stability_dw", dh="stability_dh",
              source=src["map"], color_mapper=mapper)  # fmt: skip
    fig.quad(left="stability_band_start", right="stability_band_end", bottom="stability_band_bottom",
             top="stability_band_top", source=src["bands"], fill_color=RED, fill_alpha=0.8, line_color="#67000d",
             legend_label="unstable band (exact edges)")  # fmt: skip
    fig.line(x="stability_speed", y="stability_depth", source=src["depth"], color="black", line_width=2,
             line_dash="dotted", legend_label="current crack depth")  # fmt: skip
    fig.add_layout(ColorBar(color_mapper=mapper, title="Re λ [1/s]", width=12), "right")
    fig.xaxis.formatter = thousands()
    _legend(fig)
    return fig


def _diverging() -> list[str]:
    """Blue (decaying) - white (neutral) - red (growing), 21 colours."""
    out = []
    for s in np.linspace(-1.0, 1.0, 21):
        if s < 0:
            r = g = int(255 * (1 + s * 0.8))
            b = 255
        else:
            r = 255
            g = b = int(255 * (1 - s * 0.85))
        out.append(f"#{r:02x}{g:02x}{b:02x}")
    return out


# -- forced response -----------------------------------------------------------------------------------------------
def _positive(values: FloatArray) -> FloatArray:
    """Amplitudes in mm; zero and unbounded (undamped resonance) entries as NaN, not drawable on a log axis."""
    out = m_to_mm(np.asarray(values, dtype=float))
    return np.where(np.isfinite(out) & (out > 0.0), out, np.nan)


def forced_data(fr: DeLavalForcedResult, component: int, healthy: DeLavalForcedResult | None = None) -> Data:
    """Columns of one rotating-frame amplitude (0 = xi, 1 = eta, 2 = u) vs speed [rpm], in mm.

    Unbalance response (paper 000 eqs. 3.7-3.8, Figure 5) and disc-weight response (eqs. 3.9-3.12, Figure 6),
    the healthy rotor's (empty without ``healthy``), and the weight's resonance speeds when in range: the
    sub-critical speed (eq. 3.13) and the longitudinal one.
    """
    speed = rad_s_to_rpm(np.asarray(fr.speeds, dtype=float))

    def curve(values: FloatArray | None) -> Columns:
        if values is None:
            return {"forced_speed": np.zeros(0), "forced_amplitude": np.zeros(0)}
        return {"forced_speed": speed, "forced_amplitude": _positive(values)}

    marks = [rad_s_to_rpm(float(fr.subcritical_speed)), rad_s_to_rpm(float(fr.longitudinal_speed))]
    shown = np.array([m for m in marks if speed.size and speed.min() <= m <= speed.max()], dtype=float)
    return {
        "unbalance": curve(fr.unbalance[:, component]),
        "weight": curve(fr.gravity[:, component]),
        "healthy_unbalance": curve(None if healthy is None else healthy.unbalance[:, component]),
        "healthy_weight": curve(None if healthy is None else healthy.gravity[:, component]),
        "marks": {"forced_resonance": shown},
    }


def forced_figure(src: dict[str, ColumnDataSource], component: int, *, legend: bool = True) -> Any:
    """Amplitude of one coordinate vs spin speed, log scale, from the sources of :func:`forced_data`."""
    label = FORCED_COMPONENTS[component][1]
    fig = _figure(label.split(" [")[0], "spin speed Ω [rpm]", label, y_axis_type="log", height=PLOT_HEIGHT - 40)
    xy = {"x": "forced_speed", "y": "forced_amplitude"}
    fig.line(source=src["healthy_unbalance"], legend_label="healthy: unbalance", **{**HEALTHY, "color": BLUE}, **xy)
    fig.line(source=src["healthy_weight"], legend_label="healthy: weight", **{**HEALTHY, "color": ORANGE}, **xy)
    fig.line(source=src["unbalance"], color=BLUE, line_width=2, legend_label="unbalance", **xy)
    fig.line(source=src["weight"], color=ORANGE, line_width=2, legend_label="disc weight", **xy)
    fig.vspan(x="forced_resonance", source=src["marks"], color="gray", line_dash="dashed",
              legend_label="resonances of the weight")  # fmt: skip
    fig.xaxis.formatter = thousands()
    _legend(fig)
    fig.legend.visible = legend
    return fig


# -- time response -------------------------------------------------------------------------------------------------
def _step(n: int, most: int) -> int:
    return max(1, int(np.ceil(n / most)))


def decimated(*series: Any, most: int = MAX_TRACE_POINTS) -> list[FloatArray]:
    """Every k-th sample of each series, k chosen so that at most ``most`` remain (the time traces of all pages)."""
    step = _step(len(series[0]), most)
    return [np.asarray(s, dtype=float)[::step] for s in series]


def steady_mask(tr: DeLavalTimeResult) -> npt.NDArray[np.bool_]:
    """Samples of the last STEADY_REVOLUTIONS revolutions (all samples at zero speed or if shorter)."""
    t = np.asarray(tr.t, dtype=float)
    if tr.speed <= 0.0:
        return np.ones(t.shape, dtype=bool)
    return np.asarray(t >= t[-1] - STEADY_REVOLUTIONS * 2.0 * np.pi / tr.speed)


def square_limits(a: FloatArray, b: FloatArray) -> tuple[tuple[float, float], tuple[float, float]]:
    """Axis limits of equal span around the data, so a square frame draws both axes to the same scale."""
    if not (a.size and np.isfinite(a).any() and np.isfinite(b).any()):
        return (-1.0, 1.0), (-1.0, 1.0)
    lo_a, hi_a, lo_b, hi_b = np.nanmin(a), np.nanmax(a), np.nanmin(b), np.nanmax(b)
    half = 0.55 * max(hi_a - lo_a, hi_b - lo_b, 1e-9)
    mid_a, mid_b = 0.5 * (lo_a + hi_a), 0.5 * (lo_b + hi_b)
    return (float(mid_a - half), float(mid_a + half)), (float(mid_b - half), float(mid_b + half))


def _empty(*names: str) -> Columns:
    return {n: np.zeros(0) for n in names}


def orbit_data(tr: DeLavalTimeResult, analysis: Any, healthy: DeLavalTimeResult | None = None) -> Data:
    """Columns of the X-Y orbit [mm]: from rest (decimated), the last revolutions raw and filtered to 1X and 2X,
    the keyphasor marks on the raw and 1X orbits, and the healthy rotor's last revolutions.

    ``analysis`` is the :class:`app.compute.TimeAnalysis` of ``tr``.
    """
    x_mm, y_mm = m_to_mm(np.asarray(tr.x, dtype=float)), m_to_mm(np.asarray(tr.y, dtype=float))
    last = steady_mask(tr)
    step = _step(x_mm.size, MAX_TRACE_POINTS)
    t_start = float(np.asarray(tr.t)[last][0])
    out: Data = {
        "path": _xy("orbit", y_mm[::step], x_mm[::step]),
        "steady": _xy("orbit", y_mm[last], x_mm[last]),
    }
    for k, filtered in zip((1, 2), analysis.filtered, strict=True):
        keep = np.asarray(filtered.time) >= t_start
        out[f"filtered_{k}x"] = _xy("orbit", m_to_mm(filtered.y[keep]), m_to_mm(filtered.x[keep]))
    marks = analysis.marks
    keep = np.asarray(marks.time) >= t_start
    out["marks"] = _xy("orbit", m_to_mm(marks.y[keep]), m_to_mm(marks.x[keep]))
    f1 = analysis.filtered[0]
    on_mark = np.isclose(np.mod(f1.angle, 2.0 * np.pi), 0.0, atol=1e-9) & (np.asarray(f1.time) >= t_start)
    out["marks_1x"] = _xy("orbit", m_to_mm(f1.y[on_mark]), m_to_mm(f1.x[on_mark]))
    if healthy is None:
        out["healthy"] = _empty("orbit_x", "orbit_y")
    else:
        h = steady_mask(healthy)
        out["healthy"] = _xy("orbit", m_to_mm(np.asarray(healthy.y)[h]), m_to_mm(np.asarray(healthy.x)[h]))
    return out


def orbit_limits(data: Data) -> tuple[tuple[float, float], tuple[float, float]]:
    """Equal-span (Y, X) limits [mm] around the steady orbit and the healthy one."""
    ys = np.concatenate([data["steady"]["orbit_x"], data["healthy"]["orbit_x"]])
    xs = np.concatenate([data["steady"]["orbit_y"], data["healthy"]["orbit_y"]])
    return square_limits(ys, xs)


def orbit_figure(src: dict[str, ColumnDataSource]) -> Any:
    """The X-Y orbit (paper 000 Figure 7a), X down (the weight points down on the screen), equal scales."""
    fig = _figure(
        "Orbit in the stationary X-Y plane (paper 000, Fig. 7a)",
        "Y, horizontal [mm]",
        "X, vertical (gravity down) [mm]",
        sizing_mode="fixed",
        width=ORBIT_SIZE + 40,
        height=ORBIT_SIZE,
        x_range=Range1d(-1.0, 1.0),
        y_range=Range1d(1.0, -1.0),  # inverted: +X (down) at the bottom
    )
    xy = {"x": "orbit_x", "y": "orbit_y"}
    fig.line(source=src["path"], color="#9ecae1", line_width=1, legend_label="from rest", **xy)
    fig.line(source=src["healthy"], legend_label="healthy rotor", **HEALTHY, **xy)
    fig.line(source=src["steady"], color="#08519c", line_width=2.5, legend_label="last revolutions (raw)", **xy)
    fig.line(source=src["filtered_1x"], color=GREEN, line_width=2, legend_label="filtered 1X", **xy)
    fig.line(source=src["filtered_2x"], color=PURPLE, line_width=2, legend_label="filtered 2X", **xy)
    fig.scatter(source=src["marks"], size=9, color="black", legend_label="keyphasor (raw)", **xy)
    fig.scatter(source=src["marks_1x"], size=9, marker="triangle", color=GREEN, legend_label="keyphasor (1X)", **xy)
    _legend(fig, "top_right")
    fig.legend.label_text_font_size = "10px"
    return fig


def set_orbit_ranges(fig: Any, data: Data) -> None:
    """Equal-span axes around the steady orbits of ``data``, X inverted."""
    (x_lo, x_hi), (y_lo, y_hi) = orbit_limits(data)
    fig.x_range.update(start=y_lo, end=y_hi)
    fig.y_range.update(start=x_hi, end=x_lo)


def trajectory_figure(tr: DeLavalTimeResult) -> dict[str, Any]:
    """Plotly figure (as a dict) of the x-y-z trajectory of the disc centre in mm (paper 000 Figure 7b).

    ``uirevision`` is constant, so a camera the user has rotated survives updates of the data; the cube
    aspect keeps the small axial motion visible next to the lateral one. At most MAX_3D_POINTS vertices.
    """
    step = _step(np.asarray(tr.t).size, MAX_3D_POINTS)
    x, y, z = (m_to_mm(np.asarray(a, dtype=float))[::step] for a in (tr.x, tr.y, tr.z))
    t = np.asarray(tr.t, dtype=float)[::step]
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


#: Highest frequency of the spectrum and spectrogram, in multiples of the rotation frequency [-] (3X and the
#: bending natural frequency, ~24 Hz, at every operating speed above ~300 rpm).
MAX_ORDER_SHOWN = 4.5
#: Lowest plotted spectral amplitude relative to the largest [-]: keeps the log axis on the lines, not on the
#: window's leakage floor (~1e-6 relative) .
SPECTRUM_FLOOR = 1e-6


def _f_max(analysis: Any) -> float:
    return float(max(MAX_ORDER_SHOWN * analysis.rotation, 40.0))


def spectrum_data(analysis: Any, healthy: Any | None = None, *, cracked: bool = True) -> Data:
    """Columns of the amplitude spectra [mm] of X, Y and (only when ``cracked``) the axial Z, over the second
    half of the record, up to MAX_ORDER_SHOWN orders; the healthy rotor's X; the 1X, 2X, 3X frequencies [Hz]."""
    f_max = _f_max(analysis)
    out: Data = {}
    floor = SPECTRUM_FLOOR * max(float(np.max(s.amplitude)) for s in analysis.spectra) * 1e3
    for name, spec, shown in zip(("x", "y", "z"), analysis.spectra, (True, True, cracked), strict=True):
        band = spec.frequency <= f_max
        amp = m_to_mm(spec.amplitude[band])
        out[name] = (
            {"spectrum_frequency": spec.frequency[band], "spectrum_amplitude": np.where(amp > floor, amp, np.nan)}
            if shown
            else _empty("spectrum_frequency", "spectrum_amplitude")
        )
    if healthy is None:
        out["healthy"] = _empty("spectrum_frequency", "spectrum_amplitude")
    else:
        spec = healthy.spectra[0]
        band = spec.frequency <= f_max
        amp = m_to_mm(spec.amplitude[band])
        out["healthy"] = {
            "spectrum_frequency": spec.frequency[band],
            "spectrum_amplitude": np.where(amp > floor, amp, np.nan),
        }
    out["orders"] = {"spectrum_order": np.array([1.0, 2.0, 3.0]) * analysis.rotation}
    return out


def spectrum_figure(src: dict[str, ColumnDataSource]) -> Any:
    """Amplitude spectra of the steady response, log scale, with the 1X, 2X, 3X frequencies marked."""
    fig = _figure("Spectrum of the response (second half of the record)", "frequency f [Hz]", "amplitude [mm]",
                  y_axis_type="log")  # fmt: skip
    xy = {"x": "spectrum_frequency", "y": "spectrum_amplitude"}
    fig.vspan(x="spectrum_order", source=src["orders"], color="gray", line_dash="dotted", legend_label="1X, 2X, 3X")
    fig.line(source=src["healthy"], legend_label="healthy: X", **HEALTHY, **xy)
    fig.line(source=src["x"], color=BLUE, line_width=2, legend_label="X (vertical)", **xy)
    fig.line(source=src["y"], color=ORANGE, line_width=1.5, legend_label="Y (horizontal)", **xy)
    fig.line(source=src["z"], color=RED, line_width=2, legend_label="Z (axial, crack only)", **xy)
    _legend(fig, "top_right")
    return fig


def spectrogram_data(analysis: Any) -> Data:
    """Columns of the spectrogram of X [dB re its largest displacement], up to MAX_ORDER_SHOWN orders, and the
    1X, 2X, 3X order lines [Hz]."""
    spec = analysis.spectrogram
    band = spec.frequency <= _f_max(analysis)
    f, t = spec.frequency[band], spec.time
    mag = np.asarray(spec.magnitude[band], dtype=float)
    df = float(f[1] - f[0]) if f.size > 1 else 1.0
    dt = float(t[1] - t[0]) if t.size > 1 else 1.0
    image = {
        "spectrogram_db": [np.maximum(mag, -100.0)],
        "spectrogram_x": [float(t[0]) - dt / 2],
        "spectrogram_y": [float(f[0]) - df / 2],
        "spectrogram_dw": [float(t[-1] - t[0]) + dt],
        "spectrogram_dh": [float(f[-1] - f[0]) + df],
    }
    lines = spec.order_lines  # (n_orders, n_time)
    xs, ys = joined(t, lines.T) if lines.size else (np.zeros(0), np.zeros(0))
    return {"image": image, "orders": {"spectrogram_time": xs, "spectrogram_frequency": ys}}


def spectrogram_figure(src: dict[str, ColumnDataSource]) -> Any:
    """Spectrogram of X over the whole record (the start-up transient at the natural frequencies decays, the
    steady 1X and 2X stay), with the order lines."""
    fig = _figure("Spectrogram of X (from rest)", "time t [s]", "frequency f [Hz]",
                  tools="pan,wheel_zoom,box_zoom,reset,save")  # fmt: skip
    mapper = LinearColorMapper(palette="Viridis256", low=-80.0, high=0.0)
    fig.image(image="spectrogram_db", x="spectrogram_x", y="spectrogram_y", dw="spectrogram_dw",
              dh="spectrogram_dh", source=src["image"], color_mapper=mapper)  # fmt: skip
    fig.line(x="spectrogram_time", y="spectrogram_frequency", source=src["orders"], color="white", line_dash="dashed",
             line_width=1.5, legend_label="1X, 2X, 3X")  # fmt: skip
    fig.add_layout(ColorBar(color_mapper=mapper, title="dB re max |X|", width=12), "right")
    _legend(fig, "top_right")
    return fig


def sources(data: Data, prefix: str | None = None) -> dict[str, ColumnDataSource]:
    """One ColumnDataSource per entry of ``data`` (named ``prefix + entry`` when a prefix is given)."""
    return {
        name: ColumnDataSource(dict(columns), name=None if prefix is None else f"{prefix}{name}")
        for name, columns in data.items()
    }


def update(src: dict[str, ColumnDataSource], data: Data) -> None:
    """Assign new data to the existing sources whose data changed (the figures are kept).

    An unchanged source sends nothing, and a source whose columns keep their names and lengths sends only the
    columns that changed (Bokeh's ``ColumnDataChanged`` event with those columns): a Campbell diagram's speed
    axis, order lines and healthy-rotor curves stay put while the crack-depth slider moves, so its patch carries
    the cracked curves alone. A slider step of the de Laval page sent ~50 binary buffers of 2-12 kB, each its
    own websocket frame and socket write (a quarter of the event loop's time in the load test).
    """
    for name, columns in data.items():
        source = src[name]
        old = source.data
        changed = {key: value for key, value in columns.items() if key not in old or not same_column(old[key], value)}
        same_names = set(old) == set(columns)
        if same_names and not changed:
            continue
        if same_names and all(len(old[key]) == len(value) for key, value in changed.items()):
            source.data.update(changed)  # one event naming only these columns (Bokeh: all of one length)
        else:
            source.data = dict(columns)


def same_column(a: Any, b: Any) -> bool:
    """Whether two columns hold the same values (NaN equal to NaN; an image column is a list of 2-D arrays)."""
    if isinstance(b, list) and b and isinstance(b[0], np.ndarray):
        if not isinstance(a, list) or len(a) != len(b):
            return False
        return all(np.array_equal(np.asarray(u), v, equal_nan=_numeric(v)) for u, v in zip(a, b, strict=True))
    return bool(np.array_equal(np.asarray(a), np.asarray(b), equal_nan=_numeric(b)))


def _numeric(values: Any) -> bool:
    """Whether ``values`` are numbers (``equal_nan`` fails on strings)."""
    return bool(np.asarray(values).dtype.kind in "fc")
