"""Properties of rotorlab.sweep: assignments reach the model, and every case sits at its own coordinates."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from rotorlab.analyses.static import run_static
from rotorlab.io import load_rotor
from rotorlab.metrics import MaxDeflection
from rotorlab.study import StaticAnalysis, build_case, load_base, sweep

PRESET = "paper001_fe_rotor"
BASE = load_base(PRESET)
STIFF = st.floats(min_value=1e3, max_value=1e8, allow_nan=False)
KEYS = st.sampled_from(["kxx", "kyy", "cxx", "cyy", "kzz"])


@settings(max_examples=40, deadline=None)
@given(index=st.sampled_from(["0", "1", "*"]), key=KEYS, value=STIFF)
def test_assignment_reaches_the_model(index: str, key: str, value: float) -> None:
    rotor_doc, _ = build_case(BASE, {f"bearing.{index}.{key}": value}, StaticAnalysis())
    rotor = load_rotor(rotor_doc)
    changed = [0, 1] if index == "*" else [int(index)]
    for i, (_, bearing) in enumerate(rotor.bearings):
        expected = value if i in changed else BASE["bearing"][i].get(key, 0.0)
        assert getattr(bearing, key) == expected
    assert load_base(PRESET) == BASE  # the base description is never mutated


@settings(max_examples=8, deadline=None)
@given(
    stiffness=st.lists(STIFF, min_size=1, max_size=3, unique=True),
    density=st.lists(st.floats(min_value=1e3, max_value=1e4), min_size=1, max_size=2, unique=True),
)
def test_each_case_is_at_its_coordinates(stiffness: list[float], density: list[float]) -> None:
    """The study's value at (k, rho) equals a direct run of that case (no permutation of the factorial grid)."""
    grid = {"bearing.*.kxx,bearing.*.kyy": stiffness, "materials.aluminium.density": density}
    ds = sweep(PRESET, grid, StaticAnalysis(), [MaxDeflection()])
    assert ds["max_deflection"].shape == (len(stiffness), len(density))
    for i, k in enumerate(stiffness):
        for j, rho in enumerate(density):
            doc, spec = build_case(BASE, {"bearing.*.kxx,bearing.*.kyy": k, "materials.aluminium.density": rho},
                                   StaticAnalysis())  # fmt: skip
            direct = run_static(load_rotor(doc), gravity=spec.gravity).max_deflection
            assert ds["max_deflection"].values[i, j] == direct
    np.testing.assert_array_equal(ds["bearing.*.kxx,bearing.*.kyy"].values, stiffness)
