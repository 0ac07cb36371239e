"""Random and malformed input to every door of the numerics: nothing but a documented ValueError comes out.

Issue 9 ("bad input"): whatever a client sends (slider values, URL query strings, an uploaded rotor file), the
server answers with a message, never a traceback, and never plots NaN or infinity. Hypothesis feeds

* random and mutated rotor descriptions (dicts, TOML bytes, arbitrary bytes) to ``rotorlab.io.load_rotor``:
  it returns a rotor or raises ``RotorFileError``;
* random query strings and raw values to the app's forms (``app.forms``, ``app.fe.forms``,
  ``app.cardan.forms``; imported read-only), through ``app.common.apply_query`` as the URL does, then the
  form's ``to_params``: at most a ``ValueError``, and valid settings are finite;
* random parameter sets, with small sizes, to the ``run_*`` entry points (de Laval, FE modal / Campbell /
  unbalance / run-up, Cardan): a ``ValueError`` or a result whose every number is finite.

The only infinities allowed are the documented ones: ``run_delaval_forced`` returns ``inf`` amplitudes at an
undamped resonance (its docstring), which the app hides. Each test draws a bounded number of examples with no
deadline (the machine is shared), the whole module taking well under 60 s.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rotorlab.io import RotorFileError, load_rotor
from rotorlab.models.fe_rotor import FERotor

PRESETS = Path(__file__).resolve().parents[2] / "assets" / "presets"
FE_PRESETS = ["paper001_fe_rotor.toml", "paper000_delaval_fe.toml", "two_disk_rotor.toml"]
#: Examples per test: enough to hit every mutation kind many times, few enough for < 60 s in all.
FAST = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
SLOW = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
#: Most shaft elements of a random rotor [-]: small systems keep each solver call in milliseconds.
SMALL_ELEMENTS = 6

# ----------------------------------------------------------------------------------------------- strategies
JUNK = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.sampled_from([math.nan, math.inf, -math.inf, 0, -0.0, 1e308, -1e-308, 10**400, True, False, None]),
    st.text(max_size=6),
    st.lists(st.integers(), max_size=3),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)
POSITIVE = st.floats(min_value=1e-3, max_value=1e3)


@st.composite
def rotor_dicts(draw: st.DrawFn) -> dict[str, Any]:
    """A small rotor description with plausible random values (mostly valid), optional crack, fluid and bow."""
    n_el = draw(st.integers(1, SMALL_ELEMENTS))
    length = draw(st.floats(0.1, 3.0))
    nodes = [length * i / n_el for i in range(n_el + 1)]
    node = st.sampled_from(nodes)
    data: dict[str, Any] = {
        "materials": {
            "m": {
                "density": draw(st.floats(100.0, 2e4)),
                "youngs_modulus": draw(st.floats(1e9, 5e11)),
                "poisson_ratio": draw(st.floats(0.0, 0.49)),
            }
        },
        "shaft": [{"length": length, "outer_diameter": draw(st.floats(0.005, 0.2)), "material": "m", "elements": n_el}],
        "bearing": [
            {"position": 0.0, "kxx": draw(st.floats(1e3, 1e10)), "kyy": draw(st.floats(1e3, 1e10)), "cxx": 10.0},
            {"position": length, "kxx": draw(st.floats(1e3, 1e10)), "kyy": draw(st.floats(1e3, 1e10)), "cyy": 10.0},
        ],
        "disk": [{"position": draw(node), "mass": draw(POSITIVE), "polar_inertia": 0.01, "diametral_inertia": 0.005}],
        "unbalance": [{"position": draw(node), "mass": 1e-3, "radius": 0.02, "phase": draw(st.floats(-7.0, 7.0))}],
    }
    if draw(st.booleans()):
        data["crack"] = {
            "position": draw(st.floats(0.0, length)),
            "depth_ratio": draw(st.floats(0.01, 0.5)),
            "model": draw(st.sampled_from(["open", "mayes", "gasch", "weight_dominated", "response_dependent"])),
        }
        if data["crack"]["model"] == "weight_dominated":  # defined on the area-moment element only
            data["crack"]["kind"] = "area_moment"
    if draw(st.booleans()):
        data["model"] = {"rayleigh_beta": draw(st.floats(0.0, 1e-4)), "timoshenko": draw(st.booleans())}
    if n_el >= 2 and draw(st.booleans()):
        data["fluid"] = {"start": nodes[0], "end": nodes[-1], "density": 1000.0, "viscosity": draw(POSITIVE) * 1e-3}
    if draw(st.booleans()):
        data["bow"] = {"amplitude": draw(st.floats(0.0, 1e-4))}
    return data


def _leaf_paths(data: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    paths = [prefix] if prefix else []
    if isinstance(data, dict):
        for key, value in data.items():
            paths += _leaf_paths(value, (*prefix, key))
    elif isinstance(data, list):
        for i, value in enumerate(data):
            paths += _leaf_paths(value, (*prefix, i))
    return paths


@st.composite
def mutated_rotor_dicts(draw: st.DrawFn) -> dict[str, Any]:
    """A rotor description with 1-3 of its entries replaced by junk, deleted, or joined by an unknown key."""
    data = copy.deepcopy(draw(rotor_dicts()))
    for _ in range(draw(st.integers(1, 3))):
        paths = _leaf_paths(data)
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent: Any = data
        for key in path[:-1]:
            parent = parent[key]
        action = draw(st.sampled_from(["junk", "delete", "unknown", "scale"]))
        if action == "junk":
            parent[path[-1]] = draw(JUNK)
        elif action == "delete":
            del parent[path[-1]]
        elif action == "unknown" and isinstance(parent, dict):
            parent[draw(st.text(min_size=1, max_size=8))] = draw(JUNK)
        elif action == "scale" and isinstance(parent[path[-1]], float):
            parent[path[-1]] *= draw(st.sampled_from([-1.0, 0.0, 1e-30, 1e30, math.nan]))
    return data


def _run_fe(rotor: FERotor) -> None:
    """Modal analysis at rest: frequencies finite (or a ValueError)."""
    from rotorlab.analyses.modal import run_modal

    try:
        modal = run_modal(rotor, 0.0, n_modes=2)
    except ValueError:
        return
    assert_finite(modal)


# ------------------------------------------------------------------------------------------- finiteness
def _numbers(value: Any, where: str, seen: set[int]) -> list[tuple[str, Any]]:
    """Every numeric leaf of a result (dataclasses, mappings, sequences, arrays), with its field path."""
    if id(value) in seen:
        return []
    seen.add(id(value))
    if isinstance(value, np.ndarray):
        return [(where, value)] if value.dtype.kind in "fc" else []
    if isinstance(value, bool | int | str | bytes) or value is None:
        return []
    if isinstance(value, float | complex | np.floating | np.complexfloating):
        return [(where, np.asarray(value))]
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        out = []
        for f in dataclasses.fields(value):
            out += _numbers(getattr(value, f.name), f"{where}.{f.name}", seen)
        return out
    if isinstance(value, dict):
        return [item for k, v in value.items() for item in _numbers(v, f"{where}[{k!r}]", seen)]
    if isinstance(value, list | tuple):
        return [item for i, v in enumerate(value) for item in _numbers(v, f"{where}[{i}]", seen)]
    return []


def assert_finite(result: Any, *, allow_inf: tuple[str, ...] = ()) -> None:
    """Every number of ``result`` is finite, except ``inf`` (never NaN) in the fields named by ``allow_inf``."""
    for where, array in _numbers(result, type(result).__name__, set()):
        finite = np.isfinite(array)
        if finite.all():
            continue
        documented = any(f".{name}" in where for name in allow_inf) and not np.isnan(array).any()
        assert documented, f"{where} has {np.size(array) - np.count_nonzero(finite)} non-finite values"


# -------------------------------------------------------------------------------------------- load_rotor
@FAST
@given(data=mutated_rotor_dicts())
def test_load_rotor_on_mutated_dicts(data: dict[str, Any]) -> None:
    try:
        rotor = load_rotor(data, max_elements=SMALL_ELEMENTS)
    except RotorFileError:
        return
    assert isinstance(rotor, FERotor)
    _run_fe(rotor)


@FAST
@given(junk=st.one_of(JUNK, st.dictionaries(st.text(max_size=8), JUNK, max_size=6)))
def test_load_rotor_on_junk_structures(junk: Any) -> None:
    source = junk if isinstance(junk, dict) else {"shaft": junk, "materials": junk}
    with pytest.raises(RotorFileError):
        load_rotor(source)


TOML_ALPHABET = st.sampled_from(list("=[]{}\"'.,\n #0123456789eE+-_") + ["nan", "inf", "true", "[[disk]]", "\x00"])


@st.composite
def mutated_files(draw: st.DrawFn) -> bytes:
    """A preset's text with random TOML-looking fragments inserted, replaced or cut out."""
    text = (PRESETS / draw(st.sampled_from(FE_PRESETS))).read_text(encoding="utf-8")
    for _ in range(draw(st.integers(1, 4))):
        start = draw(st.integers(0, len(text)))
        stop = min(len(text), start + draw(st.integers(0, 20)))
        fragment = "".join(draw(st.lists(TOML_ALPHABET, max_size=6)))
        text = text[:start] + fragment + text[stop:]
    return text.encode("utf-8")


