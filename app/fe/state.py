"""The FE page's shareable state: URL fields, uploaded rotor files and the exported tables.

Several pages share one document, so the URL fields carry the prefix :data:`URL_PREFIX`; an uploaded file is
validated with the server's size bounds (:data:`app.limits.MAX_ELEMENTS`, :data:`app.limits.MAX_UPLOAD_BYTES`)
before it becomes a preset. The tables are the plotted data (display units in the column names).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import param

from app import common
from app.fe import compute, plots
from app.fe.forms import FERotorForm, FESettings, register_upload, rotor_data
from app.fe.readouts import RunUpViews
from app.forms import field_names
from app.limits import MAX_ELEMENTS, MAX_UPLOAD_BYTES
from app.units import m_to_mm, rad_s_to_rpm
from rotorlab.io import load_rotor, parse_rotor_file

Tables = dict[str, dict[str, Any]]
#: URL query prefix of this page's fields: several pages share one document (``crack_depth`` elsewhere).
URL_PREFIX = "fe_"


def values(form: FERotorForm) -> dict[str, Any]:
    """The form's field values (display units, as the sidebar shows them)."""
    return {name: getattr(form, name) for name in field_names(form)}


#: The URL fields: every form field under a prefixed name, validated by the same bounds (app.common.link_url).
FIELDS = tuple(field_names(FERotorForm))
FEURLState = type(
    "FEURLState", (param.Parameterized,), {URL_PREFIX + n: common.clone_parameter(FERotorForm.param[n]) for n in FIELDS}
)


def mirror(form: FERotorForm, *followers: FERotorForm) -> param.Parameterized:
    """An FEURLState kept equal to ``form`` both ways, its link values also set in ``followers``
    (:func:`app.common.mirror`; an uploaded preset is not a URL value: it stays out)."""
    return common.mirror(FEURLState, URL_PREFIX, FIELDS, form, *followers)


def accept_upload(filename: str, raw: bytes) -> str:
    """Validate an uploaded rotor file (size, UTF-8 TOML, every key by ``load_rotor`` within the server's
    element bound, supports present) and register it; returns its preset key. Raises RotorFileError or
    ValueError with a message naming the key."""
    if len(raw) > MAX_UPLOAD_BYTES:
        raise ValueError(f"the file has {len(raw):,} bytes; at most {MAX_UPLOAD_BYTES:,} are accepted")
    data = parse_rotor_file(raw, max_bytes=MAX_UPLOAD_BYTES)
    load_rotor(data, max_elements=MAX_ELEMENTS)
    if not data.get("bearing"):
        raise ValueError("[[bearing]] is missing: the FE page needs at least one support (its sliders set them)")
    key = register_upload(filename, data)
    load_rotor(rotor_data(FESettings(preset=key)), max_elements=MAX_ELEMENTS)  # with the page's supports
    return key


def parameters(form: FERotorForm) -> dict[str, Any]:
    """The form's settings as a rotor file (SI) whose ``[meta.form]`` holds the form values."""
    return {**rotor_data(form.current()), "meta": {"form": values(form)}}


def campbell_tables(settings: FESettings) -> Tables:
    """Campbell diagram: tracked frequencies [Hz] per mode vs speed [rpm], and the critical speeds."""
    cr = compute.campbell(settings)
    table = {"speed [rpm]": rad_s_to_rpm(np.asarray(cr.speeds, dtype=float))}
    for j in range(cr.frequencies.shape[1]):
        table[f"mode {j + 1} [Hz]"] = plots.hz(cr.frequencies[:, j])
    crit = cr.critical_speeds
    return {
        "frequencies": table,
        "critical_speeds": {
            "harmonic [-]": [c.harmonic for c in crit], "whirl [-]": [c.whirl for c in crit],
            "speed [rpm]": [rad_s_to_rpm(c.speed) for c in crit],
            "frequency [Hz]": [float(plots.hz(c.frequency)) for c in crit],
        },
    }  # fmt: skip


def unbalance_tables(settings: FESettings) -> Tables:
    """Unbalance response at the output node: amplitude [mm] and phase [deg] of X and Y vs speed [rpm]."""
    ur = compute.unbalance_response(settings)
    node = compute.output_node(compute.build_rotor(settings, healthy=True), settings)
    x, y = np.asarray(ur.x[:, node]), np.asarray(ur.y[:, node])
    return {"unbalance_response": {
        "speed [rpm]": rad_s_to_rpm(np.asarray(ur.speeds, dtype=float)),
        "|X| [mm]": m_to_mm(np.abs(x)), "phase X [deg]": np.degrees(np.angle(x)),
        "|Y| [mm]": m_to_mm(np.abs(y)), "phase Y [deg]": np.degrees(np.angle(y)),
    }}  # fmt: skip


def runup_tables(views: RunUpViews) -> Tables:
    """The settled run at the output node: time series, envelope and order tracks."""
    tr, j = views.run.result, views.run.node
    speed, radius = plots.envelope(views.run)
    track = views.analysis.orders
    orders = {"speed [rpm]": rad_s_to_rpm(np.asarray(track.speed))}
    for k, order in enumerate(track.orders):
        if order > 0:
            orders[f"{order:g}X amplitude [mm]"] = m_to_mm(track.amplitude[:, k])
            orders[f"{order:g}X phase [deg]"] = np.degrees(track.phase[:, k])
    return {
        "time_series": {
            "time [s]": tr.t, "speed [rpm]": rad_s_to_rpm(np.asarray(tr.speed, dtype=float)),
            "X [mm]": m_to_mm(tr.x[:, j]), "Y [mm]": m_to_mm(tr.y[:, j]),
        },
        "envelope": {"speed [rpm]": rad_s_to_rpm(speed), "orbit radius [mm]": m_to_mm(radius)},
        "orders": orders,
    }  # fmt: skip
