"""Pure ``StudyOutcome -> HoloViews`` functions of the Study page: a line (one parameter) or a heat map (two).

Values are shown in the display units of :mod:`app.study.forms` (mm, rpm, Hz). Cases that did not finish
(failed, diverged, cancelled: the ``status`` of :func:`rotorlab.sweep`) are drawn as red crosses and never as
values; a heat map leaves their cells grey. Dimension names carry a ``study_`` prefix so that HoloViews does
not link these axes with another page's. Every toolbar keeps Bokeh's save tool (PNG export).
"""

from __future__ import annotations

from typing import Any

import holoviews as hv
import numpy as np
import numpy.typing as npt

from app.study.compute import StudyAxis, StudyOutcome, StudyRequest
from app.study.forms import METRICS, PARAMETERS
from rotorlab.study import STATUS_NAMES

FloatArray = npt.NDArray[np.float64]

if "bokeh" not in hv.Store.renderers:  # options below are validated against the Bokeh backend
    hv.extension("bokeh", logo=False)

TOOLS = ["hover", "tap", "save"]
FAILED_STYLE = {"marker": "x", "color": "#d62728", "size": 14, "line_width": 3}
FAILED_LABEL = "case without a value (failed, diverged or cancelled)"
WIDTH, HEIGHT = 760, 460


def _dim(axis: StudyAxis, which: str) -> hv.Dimension:
    return hv.Dimension(f"study_{which}", label=PARAMETERS[axis.name].axis_label())


def _value_dim(metric: str) -> hv.Dimension:
    choice = METRICS[metric]
    return hv.Dimension("study_value", label=choice.label.split(": ", 1)[-1])


def values(outcome: StudyOutcome, metric: str) -> tuple[FloatArray, npt.NDArray[np.int8]]:
    """(metric in its display unit, status) per case, axes in the request's order (x first), NaN where not ok."""
    ds, keys = outcome.dataset, [a.key for a in outcome.request.axes]
    raw = ds[metric].transpose(*keys).values * METRICS[metric].scale
    status = ds["status"].transpose(*keys).values
    return np.where(status == 0, raw, np.nan), status


def _edges(centres: FloatArray, log: bool) -> FloatArray:
    """Cell edges around increasing centres: midpoints (geometric on a log axis), ends mirrored."""
    c = np.log(centres) if log else centres
    if c.size == 1:
        e = np.array([c[0] - 0.5, c[0] + 0.5]) if not log else np.array([c[0] - 0.1, c[0] + 0.1])
    else:
        mid = 0.5 * (c[1:] + c[:-1])
        e = np.concatenate([[2.0 * c[0] - mid[0]], mid, [2.0 * c[-1] - mid[-1]]])
    return np.exp(e) if log else e


def line_plot(outcome: StudyOutcome, metric: str) -> hv.Overlay:
    """The metric over one parameter: a line through the finished cases, points, red crosses for the others."""
    (axis,) = outcome.request.axes
    x, (y, status) = axis.display(), values(outcome, metric)
    xd, yd = _dim(axis, "x"), _value_dim(metric)
    ok = status == 0
    floor = float(np.nanmin(y)) if ok.any() else 0.0
    messages = outcome.dataset["message"].values.astype(str)
    curve = hv.Curve((x, y), xd, yd, label=METRICS[metric].label).opts(line_width=2, color="#1f77b4")
    points = hv.Scatter((x[ok], y[ok]), xd, yd, label="case (click: open it)").opts(size=8, color="#1f77b4")
    failed = hv.Points(
        (x[~ok], np.full((~ok).sum(), floor), [STATUS_NAMES[s] for s in status[~ok]], messages[~ok]),
        [xd, yd], ["study_status", "study_message"], label=FAILED_LABEL if (~ok).any() else "",
    ).opts(**FAILED_STYLE)  # fmt: skip
    return (curve * points * failed).opts(
        hv.opts.Curve(tools=TOOLS, show_grid=True),
        hv.opts.Scatter(tools=TOOLS),
        hv.opts.Overlay(logx=axis.log, width=WIDTH, height=HEIGHT, legend_position="top", title=_title(outcome)),
    )


