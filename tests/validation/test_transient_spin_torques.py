"""The spin equation of the torque drive: crack-stiffness and gyroscopic torques (Lagrange for the spin angle).

Source: Lagrange's equations of paper 001 (Mehralian, Firouz-Abadi & Yousefi, "Effect of support parameters on
the vibrations of a cracked rotor passing through critical speed", eq. 1) with the spin angle as a generalised
coordinate, ``T = 1/2 q'^T M q' + 1/2 J phi'^2 + 1/2 phi' q'^T G q``, ``U = 1/2 q^T K(phi) q``:

    J phi'' = T_drive - 1/2 q^T dK/dphi q - 1/2 q''^T G q

(see ``rotorlab.integrate._stepper``). Independent method: the same equations written out here as a first-order
ODE and solved by scipy's DOP853 at tight tolerances. Both Newmark loops are checked: the readable one (the
model as callables: a central difference of the crack block for its torque) and the compiled one (the model
as data: the block's trigonometric coefficients, differentiated exactly, a linear torque, a separable load).

Case: a two-plane rotor (x, y, theta_x, theta_y) whose shaft stiffness breathes with the angle like an open
crack (a loss along the rotating crack normal), with a disc's gyroscopic coupling, under a static side load, spun
up by a small constant torque from a low speed. The crack torque is of the size of the drive torque, so the
speed history shows it: with the coupling torques switched off the speed differs by far more than the
tolerance.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rotorlab.integrate._compiled import compiled_applies
from rotorlab.integrate.newmark import NewmarkOptions, integrate_newmark
from rotorlab.integrate.system import FreeSpin, LinearTorque, SecondOrderSystem, SeparableLoad, TrigonometricBlock

MASS = np.diag([1.0, 1.0, 0.02, 0.02])
GYRO = np.zeros((4, 4))
GYRO[2, 3], GYRO[3, 2] = 0.03, -0.03  # polar inertia of the disc [kg m^2]
STIFF = np.array([[100.0, 0.0, 0.0, 5.0], [0.0, 100.0, -5.0, 0.0], [0.0, -5.0, 4.0, 0.0], [5.0, 0.0, 0.0, 4.0]])
DEPTH = 0.3  # relative stiffness loss along the crack normal [-]
FORCE = np.array([10.0, 0.0, 0.0, 0.0])  # static side load [N]
INERTIA, TORQUE, SPEED0 = 0.05, 0.02, 1.0  # [kg m^2], [N m], [rad/s]
DURATION, STEP = 6.0, 2e-3
#: Newmark is second order: the final-speed error is -5.2e-5 relative at h = 2e-3 and -1.3e-5 at 1e-3
#: (ratio 4.0, so it is the scheme's truncation, ~(omega h)^2 / 12 with omega ~ 10 rad/s); 2e-4 leaves a
#: factor 4 of margin. The coupling torques change the final speed by a factor ~7 (0.46 vs 3.4 rad/s).
SPEED_RTOL = 2e-4


def _dk(angle: float, q: np.ndarray) -> np.ndarray:
    """Open-crack-like loss of the translational stiffness along the rotating normal (cos, sin)."""
    c, s = math.cos(angle), math.sin(angle)
    n = np.array([c, s, 0.0, 0.0])
    return -DEPTH * STIFF[0, 0] * np.outer(n, n)


def _ddk(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    out = np.zeros((4, 4))
    out[:2, :2] = -DEPTH * STIFF[0, 0] * np.array([[-2 * c * s, c * c - s * s], [c * c - s * s, 2 * c * s]])
    return out


def _trig_coefficients() -> np.ndarray:
    """``_dk`` as ``sum_k trig_columns(angle)[k] A_k``: ``c^2 = (1 + cos 2a) / 2``, ``s^2 = (1 - cos 2a) / 2``,
    ``c s = sin 2a / 2`` (columns 0, 2 and 5 of ``[1, cos a, cos 2a, cos 3a, sin a, sin 2a, sin 3a]``)."""
    coef = np.zeros((7, 4, 4))
    k = -DEPTH * STIFF[0, 0]
    coef[0, :2, :2] = 0.5 * k * np.eye(2)
    coef[2, :2, :2] = 0.5 * k * np.diag([1.0, -1.0])
    coef[5, :2, :2] = 0.5 * k * np.array([[0.0, 1.0], [1.0, 0.0]])
    return coef


def _system(compiled: bool) -> SecondOrderSystem:
    batch = TrigonometricBlock(coefficients=_trig_coefficients()) if compiled else None
    return SecondOrderSystem(mass=MASS, stiffness=STIFF, damping=0.02 * STIFF, gyroscopic=GYRO,
                             local_map=np.eye(4), local_stiffness=_dk, local_stiffness_batch=batch)  # fmt: skip


def _load(t: np.ndarray, a: np.ndarray, w: np.ndarray, acc: np.ndarray) -> np.ndarray:
    return np.tile(FORCE, (np.size(t), 1))


#: The static side load as ``load_features @ shapes``: the constant feature only.
SEPARABLE_LOAD = SeparableLoad(shapes=np.vstack([FORCE, np.zeros((6, 4))]))


def _reference(coupling: bool) -> np.ndarray:
    """Speed at the end [rad/s] from DOP853 on the documented equations (start at rest at the static sag)."""

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        q, v, phi, w = y[:4], y[4:8], y[8], y[9]
        k = STIFF + _dk(phi, q)
        qdd = np.linalg.solve(MASS, FORCE - (0.02 * STIFF + w * GYRO) @ v - k @ q)
        torque = TORQUE
        if coupling:
            torque += -0.5 * q @ _ddk(phi) @ q - 0.5 * qdd @ GYRO @ q
        return np.concatenate([v, qdd, [w, torque / INERTIA]])

    q0 = np.linalg.solve(STIFF + _dk(0.0, np.zeros(4)), FORCE)
    y0 = np.concatenate([q0, np.zeros(4), [0.0, SPEED0]])
    sol = solve_ivp(rhs, (0.0, DURATION), y0, method="DOP853", rtol=1e-11, atol=1e-13)
    return np.asarray(sol.y[9, -1])


def _newmark(coupling: bool, compiled: bool) -> float:
    q0 = np.linalg.solve(STIFF + _dk(0.0, np.zeros(4)), FORCE)
    torque = LinearTorque(at_rest=TORQUE, slope=0.0) if compiled else (lambda w: TORQUE)
    spin = FreeSpin(inertia=INERTIA, torque=torque, initial_speed=SPEED0, coupling_torques=coupling)
    system, load, opts = _system(compiled), SEPARABLE_LOAD if compiled else _load, NewmarkOptions(rtol=1e-12)
    assert compiled_applies(system, spin, opts, load) is compiled
    res = integrate_newmark(system, load, spin, DURATION, initial_state=(q0, np.zeros(4)), time_step=STEP,
                            options=opts)  # fmt: skip
    assert res.success
    return float(res.speed[-1])


@pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])
def test_crack_and_gyroscopic_torques_match_the_lagrange_equation(compiled: bool) -> None:
    assert _newmark(True, compiled) == pytest.approx(float(_reference(True)), rel=SPEED_RTOL)


@pytest.mark.parametrize("compiled", [False, True], ids=["python", "compiled"])
def test_the_coupling_torques_matter_here(compiled: bool) -> None:
    with_torques, without = _newmark(True, compiled), _newmark(False, compiled)
    assert without == pytest.approx(float(_reference(False)), rel=SPEED_RTOL)
    assert abs(with_torques - without) > 1000 * SPEED_RTOL * abs(without)  # the test above can fail
