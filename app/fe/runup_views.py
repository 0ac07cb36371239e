"""The FE page's run-up and analysis views on Bokeh sources whose data is replaced per run (issue #8 latency).

The run-up views (envelope, spin speed, waveform) and the analysis views (spectrogram with order lines,
order-tracked 1X/2X/3X Bode amplitude and phase, polar plot, full spectrum, keyphasor orbit) are plain Bokeh
figures built once (:func:`figures`); a new run only assigns new columns to their ColumnDataSources
(:func:`update`, one patch per source, figures and ranges kept, so a zoomed plot stays zoomed: a
``DataRange1d`` stops following the data once the user pans or zooms, until the reset tool). Rebuilding the
HoloViews DynamicMaps of each view per run cost most of a crack-depth step (see the module's measurements in
the page's report). The conversion from results (SI) to columns (rpm, Hz, mm, degrees) is pure
(:func:`runup_data`, :func:`analysis_data`, :func:`orbit_data`) and tested against the computed results.

Column names start with ``fe_`` and none with ``fe_campbell_`` / ``fe_bode_``: ``benchmarks/bench_app_latency.py``
and the browser tests count these sources as transient views. A healthy rotor that is not compared has empty
columns (its legend entry stays: a legend that changes length would re-measure the plot).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from bokeh.models import ColorBar, ColumnDataSource, DataRange1d, LinearColorMapper, Span
from bokeh.palettes import RdBu11
from bokeh.plotting import figure

from app import plots as app_plots
from app.fe.analysis import ORDERS, Orbit, RunUpAnalysis, order_columns
from app.fe.analysis_plots import AMPLITUDE_FLOOR, HEALTHY_STYLE, SPECTROGRAM_RANGE_DB, SQUARE, top_frequency
from app.fe.plots import HARMONIC_COLOURS, PLOT_HEIGHT, envelope
from app.fe.readouts import RunUpViews
from app.plots import TOOLS, browser_ranges, decimated, thousands
from app.units import m_to_mm, rad_s_to_rpm

Columns = dict[str, Any]
Data = dict[str, Columns]
#: Style of the healthy rotor's curves (faint, dashed) and of this rotor's in the run-up plots.
HEALTHY_RUN = {"color": "black", "alpha": 0.45, "line_width": 1.5, "line_dash": "dashed"}
THIS_RUN = {"color": "#1f77b4", "line_width": 2.5}
#: The orbit orders shown faint for the healthy rotor in the polar plot.
POLAR_ORDERS = (1.0, 2.0)
_EMPTY = np.zeros(0)
#: Colours of the stability map's growth rate: blue stable (< 0), red unstable (> 0).
_RDBU = RdBu11


def _label(order: float) -> str:
    return f"{order:g}X"


# -- pure data functions: results (SI) -> columns (display units) ------------------------------------------------


def _envelope_columns(run: Any, prefix: str) -> Columns:
    if run is None:
        return {f"{prefix}speed": _EMPTY, f"{prefix}amplitude": _EMPTY}
    speed, radius = envelope(run)
    return {f"{prefix}speed": rad_s_to_rpm(speed), f"{prefix}amplitude": m_to_mm(radius)}


def _speed_columns(run: Any, prefix: str) -> Columns:
    if run is None:
        return {f"{prefix}time": _EMPTY, f"{prefix}speed": _EMPTY}
    t, speed = decimated(run.result.t, rad_s_to_rpm(np.asarray(run.result.speed, dtype=float)))
    return {f"{prefix}time": t, f"{prefix}speed": speed}


def runup_data(views: RunUpViews) -> Data:
    """Run-up views as columns: the envelope (orbit radius per revolution [mm] vs spin speed [rpm]) of this
    rotor and of the healthy one, the spin speed [rpm] vs time [s] of both runs (decimated to
    ``app.plots.MAX_TRACE_POINTS``), the first forward 1X critical speed [rpm] as a line over the run's time, and
    the X / Y waveform [mm] at the output node vs time [s] (decimated)."""
    run, healthy = views.run, views.healthy
    tr, j = run.result, run.node
    t, x, y = decimated(tr.t, m_to_mm(tr.x[:, j]), m_to_mm(tr.y[:, j]))
    if views.critical is None:
        crit_t, crit_speed = _EMPTY, _EMPTY
    else:
        crit_t = np.array([float(tr.t[0]), float(tr.t[-1])])
        crit_speed = np.full(2, float(rad_s_to_rpm(views.critical)))
    return {
        "envelope": _envelope_columns(run, "fe_runup_"),
        "envelope_healthy": _envelope_columns(healthy, "fe_runup_healthy_"),
        "speed": _speed_columns(run, "fe_drive_"),
        "speed_healthy": _speed_columns(healthy, "fe_drive_healthy_"),
        "critical": {"fe_drive_critical_time": crit_t, "fe_drive_critical_speed": crit_speed},
        "waveform": {"fe_time": t, "fe_displacement_x": x, "fe_displacement_y": y},
    }


def _order_columns(an: RunUpAnalysis | None, order: float) -> Columns:
    if an is None:
        return {"fe_order_speed": _EMPTY, "fe_order_amplitude": _EMPTY, "fe_order_phase": _EMPTY}
    track, col = an.orders, order_columns(an.orders)[order]
    floor = AMPLITUDE_FLOOR * float(np.max(track.amplitude[:, order_columns(track)[1.0]]))
    amp = m_to_mm(track.amplitude[:, col])
    return {
        "fe_order_speed": rad_s_to_rpm(np.asarray(track.speed)),
        "fe_order_amplitude": np.where(amp > m_to_mm(floor), amp, np.nan),  # log axis: nothing below the floor
        "fe_order_phase": np.degrees(track.phase_unwrapped[:, col]),
    }


def _polar_columns(an: RunUpAnalysis | None, order: float) -> Columns:
    if an is None:
        return {"fe_polar_re": _EMPTY, "fe_polar_im": _EMPTY}
    p = m_to_mm(np.asarray(an.orders.phasor[:, order_columns(an.orders)[order]]))
    return {"fe_polar_re": p.real, "fe_polar_im": p.imag}


def _full_columns(an: RunUpAnalysis | None, top: float, forward: bool) -> Columns:
    if an is None:
        return {"fe_full_frequency": _EMPTY, "fe_full_radius": _EMPTY}
    full = an.full
    band = np.asarray(full.frequency <= top)
    f = np.asarray(full.frequency[band], dtype=float)
    radius = full.forward[band] if forward else full.backward[band]
    return {"fe_full_frequency": f if forward else -f, "fe_full_radius": m_to_mm(np.asarray(radius))}


def spectrogram_level_range(an: RunUpAnalysis) -> tuple[float, float]:
    """Colour range of the spectrogram [dB]: ``SPECTROGRAM_RANGE_DB`` below its largest cell to that cell."""
    sg = an.spectrogram
    level = np.asarray(sg.magnitude[np.asarray(sg.frequency <= top_frequency(an))])
    top = float(level.max()) if level.size else 0.0
    return top - SPECTROGRAM_RANGE_DB, top


def analysis_data(an: RunUpAnalysis, healthy: RunUpAnalysis | None = None) -> Data:
    """Analysis views as columns (healthy ones empty if ``healthy`` is None).

    * ``spectrogram``: the STFT level of X [dB re 1 um] up to ``MAX_ORDER_SHOWN`` times the top 1X frequency as
      one image (rows: frequency, columns: time) with its corner [s, Hz] and size [s, Hz];
    * ``line hX``: order lines f = h Omega(t) / 2 pi [Hz] vs time [s];
    * ``order hX`` / ``order healthy hX``: order-tracked amplitude [mm] (NaN below ``AMPLITUDE_FLOOR`` times the
      largest 1X amplitude, log axis) and unwrapped phase [deg] vs spin speed [rpm];
    * ``polar hX`` / ``polar healthy hX`` (1X, 2X): the order phasor P [mm] (real, imaginary part);
    * ``full forward`` / ``full backward`` (and healthy): whirl radius [mm] vs whirl frequency [Hz], backward
      at negative frequencies.
    """
    sg = an.spectrogram
    band = np.asarray(sg.frequency <= top_frequency(an))
    time, freq = np.asarray(sg.time, dtype=float), np.asarray(sg.frequency[band], dtype=float)
    level = np.asarray(sg.magnitude[band], dtype=float)
    dt = float(time[1] - time[0]) if time.size > 1 else 1.0
    df = float(freq[1] - freq[0]) if freq.size > 1 else 1.0
    data: Data = {  # cells centred on the STFT's times and frequencies
        "spectrogram": {"fe_sg_level": [level], "fe_sg_x": [time[0] - 0.5 * dt], "fe_sg_y": [freq[0] - 0.5 * df],
                        "fe_sg_dw": [time.size * dt], "fe_sg_dh": [freq.size * df]},
    }  # fmt: skip
    for i, order in enumerate(ORDERS):
        line = np.asarray(sg.order_lines[i], dtype=float) if i < len(sg.orders) else _EMPTY
        data[f"line {_label(order)}"] = {"fe_sg_time": time if line.size else _EMPTY, "fe_sg_frequency": line}
    for order in ORDERS:
        data[f"order {_label(order)}"] = _order_columns(an, order)
        data[f"order healthy {_label(order)}"] = _order_columns(healthy, order)
    for order in POLAR_ORDERS:
        data[f"polar {_label(order)}"] = _polar_columns(an, order)
        data[f"polar healthy {_label(order)}"] = _polar_columns(healthy, order)
    top = top_frequency(an)
    for forward, name in ((True, "forward"), (False, "backward")):
        data[f"full {name}"] = _full_columns(an, top, forward)
        data[f"full healthy {name}"] = _full_columns(healthy, top, forward)
    return data


def _orbit_columns(orbit: Orbit | None, prefix: str) -> Columns:
    if orbit is None:
        return {f"{prefix}y": _EMPTY, f"{prefix}x": _EMPTY}
    return {f"{prefix}y": m_to_mm(orbit.y), f"{prefix}x": m_to_mm(orbit.x)}


def orbit_data(an: RunUpAnalysis, which: str, healthy: RunUpAnalysis | None = None) -> Data:
    """The orbit over the last revolutions, raw or filtered to one order (``which``, a key of ``ORBIT_FILTERS``):
    Y (horizontal) and X (vertical) [mm] of this rotor and of the healthy one, and the keyphasor marks [mm]."""
    orbit = an.orbits[which]
    return {
        "orbit": _orbit_columns(orbit, "fe_kp_orbit_"),
        "orbit healthy": _orbit_columns(healthy.orbits[which] if healthy is not None else None, "fe_kp_healthy_"),
        "marks": {"fe_kp_mark_y": m_to_mm(orbit.mark_y), "fe_kp_mark_x": m_to_mm(orbit.mark_x)},
    }


def titles(views: RunUpViews, which: str) -> dict[str, str]:
    """Figure titles that name the node analysed and the orbit filter."""
    an = views.analysis
    return {
        "spectrogram": f"Spectrogram of X at node {an.node} (z = {an.position:.3g} m) with order lines",
        "order_amplitude": f"Order-tracked amplitude of X at node {an.node} (Bode)",
        "full": f"Full spectrum of the orbit at node {an.node}, end speed",
        "orbit": f"Orbit at node {an.node} ({which}), keyphasor marks",
    }


# -- sources and figures -------------------------------------------------------------------------------------------


def sources(data: Data) -> dict[str, ColumnDataSource]:
    """One ColumnDataSource per entry of ``data`` (named ``fe_runup_<entry>``)."""
    return app_plots.sources(data, prefix="fe_runup_")


#: Assign new columns to the sources whose data changed (app.plots.update: one patch each, figures kept).
update = app_plots.update


def _figure(title: str, height: int, x_label: str, y_label: str, **kwargs: Any) -> Any:
    opts = {"sizing_mode": "stretch_width", "tools": TOOLS, "x_range": DataRange1d(), "y_range": DataRange1d()}
    opts.update(kwargs)
    fig = figure(title=title, height=height, x_axis_label=x_label, y_axis_label=y_label, **opts)
    return browser_ranges(fig)


def _square(title: str, x_label: str, y_label: str, **kwargs: Any) -> Any:
    # sized by its frame (a square plot area); sizing_mode None: "fixed" would also want width and height (W-1005)
    return _figure(title, SQUARE, x_label, y_label, sizing_mode=None, frame_width=SQUARE, frame_height=SQUARE,
                   match_aspect=True, **kwargs)  # fmt: skip


def figures(src: dict[str, ColumnDataSource]) -> dict[str, Any]:
    """The run-up and analysis figures drawn from ``src`` (the sources of :func:`runup_data`,
    :func:`analysis_data` and :func:`orbit_data` together); the spectrogram's colour mapper is ``"mapper"``."""
    figs: dict[str, Any] = {}
    env = figs["envelope"] = _figure("Run envelope at the output node", PLOT_HEIGHT - 40, "spin speed Ω [rpm]",
                                     "orbit radius at the output node [mm]")  # fmt: skip
    env.line("fe_runup_healthy_speed", "fe_runup_healthy_amplitude", source=src["envelope_healthy"],
             legend_label="healthy rotor", **HEALTHY_RUN)  # fmt: skip
    env.line("fe_runup_speed", "fe_runup_amplitude", source=src["envelope"], legend_label="this rotor", **THIS_RUN)
    env.xaxis.formatter = thousands()
    app_plots.clickable_legend(env, "top_left")

    spd = figs["speed"] = _figure("Spin speed of the run (drive)", PLOT_HEIGHT - 100, "time t [s]",
                                  "spin speed Ω [rpm]")  # fmt: skip
    spd.line("fe_drive_healthy_time", "fe_drive_healthy_speed", source=src["speed_healthy"],
             legend_label="healthy rotor", **HEALTHY_RUN)  # fmt: skip
    spd.line("fe_drive_time", "fe_drive_speed", source=src["speed"], legend_label="this rotor", **THIS_RUN)
    spd.line("fe_drive_critical_time", "fe_drive_critical_speed", source=src["critical"], color="#d62728",
             line_dash="dotted", line_width=1.5, legend_label="first 1X critical")  # fmt: skip
    spd.yaxis.formatter = thousands()
    app_plots.clickable_legend(spd, "bottom_right")

    wav = figs["waveform"] = _figure("Time waveform at the output node", PLOT_HEIGHT - 60, "time t [s]",
                                     "displacement at the output node [mm]")  # fmt: skip
    wav.line("fe_time", "fe_displacement_x", source=src["waveform"], line_width=1, color="#1f77b4",
             legend_label="X (vertical)")  # fmt: skip
    wav.line("fe_time", "fe_displacement_y", source=src["waveform"], line_width=1, color="#ff7f0e", alpha=0.8,
             legend_label="Y (horizontal)")  # fmt: skip
    app_plots.clickable_legend(wav, "top_left")

    mapper = figs["mapper"] = LinearColorMapper(palette="Viridis256", low=-SPECTROGRAM_RANGE_DB, high=0.0)
    sgm = figs["spectrogram"] = _figure("Spectrogram of X with order lines", PLOT_HEIGHT, "time t [s]",
                                        "frequency f [Hz]", tools=TOOLS.replace(",hover", ""))  # fmt: skip
    sgm.image(image="fe_sg_level", x="fe_sg_x", y="fe_sg_y", dw="fe_sg_dw", dh="fe_sg_dh", source=src["spectrogram"],
              color_mapper=mapper)  # fmt: skip
    sgm.add_layout(ColorBar(color_mapper=mapper, title="amplitude of X [dB re 1 µm]"), "right")
    for order in ORDERS:
        sgm.line("fe_sg_time", "fe_sg_frequency", source=src[f"line {_label(order)}"], line_dash="dashed",
                 line_width=2, color=HARMONIC_COLOURS[int(order)], legend_label=_label(order))  # fmt: skip
    app_plots.clickable_legend(sgm, "top_left")

    amp = figs["order_amplitude"] = _figure("Order-tracked amplitude of X (Bode)", PLOT_HEIGHT - 40,
                                            "spin speed Ω [rpm]", "order amplitude of X [mm]",
                                            y_axis_type="log")  # fmt: skip
    phs = figs["order_phase"] = _figure("Order-tracked phase (x ≈ Σ |P_h| cos(hΦ + φ_h))", PLOT_HEIGHT - 100,
                                        "spin speed Ω [rpm]", "order phase of X [deg]")  # fmt: skip
    for fig, column in ((amp, "fe_order_amplitude"), (phs, "fe_order_phase")):
        for healthy in (True, False):
            for order in ORDERS:
                key = f"order {'healthy ' if healthy else ''}{_label(order)}"
                style = {"color": HARMONIC_COLOURS[int(order)], "line_width": 2.5, **(HEALTHY_STYLE if healthy else {})}
                fig.line("fe_order_speed", column, source=src[key], legend_label=key.removeprefix("order "), **style)
        fig.xaxis.formatter = thousands()
        app_plots.clickable_legend(fig, "top_left")

    pol = figs["polar"] = _square("Polar plot of 1X and 2X", "Re P (in phase with the keyphasor) [mm]", "Im P [mm]")
    for healthy in (True, False):
        for order in POLAR_ORDERS:
            key = f"polar {'healthy ' if healthy else ''}{_label(order)}"
            style = {"color": HARMONIC_COLOURS[int(order)], "line_width": 2, **(HEALTHY_STYLE if healthy else {})}
            pol.line("fe_polar_re", "fe_polar_im", source=src[key], legend_label=key.removeprefix("polar "), **style)
    pol.scatter([0.0], [0.0], marker="cross", size=10, color="black", legend_label="origin")
    app_plots.clickable_legend(pol, "top_right")

    ful = figs["full"] = _figure("Full spectrum of the orbit, end speed", PLOT_HEIGHT - 40,
                                 "whirl frequency [Hz] (< 0 backward, > 0 forward)", "whirl radius [mm]")  # fmt: skip
    for healthy in (True, False):
        for name, colour in (("forward", "#1f77b4"), ("backward", "#ff7f0e")):
            key = f"full {'healthy ' if healthy else ''}{name}"
            style = {"color": colour, "line_width": 2, **(HEALTHY_STYLE if healthy else {})}
            ful.line("fe_full_frequency", "fe_full_radius", source=src[key], legend_label=key.removeprefix("full "),
                     **style)  # fmt: skip
    ful.add_layout(Span(location=0.0, dimension="height", line_color="gray", line_alpha=0.5))
    app_plots.clickable_legend(ful, "top_left")

    orb = figs["orbit"] = _square("Orbit at the output node, keyphasor marks", "Y, horizontal [mm]",
                                  "X, vertical (gravity down) [mm]", y_range=DataRange1d(flipped=True))  # fmt: skip
    orb.line("fe_kp_healthy_y", "fe_kp_healthy_x", source=src["orbit healthy"], legend_label="healthy rotor",
             **{**HEALTHY_STYLE, "color": "black"})  # fmt: skip
    orb.line("fe_kp_orbit_y", "fe_kp_orbit_x", source=src["orbit"], color="#08519c", line_width=2,
             legend_label="last revolutions")  # fmt: skip
    orb.scatter("fe_kp_mark_y", "fe_kp_mark_x", source=src["marks"], color="#d62728", size=9, marker="circle",
                legend_label="keyphasor (Φ = 0)")  # fmt: skip
    app_plots.clickable_legend(orb, "top_right")
    for fig in (env, spd, wav, amp, phs, ful):
        fig.grid.grid_line_alpha = 0.5
    return figs


