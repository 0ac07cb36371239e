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
