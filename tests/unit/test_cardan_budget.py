"""run_cardan's wall-time and step budgets: a run over budget stops cleanly with its samples so far and a status
message; under budget the chunked integration gives the states of one uninterrupted run."""

import math

import numpy as np
import pytest

from rotorlab.analyses.cardan import BUDGET_CHUNK, run_cardan
from rotorlab.models.cardan import load_cardan_preset

PRESET = "assets/presets/paper002_cardan.toml"
#: Chunked vs one-call RK4: the same arithmetic in the same order (the stage times are (first + step) dt) [-].
CHUNKED_RK4_ATOL = 0.0
#: Chunked vs one-call RK45 at rtol 1e-8: each chunk restarts the step-size control, so the two runs take
#: different steps; both are within the tolerance of the solution, measured 4e-9 of the largest state.
CHUNKED_RK45_RTOL = 1e-6


@pytest.fixture(scope="module")
def rotor():  # type: ignore[no-untyped-def]
    return load_cardan_preset(PRESET, with_crack=True)


def test_step_budget_stops_at_the_budget(rotor) -> None:  # type: ignore[no-untyped-def]
    result = run_cardan(rotor, duration=2.0, max_steps=777)
    assert not result.success
    assert "step budget of 777 steps" in result.message and "t = 0.777 s" in result.message
    assert result.n_steps == 777 and result.t[-1] == pytest.approx(0.777)
    full = run_cardan(rotor, duration=2.0)
    np.testing.assert_array_equal(result.states, full.states[: result.t.size])


def test_wall_time_budget_stops_after_the_first_chunk(rotor) -> None:  # type: ignore[no-untyped-def]
    result = run_cardan(rotor, duration=2.0, max_wall_time=1e-9)  # over budget as soon as it is checked
    assert not result.success and "wall-time budget" in result.message
    assert result.t[-1] == pytest.approx(BUDGET_CHUNK) and np.all(np.isfinite(result.states))


def test_under_budget_the_chunked_run_equals_one_run(rotor) -> None:  # type: ignore[no-untyped-def]
    one = run_cardan(rotor, duration=1.0)
    chunked = run_cardan(rotor, duration=1.0, max_wall_time=60.0, max_steps=10_000)
    assert chunked.success and chunked.message == one.message
    np.testing.assert_allclose(chunked.states, one.states, rtol=0.0, atol=CHUNKED_RK4_ATOL)


def test_adaptive_methods_obey_the_budgets(rotor) -> None:  # type: ignore[no-untyped-def]
    stopped = run_cardan(rotor, duration=0.3, method="RK45", max_steps=50)
    assert not stopped.success and "step budget" in stopped.message and stopped.t[-1] < 0.3
    one = run_cardan(rotor, duration=0.3, method="RK45")
    chunked = run_cardan(rotor, duration=0.3, method="RK45", max_wall_time=60.0)
    assert one.success and chunked.success
    scale = float(np.abs(one.states).max(axis=0).max())
    np.testing.assert_allclose(chunked.states, one.states, rtol=0.0, atol=CHUNKED_RK45_RTOL * scale)


@pytest.mark.parametrize(("field", "value"), [("max_wall_time", 0.0), ("max_wall_time", math.inf),
                                              ("max_steps", 0), ("max_steps", 2.5)])  # fmt: skip
def test_bad_budgets_name_the_field(rotor, field: str, value: float) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ValueError, match=field):
        run_cardan(rotor, duration=0.1, **{field: value})
