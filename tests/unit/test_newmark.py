"""Unit tests for rotorlab.integrate.newmark: accuracy order, implicit local stiffness, status reporting."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rotorlab.analyses.drives import ConstantSpeed, SpeedRamp
from rotorlab.integrate.newmark import (
    STATUS_DIVERGED,
    STATUS_NOT_CONVERGED,
    NewmarkOptions,
    integrate_newmark,
    suggest_time_step,
)
from rotorlab.integrate.system import FreeSpin, SecondOrderSystem, selection_map

# Second order: halving h divides the error by 4. A lagged (explicit) stiffness would be first order (ratio 2);
# 3.5 separates the two with margin for the pre-asymptotic range.
MIN_ORDER2_RATIO = 3.5
REF_RTOL, REF_ATOL = 1e-12, 1e-14  # DOP853 reference: error negligible against the Newmark errors (>1e-6)
# Constant angular acceleration is integrated exactly by the trapezoidal rule: only rounding remains.
EXACT_RTOL = 1e-12


def _zero_load(n: int):  # type: ignore[no-untyped-def]
    return lambda t, a, w, acc: np.zeros((np.size(t), n))


def _mathieu_system(depth: float) -> SecondOrderSystem:
    """Jeffcott rotor whose stiffness breathes in the rotating frame (a crack-like 2X parametric term)."""

    def dk(angle: float, q: np.ndarray) -> np.ndarray:
        c, s = math.cos(angle), math.sin(angle)
        t = np.array([[c, s], [-s, c]])
        return -depth * 0.5 * (1 + c) * (t.T @ np.diag([1.0, 0.0]) @ t)

    return SecondOrderSystem(
        mass=np.eye(2), stiffness=np.eye(2), damping=0.04 * np.eye(2), local_map=np.eye(2), local_stiffness=dk
    )


def _forcing(t: np.ndarray, a: np.ndarray, w: np.ndarray, acc: np.ndarray) -> np.ndarray:
    return 0.05 * np.stack([w**2 * np.cos(a) + acc * np.sin(a) + 1.0, w**2 * np.sin(a) - acc * np.cos(a)], axis=1)


def _mathieu_reference(speed: float, depth: float, t_end: float) -> np.ndarray:
    system = _mathieu_system(depth)
    assert system.local_stiffness is not None

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        ang = speed * t
        k = np.eye(2) + system.local_stiffness(ang, y[:2])  # type: ignore[misc]
        f = _forcing(np.array([t]), np.array([ang]), np.array([speed]), np.zeros(1))[0]
        return np.concatenate([y[2:], f - 0.04 * y[2:] - k @ y[:2]])

    sol = solve_ivp(rhs, (0, t_end), np.zeros(4), method="DOP853", rtol=REF_RTOL, atol=REF_ATOL)
    return np.asarray(sol.y[:2, -1])


@pytest.mark.parametrize("speed", [0.3, 0.55], ids=["W=0.3", "W=0.55(2X near resonance)"])
def test_angle_dependent_stiffness_is_second_order(speed: float) -> None:
    depth, t_end = 0.3, 30.0
    ref = _mathieu_reference(speed, depth, t_end)
    errs = []
    for h in (0.04, 0.02):
        res = integrate_newmark(_mathieu_system(depth), _forcing, ConstantSpeed(speed=speed), t_end, time_step=h)
        assert res.success and res.n_factorizations == 1  # Woodbury on one factorisation
        errs.append(float(np.max(np.abs(res.displacement[-1] - ref))))
    assert errs[0] / errs[1] > MIN_ORDER2_RATIO


def test_woodbury_and_dense_paths_agree() -> None:
    """A gyroscopic system at varying speed is solved densely; at constant speed through Woodbury."""
    depth = 0.3
    base = _mathieu_system(depth)
    g = np.array([[0.0, 0.0], [0.0, 0.0]])
    gyro = SecondOrderSystem(
        mass=base.mass, stiffness=base.stiffness, damping=base.damping, gyroscopic=g,
        local_map=base.local_map, local_stiffness=base.local_stiffness,
    )  # fmt: skip
    ramp = SpeedRamp(start_speed=0.2, end_speed=0.6, acceleration=0.02)
    a = integrate_newmark(base, _forcing, ramp, 20.0, time_step=0.02)
    b = integrate_newmark(gyro, _forcing, ramp, 20.0, time_step=0.02)
    assert b.n_factorizations == b.n_steps  # dense solve every step
    np.testing.assert_allclose(a.displacement, b.displacement, rtol=1e-9, atol=1e-13)


def test_response_dependent_stiffness_iterates_to_the_implicit_solution() -> None:
    """Duffing oscillator x'' + 0.1 x' + x + x^3 = 0.5 cos(0.8 t): the cubic term is a response-dependent dK."""
    system = SecondOrderSystem(
        mass=np.eye(1), stiffness=np.eye(1), damping=0.1 * np.eye(1), local_map=np.eye(1),
        local_stiffness=lambda ang, q: np.array([[q[0] ** 2]]), response_dependent=True,
    )  # fmt: skip

    def load(t: np.ndarray, a: np.ndarray, w: np.ndarray, acc: np.ndarray) -> np.ndarray:
        return 0.5 * np.cos(a)[:, None]

    t_end = 20.0
    sol = solve_ivp(
        lambda t, y: [y[1], 0.5 * math.cos(0.8 * t) - 0.1 * y[1] - y[0] - y[0] ** 3],
        (0, t_end), [0.0, 0.0], method="DOP853", rtol=REF_RTOL, atol=REF_ATOL,
    )  # fmt: skip
    errs = []
    for h in (0.02, 0.01):
        res = integrate_newmark(system, load, ConstantSpeed(speed=0.8), t_end, time_step=h)
        assert res.success and res.max_step_iterations > 1
        errs.append(abs(res.displacement[-1, 0] - sol.y[0, -1]))
    assert errs[0] / errs[1] > MIN_ORDER2_RATIO