@FAST
@given(content=st.one_of(mutated_files(), st.binary(max_size=300)))
def test_load_rotor_on_mutated_files(content: bytes) -> None:
    try:
        rotor = load_rotor(content)
    except RotorFileError:
        return
    assert isinstance(rotor, FERotor)


# ---------------------------------------------------------------------------------------------- app forms
QUERY_VALUES = st.one_of(
    st.text(max_size=12),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(10**20), 10**20).map(str),
    st.sampled_from(["nan", "inf", "-inf", "NaN", "1e308", "-0", "", "true", "[1, 2]", "(0, 1e400)", "%00"]),
)


def _forms() -> list[Any]:
    from app.cardan.forms import CardanForm
    from app.fe.forms import FERotorForm
    from app.forms import DeLavalForm, RunForm

    return [DeLavalForm, RunForm, FERotorForm, CardanForm]


FORM_NAMES = ["DeLavalForm", "RunForm", "FERotorForm", "CardanForm"]


def _settings_of(form: Any) -> Any:
    try:
        return form.to_params()
    except ValueError:
        return None


@pytest.mark.parametrize("index", range(len(FORM_NAMES)), ids=FORM_NAMES)
@FAST
@given(data=st.data())
def test_forms_from_random_urls(index: int, data: st.DataObject) -> None:
    """The URL path: apply_query reports bad values and keeps the field; to_params is then valid and finite."""
    from app.common import apply_query
    from app.forms import field_names

    form = _forms()[index]()
    fields = field_names(form)
    query = data.draw(st.dictionaries(st.sampled_from(fields), QUERY_VALUES, max_size=len(fields)))
    problems = apply_query(form, fields, query)
    assert all(isinstance(p, str) for p in problems)
    settings_ = _settings_of(form)
    if settings_ is not None:
        assert_finite(settings_)


