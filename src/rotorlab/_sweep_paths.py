"""Parameter paths of a sweep: parsing, validation against the rotor-file schema, application to a case.

A path names one value of a study case with dot-separated keys:

* rotor-file paths follow the TOML schema of :mod:`rotorlab.io`: ``bearing.0.kxx`` (array tables take an index,
  or ``*`` for every entry), ``fluid.viscosity``, ``materials.steel.youngs_modulus``, ``model.rayleigh_beta``;
* ``drive.<field>`` (nested: ``drive.motor.stall_torque``) is a field of the analysis' drive dataclass;
* ``analysis.<field>`` is an option of the analysis spec (``analysis.speed``, ``analysis.duration``).

A grid key may join several paths with commas (``bearing.*.kxx,bearing.*.kyy``): every path receives the same
value (isotropic supports). Errors are :class:`SweepPathError` (a ``ValueError``) naming the path.
"""

from __future__ import annotations

import copy
import dataclasses
import re
from collections.abc import Mapping
from typing import Any

__all__ = ["SweepPathError", "RotorPath", "parse_key", "apply_rotor", "apply_spec", "unit_of", "TABLE_ARRAYS"]

_K, _C = "N/m", "N s/m"
#: Leaf keys and units of the rotor-file schema (mirrors the docstring of rotorlab.io).
_SCHEMA: dict[str, dict[str, str]] = {
    "model": {"timoshenko": "-", "rayleigh_alpha": "1/s", "rayleigh_beta": "s"},
    "materials": {"density": "kg/m^3", "youngs_modulus": "Pa", "poisson_ratio": "-", "shear_modulus": "Pa"},
    "shaft": {"length": "m", "outer_diameter": "m", "inner_diameter": "m", "material": "", "elements": "-"},
    "disk": {
        "position": "m", "mass": "kg", "polar_inertia": "kg m^2", "diametral_inertia": "kg m^2",
        "outer_diameter": "m", "inner_diameter": "m", "thickness": "m", "material": "",
    },
    "bearing": {
        "position": "m", "kxx": _K, "kyy": _K, "kxy": _K, "kyx": _K, "kzz": _K, "cxx": _C, "cyy": _C, "cxy": _C,
        "cyx": _C, "czz": _C, "pedestal_mass": "kg", "pedestal_stiffness": _K, "pedestal_damping": _C,
    },
    "unbalance": {"position": "m", "mass": "kg", "radius": "m", "phase": "rad"},
    "bow": {"amplitude": "m", "phase": "rad", "shape": ""},
    "crack": {"position": "m", "depth_ratio": "-", "model": "", "kind": ""},
    "fluid": {
        "start": "m", "end": "m", "density": "kg/m^3", "viscosity": "Pa s", "outer_radius": "m",
        "frequency": "rad/s",
    },
}  # fmt: skip
#: Tables that are arrays of tables (``[[shaft]]``) and take an index.
TABLE_ARRAYS = frozenset({"shaft", "disk", "bearing", "unbalance"})
#: Tables that a path may create when the base rotor has none (all their keys are optional).
_CREATABLE = frozenset({"model"})
_SPEC_ROOTS = ("drive", "analysis")


class SweepPathError(ValueError):
    """A grid path that does not name a parameter of the case; the message names the path."""


@dataclasses.dataclass(frozen=True, slots=True)
class RotorPath:
    """One validated path: ``root`` is ``"rotor"``, ``"drive"`` or ``"analysis"``; ``keys`` the rest."""

    text: str
    root: str
    keys: tuple[str, ...]
    unit: str


def _rotor_path(text: str, keys: list[str], base: Mapping[str, Any]) -> RotorPath:
    top = keys[0]
    if top not in _SCHEMA:
        roots = sorted([*_SCHEMA, *_SPEC_ROOTS])
        raise SweepPathError(f"path {text!r}: unknown table {top!r}; a path starts with one of {roots}")
    if top in TABLE_ARRAYS:
        entries = base.get(top, [])
        if len(keys) != 3:
            raise SweepPathError(f"path {text!r}: expected {top}.INDEX.KEY (INDEX an integer or *)")
        if keys[1] != "*" and not (keys[1].isdigit() and int(keys[1]) < len(entries)):
            raise SweepPathError(f"path {text!r}: index {keys[1]!r} not in the base rotor's {len(entries)} [[{top}]]")
        if not entries:
            raise SweepPathError(f"path {text!r}: the base rotor has no [[{top}]] table")
    elif top == "materials":
        if len(keys) != 3 or keys[1] not in base.get("materials", {}):
            names = sorted(base.get("materials", {}))
            raise SweepPathError(f"path {text!r}: expected materials.NAME.KEY with NAME in {names}")
    else:
        if len(keys) != 2:
            raise SweepPathError(f"path {text!r}: expected {top}.KEY")
        if top not in base and top not in _CREATABLE:
            raise SweepPathError(f"path {text!r}: the base rotor has no [{top}] table to vary")
    leaf = keys[-1]
    if leaf not in _SCHEMA[top]:
        raise SweepPathError(f"path {text!r}: unknown key {leaf!r} in [{top}]; allowed: {sorted(_SCHEMA[top])}")
    return RotorPath(text=text, root="rotor", keys=tuple(keys), unit=_SCHEMA[top][leaf])


