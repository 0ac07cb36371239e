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
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from rotorlab.elements.bearing import Bearing
from rotorlab.elements.disk import Disk, disk_from_geometry
from rotorlab.materials import Material
from rotorlab.models.fe_rotor import CrackSpec, FERotor, FluidSpan, ShaftSegment, Unbalance, cracked_element_stiffness

__all__ = ["load_rotor", "POSITION_TOL", "RotorFileError", "CRACK_MODELS"]

POSITION_TOL = 1e-6
"""Relative tolerance (to the total length) for matching a position to a node [-]."""

CRACK_MODELS = ("open", "mayes", "gasch", "weight_dominated", "response_dependent")
"""Crack model names accepted in ``[crack] model`` (the registry of ``rotorlab.cracks.models``)."""

_TOP_KEYS = {"model", "materials", "shaft", "disk", "bearing", "unbalance", "bow", "crack", "fluid", "meta"}
_BEARING_KEYS = {
    "position", "kxx", "kyy", "kxy", "kyx", "cxx", "cyy", "cxy", "cyx", "kzz", "czz",
    "pedestal_mass", "pedestal_stiffness", "pedestal_damping",
}  # fmt: skip


class RotorFileError(ValueError):
    """Invalid rotor description; the message names the key, its unit and the bound."""


def _num(table: Mapping[str, Any], key: str, where: str, unit: str, *, low: float | None = 0.0,
         strict: bool = True, default: float | None = None) -> float:  # fmt: skip
    """A finite number from ``table[key]`` with an optional lower bound."""
    if key not in table:
        if default is None:
            raise RotorFileError(f"{where}.{key} is required [{unit}]")
        return default
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise RotorFileError(f"{where}.{key} must be a finite number [{unit}], got {value!r}")
    if low is not None and (value <= low if strict else value < low):
        raise RotorFileError(f"{where}.{key} must be {'>' if strict else '>='} {low} [{unit}], got {value!r}")
    return float(value)


def _unknown(table: Mapping[str, Any], allowed: set[str], where: str) -> None:
    extra = sorted(set(table) - allowed)
    if extra:
        raise RotorFileError(f"{where}: unknown key(s) {extra}; allowed: {sorted(allowed)}")


def _materials(data: Mapping[str, Any]) -> dict[str, Material]:
    tables = data.get("materials", {})
    if not isinstance(tables, Mapping) or not tables:
        raise RotorFileError("[materials] must define at least one material table [materials.NAME]")
    out = {}
    for name, t in tables.items():
        where = f"materials.{name}"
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


def _shaft(data: Mapping[str, Any], materials: dict[str, Material]) -> tuple[ShaftSegment, ...]:
    sections = data.get("shaft", [])
    if not sections:
        raise RotorFileError("[[shaft]] must contain at least one section")
    segs: list[ShaftSegment] = []
    for i, t in enumerate(sections):
        where = f"shaft[{i}]"
        _unknown(t, {"length", "outer_diameter", "inner_diameter", "material", "elements"}, where)
        length = _num(t, "length", where, "m")
        do = _num(t, "outer_diameter", where, "m")
        di = _num(t, "inner_diameter", where, "m", strict=False, default=0.0)
        if di >= do:
            raise RotorFileError(f"{where}.inner_diameter must be < outer_diameter = {do} [m], got {di}")
        n_el = t.get("elements", 1)
        if isinstance(n_el, bool) or not isinstance(n_el, int) or n_el < 1:
            raise RotorFileError(f"{where}.elements must be an integer >= 1 [-], got {n_el!r}")
        mat = t.get("material")
        if mat not in materials:
            raise RotorFileError(f"{where}.material {mat!r} is not defined in [materials]: {sorted(materials)}")
        seg = ShaftSegment(length=length / n_el, outer_diameter=do, inner_diameter=di, material=materials[mat])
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
    for i, t in enumerate(data.get("disk", [])):
        where = f"disk[{i}]"
        geometric = {"outer_diameter", "inner_diameter", "thickness", "material"}
        inertial = {"mass", "polar_inertia", "diametral_inertia"}
        _unknown(t, {"position"} | geometric | inertial, where)
        node = _node_at(_num(t, "position", where, "m", strict=False), nodes, where)
        try:
            if set(t) & geometric:
                if t.get("material") not in materials:
                    raise RotorFileError(f"{where}.material {t.get('material')!r} is not defined in [materials]")
                disk = disk_from_geometry(
                    outer_diameter=_num(t, "outer_diameter", where, "m"),
                    inner_diameter=_num(t, "inner_diameter", where, "m", strict=False, default=0.0),
                    thickness=_num(t, "thickness", where, "m"),
                    material=materials[t["material"]],
                )
            else:
                disk = Disk(
                    mass=_num(t, "mass", where, "kg", strict=False),
                    polar_inertia=_num(t, "polar_inertia", where, "kg m^2", strict=False),
                    diametral_inertia=_num(t, "diametral_inertia", where, "kg m^2", strict=False),
                )
        except RotorFileError:
            raise
        except ValueError as exc:
            raise RotorFileError(f"{where}: {exc}") from exc
        out.append((node, disk))
    return tuple(out)