@pytest.mark.parametrize("index", range(len(FORM_NAMES)), ids=FORM_NAMES)
@FAST
@given(data=st.data())
def test_forms_from_raw_values(index: int, data: st.DataObject) -> None:
    """Raw values (what a crafted websocket message could set): refused with a ValueError or valid."""
    from app.forms import field_names

    form = _forms()[index]()
    name = data.draw(st.sampled_from(field_names(form)))
    value = data.draw(st.one_of(JUNK, st.tuples(JUNK, JUNK)))
    try:
        setattr(form, name, value)
    except ValueError:
        return
    settings_ = _settings_of(form)
    if settings_ is not None:
        assert_finite(settings_)


# ------------------------------------------------------------------------------------------ run_* entries
def _valid_rotor(data: dict[str, Any]) -> FERotor:
    """The rotor of a plausible description; one the loader refuses (e.g. a crack too deep for the element
    kind's model) is replaced by the same shaft without its crack, so the solvers still get an example."""
    try:
        return load_rotor(data)
    except RotorFileError:
        return load_rotor({k: v for k, v in data.items() if k != "crack"})


def _quietly(run: Any, *args: Any, **kwargs: Any) -> Any:
    """``run(...)`` with warnings ignored, as in the server (a warning reaches no user; a NaN would): the
    result is then checked, or None for the documented ValueError."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return run(*args, **kwargs)
        except ValueError:
            return None


#: Values no form lets through but a crafted request could send: refused with a ValueError, never computed.
SPECIAL = st.sampled_from([math.nan, math.inf, -math.inf, -1.0, -0.0])
#: Spin speeds the app can request [rad/s]: up to the de Laval sweep's 50 000 rpm.
APP_SPEEDS = st.one_of(st.floats(0.0, 5236.0), SPECIAL)


@SLOW
@given(
    depth=st.one_of(st.floats(0.0, 0.5), SPECIAL),
    damping=st.one_of(st.floats(0.0, 0.2), SPECIAL),
    eccentricity=st.tuples(st.floats(0.0, 0.01), st.one_of(st.floats(0.0, 0.01), SPECIAL)),
    speeds=st.lists(APP_SPEEDS, min_size=1, max_size=5),
    duration=st.one_of(st.floats(1e-3, 0.05), SPECIAL),
    samples=st.integers(-3, 60),
)
def test_delaval_entry_points(
    depth: float, damping: float, eccentricity: tuple[float, float], speeds: list[float], duration: float, samples: int
) -> None:
    from rotorlab.analyses.delaval import run_delaval_eigen, run_delaval_forced, run_delaval_time
    from rotorlab.models.delaval import DeLavalRotor

    rotor = _quietly(DeLavalRotor, crack_depth=depth, damping_ratio=damping, eccentricities=eccentricity, gravity=True)
    if rotor is None:
        return
    assert_finite(_quietly(run_delaval_eigen, rotor, np.asarray(speeds)))
    # inf only where documented: the amplitudes at an undamped resonance (damping_ratio = 0)
    allow = ("unbalance", "gravity") if damping == 0.0 else ()
    assert_finite(_quietly(run_delaval_forced, rotor, np.asarray(speeds)), allow_inf=allow)
    assert_finite(_quietly(run_delaval_time, rotor, speeds[0], duration, n_samples=samples))


@SLOW
@given(data=rotor_dicts(), speeds=st.lists(st.one_of(st.floats(0.0, 1000.0), SPECIAL), min_size=1, max_size=3))
def test_fe_entry_points(data: dict[str, Any], speeds: list[float]) -> None:
    from rotorlab.analyses.campbell import run_campbell
    from rotorlab.analyses.harmonic import run_unbalance_response

    rotor = _valid_rotor(data)
    _run_fe(rotor)
    assert_finite(_quietly(run_campbell, rotor, np.asarray(speeds), n_modes=4))
    assert_finite(_quietly(run_unbalance_response, rotor, np.asarray(speeds)))


@SLOW
@given(
    preset=st.sampled_from(FE_PRESETS),
    end=st.one_of(st.floats(1.0, 630.0), SPECIAL),
    acceleration=st.one_of(st.floats(20.0, 1000.0), SPECIAL),
    duration=st.one_of(st.floats(2e-3, 5e-3), SPECIAL),
)
def test_fe_runup_entry_point(preset: str, end: float, acceleration: float, duration: float) -> None:
    """The run-up's own checks of drive and duration, on the presets (random rotors: the tests above)."""
    from rotorlab.analyses.drives import SpeedRamp
    from rotorlab.analyses.transient import TransientOptions, run_transient

    rotor = load_rotor(PRESETS / preset)
    drive = _quietly(SpeedRamp, start_speed=0.0, end_speed=end, acceleration=acceleration)
    if drive is not None:
        options = TransientOptions(n_modes=4, time_step=1e-3)
        assert_finite(_quietly(run_transient, rotor, drive, duration, options=options))