_UNIT_RE = r"\n    {name} : [^\n]*\n(?:        [^\n]*\n)*?        [^\n]*\[([^\]]+)\]"


def _field_unit(cls: type, name: str) -> str:
    """Unit in brackets of a numpydoc ``Parameters`` entry of a dataclass ([-] if none is stated)."""
    for klass in cls.__mro__:
        match = re.search(_UNIT_RE.format(name=re.escape(name)), klass.__doc__ or "")
        if match:
            return match.group(1)
    return "-"


def _spec_path(text: str, keys: list[str], spec: object) -> RotorPath:
    obj: object = spec
    chain = keys if keys[0] == "drive" else keys[1:]
    if not chain:
        raise SweepPathError(f"path {text!r}: expected analysis.FIELD")
    unit = "-"
    for depth, key in enumerate(chain):
        if not dataclasses.is_dataclass(obj) or key not in {f.name for f in dataclasses.fields(obj)}:
            names = sorted(f.name for f in dataclasses.fields(obj)) if dataclasses.is_dataclass(obj) else []
            owner = type(obj).__name__
            raise SweepPathError(f"path {text!r}: {owner} has no field {key!r}; fields: {names}")
        unit = _field_unit(type(obj), key)
        if depth < len(chain) - 1:
            obj = getattr(obj, key)
    return RotorPath(text=text, root=keys[0], keys=tuple(chain), unit=unit)


def parse_key(key: str, base: Mapping[str, Any], spec: object) -> tuple[RotorPath, ...]:
    """Validate a grid key (one path or comma-joined paths) against the base rotor and the analysis spec.

    Parameters
    ----------
    key : str
        Grid key, e.g. ``"bearing.*.kxx,bearing.*.kyy"`` or ``"drive.acceleration"``.
    base : mapping
        Base rotor description (the parsed TOML schema).
    spec : dataclass
        Analysis spec (holds ``drive`` for ``drive.*`` paths).

    Returns
    -------
    tuple of RotorPath

    Raises
    ------
    SweepPathError
        Naming the offending path and what would be valid.
    """
    out = []
    for text in (part.strip() for part in key.split(",")):
        keys = text.split(".")
        if not text or any(not k for k in keys):
            raise SweepPathError(f"path {text!r} in grid key {key!r}: empty key")
        if keys[0] in _SPEC_ROOTS:
            out.append(_spec_path(text, keys, spec))
        else:
            out.append(_rotor_path(text, keys, base))
    units = {p.unit for p in out}
    if len(units) > 1:
        raise SweepPathError(f"grid key {key!r} joins paths of different units {sorted(units)}")
    return tuple(out)


def unit_of(paths: tuple[RotorPath, ...]) -> str:
    """Common unit of the paths of one grid key."""
    return paths[0].unit


def _plain(value: Any) -> Any:
    """numpy scalars to the Python types the TOML loader accepts."""
    return value.item() if hasattr(value, "item") else value


def apply_rotor(base: Mapping[str, Any], assignments: list[tuple[RotorPath, Any]]) -> dict[str, Any]:
    """A deep copy of ``base`` with the rotor-file assignments made."""
    doc: dict[str, Any] = copy.deepcopy(dict(base))
    for path, value in assignments:
        top, *rest = path.keys
        if top in TABLE_ARRAYS:
            entries = doc[top] if rest[0] == "*" else [doc[top][int(rest[0])]]
            for entry in entries:
                entry[rest[1]] = _plain(value)
        elif top == "materials":
            doc["materials"][rest[0]][rest[1]] = _plain(value)
        else:
            doc.setdefault(top, {})[rest[0]] = _plain(value)
    return doc


def _replace(obj: Any, keys: tuple[str, ...], value: Any) -> Any:
    if len(keys) == 1:
        return dataclasses.replace(obj, **{keys[0]: _plain(value)})
    return dataclasses.replace(obj, **{keys[0]: _replace(getattr(obj, keys[0]), keys[1:], value)})


def apply_spec(spec: Any, assignments: list[tuple[RotorPath, Any]]) -> Any:
    """The analysis spec with ``drive.*`` / ``analysis.*`` assignments made (validated by its dataclasses)."""
    for path, value in assignments:
        spec = _replace(spec, path.keys, value)
    return spec