def set_titles(figs: dict[str, Any], text: dict[str, str]) -> None:
    """Set the titles of ``figs`` that changed (a title of the same text sends nothing)."""
    for name, title in text.items():
        if figs[name].title.text != title:
            figs[name].title.text = title


def set_level_range(figs: dict[str, Any], low_high: tuple[float, float]) -> None:
    """The spectrogram's colour range [dB] (see :func:`spectrogram_level_range`)."""
    mapper = figs["mapper"]
    low, high = low_high
    if (mapper.low, mapper.high) != (low, high):
        mapper.update(low=low, high=high)


# -- the Floquet stability map: built once, its image replaced when the map is recomputed, the depth line moved --

#: Title of the map before a crack is set (the map is computed for the first cracked settings).
NO_MAP_TITLE = "Floquet stability map: set a crack depth a/D > 0 to compute it"


def stability_data(sm: Any | None) -> Data:
    """The stability map as columns: the growth rate [1/s] as one image over spin speed [rpm] (columns) x
    crack depth [-] (rows) with its corner and size (cells centred on the grid; uniform grids), and the
    unstable cells' centres [rpm, -]; one transparent NaN cell and no unstable cells before a map exists
    (``sm`` None)."""
    if sm is None:  # one transparent cell: Bokeh cannot draw a 0 x 0 image (getImageData fails, no page at all)
        return {
            "map": {"fe_stab_growth": [np.full((1, 1), np.nan)], "fe_stab_x": [0.0], "fe_stab_y": [0.0],
                    "fe_stab_dw": [1.0], "fe_stab_dh": [0.01]},
            "unstable": {"fe_stab_speed": _EMPTY, "fe_stab_depth": _EMPTY},
        }  # fmt: skip
    speed = rad_s_to_rpm(np.asarray(sm.speeds, dtype=float))
    depths = np.asarray(sm.depth_ratios, dtype=float)
    ds = float(speed[1] - speed[0]) if speed.size > 1 else 1.0
    dd = float(depths[1] - depths[0]) if depths.size > 1 else 0.1
    grid_speed, grid_depth = np.meshgrid(speed, depths)
    bad = np.asarray(sm.unstable)
    return {
        "map": {"fe_stab_growth": [np.asarray(sm.growth_rate, dtype=float)], "fe_stab_x": [speed[0] - 0.5 * ds],
                "fe_stab_y": [depths[0] - 0.5 * dd], "fe_stab_dw": [speed.size * ds], "fe_stab_dh": [depths.size * dd]},
        "unstable": {"fe_stab_speed": grid_speed[bad], "fe_stab_depth": grid_depth[bad]},
    }  # fmt: skip