@SLOW
@given(data=st.data())
def test_cardan_entry_point(data: st.DataObject) -> None:
    """Every numeric field of the Cardan form at a random value within its bounds, or a special value."""
    from app.cardan.forms import CardanForm, build_rotor

    from rotorlab.analyses.cardan import run_cardan

    form = CardanForm()
    for name, parameter in form.param.objects("existing").items():
        low_high = getattr(parameter, "bounds", None)
        if name == "duration" or not low_high or None in low_high or not data.draw(st.booleans()):
            continue
        value = data.draw(st.one_of(st.floats(*map(float, low_high)), SPECIAL))
        with contextlib.suppress(ValueError):  # the parameter refuses NaN and out-of-bounds values
            setattr(form, name, value)
    settings_ = _quietly(form.to_params)
    if settings_ is None:
        return
    rotor = build_rotor(settings_)
    assert_finite(_quietly(run_cardan, rotor, duration=0.05))


# -------------------------------------------- absurd finite inputs (issue 9 findings, fixed: refused by a bound)
EXTREME_CASES = {
    "delaval-time-at-1e10-rad-s": lambda: _delaval_time(speed=1.2e10, eccentricity=(0.0, 0.0)),
    "delaval-eccentricity-1e237-m": lambda: _delaval_time(speed=1.0, eccentricity=(0.0, 1.5e237)),
    "fe-campbell-at-1e154-rad-s": lambda: _fe(lambda r: _campbell(r, [0.0, 1.34e154])),
    "fluid-stokes-parameter-1e13": lambda: _fluid(frequency=1e23, outer_radius=None),
    "fluid-annulus-stokes-parameter-1e10": lambda: _fluid(frequency=1e17, outer_radius=0.05),
}