def test_iteration_failure_is_reported() -> None:
    system = SecondOrderSystem(
        mass=np.eye(1), stiffness=np.eye(1), local_map=np.eye(1),
        local_stiffness=lambda ang, q: np.array([[q[0] ** 2]]), response_dependent=True,
    )  # fmt: skip
    res = integrate_newmark(
        system, lambda t, a, w, acc: np.full((np.size(t), 1), 1.0), ConstantSpeed(speed=1.0), 1.0,
        time_step=0.1, options=NewmarkOptions(max_iterations=1),
    )  # fmt: skip
    assert res.status == STATUS_NOT_CONVERGED and not res.success
    assert res.n_steps == 1 and "converge" in res.message


def test_unbounded_growth_stops_cleanly() -> None:
    system = SecondOrderSystem(mass=np.eye(1), stiffness=-np.eye(1))  # statically unstable: cosh growth
    res = integrate_newmark(
        system, _zero_load(1), ConstantSpeed(speed=0.0), 100.0, initial_state=([1e-3], [0.0]),
        time_step=0.01, options=NewmarkOptions(max_displacement=1.0, compiled=False),
    )  # fmt: skip
    assert res.status == STATUS_DIVERGED and not res.success
    # x = 1e-3 cosh(t) reaches 1 at t = acosh(1000) = 7.6 s
    assert res.t[-1] == pytest.approx(math.acosh(1000.0), abs=0.02)
    assert np.all(np.isfinite(res.displacement))


def test_hht_alpha_damps_unresolved_modes_only() -> None:
    """alpha = -0.1: a mode at omega h = 10 decays; one at omega h = 0.05 keeps its amplitude."""
    system = SecondOrderSystem(mass=np.eye(2), stiffness=np.diag([1.0, 1.0e4 * 4]))
    opts = NewmarkOptions(alpha=-0.1)
    res = integrate_newmark(
        system, _zero_load(2), ConstantSpeed(speed=0.0), 5.0, initial_state=([1.0, 1.0], [0.0, 0.0]),
        time_step=0.05, options=opts,
    )  # fmt: skip
    high = np.abs(res.displacement[-20:, 1]).max()
    low_energy = res.displacement[-1, 0] ** 2 + res.velocity[-1, 0] ** 2
    assert high < 1e-3  # spectral radius ~0.82 per step over 100 steps
    assert low_energy == pytest.approx(1.0, rel=1e-3)  # numerical damping ~ O((omega h)^3) for resolved modes
    plain = integrate_newmark(
        system, _zero_load(2), ConstantSpeed(speed=0.0), 5.0, initial_state=([1.0, 1.0], [0.0, 0.0]),
        time_step=0.05,
    )  # fmt: skip
    assert np.abs(plain.displacement[-20:, 1]).max() > 0.5  # average acceleration: no damping


