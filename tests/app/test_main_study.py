"""The Study page mounted in the shell: a case opened from it shows the FE page with the case's values."""

import math

import pytest
from app.fe.forms import FERotorForm
from app.main import MODELS, ModelSwitcher, study_case_to_fe


@pytest.fixture(scope="module")
def switcher() -> ModelSwitcher:
    return ModelSwitcher("study")


def test_study_is_a_model_of_the_selector(switcher: ModelSwitcher) -> None:
    assert "study" in MODELS and switcher.selector.value == "study"
    assert switcher.pages["study"].on_open == switcher.open_case


def test_an_opened_case_sets_the_fe_controls(switcher: ModelSwitcher) -> None:
    switcher.open_case({"support_stiffness": 2.5e5, "support_damping": 40.0, "crack_depth": 0.3})
    fe = switcher.pages["fe"]
    assert switcher.selector.value == "fe"
    # the FE slider is log10(k / 1 N/m): exact up to the float log10 (1e-12 is far below the slider step 0.1)
    assert fe.form.log_support_stiffness == pytest.approx(math.log10(2.5e5), abs=1e-12)
    assert (fe.form.support_damping, fe.form.crack_depth) == (40.0, 0.3)
    assert fe.settled.crack_depth == 0.3  # the run-up (settled form) follows too
    assert switcher.case_note.visible and "2.5e+05" in switcher.case_note.object


def test_values_without_an_fe_control_or_out_of_range_are_noted() -> None:
    form = FERotorForm()
    fields, notes = study_case_to_fe({"fluid_viscosity": 0.1, "support_damping": 1e4, "stall_torque": 0.2}, None, form)
    high = form.param.support_damping.bounds[1]
    assert fields == {"support_damping": high, "motor_torque": 0.2, "drive": "torque"}
    assert any("fluid_viscosity" in n for n in notes) and any("outside" in n for n in notes)