def _fluid(*, frequency: float, outer_radius: float | None) -> Any:
    """Water on a 20 mm shaft: s = 0.02 sqrt(frequency / 1e-6) (1e10: past scipy's complex kve, 1e13: past the
    continuum bound)."""
    from rotorlab.elements.fluid import fluid_coefficients

    return _quietly(
        fluid_coefficients, radius=0.02, frequency=frequency, density=1e3, viscosity=1e-3, outer_radius=outer_radius
    )


def _delaval_time(*, speed: float, eccentricity: tuple[float, float]) -> Any:
    from rotorlab.analyses.delaval import run_delaval_time
    from rotorlab.models.delaval import DeLavalRotor

    rotor = _quietly(DeLavalRotor, crack_depth=0.0, damping_ratio=0.0, eccentricities=eccentricity, gravity=True)
    return None if rotor is None else _quietly(run_delaval_time, rotor, speed, 0.03125, n_samples=2)


def _fe(run: Any) -> Any:
    return run(load_rotor(PRESETS / "two_disk_rotor.toml"))


def _campbell(rotor: FERotor, speeds: list[float]) -> Any:
    from rotorlab.analyses.campbell import run_campbell

    return _quietly(run_campbell, rotor, np.asarray(speeds), n_modes=4)


@pytest.mark.parametrize("case", sorted(EXTREME_CASES))
def test_absurd_finite_inputs_are_refused_or_finite(case: str) -> None:
    """Found by the tests above with unbounded floats. The app cannot send these (its forms bound every
    value); the library refuses them with a ValueError (the speed bounds ``DeLavalRotor.speed_limit`` and
    ``material_speed_limit``, eccentricity within the span, ``MAX_STOKES_PARAMETER``) or returns finite numbers
    (the Hankel expansions of the fluid's Bessel functions)."""
    assert_finite(EXTREME_CASES[case]())
