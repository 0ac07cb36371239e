"""The run-up analysis views' shared constants and the waterfall (a Plotly 3D figure dictionary), from
:class:`app.fe.analysis.RunUpAnalysis` (SI) to display units (rpm, Hz, mm). The other analysis views are Bokeh
figures patched in place: :mod:`app.fe.runup_views`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from app.fe.analysis import ORDERS, RunUpAnalysis
from app.fe.plots import HARMONIC_COLOURS, SHAFT_HEIGHT
from app.plots import gapped
from app.units import m_to_mm, rad_s_to_rpm

FloatArray = npt.NDArray[np.float64]


#: Dynamic range of the spectrogram's colour scale below its largest cell [dB].
SPECTROGRAM_RANGE_DB = 60.0
#: Highest frequency drawn, as a multiple of the top 1X frequency [-]: 3X and a margin.
MAX_ORDER_SHOWN = 3.5
#: Order amplitudes below this share of the largest 1X amplitude are not drawn on the log axis [-].
AMPLITUDE_FLOOR = 1.0e-4
#: Side of the square plot frames [px].
SQUARE = 300
HEALTHY_STYLE = {"alpha": 0.45, "line_dash": "dashed", "line_width": 1.5}


def top_frequency(an: RunUpAnalysis) -> float:
    return MAX_ORDER_SHOWN * float(np.max(an.spectrogram.order_lines[0])) if an.spectrogram.orders.size else 1.0


def waterfall_figure(an: RunUpAnalysis) -> dict[str, Any]:
    """Plotly figure (dict): amplitude spectra of X [mm] vs frequency [Hz], one line per speed [rpm].

    The spectra are one trace, each line ended by a gap (NaN, :func:`app.plots.gapped`), as the mode shape's
    node orbits: a WebGL scene draws every trace as an object of its own, and the browser redrew this scene at
    every run-up, in software on this 2-core machine (``benchmarks/bench_app_latency.py``), with 24 traces for
    the spectra before.
    """
    wf = an.waterfall
    band = np.asarray(wf.frequency <= top_frequency(an))
    freq = np.asarray(wf.frequency[band])
    speeds = rad_s_to_rpm(np.asarray(wf.speed))
    amplitude = m_to_mm(np.asarray(wf.amplitude, dtype=float)[:, band])
    xs = gapped(np.broadcast_to(freq, amplitude.shape))
    ys = gapped(np.broadcast_to(speeds[:, None], amplitude.shape))
    zs = gapped(amplitude)
    traces: list[dict[str, Any]] = [{
        "type": "scatter3d", "mode": "lines", "name": f"spectra at {speeds.size} speeds", "showlegend": False,
        "x": xs, "y": ys, "z": zs, "connectgaps": False, "line": {"color": "#1f77b4", "width": 3},
        "hovertemplate": "f %{x:.1f} Hz<br>Ω %{y:,.0f} rpm<br>|X| %{z:.4f} mm<extra></extra>",
    }]  # fmt: skip
    for order in ORDERS:
        traces.append({
            "type": "scatter3d", "mode": "lines", "name": f"{order:g}X", "x": order * speeds / 60.0,
            "y": speeds, "z": np.zeros(speeds.size), "hoverinfo": "skip",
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