def heat_map(outcome: StudyOutcome, metric: str) -> hv.Overlay:
    """The metric over two parameters: cells coloured by value (colorbar), grey with a red cross if no value."""
    ax, ay = outcome.request.axes
    x, y = ax.display(), ay.display()
    z, status = values(outcome, metric)  # shape (nx, ny)
    xd, yd, vd = _dim(ax, "x"), _dim(ay, "y"), _value_dim(metric)
    mesh = hv.QuadMesh((_edges(x, ax.log), _edges(y, ay.log), z.T), [xd, yd], vd, label=METRICS[metric].label)
    mesh = mesh.opts(
        colorbar=True, cmap="viridis", clabel=METRICS[metric].label, tools=TOOLS,
        clipping_colors={"NaN": "#d9d9d9"}, line_width=0,
    )  # fmt: skip
    bad = np.argwhere(status != 0)
    messages = outcome.dataset["message"].transpose(ax.key, ay.key).values.astype(str)
    failed = hv.Points(
        (x[bad[:, 0]], y[bad[:, 1]], [STATUS_NAMES[status[i, j]] for i, j in bad], [messages[i, j] for i, j in bad]),
        [xd, yd], ["study_status", "study_message"], label=FAILED_LABEL if bad.size else "",
    ).opts(**FAILED_STYLE, tools=["hover"])  # fmt: skip
    overlay = mesh * failed
    return overlay.opts(hv.opts.Overlay(logx=ax.log, logy=ay.log, width=WIDTH, height=HEIGHT, legend_position="top",
                                        title=_title(outcome)))  # fmt: skip


def _title(outcome: StudyOutcome) -> str:
    done = int((outcome.dataset["status"].values == 0).sum())
    return f"{done} of {outcome.request.n_cases} cases · {outcome.elapsed:.1f} s · click a case to open it"


def study_plot(outcome: StudyOutcome, metric: str) -> hv.Overlay:
    """:func:`line_plot` or :func:`heat_map`, by the number of swept parameters."""
    return line_plot(outcome, metric) if len(outcome.request.axes) == 1 else heat_map(outcome, metric)


def nearest_case(study: StudyRequest, x: float, y: float | None) -> tuple[int, ...] | None:
    """Index (per axis) of the case nearest a click at (x, y) in display units (on a log axis: in log), or None."""
    index = []
    for axis, value in zip(study.axes, (x, y), strict=False):
        if value is None or not np.isfinite(value) or (axis.log and value <= 0.0):
            return None
        grid = axis.display()
        dist = np.abs(np.log(grid) - np.log(value)) if axis.log else np.abs(grid - value)
        index.append(int(np.argmin(dist)))
    return tuple(index)


def case_text(outcome: StudyOutcome, index: tuple[int, ...]) -> str:
    """Markdown: the case's parameter values (display units), every metric, its status and message."""
    study, ds = outcome.request, outcome.dataset
    at = {a.key: i for a, i in zip(study.axes, index, strict=True)}
    case = ds.isel(at)
    parts = [f"{PARAMETERS[a.name].label} = {a.display()[i]:.4g} {PARAMETERS[a.name].unit}"
             for a, i in zip(study.axes, index, strict=True)]  # fmt: skip
    status = STATUS_NAMES[int(case["status"])]
    line = "**Case:** " + ", ".join(parts) + f" · **status:** {status}"
    if status == "ok":
        line += " · " + ", ".join(
            f"{METRICS[m.name].label.split(': ', 1)[-1].rsplit(' [', 1)[0]} = "
            f"{float(case[m.name]) * METRICS[m.name].scale:.4g} {METRICS[m.name].unit}"
            for m in study.metrics
        )
    message = str(case["message"].values)
    return line + (f" · {message}" if message else "")


def summary(outcome: StudyOutcome) -> str:
    """Markdown: counts per status and the first failure message."""
    status = outcome.dataset["status"].values.ravel()
    counts = ", ".join(f"{np.count_nonzero(status == k)} {name}" for k, name in enumerate(STATUS_NAMES)
                       if np.any(status == k))  # fmt: skip
    text = f"**{outcome.request.n_cases} cases in {outcome.elapsed:.1f} s:** {counts}."
    bad = np.flatnonzero(status != 0)
    if bad.size:
        text += f" First problem: {outcome.dataset['message'].values.ravel()[bad[0]]}"
    return text


def empty_plot(text: str) -> Any:
    """A placeholder before the first study (or when no case has a value)."""
    return hv.Text(0.5, 0.5, text).opts(width=WIDTH, height=HEIGHT, xaxis=None, yaxis=None, toolbar=None)
