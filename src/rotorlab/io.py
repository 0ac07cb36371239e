"""TOML rotor description (the user's file format) and ``load_rotor``.

A rotor file (or the same structure as a ``dict``) uses SI units and keys named by quantity::

    [model]                      # optional
    timoshenko = true            # false: Euler-Bernoulli elements
    rayleigh_alpha = 0.0         # [1/s]  C_s = alpha M_s + beta K_s
    rayleigh_beta = 0.0          # [s]

    [materials.steel]
    density = 7810.0             # [kg/m^3]
    youngs_modulus = 2.11e11     # [Pa]
    poisson_ratio = 0.3          # [-]   (or shear_modulus [Pa])

    [[shaft]]                    # sections from the left end, split into `elements` equal elements
    length = 1.2                 # [m]
    outer_diameter = 0.05        # [m]
    inner_diameter = 0.0         # [m]
    material = "steel"
    elements = 12

    [[disk]]                     # at a node; either inertias ...
    position = 0.6               # [m] from the left end of the shaft
    mass = 3.0                   # [kg]
    polar_inertia = 0.01         # [kg m^2]
    diametral_inertia = 0.005    # [kg m^2]
    # ... or geometry: outer_diameter, inner_diameter, thickness [m], material

    [[bearing]]                  # at a node; omitted coefficients are zero
    position = 0.0               # [m]
    kxx = 1e5                    # [N/m]   also kyy, kxy, kyx, kzz
    cxx = 20.0                   # [N s/m] also cyy, cxy, cyx, czz
    pedestal_mass = 0.0          # [kg]    with pedestal_stiffness [N/m], pedestal_damping [N s/m]

    [[unbalance]]
    position = 0.6               # [m]
    mass = 0.003                 # [kg]
    radius = 0.025               # [m]
    phase = 0.0                  # [rad]

    [bow]                        # residual bow in the shape of the first bending mode (paper 001)
    amplitude = 1e-5             # [m] at the largest point of the shape
    phase = 0.0                  # [rad] direction of the bow from +X towards +Y

    [crack]                      # element from rotorlab.elements.cracked_shaft
    position = 0.6               # [m] crack position (inside the element that contains it; at a node:
                                 #     the element to its right, crack at that element's left end)
    depth_ratio = 0.3            # [-] a / D (limit set by the crack module per element kind)
    model = "open"               # open, mayes, gasch, weight_dominated, response_dependent
    kind = "flexibility"         # or "area_moment" (paper 001 section moments)

    [fluid]
    start = 0.2                  # [m]
    end = 1.0                    # [m]
    density = 1000.0             # [kg/m^3]
    viscosity = 1e-3             # [Pa s]
    outer_radius = 0.05          # [m] concentric rigid wall (omit: unconfined)
    frequency = 160.0            # [rad/s] at which H(s) is evaluated (omit: first dry lateral frequency)

Positions must coincide with a node (within ``POSITION_TOL`` of the shaft length). Every error names the key,
its unit and the bound.

Untrusted input (a file uploaded to the dashboard, a dict built from a form) is held to the same rules and to
a few more, so that nothing outside a physical rotor reaches the solvers: a file is at most ``MAX_FILE_BYTES``
(checked before it is read, and a path must be a regular file), UTF-8 TOML; every number is finite and within
the generous physical range of its key (``BOUNDS``: masses and stiffnesses >= 0, densities and moduli > 0,
nothing larger than any machine), the shaft has at most ``MAX_ELEMENTS`` finite elements (callers may ask for
fewer), each list of tables at most ``MAX_TABLES`` entries, and every table, list and name has its expected
type. Whatever the input, ``load_rotor`` either returns a rotor or raises :class:`RotorFileError`.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import os
import stat
import tomllib
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from rotorlab.elements.bearing import Bearing
from rotorlab.elements.disk import Disk, disk_from_geometry
from rotorlab.materials import Material
from rotorlab.models.fe_rotor import CrackSpec, FERotor, FluidSpan, ShaftSegment, Unbalance, cracked_element_stiffness

__all__ = [
    "BOUNDS",
    "CRACK_MODELS",
    "MAX_ELEMENTS",
    "MAX_FILE_BYTES",
    "MAX_TABLES",
    "POSITION_TOL",
    "RotorFileError",
    "load_rotor",
    "parse_rotor_file",
]

POSITION_TOL = 1e-6
"""Relative tolerance (to the total length) for matching a position to a node [-]."""

CRACK_MODELS = ("open", "mayes", "gasch", "weight_dominated", "response_dependent")
"""Crack model names accepted in ``[crack] model`` (the registry of ``rotorlab.cracks.models``)."""

MAX_FILE_BYTES = 256 * 1024
"""Largest rotor file read [bytes]: the presets are 1-3 kB; a hand-written rotor of MAX_ELEMENTS is ~50 kB."""

MAX_ELEMENTS = 500
"""Most shaft finite elements of a rotor file [-] (3006 DOF); the dashboard allows fewer (``app.limits``)."""

MAX_TABLES = 1000
"""Most entries of one list of tables ([[shaft]], [[disk]], [[bearing]], [[unbalance]]) or of [materials] [-]."""

_BIG = 1.0e13  # [N/m], [Pa]: ten times diamond's Young's modulus; stiffer than any bearing or material
BOUNDS: dict[str, tuple[float, float]] = {
    "density": (0.0, 1.0e5),  # [kg/m^3]: osmium is 22 590; fluids from gases (~1) up
    "youngs_modulus": (0.0, _BIG),  # [Pa]
    "shear_modulus": (0.0, _BIG),  # [Pa]
    "length": (0.0, 1.0e3),  # [m] of shaft, position, diameter, radius, thickness
    "mass": (0.0, 1.0e7),  # [kg] of a disc, pedestal or unbalance
    "inertia": (0.0, 1.0e7),  # [kg m^2]
    "stiffness": (-_BIG, _BIG),  # [N/m] (direct terms >= 0, cross-coupled terms either sign)
    "damping": (-1.0e10, 1.0e10),  # [N s/m] (direct terms >= 0)
    "angle": (-1.0e4, 1.0e4),  # [rad]: phases; beyond a few thousand radians cos/sin lose digits
    "rayleigh_alpha": (0.0, 1.0e5),  # [1/s]
    "rayleigh_beta": (0.0, 1.0),  # [s]
    "viscosity": (1.0e-6, 1.0e4),  # [Pa s]: hydrogen gas is 8.8e-6, glycerol 1.4; no rotor runs in pitch
    "frequency": (0.0, 1.0e7),  # [rad/s]
}
"""Physical range ``(low, high)`` of each kind of number in a rotor file (the key's own lower bound applies too)."""

_TOP_KEYS = {"model", "materials", "shaft", "disk", "bearing", "unbalance", "bow", "crack", "fluid", "meta"}
_BEARING_KEYS = {
    "position", "kxx", "kyy", "kxy", "kyx", "cxx", "cyy", "cxy", "cyx", "kzz", "czz",
    "pedestal_mass", "pedestal_stiffness", "pedestal_damping",
}  # fmt: skip


class RotorFileError(ValueError):
    """Invalid rotor description; the message names the key, its unit and the bound."""


def _num(table: Mapping[str, Any], key: str, where: str, unit: str, *, low: float | None = 0.0,
         strict: bool = True, default: float | None = None, kind: str = "") -> float:  # fmt: skip
    """A finite number from ``table[key]`` with an optional lower bound and the upper bound of ``BOUNDS[kind]``."""
    if key not in table:
        if default is None:
            raise RotorFileError(f"{where}.{key} is required [{unit}]")
        return default
    value = table[key]
    number = _finite_or_nan(value)
    if not math.isfinite(number):
        raise RotorFileError(f"{where}.{key} must be a finite number [{unit}], got {_show(value)}")
    if low is not None and (number <= low if strict else number < low):
        raise RotorFileError(f"{where}.{key} must be {'>' if strict else '>='} {low} [{unit}], got {_show(value)}")
    lowest, highest = BOUNDS.get(kind or key, (-math.inf, math.inf))
    if not lowest <= number <= highest:
        raise RotorFileError(f"{where}.{key} must be in [{lowest:g}, {highest:g}] [{unit}], got {_show(value)}")
    return number


def _finite_or_nan(value: object) -> float:
    """``float(value)`` for a real number (bool excluded), ``nan`` for anything else or beyond the float range."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return math.nan
    try:
        return float(value)
    except (OverflowError, ValueError, TypeError):  # an integer beyond the float range, an odd Real
        return math.nan


def _show(value: Any) -> str:
    """``repr`` of a user value, cut short (a message must not echo a whole uploaded file)."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _table(value: Any, where: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise RotorFileError(f"{where} must be a table, got {_show(value)}")
    return value


def _tables(data: Mapping[str, Any], key: str) -> list[Mapping[str, Any]]:
    """The list of tables ``[[key]]`` (empty if absent), each checked to be a table, at most MAX_TABLES."""
    value = data.get(key, [])
    if isinstance(value, str | bytes) or not isinstance(value, Sequence):
        raise RotorFileError(f"[[{key}]] must be a list of tables, got {_show(value)}")
    if len(value) > MAX_TABLES:
        raise RotorFileError(f"[[{key}]] may have at most {MAX_TABLES} entries, got {len(value)}")
    return [_table(t, f"{key}[{i}]") for i, t in enumerate(value)]


def _name(value: Any, where: str, choices: Mapping[str, Any] | Sequence[str]) -> str:
    """A string among ``choices`` (a name of [materials], a crack model, ...)."""
    if not isinstance(value, str) or value not in choices:
        raise RotorFileError(f"{where} {_show(value)} is not one of {sorted(choices)}")
    return value


def _unknown(table: Mapping[str, Any], allowed: set[str], where: str) -> None:
    extra = sorted(_show(k) for k in set(table) - allowed)
    if extra:
        shown = ", ".join(extra[:10]) + (f" and {len(extra) - 10} more" if len(extra) > 10 else "")
        raise RotorFileError(f"{where}: unknown key(s) {shown}; allowed: {', '.join(sorted(allowed))}")


def _materials(data: Mapping[str, Any]) -> dict[str, Material]:
    tables = data.get("materials", {})
    if not isinstance(tables, Mapping) or not tables:
        raise RotorFileError("[materials] must define at least one material table [materials.NAME]")
    if len(tables) > MAX_TABLES:
        raise RotorFileError(f"[materials] may define at most {MAX_TABLES} materials, got {len(tables)}")
    out = {}
    for name, value in tables.items():
        if not isinstance(name, str) or not name:
            raise RotorFileError(f"[materials] names must be non-empty strings, got {_show(name)}")
        where = f"materials.{name}"
        t = _table(value, where)
        _unknown(t, {"density", "youngs_modulus", "poisson_ratio", "shear_modulus"}, where)
        rho = _num(t, "density", where, "kg/m^3")
        e = _num(t, "youngs_modulus", where, "Pa")
        if ("poisson_ratio" in t) == ("shear_modulus" in t):
            raise RotorFileError(f"{where}: give exactly one of poisson_ratio [-] or shear_modulus [Pa]")
        try:
            if "poisson_ratio" in t:
                nu = _num(t, "poisson_ratio", where, "-", low=None)
                out[name] = Material.from_poisson(density=rho, youngs_modulus=e, poisson_ratio=nu, name=name)
            else:
                g = _num(t, "shear_modulus", where, "Pa")
                out[name] = Material(density=rho, youngs_modulus=e, shear_modulus=g, name=name)
        except ValueError as exc:
            raise RotorFileError(f"{where}: {exc}") from exc
    return out


def _shaft(data: Mapping[str, Any], materials: dict[str, Material], max_elements: int) -> tuple[ShaftSegment, ...]:
    sections = _tables(data, "shaft")
    if not sections:
        raise RotorFileError("[[shaft]] must contain at least one section")
    segs: list[ShaftSegment] = []
    for i, t in enumerate(sections):
        where = f"shaft[{i}]"
        _unknown(t, {"length", "outer_diameter", "inner_diameter", "material", "elements"}, where)
        length = _num(t, "length", where, "m")
        do = _num(t, "outer_diameter", where, "m", kind="length")
        di = _num(t, "inner_diameter", where, "m", strict=False, default=0.0, kind="length")
        if di >= do:
            raise RotorFileError(f"{where}.inner_diameter must be < outer_diameter = {do} [m], got {di}")
        raw_n = t.get("elements", 1)
        if isinstance(raw_n, bool) or not isinstance(raw_n, numbers.Integral) or int(raw_n) < 1:
            raise RotorFileError(f"{where}.elements must be an integer >= 1 [-], got {_show(raw_n)}")
        n_el = int(raw_n)
        if len(segs) + n_el > max_elements:
            raise RotorFileError(
                f"{where}.elements: the shaft may have at most {max_elements} elements [-] in all, "
                f"got {len(segs) + n_el} so far"
            )
        mat = t.get("material")
        if not isinstance(mat, str) or mat not in materials:
            raise RotorFileError(f"{where}.material {_show(mat)} is not defined in [materials]: {sorted(materials)}")
        try:
            seg = ShaftSegment(length=length / n_el, outer_diameter=do, inner_diameter=di, material=materials[mat])
        except ValueError as exc:
            raise RotorFileError(f"{where}: {exc}") from exc
        segs.extend([seg] * n_el)
    return tuple(segs)


def _node_at(position: float, nodes: np.ndarray[Any, np.dtype[np.float64]], where: str) -> int:
    total = float(nodes[-1])
    j = int(np.argmin(np.abs(nodes - position)))
    if not (-POSITION_TOL * total <= position <= total * (1 + POSITION_TOL)):
        raise RotorFileError(f"{where}.position must be in [0, {total}] [m], got {position}")
    if abs(nodes[j] - position) > POSITION_TOL * total:
        raise RotorFileError(
            f"{where}.position = {position} [m] is not at a node; nearest node {j} at {nodes[j]:.9g} m "
            "(refine [[shaft]] sections so that a node falls there)"
        )
    return j


def _disks(data: Mapping[str, Any], materials: dict[str, Material], nodes: Any) -> tuple[tuple[int, Disk], ...]:
    out = []
    for i, t in enumerate(_tables(data, "disk")):
        where = f"disk[{i}]"
        geometric = {"outer_diameter", "inner_diameter", "thickness", "material"}
        inertial = {"mass", "polar_inertia", "diametral_inertia"}
        _unknown(t, {"position"} | geometric | inertial, where)
        node = _node_at(_num(t, "position", where, "m", strict=False, kind="length"), nodes, where)
        try:
            if set(t) & geometric:
                disk = disk_from_geometry(
                    outer_diameter=_num(t, "outer_diameter", where, "m", kind="length"),
                    inner_diameter=_num(t, "inner_diameter", where, "m", strict=False, default=0.0, kind="length"),
                    thickness=_num(t, "thickness", where, "m", kind="length"),
                    material=materials[_name(t.get("material"), f"{where}.material", materials)],
                )
            else:
                disk = Disk(
                    mass=_num(t, "mass", where, "kg", strict=False),
                    polar_inertia=_num(t, "polar_inertia", where, "kg m^2", strict=False, kind="inertia"),
                    diametral_inertia=_num(t, "diametral_inertia", where, "kg m^2", strict=False, kind="inertia"),
                )
        except RotorFileError:
            raise
        except ValueError as exc:
            raise RotorFileError(f"{where}: {exc}") from exc
        out.append((node, disk))
    return tuple(out)


def _bearings(data: Mapping[str, Any], nodes: Any) -> tuple[tuple[int, Bearing], ...]:
    out = []
    for i, t in enumerate(_tables(data, "bearing")):
        where = f"bearing[{i}]"
        _unknown(t, _BEARING_KEYS, where)
        node = _node_at(_num(t, "position", where, "m", strict=False, kind="length"), nodes, where)
        kwargs = {}
        for key in sorted(_BEARING_KEYS - {"position"}):
            cross = key in ("kxy", "kyx", "cxy", "cyx")
            unit = {"k": "N/m", "c": "N s/m"}.get(key[0], "kg")
            unit = {"pedestal_stiffness": "N/m", "pedestal_damping": "N s/m"}.get(key, unit)
            kind = {"N/m": "stiffness", "N s/m": "damping", "kg": "mass"}[unit]
            kwargs[key] = _num(t, key, where, unit, low=None if cross else 0.0, strict=False, default=0.0, kind=kind)
        try:
            out.append((node, Bearing(**kwargs)))
        except ValueError as exc:
            raise RotorFileError(f"{where}: {exc}") from exc
    return tuple(out)


def _unbalances(data: Mapping[str, Any], nodes: Any) -> tuple[Unbalance, ...]:
    out = []
    for i, t in enumerate(_tables(data, "unbalance")):
        where = f"unbalance[{i}]"
        _unknown(t, {"position", "mass", "radius", "phase"}, where)
        node = _node_at(_num(t, "position", where, "m", strict=False, kind="length"), nodes, where)
        try:
            unbalance = Unbalance(
                node=node,
                mass=_num(t, "mass", where, "kg", strict=False),
                radius=_num(t, "radius", where, "m", strict=False, kind="length"),
                phase=_num(t, "phase", where, "rad", low=None, default=0.0, kind="angle"),
            )
        except ValueError as exc:
            raise RotorFileError(f"{where}: {exc}") from exc
        out.append(unbalance)
    return tuple(out)


def _first_bending_shape(rotor: FERotor) -> np.ndarray[Any, np.dtype[np.float64]]:
    """Lowest undamped bending mode of the X-Z plane at rest, ux at the nodes, largest |ux| = 1 [-]."""
    from rotorlab.models.fe_rotor import assemble

    system = assemble(rotor)
    nodes = np.arange(rotor.n_nodes)
    plane = np.sort(np.concatenate([6 * nodes, 6 * nodes + 4]))
    ix = np.ix_(plane, plane)
    k = 0.5 * (system.stiffness[ix] + system.stiffness[ix].T)
    import scipy.linalg

    _, vec = scipy.linalg.eigh(k, system.mass[ix], subset_by_index=(0, 0))
    ux = vec[0::2, 0]
    return np.asarray(ux / ux[np.argmax(np.abs(ux))], dtype=np.float64)


def _bow(data: Mapping[str, Any], rotor: FERotor) -> tuple[float, ...]:
    if data.get("bow") is None:
        return ()
    t = _table(data["bow"], "bow")
    _unknown(t, {"amplitude", "phase", "shape"}, "bow")
    amplitude = _num(t, "amplitude", "bow", "m", strict=False, kind="length")
    phase = _num(t, "phase", "bow", "rad", low=None, default=0.0, kind="angle")
    if t.get("shape", "first_mode") != "first_mode":
        raise RotorFileError(f"bow.shape must be 'first_mode', got {_show(t.get('shape'))}")
    try:
        shape = _first_bending_shape(rotor) * amplitude
    except ValueError as exc:  # scipy's LinAlgError is a ValueError
        raise RotorFileError(f"bow: the first bending mode cannot be computed for this rotor ({exc})") from exc
    return tuple(np.column_stack([shape * math.cos(phase), shape * math.sin(phase)]).ravel().tolist())


def _crack(data: Mapping[str, Any], rotor: FERotor) -> CrackSpec | None:
    """``[crack]`` -> CrackSpec in the element containing the position (the right one at a node)."""
    if data.get("crack") is None:
        return None
    t = _table(data["crack"], "crack")
    _unknown(t, {"position", "depth_ratio", "model", "kind"}, "crack")
    nodes = rotor.node_positions
    total = float(nodes[-1])
    position = _num(t, "position", "crack", "m", strict=False, kind="length")
    if position > total:
        raise RotorFileError(f"crack.position must be in [0, {total}] [m], got {position}")
    depth = _num(t, "depth_ratio", "crack", "-")
    if depth > 1.0:
        raise RotorFileError(f"crack.depth_ratio must be in (0, 1] [-] (a / D), got {depth}")
    model = t.get("model", "open")
    if not isinstance(model, str) or model not in CRACK_MODELS:
        raise RotorFileError(f"crack.model must be one of {CRACK_MODELS}, got {_show(model)}")
    kind = t.get("kind", "flexibility")
    if not isinstance(kind, str) or kind not in ("flexibility", "area_moment"):
        raise RotorFileError(f"crack.kind must be 'flexibility' or 'area_moment', got {_show(kind)}")
    element = min(int(np.searchsorted(nodes, position, side="right")) - 1, len(rotor.shaft) - 1)
    spec = CrackSpec(
        element=element,
        crack_position=min(max(position - float(nodes[element]), 0.0), rotor.shaft[element].length),
        depth_ratio=depth,
        model=model,
        kind=kind,
    )
    try:
        cracked_element_stiffness(dataclasses.replace(rotor, crack=spec), 0.0)
    except ValueError as exc:  # depth beyond the element kind's limit, hollow element, ...
        raise RotorFileError(f"crack: {exc}") from exc
    return spec


def _fluid(data: Mapping[str, Any], rotor: FERotor) -> tuple[FluidSpan, ...]:
    if data.get("fluid") is None:
        return ()
    from rotorlab.elements.fluid import fluid_coefficients

    t = _table(data["fluid"], "fluid")
    _unknown(t, {"start", "end", "density", "viscosity", "outer_radius", "frequency"}, "fluid")
    nodes = rotor.node_positions
    first = _node_at(_num(t, "start", "fluid", "m", strict=False, kind="length"), nodes, "fluid.start")
    last = _node_at(_num(t, "end", "fluid", "m", strict=False, kind="length"), nodes, "fluid.end")
    if last <= first:
        raise RotorFileError(f"fluid.end must be > fluid.start [m], got start {t['start']}, end {t['end']}")
    density = _num(t, "density", "fluid", "kg/m^3")
    viscosity = _num(t, "viscosity", "fluid", "Pa s")
    outer = _num(t, "outer_radius", "fluid", "m", kind="length") if "outer_radius" in t else None
    if "frequency" in t:
        frequency = _num(t, "frequency", "fluid", "rad/s")
    else:
        from rotorlab.analyses.modal import run_modal

        modal = run_modal(rotor, 0.0, n_modes=6)
        lateral = [
            w for w, kind in zip(modal.natural_frequencies, modal.kinds, strict=True) if kind in ("lateral", "coupled")
        ]
        frequency = float(lateral[0] if lateral else modal.natural_frequencies[0])
        if not (math.isfinite(frequency) and frequency > 0.0):
            raise RotorFileError(
                f"fluid.frequency [rad/s] is required for this rotor: its lowest lateral mode is {frequency!r} rad/s"
            )
    spans = []
    for i in range(first, last):
        radius = rotor.shaft[i].outer_diameter / 2.0
        if outer is not None and outer <= radius:
            raise RotorFileError(f"fluid.outer_radius must be > shaft radius {radius} [m], got {outer}")
        try:
            with warnings.catch_warnings(), np.errstate(all="ignore"):
                warnings.simplefilter("ignore", RuntimeWarning)  # checked below: a non-finite coefficient
                c = fluid_coefficients(
                    radius=radius, frequency=frequency, density=density, viscosity=viscosity, outer_radius=outer
                )
        except ValueError as exc:
            raise RotorFileError(f"fluid: {exc}") from exc
        if not (math.isfinite(c.added_mass_per_length) and math.isfinite(c.damping_per_length)):
            raise RotorFileError(
                f"fluid: the fluid model cannot be evaluated at this Stokes number (radius {radius} m, frequency "
                f"{frequency:.6g} rad/s, density {density} kg/m^3, viscosity {viscosity} Pa s)"
            )
        spans.append(
            FluidSpan(
                elements=(i,),
                added_mass_per_length=c.added_mass_per_length,
                damping_per_length=c.damping_per_length,
                laminar=c.laminar,
            )
        )
    return tuple(spans)


def _model_options(data: Mapping[str, Any]) -> dict[str, Any]:
    t = _table(data.get("model", {}), "model")
    _unknown(t, {"timoshenko", "rayleigh_alpha", "rayleigh_beta"}, "model")
    timoshenko = t.get("timoshenko", True)
    if not isinstance(timoshenko, bool):
        raise RotorFileError(f"model.timoshenko must be true or false, got {_show(timoshenko)}")
    return {
        "timoshenko": timoshenko,
        "rayleigh_alpha": _num(t, "rayleigh_alpha", "model", "1/s", strict=False, default=0.0),
        "rayleigh_beta": _num(t, "rayleigh_beta", "model", "s", strict=False, default=0.0),
    }


def parse_rotor_file(source: str | os.PathLike[str] | bytes | bytearray, *,
                     max_bytes: int = MAX_FILE_BYTES) -> dict[str, Any]:  # fmt: skip
    """The parsed TOML of a rotor file: a path, or the file's content as ``bytes`` (e.g. an upload).

    The size is checked before anything is read (a path must name a regular file of at most ``max_bytes``;
    at most ``max_bytes + 1`` bytes are ever read, in case it grows), then the bytes are decoded as UTF-8 and
    parsed. Nothing is executed and nothing is written.

    Parameters
    ----------
    source : str, path-like or bytes
        Path of a ``.toml`` file, or its content.
    max_bytes : int
        Largest accepted size [bytes].

    Raises
    ------
    RotorFileError
        Too large, not a regular file, unreadable, not UTF-8 or not TOML.
    """
    if isinstance(source, bytes | bytearray):
        raw = bytes(source)
    else:
        path = Path(source)
        try:
            info = path.stat()
            if not stat.S_ISREG(info.st_mode):
                raise RotorFileError(f"rotor file {path.name!r} is not a regular file")
            if info.st_size > max_bytes:
                raise RotorFileError(f"rotor file is {info.st_size} bytes; at most {max_bytes} bytes are accepted")
            with path.open("rb") as fh:
                raw = fh.read(max_bytes + 1)
        except OSError as exc:
            raise RotorFileError(f"rotor file {path.name!r} cannot be read: {exc.strerror or exc}") from exc
    if len(raw) > max_bytes:
        raise RotorFileError(f"rotor file is {len(raw)} bytes or more; at most {max_bytes} bytes are accepted")
    try:
        return tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise RotorFileError(f"rotor file is not UTF-8 text (byte {exc.start})") from exc
    except tomllib.TOMLDecodeError as exc:
        raise RotorFileError(f"rotor file is not valid TOML: {exc}") from exc
    except RecursionError:
        raise RotorFileError("rotor file is not valid TOML: nested too deeply") from None


def load_rotor(source: str | os.PathLike[str] | bytes | bytearray | Mapping[str, Any], *,
               max_elements: int = MAX_ELEMENTS, max_bytes: int = MAX_FILE_BYTES) -> FERotor:  # fmt: skip
    """Build an :class:`~rotorlab.models.fe_rotor.FERotor` from a TOML file, its content or an equivalent dict.

    Parameters
    ----------
    source : str, path-like, bytes or mapping
        Path of a ``.toml`` rotor file, the file's content as ``bytes`` (e.g. an upload; see
        :func:`parse_rotor_file`), or the parsed structure (schema in the module docstring).
    max_elements : int
        Most shaft finite elements accepted [-], at most ``MAX_ELEMENTS``.
    max_bytes : int
        Largest file accepted [bytes] (paths and bytes only).

    Returns
    -------
    FERotor

    Raises
    ------
    RotorFileError
        (a ``ValueError``) naming the offending key, its unit and the bound.
    """
    data = _table(
        source if isinstance(source, Mapping) else parse_rotor_file(source, max_bytes=max_bytes), "rotor file"
    )
    _unknown(data, _TOP_KEYS, "rotor file")
    materials = _materials(data)
    shaft = _shaft(data, materials, min(max_elements, MAX_ELEMENTS))
    try:
        return _assemble(data, materials, shaft)
    except RotorFileError:
        raise
    except ValueError as exc:  # a model-level check (FERotor, elements) that the table checks did not catch
        raise RotorFileError(f"rotor file: {exc}") from exc


def _assemble(data: Mapping[str, Any], materials: dict[str, Material], shaft: tuple[ShaftSegment, ...]) -> FERotor:
    options = _model_options(data)
    base = FERotor(shaft=shaft, **options)
    nodes = base.node_positions
    dry = FERotor(
        shaft=shaft,
        disks=_disks(data, materials, nodes),
        bearings=_bearings(data, nodes),
        unbalances=_unbalances(data, nodes),
        **options,
    )
    fluid = _fluid(data, dry)
    bow = _bow(data, dry)
    crack = _crack(data, dry)
    return FERotor(
        shaft=dry.shaft,
        disks=dry.disks,
        bearings=dry.bearings,
        unbalances=dry.unbalances,
        fluid=fluid,
        bow=bow,
        timoshenko=dry.timoshenko,
        rayleigh_alpha=dry.rayleigh_alpha,
        rayleigh_beta=dry.rayleigh_beta,
        crack=crack,
    )