def stability_title(sm: Any | None) -> str:
    """Title of the map: the crack model, or how to get a map."""
    if sm is None:
        return NO_MAP_TITLE
    return f"Floquet stability map ({sm.model} crack): growth rate of the least stable motion"


def stability_figure(src: dict[str, ColumnDataSource]) -> dict[str, Any]:
    """The stability map drawn from ``src`` (see :func:`stability_data`): ``"figure"``, its colour ``"mapper"``
    (symmetric about 0: blue stable, red unstable) and the current depth's line ``"depth"`` (a Span)."""
    mapper = LinearColorMapper(palette=_RDBU, low=-1.0, high=1.0, nan_color=(0, 0, 0, 0))
    fig = _figure(NO_MAP_TITLE, PLOT_HEIGHT - 40, "spin speed Ω [rpm]", "crack depth a/D [-]",
                  tools=TOOLS.replace(",hover", ""))  # fmt: skip
    fig.image(image="fe_stab_growth", x="fe_stab_x", y="fe_stab_y", dw="fe_stab_dw", dh="fe_stab_dh",
              source=src["map"], color_mapper=mapper)  # fmt: skip
    fig.add_layout(ColorBar(color_mapper=mapper, title="growth rate ln|μ|max / T [1/s] (> 0 unstable)"), "right")
    fig.scatter("fe_stab_speed", "fe_stab_depth", source=src["unstable"], marker="x", size=10, color="black",
                legend_label="unstable (|μ| > 1)")  # fmt: skip
    depth = Span(location=0.0, dimension="width", line_color="white", line_dash="dashed", line_width=2)
    fig.add_layout(depth)
    fig.line([], [], line_color="white", line_dash="dashed", line_width=2, legend_label="current depth (dashed)")
    fig.xaxis.formatter = thousands()
    app_plots.clickable_legend(fig, "top_left")
    return {"figure": fig, "mapper": mapper, "depth": depth}


def set_stability(parts: dict[str, Any], src: dict[str, ColumnDataSource], sm: Any | None, depth: float) -> None:
    """Draw map ``sm`` (None: empty) with the current ``depth`` [-]; only what changed is sent."""
    update(src, stability_data(sm))
    title = stability_title(sm)
    if parts["figure"].title.text != title:
        parts["figure"].title.text = title
    limit = float(np.max(np.abs(sm.growth_rate))) if sm is not None and np.size(sm.growth_rate) else 1.0
    if (parts["mapper"].low, parts["mapper"].high) != (-limit, limit):
        parts["mapper"].update(low=-limit, high=limit)
    if parts["depth"].location != float(depth):
        parts["depth"].location = float(depth)