def test_kernel_ignores_stale_heap() -> None:
    """Regression: the compiled loop must not read a work buffer it never wrote.

    Without a local block the kernel used an uninitialised (np.empty) buffer times a zero correction; a NaN
    left on the heap by earlier code turned the step into NaN (status "non-finite") in grouped test runs only.
    Freeing NaN-filled arrays allocated by numba (the kernel's allocator) right before the run reproduced it
    20 times in 20 on the old kernel.
    """
    from numba import njit

    @njit
    def leave_nans(k: int) -> float:  # allocate NaN arrays of the kernel's buffer sizes, then free them
        arrs = [np.full(1 + i % 3, np.nan) for i in range(k)]
        return float(sum([a.size for a in arrs]))

    system = SecondOrderSystem(mass=np.eye(2), stiffness=np.diag([1.0, 4.0e4]), gyroscopic=np.array([[0.0, 1e-3],
                               [-1e-3, 0.0]]))  # fmt: skip
    for drive in (ConstantSpeed(speed=0.0), SpeedRamp(start_speed=0.0, end_speed=5.0, acceleration=1.0)):
        for _ in range(3):
            leave_nans(64)
            res = integrate_newmark(
                system, _zero_load(2), drive, 5.0, initial_state=([1.0, 1.0], [0.0, 0.0]), time_step=0.05,
                options=NewmarkOptions(alpha=-0.1),
            )  # fmt: skip
            assert res.success, res.message
            assert np.all(np.isfinite(res.displacement))


def test_free_spin_constant_torque_is_exact() -> None:
    system = SecondOrderSystem(mass=np.eye(1), stiffness=np.eye(1))
    spin = FreeSpin(inertia=0.5, torque=lambda w: 2.0, initial_speed=1.0, initial_angle=0.3)
    res = integrate_newmark(system, _zero_load(1), spin, 2.0, time_step=0.01)
    t = res.t
    np.testing.assert_allclose(res.speed, 1.0 + 4.0 * t, rtol=EXACT_RTOL)
    np.testing.assert_allclose(res.angle, 0.3 + t + 2.0 * t**2, rtol=EXACT_RTOL)


def test_suggest_time_step() -> None:
    system = SecondOrderSystem(mass=np.eye(2), stiffness=np.diag([1.0, 100.0]))
    assert suggest_time_step(system, 1.0) == pytest.approx(2 * math.pi / (20 * 10.0))
    assert suggest_time_step(system, 5.0, frequency_limit=2.0) == pytest.approx(2 * math.pi / (20 * 15.0))


def test_saving_and_counters() -> None:
    system = SecondOrderSystem(mass=np.eye(2), stiffness=np.eye(2))
    res = integrate_newmark(
        system, _forcing, ConstantSpeed(speed=0.5), 1.0, time_step=0.1, save_dofs=[1],
        options=NewmarkOptions(save_every=3),
    )  # fmt: skip
    np.testing.assert_allclose(res.t, [0.0, 0.3, 0.6, 0.9, 1.0])
    assert res.displacement.shape == (5, 1) and res.n_steps == 10 and res.n_iterations == 10


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [({"alpha": -0.5}, "alpha"), ({"rtol": 0.0}, "rtol"), ({"max_iterations": 0}, "max_iterations"),
     ({"save_every": 0}, "save_every")],
    ids=["alpha", "rtol", "max_iterations", "save_every"],
)  # fmt: skip
def test_options_validation(kwargs: dict[str, float], field: str) -> None:
    with pytest.raises(ValueError, match=field):
        NewmarkOptions(**kwargs)  # type: ignore[arg-type]


