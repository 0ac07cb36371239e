"""Run budgets of the transient solver (wall time, step count) and the divergence check of a reduced model."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rotorlab.analyses.drives import ConstantSpeed, ConstantTorque, SpeedRamp, TorqueDrive
from rotorlab.analyses.transient import TransientOptions, run_transient
from rotorlab.integrate.newmark import STATUS_TIME_BUDGET, NewmarkOptions, integrate_newmark
from rotorlab.integrate.system import SecondOrderSystem
from rotorlab.io import load_rotor

PRESETS = Path(__file__).resolve().parents[2] / "assets" / "presets"
RAMP = SpeedRamp(start_speed=0.0, end_speed=200.0, acceleration=100.0)
#: The reduced run (12 modes + static corrections) and the full model of the near-massless paper 000 shaft:
#: the disc response is one mode plus the static corrections, so they agree to ~1e-9 (observed 4e-10).
REDUCED_RTOL = 1e-6


def _oscillator(n: int = 2) -> SecondOrderSystem:
    return SecondOrderSystem(mass=np.eye(n), stiffness=np.eye(n), damping=0.01 * np.eye(n))


def _load(t: np.ndarray, a: np.ndarray, w: np.ndarray, acc: np.ndarray) -> np.ndarray:
    return np.stack([np.cos(a), np.sin(a)], axis=1)


@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "python"])
def test_wall_time_budget_stops_cleanly(compiled: bool) -> None:
    # 1e-9 s is exceeded by the first step (Python loop) or the first chunk of 2048 steps (compiled loop)
    res = integrate_newmark(
        _oscillator(), _load, ConstantSpeed(speed=0.5), 100.0, time_step=0.001,
        options=NewmarkOptions(max_wall_time=1e-9, compiled=compiled),
    )  # fmt: skip
    assert res.status == STATUS_TIME_BUDGET and not res.success
    assert "max_wall_time = 1e-09 s was exceeded" in res.message and f"after {res.n_steps} of 100000" in res.message
    assert 1 <= res.n_steps <= 2048
    # the history ends at the step that stopped the run, and is a valid response up to there
    assert res.t[-1] == pytest.approx(res.n_steps * 0.001) and res.t.size == res.n_steps + 1
    assert np.all(np.isfinite(res.displacement)) and np.abs(res.displacement[-1]).max() > 0.0


def test_wall_time_budget_through_run_transient() -> None:
    rotor = load_rotor(PRESETS / "paper001_fe_rotor.toml")
    res = run_transient(rotor, RAMP, 2.0, options=TransientOptions(time_step=1e-4, n_modes=8, max_wall_time=1e-9))
    assert res.status == 4 and not res.success and "max_wall_time" in res.message
    assert res.t[-1] < 2.0 and res.x.shape[0] == res.t.size
    generous = run_transient(rotor, RAMP, 0.05, options=TransientOptions(time_step=1e-4, max_wall_time=600.0))
    assert generous.success


@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "python"])
def test_wall_time_budget_stops_a_torque_drive_cleanly(compiled: bool) -> None:
    """The budget is checked per step (readable loop) or per chunk of 8192 steps (compiled torque drive)."""
    rotor = load_rotor(PRESETS / "paper001_fe_rotor.toml")
    drive = TorqueDrive(motor=ConstantTorque(torque=0.5), initial_speed=10.0)
    opts = TransientOptions(time_step=2e-4, n_modes=8, max_wall_time=1e-9, newmark=NewmarkOptions(compiled=compiled))
    res = run_transient(rotor, drive, 2.0, options=opts)
    assert res.status == STATUS_TIME_BUDGET and not res.success and "max_wall_time" in res.message
    assert 1 <= res.n_steps <= 8192 and res.t[-1] == pytest.approx(res.n_steps * 2e-4)
    # the history ends at the step that stopped the run: times, angles, speeds and displacements line up
    assert res.t.size == res.speed.size == res.angle.size == res.x.shape[0] == res.n_steps + 1
    assert np.all(np.isfinite(res.x)) and np.all(np.diff(res.angle) > 0.0) and res.speed[-1] > 10.0


def test_step_bound_is_named() -> None:
    rotor = load_rotor(PRESETS / "paper001_fe_rotor.toml")
    with pytest.raises(ValueError, match=r"needs 20000 steps .* more than max_steps = 1000"):
        run_transient(rotor, RAMP, 2.0, options=TransientOptions(time_step=1e-4, max_steps=1000))
    with pytest.raises(ValueError, match="max_steps = 10"):
        integrate_newmark(_oscillator(), _load, ConstantSpeed(speed=0.5), 1.0, time_step=0.01,
                          options=NewmarkOptions(max_steps=10))  # fmt: skip
    assert integrate_newmark(_oscillator(), _load, ConstantSpeed(speed=0.5), 1.0, time_step=0.01,
                             options=NewmarkOptions(max_steps=100)).success  # fmt: skip


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [({"max_wall_time": 0.0}, "max_wall_time"), ({"max_wall_time": float("nan")}, "max_wall_time"),
     ({"max_steps": 0}, "max_steps")],
    ids=["zero-budget", "nan-budget", "no-steps"],
)  # fmt: skip
def test_budget_validation(kwargs: dict[str, float], field: str) -> None:
    with pytest.raises(ValueError, match=field):
        TransientOptions(**kwargs)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=field):
        NewmarkOptions(**kwargs)  # type: ignore[arg-type]


def test_reduced_paper000_preset_runs_to_the_end() -> None:
    """Defect: the modal divergence bound (limit / ||T||_inf) stopped this reduced run at step 1."""
    rotor = load_rotor(PRESETS / "paper000_delaval_fe.toml")
    runs = [run_transient(rotor, RAMP, 1.0, options=TransientOptions(n_modes=m, time_step=2e-4)) for m in (12, None)]
    assert all(r.success for r in runs) and runs[0].n_steps == runs[1].n_steps == 5000
    scale = np.abs(runs[1].x).max()
    np.testing.assert_allclose(runs[0].x, runs[1].x, rtol=0, atol=REDUCED_RTOL * scale)


def test_reduced_divergence_check_is_on_physical_displacements() -> None:
    """A limit below the run-up's peak stops the reduced and the full model at (nearly) the same step."""
    rotor = load_rotor(PRESETS / "paper001_fe_rotor.toml")
    drive = SpeedRamp(start_speed=0.0, end_speed=314.0, acceleration=157.0)
    peak = np.abs(run_transient(rotor, drive, 2.0, options=TransientOptions(time_step=2e-4, n_modes=8)).x).max()
    limit = 0.5 * peak
    stops = []
    for m in (8, None):
        res = run_transient(rotor, drive, 2.0, options=TransientOptions(time_step=2e-4, n_modes=m,
                                                                         max_displacement=limit))  # fmt: skip
        assert res.status == 1
        last = max(np.abs(res.x[-1]).max(), np.abs(res.y[-1]).max(), np.abs(res.z[-1]).max(),
                   np.abs(res.rx[-1]).max(), np.abs(res.ry[-1]).max())  # fmt: skip
        assert last > limit  # stopped only once a physical coordinate passed the limit
        stops.append(res.t[-1])
    # the reduced response is within ~1e-4 of the full one: the crossing moves by at most a few steps
    assert stops[0] == pytest.approx(stops[1], abs=5 * 2e-4)
