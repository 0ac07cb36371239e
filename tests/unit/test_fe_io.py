"""Unit tests of the TOML rotor description and load_rotor (rotorlab.io)."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from rotorlab.analyses.modal import run_modal
from rotorlab.io import RotorFileError, load_rotor

PRESETS = Path(__file__).resolve().parents[2] / "assets" / "presets"
FE_PRESETS = ["paper001_fe_rotor.toml", "paper000_delaval_fe.toml", "two_disk_rotor.toml"]

BASE: dict[str, Any] = {
    "materials": {"steel": {"density": 7800.0, "youngs_modulus": 2.0e11, "poisson_ratio": 0.3}},
    "shaft": [{"length": 1.0, "outer_diameter": 0.05, "material": "steel", "elements": 4}],
    "disk": [{"position": 0.5, "mass": 3.0, "polar_inertia": 0.01, "diametral_inertia": 0.005}],
    "bearing": [{"position": 0.0, "kxx": 1e6, "kyy": 1e6}, {"position": 1.0, "kxx": 1e6, "kyy": 1e6}],
}


def _with(path: tuple[Any, ...], value: Any) -> dict[str, Any]:
    data = copy.deepcopy(BASE)
    target: Any = data
    for key in path[:-1]:
        target = target[key]
    if value is _DELETE:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return data


_DELETE = object()


@pytest.mark.parametrize("name", FE_PRESETS)
def test_presets_load_and_solve(name: str) -> None:
    rotor = load_rotor(PRESETS / name)
    modal = run_modal(rotor, 0.0, n_modes=4)
    assert np.all(modal.natural_frequencies > 0.0)


def test_dict_and_file_forms_agree(tmp_path: Path) -> None:
    text = (PRESETS / "two_disk_rotor.toml").read_text(encoding="utf-8")
    (tmp_path / "r.toml").write_text(text, encoding="utf-8")
    import tomllib

    assert load_rotor(tmp_path / "r.toml") == load_rotor(tomllib.loads(text))


def test_elements_split_sections_and_nodes() -> None:
    rotor = load_rotor(BASE)
    assert rotor.n_nodes == 5
    assert dict(rotor.disks).keys() == {2}
    assert [node for node, _ in rotor.bearings] == [0, 4]


@pytest.mark.parametrize(
    ("path", "value", "match"),
    [
        (("materials", "steel", "density"), -1.0, r"materials.steel.density must be > 0.0 \[kg/m\^3\]"),
        (("materials", "steel", "poisson_ratio"), 0.7, r"poisson_ratio must be in \(-1, 0.5\]"),
        (("materials", "steel", "youngs_modulus"), "big", r"youngs_modulus must be a finite number \[Pa\]"),
        (("shaft", 0, "length"), 0.0, r"shaft\[0\].length must be > 0.0 \[m\]"),
        (("shaft", 0, "inner_diameter"), 0.06, r"shaft\[0\].inner_diameter must be < outer_diameter"),
        (("shaft", 0, "elements"), 0, r"shaft\[0\].elements must be an integer >= 1"),
        (("shaft", 0, "material"), "wood", r"shaft\[0\].material 'wood' is not defined"),
        (("shaft", 0, "colour"), "red", r"shaft\[0\]: unknown key"),
        (("disk", 0, "position"), 0.3, r"disk\[0\].position = 0.3 \[m\] is not at a node"),
        (("disk", 0, "position"), 1.5, r"disk\[0\].position must be in \[0, 1.0\] \[m\]"),
        (("disk", 0, "mass"), -2.0, r"disk\[0\].mass must be >= 0.0 \[kg\]"),
        (("bearing", 0, "kxx"), -5.0, r"bearing\[0\].kxx must be >= 0.0 \[N/m\]"),
        (("bearing", 0, "cyy"), -5.0, r"bearing\[0\].cyy must be >= 0.0 \[N s/m\]"),
        (("bearing", 0, "pedestal_mass"), 2.0, r"pedestal_stiffness must be > 0 \[N/m\]"),
        (("model",), {"rayleigh_beta": -1.0}, r"model.rayleigh_beta must be >= 0.0 \[s\]"),
        (("shaft", 0, "outer_diameter"), _DELETE, r"shaft\[0\].outer_diameter is required \[m\]"),
    ],
)
def test_errors_name_key_unit_and_bound(path: tuple[Any, ...], value: Any, match: str) -> None:
    with pytest.raises(RotorFileError, match=match):
        load_rotor(_with(path, value))


def test_unknown_top_level_table_is_refused() -> None:
    with pytest.raises(RotorFileError, match="unknown key"):
        load_rotor({**BASE, "seals": []})


@pytest.mark.parametrize(
    ("crack", "match"),
    [
        ({"position": 0.5, "depth_ratio": 1.5, "model": "open"}, r"crack.depth_ratio must be in \(0, 1\] \[-\]"),
        ({"position": 0.5, "depth_ratio": 0.3, "model": "magic"}, r"crack.model must be one of"),
        ({"position": 2.0, "depth_ratio": 0.3}, r"crack.position must be in \[0, 1.0\] \[m\]"),
        ({"position": 0.5, "depth_ratio": 0.7, "model": "open"}, r"crack: .*depth_ratio .*\[0, 0.5\] \[-\]"),
        ({"position": 0.5, "depth_ratio": 0.3, "kind": "glued"}, r"crack.kind must be"),
    ],
)
def test_crack_table_validated(crack: dict[str, Any], match: str) -> None:
    with pytest.raises(RotorFileError, match=match):
        load_rotor({**BASE, "crack": crack})


@pytest.mark.parametrize(("position", "element", "local"), [(0.5, 2, 0.0), (0.6, 2, 0.1), (1.0, 3, 0.25)])
def test_crack_lands_in_the_containing_element(position: float, element: int, local: float) -> None:
    rotor = load_rotor({**BASE, "crack": {"position": position, "depth_ratio": 0.3}})
    assert rotor.crack is not None
    assert rotor.crack.element == element
    assert rotor.crack.crack_position == pytest.approx(local)
    # the crack softens the rotor (frozen open at Phi = 0): first frequency below the intact one
    cracked = run_modal(rotor, 0.0, n_modes=1).natural_frequencies[0]
    assert cracked < run_modal(load_rotor(BASE), 0.0, n_modes=1).natural_frequencies[0]


def test_fluid_adds_mass_and_damping() -> None:
    dry = run_modal(load_rotor(BASE), 0.0, n_modes=2)
    fluid = {"start": 0.25, "end": 0.75, "density": 1000.0, "viscosity": 1e-3, "outer_radius": 0.05}
    rotor = load_rotor({**BASE, "fluid": fluid})
    assert [s.elements for s in rotor.fluid] == [(1,), (2,)]
    wet = run_modal(rotor, 0.0, n_modes=2)
    assert wet.natural_frequencies[0] < dry.natural_frequencies[0]
    assert abs(dry.damping_ratios[0]) < 1e-9  # undamped dry rotor (eig round-off only)
    assert wet.damping_ratios[0] > 1e-6  # viscous fluid damping
    with pytest.raises(RotorFileError, match=r"fluid.outer_radius must be > shaft radius"):
        load_rotor({**BASE, "fluid": {**fluid, "outer_radius": 0.02}})
    with pytest.raises(RotorFileError, match=r"fluid.viscosity must be > 0.0 \[Pa s\]"):
        load_rotor({**BASE, "fluid": {**fluid, "viscosity": 0.0}})


def test_bow_has_first_mode_shape() -> None:
    rotor = load_rotor({**BASE, "bow": {"amplitude": 1e-4, "phase": np.pi / 2}})
    bow = np.array(rotor.bow).reshape(-1, 2)
    assert bow.shape == (5, 2)
    np.testing.assert_allclose(bow[:, 0], 0.0, atol=1e-20)
    assert np.max(np.abs(bow[:, 1])) == pytest.approx(1e-4)
    assert np.argmax(np.abs(bow[:, 1])) == 2  # symmetric rotor: bow peaks at mid-span


# ------------------------------------------------------------------------------ untrusted input (issue 9)
from rotorlab.io import BOUNDS, MAX_ELEMENTS, MAX_TABLES, parse_rotor_file  # noqa: E402


def test_bytes_and_path_forms_agree(tmp_path: Path) -> None:
    content = (PRESETS / "two_disk_rotor.toml").read_bytes()
    (tmp_path / "r.toml").write_bytes(content)
    assert load_rotor(content) == load_rotor(tmp_path / "r.toml") == load_rotor(str(tmp_path / "r.toml"))


def test_file_size_is_checked_before_reading(tmp_path: Path) -> None:
    big = tmp_path / "big.toml"
    big.write_bytes(b"# padding\n" * 30_000)  # 300 kB of valid TOML comments, over the 256 kB default
    with pytest.raises(RotorFileError, match=r"rotor file is 300000 bytes; at most 262144 bytes"):
        load_rotor(big)
    with pytest.raises(RotorFileError, match=r"at most 262144 bytes"):
        load_rotor(big.read_bytes())
    small = (PRESETS / "two_disk_rotor.toml").read_bytes()
    with pytest.raises(RotorFileError, match=r"at most 100 bytes"):
        load_rotor(small, max_bytes=100)


def test_special_files_and_folders_are_refused(tmp_path: Path) -> None:
    with pytest.raises(RotorFileError, match="not a regular file"):
        load_rotor(tmp_path)  # a folder
    if Path("/dev/zero").exists():  # endless: would never finish reading without the regular-file check
        with pytest.raises(RotorFileError, match="not a regular file"):
            load_rotor("/dev/zero")
    with pytest.raises(RotorFileError, match="cannot be read"):
        load_rotor(tmp_path / "missing.toml")


@pytest.mark.parametrize(
    ("content", "match"),
    [
        (b"\xff\xfe[shaft]", r"not UTF-8 text \(byte 0\)"),
        (b"[materials\n", r"not valid TOML"),
        (b"x = " + b"[" * 5000 + b"]" * 5000, r"not valid TOML|unknown key"),
        (
            b"shaft = 3\n[materials.s]\ndensity = 1.0\nyoungs_modulus = 1.0\npoisson_ratio = 0.3",
            r"\[\[shaft\]\] must be a list of tables",
        ),
    ],
    ids=["not-utf8", "unclosed-table", "deep-nesting", "shaft-not-a-list"],
)
def test_malformed_files_give_a_message(content: bytes, match: str) -> None:
    with pytest.raises(RotorFileError, match=match):
        load_rotor(content)


@pytest.mark.parametrize("literal", ["nan", "inf", "-inf", "+nan"])
def test_nan_and_infinity_literals_are_refused(literal: str) -> None:
    text = (PRESETS / "two_disk_rotor.toml").read_text(encoding="utf-8")
    import re

    bad, count = re.subn(r"(?m)^(density\s*=\s*)[^#\n]+", rf"\g<1>{literal}", text, count=1)
    assert count == 1, "the preset has a density line to replace"
    with pytest.raises(RotorFileError, match=r"density must be a finite number \[kg/m\^3\]"):
        load_rotor(bad.encode())


@pytest.mark.parametrize(
    ("path", "value", "match"),
    [
        (("materials", "steel", "density"), float("nan"), r"density must be a finite number"),
        (("materials", "steel", "youngs_modulus"), 10**400, r"youngs_modulus must be a finite number"),
        (("materials", "steel", "youngs_modulus"), 1e15, r"youngs_modulus must be in \[0, 1e\+13\] \[Pa\]"),
        (("materials", "steel", "density"), True, r"density must be a finite number"),
        (("shaft", 0, "length"), 5e3, r"shaft\[0\].length must be in \[0, 1000\] \[m\]"),
        (("shaft", 0, "elements"), 10**18, r"at most 500 elements \[-\] in all"),
        (("shaft", 0, "elements"), 2.0, r"elements must be an integer >= 1"),
        (("shaft", 0, "material"), ["steel"], r"material \['steel'\] is not defined"),
        (("disk", 0, "mass"), 1e9, r"disk\[0\].mass must be in \[0, 1e\+07\] \[kg\]"),
        (("disk", 0), "heavy", r"disk\[0\] must be a table"),
        (("bearing", 0, "kxy"), -1e14, r"bearing\[0\].kxy must be in \[-1e\+13, 1e\+13\] \[N/m\]"),
        (("bearing",), {"position": 0.0}, r"\[\[bearing\]\] must be a list of tables"),
        (("materials", "steel"), 7800.0, r"materials.steel must be a table"),
        (("model",), {"timoshenko": "yes"}, r"model.timoshenko must be true or false"),
        (("model",), "fast", r"model must be a table"),
    ],
    ids=lambda v: str(v)[:20],
)
def test_untrusted_values_are_refused_with_their_bound(path: tuple[Any, ...], value: Any, match: str) -> None:
    with pytest.raises(RotorFileError, match=match):
        load_rotor(_with(path, value))


def test_unknown_keys_are_named_even_when_not_strings() -> None:
    with pytest.raises(RotorFileError, match=r"rotor file: unknown key\(s\) 'seals', 3; allowed: bearing, bow"):
        load_rotor({**BASE, "seals": [], 3: 1})


def test_element_and_table_counts_are_bounded() -> None:
    with pytest.raises(RotorFileError, match=r"at most 3 elements"):
        load_rotor(BASE, max_elements=3)  # the dashboard asks for fewer than MAX_ELEMENTS
    assert load_rotor(BASE, max_elements=4).n_nodes == 5
    many = {**BASE, "unbalance": [{"position": 0.5, "mass": 1e-3, "radius": 0.01}] * (MAX_TABLES + 1)}
    with pytest.raises(RotorFileError, match=rf"\[\[unbalance\]\] may have at most {MAX_TABLES} entries"):
        load_rotor(many)
    assert MAX_ELEMENTS * 6 < 4000  # dense eigenproblems of the library stay below ~4000 DOF


def test_bounds_admit_every_preset_value() -> None:
    """The physical ranges are generous: every number of every preset lies well inside them."""
    import tomllib

    for name in FE_PRESETS:
        load_rotor(PRESETS / name)  # no bound hit
        data = tomllib.loads((PRESETS / name).read_text(encoding="utf-8"))
        for table in data.get("bearing", []):
            assert all(abs(v) <= BOUNDS["stiffness"][1] / 1e3 for k, v in table.items() if k.startswith("k"))


def test_parse_never_writes_or_executes(tmp_path: Path) -> None:
    """A rotor file is data: parsing a file with code-looking strings returns them as strings, writes nothing."""
    before = sorted(tmp_path.iterdir())
    content = b"__import__ = \"os.system('touch pwned')\"\n[model]\ntimoshenko = true\n"
    parsed = parse_rotor_file(content)
    assert parsed["__import__"].startswith("os.system")
    with pytest.raises(RotorFileError, match=r"unknown key\(s\) '__import__'"):
        load_rotor(content)
    assert sorted(tmp_path.iterdir()) == before and not Path("pwned").exists()