def _bearings(data: Mapping[str, Any], nodes: Any) -> tuple[tuple[int, Bearing], ...]:
    out = []
    for i, t in enumerate(data.get("bearing", [])):
        where = f"bearing[{i}]"
        _unknown(t, _BEARING_KEYS, where)
        node = _node_at(_num(t, "position", where, "m", strict=False), nodes, where)
        kwargs = {}
        for key in sorted(_BEARING_KEYS - {"position"}):
            cross = key in ("kxy", "kyx", "cxy", "cyx")
            unit = {"k": "N/m", "c": "N s/m"}.get(key[0], "kg")
            unit = {"pedestal_stiffness": "N/m", "pedestal_damping": "N s/m"}.get(key, unit)
            kwargs[key] = _num(t, key, where, unit, low=None if cross else 0.0, strict=False, default=0.0)
        try:
            out.append((node, Bearing(**kwargs)))
        except ValueError as exc:
            raise RotorFileError(f"{where}: {exc}") from exc
    return tuple(out)


def _unbalances(data: Mapping[str, Any], nodes: Any) -> tuple[Unbalance, ...]:
    out = []
    for i, t in enumerate(data.get("unbalance", [])):
        where = f"unbalance[{i}]"
        _unknown(t, {"position", "mass", "radius", "phase"}, where)
        node = _node_at(_num(t, "position", where, "m", strict=False), nodes, where)
        out.append(
            Unbalance(
                node=node,
                mass=_num(t, "mass", where, "kg", strict=False),
                radius=_num(t, "radius", where, "m", strict=False),
                phase=_num(t, "phase", where, "rad", low=None, default=0.0),
            )
        )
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
    t = data.get("bow")
    if t is None:
        return ()
    _unknown(t, {"amplitude", "phase", "shape"}, "bow")
    amplitude = _num(t, "amplitude", "bow", "m", strict=False)
    phase = _num(t, "phase", "bow", "rad", low=None, default=0.0)
    if t.get("shape", "first_mode") != "first_mode":
        raise RotorFileError(f"bow.shape must be 'first_mode', got {t.get('shape')!r}")
    shape = _first_bending_shape(rotor) * amplitude
    return tuple(np.column_stack([shape * math.cos(phase), shape * math.sin(phase)]).ravel().tolist())


