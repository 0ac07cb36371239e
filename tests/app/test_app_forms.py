"""Forms -> frozen SI parameters: the one place where display units become SI, and the bounds the UI offers."""

import math

import param
import pytest
from app.forms import PAPER_ECCENTRICITIES, DeLavalForm, RunForm, RunSettings, field_names
from app.units import m_to_mm, rad_s_to_rpm, rpm_to_rad_s

from app import compute
from rotorlab.cracks.compliance import MAX_DEPTH_RATIO
from rotorlab.models.delaval import DeLavalRotor

#: Unit conversions are exact products with a constant: only round-off separates the two sides.
CONVERSION_RTOL = 1e-12


def test_rpm_conversion_against_revolutions_per_second() -> None:
    # 600 rpm is 10 revolutions per second, i.e. 20 pi rad/s; written independently of RAD_S_PER_RPM.
    assert rpm_to_rad_s(600.0) == pytest.approx(20.0 * math.pi, rel=CONVERSION_RTOL)
    assert rad_s_to_rpm(20.0 * math.pi) == pytest.approx(600.0, rel=CONVERSION_RTOL)
    assert m_to_mm(0.004) == pytest.approx(4.0, rel=CONVERSION_RTOL)


def test_rotor_form_defaults_are_the_paper_rotor(rotor_form: DeLavalForm) -> None:
    rotor = rotor_form.to_params()
    assert isinstance(rotor, DeLavalRotor)
    assert (rotor.mass, rotor.length, rotor.radius) == (3.0, 1.0, 0.01)
    assert rotor.youngs_modulus == 2.06e11
    assert rotor.crack_depth == 0.5
    assert rotor.eccentricities == PAPER_ECCENTRICITIES == (0.001, 0.004)
    assert rotor.gravity is True


def test_rotor_form_maps_every_field(rotor_form: DeLavalForm) -> None:
    rotor_form.param.update(crack_depth=0.25, damping_ratio=0.05, unbalance=False, gravity=False)
    rotor = rotor_form.to_params()
    assert rotor.crack_depth == 0.25
    assert rotor.damping_ratio == 0.05
    assert rotor.eccentricities == (0.0, 0.0)
    assert rotor.gravity is False
    assert rotor_form.rotor == rotor  # the derived reference follows the fields


def test_run_form_converts_rpm_once(run_form: RunForm) -> None:
    run_form.param.update(speed_range=(600.0, 1200.0), operating_speed=300.0, duration=2.0)
    settings = run_form.to_params()
    assert settings.speed_min == pytest.approx(20.0 * math.pi, rel=CONVERSION_RTOL)
    assert settings.speed_max == pytest.approx(40.0 * math.pi, rel=CONVERSION_RTOL)
    assert settings.operating_speed == pytest.approx(10.0 * math.pi, rel=CONVERSION_RTOL)
    assert settings.duration == 2.0
    speeds = settings.speeds()
    assert speeds[0] == settings.speed_min and speeds[-1] == settings.speed_max
    assert speeds.size == settings.n_speeds
    assert run_form.settings == settings


@pytest.mark.parametrize(
    ("form", "field", "value"),
    [
        (DeLavalForm, "crack_depth", MAX_DEPTH_RATIO + 0.01),  # beyond the compliance model's limit
        (DeLavalForm, "crack_depth", -0.01),
        (DeLavalForm, "damping_ratio", 0.5),
        (RunForm, "operating_speed", 0.0),
        (RunForm, "speed_range", (0.0, 60_000.0)),
    ],
    ids=["deep-crack", "negative-crack", "heavy-damping", "zero-speed", "sweep-too-fast"],
)
def test_form_bounds_refuse_out_of_range_values(form: type[param.Parameterized], field: str, value: object) -> None:
    with pytest.raises(ValueError, match=field):
        form(**{field: value})


@pytest.mark.parametrize("form", [DeLavalForm, RunForm], ids=["rotor", "run"])
def test_every_field_has_a_tooltip_and_numeric_fields_a_unit(form: type[param.Parameterized]) -> None:
    instance = form()
    for name in field_names(instance):
        parameter = instance.param[name]
        assert parameter.doc and len(parameter.doc) > 20, name
        if isinstance(parameter, param.Number | param.Range):
            assert parameter.label.endswith("]") and "[" in parameter.label, parameter.label


@pytest.mark.parametrize(
    ("fields", "match"),
    [
        ({"speed_min": 10.0, "speed_max": 5.0}, "speed_max"),
        ({"speed_min": 10.0, "speed_max": 10.0}, "speed_max"),
        ({"speed_min": -1.0, "speed_max": 5.0}, "speed_min"),
        ({"n_speeds": 1}, "n_speeds"),
        ({"operating_speed": 0.0}, "operating_speed"),
        ({"duration": 0.0}, "duration"),
    ],
    ids=["reversed", "empty", "negative", "one-speed", "zero-speed", "zero-duration"],
)
def test_run_settings_validation_names_the_field(fields: dict[str, float], match: str) -> None:
    values: dict[str, float] = {"speed_min": 0.0, "speed_max": 100.0, "operating_speed": 50.0, "duration": 1.0}
    with pytest.raises(ValueError, match=match):
        RunSettings(**{**values, **fields})


def test_cache_is_keyed_by_value_not_identity(rotor_form: DeLavalForm, run_form: RunForm) -> None:
    # Two equal but distinct rotor objects (as two sessions would build) must share one cached result.
    first = compute.eigen(rotor_form.to_params(), run_form.to_params())
    second = compute.eigen(rotor_form.to_params(), run_form.to_params())
    assert first is second
    rotor_form.crack_depth = 0.3
    assert compute.eigen(rotor_form.to_params(), run_form.to_params()) is not first


def test_time_samples_resolve_each_revolution() -> None:
    # 6000 rpm for 5 s is 500 revolutions: 200 samples each would be 100 001, capped at MAX_SAMPLES.
    assert compute.time_samples(rpm_to_rad_s(6000.0), 5.0) == compute.MAX_SAMPLES
    # 600 rpm for 3 s: 30 revolutions -> 6001 samples.
    assert compute.time_samples(rpm_to_rad_s(600.0), 3.0) == 30 * compute.SAMPLES_PER_REVOLUTION + 1
    assert compute.time_samples(1.0, 0.1) == compute.MIN_SAMPLES