def test_system_validation() -> None:
    with pytest.raises(ValueError, match="stiffness"):
        SecondOrderSystem(mass=np.eye(2), stiffness=np.eye(3))
    with pytest.raises(ValueError, match="together"):
        SecondOrderSystem(mass=np.eye(2), stiffness=np.eye(2), local_map=np.eye(2))
    with pytest.raises(ValueError, match="dofs"):
        selection_map([0, 0], 3)
    np.testing.assert_array_equal(selection_map([2, 0], 3), [[0, 0, 1], [1, 0, 0]])


# The compiled loop solves the same equations with a reference inverse, Woodbury and defect correction to
# 1e-14; over 1000 steps rounding differences stay around 1e-12 of the response.
LOOPS_RTOL = 1e-9


@pytest.mark.parametrize("gyro", [False, True], ids=["no-gyro", "gyro"])
def test_compiled_and_python_loops_agree(gyro: bool) -> None:
    base = _mathieu_system(0.3)
    g = np.array([[0.0, 0.3], [-0.3, 0.0]]) if gyro else None

    def batch(angles: np.ndarray) -> np.ndarray:
        assert base.local_stiffness is not None
        return np.stack([base.local_stiffness(float(a), np.zeros(2)) for a in angles])

    system = SecondOrderSystem(
        mass=base.mass, stiffness=base.stiffness, damping=base.damping, gyroscopic=g,
        local_map=base.local_map, local_stiffness=base.local_stiffness, local_stiffness_batch=batch,
    )  # fmt: skip
    ramp = SpeedRamp(start_speed=0.1, end_speed=1.5, acceleration=0.07)
    runs = [
        integrate_newmark(system, _forcing, ramp, 20.0, time_step=0.02, options=NewmarkOptions(compiled=c))
        for c in (False, True)
    ]
    scale = np.abs(runs[0].displacement).max()
    np.testing.assert_allclose(runs[1].displacement, runs[0].displacement, rtol=0, atol=LOOPS_RTOL * scale)
    np.testing.assert_allclose(
        runs[1].velocity, runs[0].velocity, rtol=0, atol=LOOPS_RTOL * np.abs(runs[0].velocity).max()
    )
    assert runs[1].n_steps == runs[0].n_steps == 1000


def test_compiled_loop_stops_on_divergence() -> None:
    system = SecondOrderSystem(mass=np.eye(1), stiffness=-np.eye(1))
    res = integrate_newmark(
        system, _zero_load(1), ConstantSpeed(speed=0.0), 100.0, initial_state=([1e-3], [0.0]),
        time_step=0.01, options=NewmarkOptions(max_displacement=1.0, compiled=True),
    )  # fmt: skip
    assert res.status == STATUS_DIVERGED
    assert res.t[-1] == pytest.approx(math.acosh(1000.0), abs=0.02)
    assert res.t.size == res.n_steps + 1


def test_direction_table_validation() -> None:
    from rotorlab.integrate.system import DirectionTable

    good = {"table": np.zeros((5, 12, 12)), "moment_map": np.zeros((2, 3)), "keep": np.array([0, 4, 7])}
    table = DirectionTable(**good)
    assert table.pairs[0].tolist() == [1.0, -1.0] and table.pairs[1].tolist() == [0.0, 1.0]
    assert table.pairs[2].tolist() == [2.0, 0.0]  # axial: not rotated
    with pytest.raises(ValueError, match="table must have shape"):
        DirectionTable(**{**good, "table": np.zeros((5, 7, 7))})
    with pytest.raises(ValueError, match="keep must be distinct"):
        DirectionTable(**{**good, "keep": np.array([0, 0, 12])})
    with pytest.raises(ValueError, match="moment_map must have shape"):
        DirectionTable(**{**good, "moment_map": np.zeros((2, 4))})
    system = {"mass": np.eye(3), "stiffness": np.eye(3), "local_map": np.eye(3),
              "local_stiffness": lambda a, q: np.zeros((3, 3))}  # fmt: skip
    with pytest.raises(ValueError, match="needs a response-dependent"):
        SecondOrderSystem(**system, local_stiffness_table=table)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="keep must have 2 entries"):
        SecondOrderSystem(**{**system, "local_map": np.eye(3)[:2]}, response_dependent=True,  # type: ignore[arg-type]
                          local_stiffness_table=table)  # fmt: skip