def _crack(data: Mapping[str, Any], rotor: FERotor) -> CrackSpec | None:
    """``[crack]`` -> CrackSpec in the element containing the position (the right one at a node)."""
    t = data.get("crack")
    if t is None:
        return None
    _unknown(t, {"position", "depth_ratio", "model", "kind"}, "crack")
    nodes = rotor.node_positions
    total = float(nodes[-1])
    position = _num(t, "position", "crack", "m", strict=False)
    if position > total:
        raise RotorFileError(f"crack.position must be in [0, {total}] [m], got {position}")
    depth = _num(t, "depth_ratio", "crack", "-")
    if depth > 1.0:
        raise RotorFileError(f"crack.depth_ratio must be in (0, 1] [-] (a / D), got {depth}")
    model = t.get("model", "open")
    if model not in CRACK_MODELS:
        raise RotorFileError(f"crack.model must be one of {CRACK_MODELS}, got {model!r}")
    kind = t.get("kind", "flexibility")
    if kind not in ("flexibility", "area_moment"):
        raise RotorFileError(f"crack.kind must be 'flexibility' or 'area_moment', got {kind!r}")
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
    t = data.get("fluid")
    if t is None:
        return ()
    from rotorlab.elements.fluid import fluid_coefficients

    _unknown(t, {"start", "end", "density", "viscosity", "outer_radius", "frequency"}, "fluid")
    nodes = rotor.node_positions
    first = _node_at(_num(t, "start", "fluid", "m", strict=False), nodes, "fluid.start")
    last = _node_at(_num(t, "end", "fluid", "m", strict=False), nodes, "fluid.end")
    if last <= first:
        raise RotorFileError(f"fluid.end must be > fluid.start [m], got start {t['start']}, end {t['end']}")
    density = _num(t, "density", "fluid", "kg/m^3")
    viscosity = _num(t, "viscosity", "fluid", "Pa s")
    outer = _num(t, "outer_radius", "fluid", "m") if "outer_radius" in t else None
    if "frequency" in t:
        frequency = _num(t, "frequency", "fluid", "rad/s")
    else:
        from rotorlab.analyses.modal import run_modal

        modal = run_modal(rotor, 0.0, n_modes=6)
        lateral = [
            w for w, kind in zip(modal.natural_frequencies, modal.kinds, strict=True) if kind in ("lateral", "coupled")
        ]
        frequency = float(lateral[0] if lateral else modal.natural_frequencies[0])
    spans = []
    for i in range(first, last):
        radius = rotor.shaft[i].outer_diameter / 2.0
        if outer is not None and outer <= radius:
            raise RotorFileError(f"fluid.outer_radius must be > shaft radius {radius} [m], got {outer}")
        c = fluid_coefficients(
            radius=radius, frequency=frequency, density=density, viscosity=viscosity, outer_radius=outer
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
    t = data.get("model", {})
    _unknown(t, {"timoshenko", "rayleigh_alpha", "rayleigh_beta"}, "model")
    timoshenko = t.get("timoshenko", True)
    if not isinstance(timoshenko, bool):
        raise RotorFileError(f"model.timoshenko must be true or false, got {timoshenko!r}")
    return {
        "timoshenko": timoshenko,
        "rayleigh_alpha": _num(t, "rayleigh_alpha", "model", "1/s", strict=False, default=0.0),
        "rayleigh_beta": _num(t, "rayleigh_beta", "model", "s", strict=False, default=0.0),
    }


def load_rotor(source: str | Path | Mapping[str, Any]) -> FERotor:
    """Build an :class:`~rotorlab.models.fe_rotor.FERotor` from a TOML file or an equivalent dict.

    Parameters
    ----------
    source : str, Path or mapping
        Path of a ``.toml`` rotor file, or the parsed structure (schema in the module docstring).

    Returns
    -------
    FERotor

    Raises
    ------
    RotorFileError
        (a ``ValueError``) naming the offending key, its unit and the bound.
    """
    if isinstance(source, Mapping):
        data: Mapping[str, Any] = source
    else:
        data = tomllib.loads(Path(source).read_text(encoding="utf-8"))
    _unknown(data, _TOP_KEYS, "rotor file")
    materials = _materials(data)
    shaft = _shaft(data, materials)
    base = FERotor(shaft=shaft, **_model_options(data))
    nodes = base.node_positions
    dry = FERotor(
        shaft=shaft,
        disks=_disks(data, materials, nodes),
        bearings=_bearings(data, nodes),
        unbalances=_unbalances(data, nodes),
        **_model_options(data),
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
