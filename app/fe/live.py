"""The FE page's live views (Campbell diagram, unbalance Bode plots, mode shape) on patched Bokeh sources.

They follow every slider movement of the live form. As on the de Laval page (``app/plots.py``), each Bokeh
figure is built once from ColumnDataSources and a change only assigns new data to the sources (one small patch
per source, the user's zoom kept): a HoloViews DynamicMap rebuilt its whole overlay per step (0.15-0.4 s of
server time for the Campbell plot alone). The numerics (:func:`live_results`, cached in :mod:`app.fe.compute`)
run off the event loop in the shared compute pool, the newest request winning; the data conversion
(:func:`campbell_data`, :func:`bode_data`) is pure and tested against the computed results. Column names start
with ``fe_campbell_`` / ``fe_bode_`` (the browser tests and ``benchmarks/bench_app_latency.py`` find the views'
data by them).
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass
from typing import Any

import numpy as np
from bokeh.models import ColumnDataSource, Range1d
from bokeh.plotting import figure

from app import plots as app_plots
from app.fe import compute
from app.fe.forms import FESettings
from app.fe.plots import (
    HARMONIC_COLOURS,
    HEADROOM,
    PLOT_HEIGHT,
    WHIRL_STYLES,
    hz,
    mode_figure,
    unstable_ranges,
)
from app.plots import TOOLS, browser_ranges, joined, thousands
from app.units import m_to_mm, rad_s_to_rpm, rpm_to_rad_s
from rotorlab.analyses.campbell import CampbellResult
from rotorlab.analyses.harmonic import UnbalanceResponseResult
from rotorlab.analyses.modal import ModalResult

Columns = dict[str, Any]
Data = dict[str, Columns]
HARMONICS = compute.HARMONICS  # the excitation lines drawn are those whose crossings the sweep finds
#: Source names of the whirl families of the Campbell diagram (forward, backward, axial/torsional/mixed).
WHIRL_NAMES = {1: "forward", -1: "backward", 0: "other"}


#: The parts of the live views, each drawn in a card of its own: the Campbell diagram (with the healthy one),
#: the unbalance Bode plots and the mode shape (in the run-up card).
PARTS = ("campbell", "bode", "mode")


@dataclass(frozen=True, slots=True, kw_only=True)
class LiveResults:
    """What the live views draw: the Campbell diagram (and the healthy one or None), the unbalance response
    read at ``node`` (index into its nodes), and the modes at the mode-shape speed with the chosen ``mode``
    (0-based). A part that was not asked for (``parts`` of :func:`live_results`) is None."""

    campbell: CampbellResult | None
    healthy: CampbellResult | None
    unbalance: UnbalanceResponseResult | None
    node: int
    modal: ModalResult | None
    mode: int

    def has(self, part: str) -> bool:
        """Whether the results hold ``part`` (one of :data:`PARTS`)."""
        return {"campbell": self.campbell, "bode": self.unbalance, "mode": self.modal}[part] is not None


def live_results(
    settings: FESettings, compare: bool, mode_number: int, mode_speed_rpm: float, parts: Collection[str] = PARTS
) -> LiveResults:
    """The live views' results for the live form's values (each one cached by :mod:`app.fe.compute`), only
    of the ``parts`` asked for (see :data:`PARTS`): the page asks for those whose card is on the screen. With
    the run-up card off the screen, a crack-depth step then skips the modal analysis at the mode-shape speed
    (~8 of its ~29 ms on this machine, 2026-12-18), and with the Bode card off the screen a support step skips
    the unbalance sweep (~12 of ~58 ms)."""
    unknown = set(parts) - set(PARTS)
    if unknown:
        raise ValueError(f"parts must be among {PARTS}, got {sorted(unknown)}")
    campbell = compute.campbell(settings) if "campbell" in parts else None
    healthy = (
        compute.campbell(settings, healthy=True) if campbell is not None and compare and settings.cracked else None
    )
    modal = compute.modal(settings, rpm_to_rad_s(float(mode_speed_rpm))) if "mode" in parts else None
    return LiveResults(
        campbell=campbell, healthy=healthy,
        unbalance=compute.unbalance_response(settings) if "bode" in parts else None,
        node=compute.output_node(compute.build_rotor(settings, healthy=True), settings), modal=modal,
        mode=0 if modal is None else min(int(mode_number), modal.natural_frequencies.size) - 1,
    )  # fmt: skip


def finite(results: LiveResults) -> bool:
    """Whether every number the live views would plot is finite (NaN or inf: a message instead)."""
    arrays = []
    if results.campbell is not None:
        arrays.append(results.campbell.frequencies)
    if results.unbalance is not None:
        arrays += [results.unbalance.x[:, results.node], results.unbalance.y[:, results.node]]
    if results.modal is not None:
        arrays.append(results.modal.mode_shapes[results.mode])
    return all(np.isfinite(np.asarray(a)).all() for a in arrays)


def _whirl_data(cr: CampbellResult) -> dict[int, tuple[Any, Any]]:
    speed, freq = rad_s_to_rpm(np.asarray(cr.speeds, dtype=float)), hz(cr.frequencies)
    whirl = np.asarray(cr.whirl)
    return {w: joined(speed, np.where(whirl == w, freq, np.nan)) for w in WHIRL_NAMES}


def campbell_data(cr: CampbellResult, healthy: CampbellResult | None = None) -> Data:
    """Campbell diagram as columns: tracked frequencies [Hz] vs spin speed [rpm] per whirl family (one line
    broken by NaN between modes), the healthy rotor's (empty if None), the excitation lines h X (frequency =
    h * speed / 60), the critical speeds [rpm, Hz] and the unstable speed ranges [rpm]."""
    speed = rad_s_to_rpm(np.asarray(cr.speeds, dtype=float))
    top = float(speed.max())
    data: Data = {
        WHIRL_NAMES[w]: {"fe_campbell_speed": x, "fe_campbell_frequency": y} for w, (x, y) in _whirl_data(cr).items()
    }
    if healthy is None:
        hx, hy = np.zeros(0), np.zeros(0)
    else:
        parts = _whirl_data(healthy)
        hx = np.concatenate([parts[w][0] for w in WHIRL_NAMES])
        hy = np.concatenate([parts[w][1] for w in WHIRL_NAMES])
    data["healthy"] = {"fe_campbell_healthy_speed": hx, "fe_campbell_healthy_frequency": hy}
    for h in HARMONICS:
        data[f"{h}X"] = {"fe_campbell_line_speed": np.array([0.0, top]),
                         "fe_campbell_line_frequency": np.array([0.0, h * top / 60.0])}  # fmt: skip
    crit = cr.critical_speeds
    data["critical"] = {
        "fe_campbell_critical_speed": np.array([rad_s_to_rpm(c.speed) for c in crit], dtype=float),
        "fe_campbell_critical_frequency": np.array([float(hz(c.frequency)) for c in crit], dtype=float),
    }
    bands = unstable_ranges(cr)
    data["unstable"] = {
        "fe_campbell_band_left": np.array([rad_s_to_rpm(lo) for lo, _ in bands], dtype=float),
        "fe_campbell_band_right": np.array([rad_s_to_rpm(hi) for _, hi in bands], dtype=float),
    }
    return data


def campbell_ranges(cr: CampbellResult) -> tuple[tuple[float, float], tuple[float, float]]:
    """Axis ranges of the Campbell diagram: speed 0 to the top speed [rpm], frequency 0 to HEADROOM times the
    highest excitation line at the top speed [Hz]."""
    top = float(rad_s_to_rpm(float(np.max(cr.speeds))))
    return (0.0, top), (0.0, HEADROOM * max(max(cr.harmonics) * top / 60.0, 1.0))


def bode_data(ur: UnbalanceResponseResult, node: int) -> Data:
    """Unbalance response at ``node``: amplitudes of X and Y [mm] (NaN where zero: log axis) and the
    unwrapped phase of X [deg] vs spin speed [rpm]."""
    speed = rad_s_to_rpm(np.asarray(ur.speeds, dtype=float))
    amp, amp_y = m_to_mm(np.abs(ur.x[:, node])), m_to_mm(np.abs(ur.y[:, node]))
    return {
        "amplitude": {"fe_bode_speed": speed, "fe_bode_x": np.where(amp > 0.0, amp, np.nan),
                      "fe_bode_y": np.where(amp_y > 0.0, amp_y, np.nan)},
        "phase": {"fe_bode_speed": speed, "fe_bode_phase": np.degrees(np.unwrap(np.angle(ur.x[:, node])))},
    }  # fmt: skip


def bode_title(ur: UnbalanceResponseResult, node: int) -> str:
    """Title of the amplitude plot: where the response is read."""
    return f"Unbalance response amplitude (node {node}, z = {ur.node_positions[node]:.3g} m)"


def sources(data: Data) -> dict[str, ColumnDataSource]:
    """One ColumnDataSource per entry of ``data`` (named ``fe_live_<entry>``)."""
    return app_plots.sources(data, prefix="fe_live_")


#: Assign new columns to the sources whose data changed (app.plots.update: one patch each, figures kept).
update = app_plots.update


def campbell_figure(src: dict[str, ColumnDataSource]) -> Any:
    """The Campbell diagram (paper 001, Fig. 3) drawn from ``src`` (see :func:`campbell_data`)."""
    fig = figure(
        title="Campbell diagram (paper 001, Fig. 3)", height=PLOT_HEIGHT, sizing_mode="stretch_width", tools=TOOLS,
        x_axis_label="spin speed Ω [rpm]", y_axis_label="natural frequency [Hz]",
        x_range=Range1d(0.0, 1.0), y_range=Range1d(0.0, 1.0),
    )  # fmt: skip
    fig.xaxis.formatter = thousands()
    fig.quad(left="fe_campbell_band_left", right="fe_campbell_band_right", bottom=0.0, top=1e9,
             source=src["unstable"], color="#d62728", alpha=0.18, legend_label="unstable")  # fmt: skip
    for h in HARMONICS:
        fig.line("fe_campbell_line_speed", "fe_campbell_line_frequency", source=src[f"{h}X"], line_width=1.2,
                 line_dash="dashdot", color=HARMONIC_COLOURS.get(h, "gray"), legend_label=f"{h}X")  # fmt: skip
    fig.line("fe_campbell_healthy_speed", "fe_campbell_healthy_frequency", source=src["healthy"], color="black",
             alpha=0.35, line_width=1.5, legend_label="healthy rotor")  # fmt: skip
    for whirl, label, style in WHIRL_STYLES:
        fig.line("fe_campbell_speed", "fe_campbell_frequency", source=src[WHIRL_NAMES[whirl]], legend_label=label,
                 **style)  # fmt: skip
    fig.scatter("fe_campbell_critical_speed", "fe_campbell_critical_frequency", source=src["critical"], size=9,
                marker="diamond", color="black", legend_label="critical speeds")  # fmt: skip
    app_plots.clickable_legend(fig, "top_left", background_alpha=None)
    return fig


def set_campbell_ranges(fig: Any, cr: CampbellResult) -> None:
    """Set the axis ranges of the Campbell figure from :func:`campbell_ranges`."""
    (x0, x1), (y0, y1) = campbell_ranges(cr)
    fig.x_range.update(start=x0, end=x1)
    fig.y_range.update(start=y0, end=y1)


def bode_figures(src: dict[str, ColumnDataSource]) -> tuple[Any, Any]:
    """The Bode amplitude (log axis) and phase figures drawn from ``src`` (see :func:`bode_data`)."""
    common = {"sizing_mode": "stretch_width", "tools": TOOLS, "x_axis_label": "spin speed Ω [rpm]"}
    amplitude = figure(title="Unbalance response amplitude", height=PLOT_HEIGHT - 60, y_axis_type="log",
                       y_axis_label="amplitude at the output node [mm]", **common)  # fmt: skip
    amplitude.line("fe_bode_speed", "fe_bode_x", source=src["amplitude"], line_width=2, legend_label="X (vertical)")
    amplitude.line("fe_bode_speed", "fe_bode_y", source=src["amplitude"], line_width=2, line_dash="dashed",
                   color="#ff7f0e", legend_label="Y (horizontal)")  # fmt: skip
    phase = figure(title="Unbalance response phase (lag < 0)", height=PLOT_HEIGHT - 100, x_range=amplitude.x_range,
                   y_axis_label="phase of X [deg]", **common)  # fmt: skip
    phase.line("fe_bode_speed", "fe_bode_phase", source=src["phase"], line_width=2, color="#d62728",
               legend_label="phase of X")  # fmt: skip
    for fig, location in ((amplitude, "top_left"), (phase, "top_right")):
        browser_ranges(fig)
        fig.xaxis.formatter = thousands()
        app_plots.clickable_legend(fig, location, background_alpha=None)
    return amplitude, phase


def mode_view(results: LiveResults) -> dict[str, Any]:
    """The Plotly figure of the chosen mode (see :func:`app.fe.plots.mode_figure`); the results must hold it."""
    if results.modal is None:
        raise ValueError("the results hold no mode shape (not among the parts asked for)")
    return mode_figure(results.modal, results.mode)
