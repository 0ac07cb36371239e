r"""The readable (Python) HHT-alpha step of :func:`rotorlab.integrate.newmark.integrate_newmark`.

It handles every case: prescribed spin with any local block (a callable ``dK(angle, L q)``), and the spin as
a degree of freedom (torque drive). The compiled loop (:mod:`rotorlab.integrate._compiled`) solves the same
equations faster for a prescribed spin, and for a torque drive whose torque, reaction, load and block are data;
tests check that both agree to rounding.

Torque drive (:class:`~rotorlab.integrate.system.FreeSpin`): the spin equation solved with the lateral step,
in one fixed-point iteration on the spin acceleration and the response, is Lagrange's equation for the spin
angle :math:`\varphi` of :math:`L = T - U`, with :math:`T = \tfrac12 \dot q^T M \dot q + \tfrac12 J
\dot\varphi^2 + \tfrac12 \dot\varphi\, \dot q^T G q` and :math:`U = \tfrac12 q^T K(\varphi, q) q`
(paper 001, eq. 1 with the spin as one of its generalised coordinates; the gyroscopic coupling written with
:math:`N = G/2`, :math:`G` skew):

.. math:: J \ddot\varphi = T_{drive}(\dot\varphi) + Q(t, \varphi, q, \ddot q)
          - \tfrac12 q^T L^T \frac{\partial\, dK}{\partial \varphi} L q - \tfrac12 \ddot q^T G q,

the last two being the torque of the breathing crack's stiffness variation and the gyroscopic reaction
(:math:`\tfrac{d}{dt}(\tfrac12 \dot q^T G q) = \tfrac12 \ddot q^T G q` since :math:`\dot q^T G \dot q = 0`).
They are switched off with ``FreeSpin(coupling_torques=False)``. The crack derivative is a central difference
in the angle at fixed :math:`L q` (step ``_ANGLE_STEP``). The same Lagrangian also puts a term
:math:`\ddot\varphi\, (G/2)\, q` into the lateral equations; it is not included (nor for a prescribed drive):
relative to the gyroscopic force :math:`\dot\varphi G \dot q` it is of order
:math:`\ddot\varphi / (2 \dot\varphi \omega)`, about 1e-3 on the paper 001 run-up.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import scipy.linalg as sla

from rotorlab.integrate._options import (
    STATUS_DIVERGED,
    STATUS_NON_FINITE,
    STATUS_NOT_CONVERGED,
    STATUS_SUCCESS,
    STATUS_TIME_BUDGET,
    NewmarkOptions,
    PrescribedSpin,
)
from rotorlab.integrate.system import FreeSpin, LoadFunction, SecondOrderSystem

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]

#: Load-evaluation chunk for prescribed drives [steps]: bounds the memory of the precomputed loads.
CHUNK = 2048
#: Angle step of the central difference of the local block for the crack torque [rad]: truncation
#: ~ (1e-6)^2 and rounding ~ 1e-16 / 1e-6 relative, both far below the torque's own size.
_ANGLE_STEP = 1e-6


class _Solver:
    """Solves ``(B(speed) + (1+alpha) L^T dK L) x = r`` reusing factorisations when possible."""

    def __init__(self, system: SecondOrderSystem, c0: float, c1: float, ap: float) -> None:
        self.base = c0 * system.mass + ap * (c1 * system.damping_matrix + system.stiffness)
        self.gyro = None if system.gyroscopic is None else ap * c1 * system.gyroscopic
        self.lmap = system.local_map
        self.ap = ap
        self.speed_ref = math.nan
        self.lu: tuple[FloatArray, IntArray] | None = None
        self.z: FloatArray | None = None
        self.s: FloatArray | None = None
        self.n_factorizations = 0

    def _matrix(self, speed: float) -> FloatArray:
        return self.base if self.gyro is None else self.base + speed * self.gyro

    def _factor(self, speed: float) -> None:
        self.lu = sla.lu_factor(self._matrix(speed), check_finite=False)
        self.speed_ref = speed
        self.n_factorizations += 1
        if self.lmap is not None:
            self.z = sla.lu_solve(self.lu, self.lmap.T, check_finite=False)
            self.s = self.lmap @ self.z

    def solve(self, speed: float, dk: FloatArray | None, rhs: FloatArray, varying: bool) -> FloatArray:
        """Solve the effective system at spin speed ``speed`` [rad/s] with local change ``dk``."""
        if varying and self.gyro is not None:
            mat = self._matrix(speed)
            if dk is not None and self.lmap is not None:
                mat = mat + self.ap * (self.lmap.T @ dk @ self.lmap)
            self.n_factorizations += 1
            return np.asarray(np.linalg.solve(mat, rhs), dtype=np.float64)
        if self.lu is None or (self.gyro is not None and speed != self.speed_ref):
            self._factor(speed)
        assert self.lu is not None
        y = np.asarray(sla.lu_solve(self.lu, rhs, check_finite=False), dtype=np.float64)
        if dk is None or self.lmap is None:
            return y
        assert self.z is not None and self.s is not None
        p = dk.shape[0]
        w = np.linalg.solve(np.eye(p) + self.ap * dk @ self.s, self.ap * dk @ (self.lmap @ y))
        return np.asarray(y - self.z @ w, dtype=np.float64)


@dataclass(slots=True)
class State:
    """Mutable state at the start of a step (private to the stepping loops)."""

    d: FloatArray
    v: FloatArray
    a: FloatArray
    f_ext: FloatArray
    f_int: FloatArray
    angle: float
    speed: float
    spin_acc: float


class Stepper:
    """One HHT-alpha step of the system, for a prescribed or a free spin."""

    def __init__(self, system: SecondOrderSystem, options: NewmarkOptions, h: float) -> None:
        self.sys = system
        self.opt = options
        self.h = h
        beta, gamma = options.beta, options.gamma
        self.c0 = 1.0 / (beta * h * h)
        self.c1 = gamma / (beta * h)
        self.ap = 1.0 + options.alpha
        self.solver = _Solver(system, self.c0, self.c1, self.ap)
        self.n_iterations = 0
        self.max_step_iterations = 0

    def local_dk(self, angle: float, d: FloatArray) -> FloatArray | None:
        """Local stiffness change at ``angle`` [rad] and displacement ``d`` [m] (None without a block)."""
        if self.sys.local_stiffness is None or self.sys.local_map is None:
            return None
        return self.sys.local_stiffness(angle, self.sys.local_map @ d)

    def internal(self, d: FloatArray, v: FloatArray, speed: float, dk: FloatArray | None) -> FloatArray:
        """Internal force ``(C + speed G) v + (K + L^T dK L) d`` [N]."""
        f = self.sys.damping_matrix @ v + self.sys.stiffness @ d
        if self.sys.gyroscopic is not None:
            f += speed * (self.sys.gyroscopic @ v)
        if dk is not None and self.sys.local_map is not None:
            f += self.sys.local_map.T @ (dk @ (self.sys.local_map @ d))
        return f

    def coupling_torque(self, angle: float, d: FloatArray, a: FloatArray) -> float:
        """Torque of the crack's stiffness variation and of the gyroscopic reaction on the spin [N m].

        ``-1/2 q^T L^T (d dK / d angle) L q - 1/2 q''^T G q`` (module docstring).
        """
        torque = 0.0
        sys = self.sys
        if sys.local_stiffness is not None and sys.local_map is not None:
            ql = sys.local_map @ d
            e = _ANGLE_STEP
            ddk = (sys.local_stiffness(angle + e, ql) - sys.local_stiffness(angle - e, ql)) / (2.0 * e)
            torque -= 0.5 * float(ql @ ddk @ ql)
        if sys.gyroscopic is not None:
            torque -= 0.5 * float(a @ sys.gyroscopic @ d)
        return torque

    def predictors(self, s: State) -> tuple[FloatArray, FloatArray]:
        """Newmark predictors of displacement [m] and velocity [m/s]."""
        h, beta, gamma = self.h, self.opt.beta, self.opt.gamma
        return s.d + h * s.v + h * h * (0.5 - beta) * s.a, s.v + h * (1.0 - gamma) * s.a

    def solve_lateral(
        self, s: State, f1: FloatArray, angle: float, speed: float, varying: bool
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray | None, int]:
        """Displacement, velocity, acceleration at the end of the step, local dK and iteration count."""
        alpha = self.opt.alpha
        d_p, v_p = self.predictors(s)
        x = v_p - self.c1 * d_p
        cx = self.sys.damping_matrix @ x
        if self.sys.gyroscopic is not None:
            cx += speed * (self.sys.gyroscopic @ x)
        rhs = self.ap * f1 - alpha * s.f_ext + alpha * s.f_int + self.c0 * (self.sys.mass @ d_p) - self.ap * cx
        d1 = d_p  # the Newmark predictor: the best explicit guess of the end-of-step displacement
        its = 0
        for its in range(1, self.opt.max_iterations + 1):  # noqa: B007
            dk = self.local_dk(angle, d1)
            d_new = self.solver.solve(speed, dk, rhs, varying)
            if not self.sys.response_dependent or self._converged(d_new, d1):
                d1 = d_new
                break
            d1 = d_new
        else:
            its = self.opt.max_iterations + 1
        a1 = self.c0 * (d1 - d_p)
        v1 = v_p + self.opt.gamma * self.h * a1
        return d1, v1, a1, dk, its

    def _converged(self, new: FloatArray, old: FloatArray) -> bool:
        diff = float(np.max(np.abs(new - old)))
        return diff <= self.opt.atol + self.opt.rtol * float(np.max(np.abs(new)))

    def count(self, its: int) -> None:
        """Accumulate the iteration counters."""
        self.n_iterations += its
        self.max_step_iterations = max(self.max_step_iterations, its)

    def step_prescribed(
        self, s: State, f1: FloatArray, angle: float, speed: float, spin_acc: float
    ) -> tuple[State, int]:
        """Advance one step with a prescribed spin (angle [rad], speed [rad/s], acceleration [rad/s^2])."""
        d1, v1, a1, dk, its = self.solve_lateral(s, f1, angle, speed, varying=speed != s.speed)
        f_int = self.internal(d1, v1, speed, dk)
        return State(d1, v1, a1, f1, f_int, angle, speed, spin_acc), its

    def spin_acceleration(self, spin: FreeSpin, t: float, angle: float, speed: float, d: FloatArray,
                          a: FloatArray) -> float:  # fmt: skip
        """Spin acceleration [rad/s^2] from the torque balance (module docstring) at the given state."""
        q = 0.0 if spin.reaction is None else spin.reaction(t, angle, d, a)
        if spin.coupling_torques:
            q += self.coupling_torque(angle, d, a)
        return (spin.torque(speed) + q) / spin.inertia

    def step_free(self, s: State, t1: float, spin: FreeSpin, load: LoadFunction) -> tuple[State, int]:
        """Advance one step with the spin angle as a degree of freedom (fixed point on spin and response)."""
        h, beta, gamma = self.h, self.opt.beta, self.opt.gamma
        phi_p = s.angle + h * s.speed + h * h * (0.5 - beta) * s.spin_acc
        w_p = s.speed + h * (1.0 - gamma) * s.spin_acc
        acc, d_prev, total = s.spin_acc, s.d, 0
        for _ in range(self.opt.max_iterations):
            angle, speed = phi_p + beta * h * h * acc, w_p + gamma * h * acc
            f1 = load(np.array([t1]), np.array([angle]), np.array([speed]), np.array([acc]))[0]
            d1, v1, a1, dk, its = self.solve_lateral(s, f1, angle, speed, varying=True)
            total += its
            acc_new = self.spin_acceleration(spin, t1, angle, speed, d1, a1)
            spin_ok = beta * h * h * abs(acc_new - acc) <= self.opt.rtol * max(1.0, abs(h * speed))
            acc = acc_new
            if spin_ok and self._converged(d1, d_prev):
                break
            d_prev = d1
        else:
            total = max(total, self.opt.max_iterations + 1)
        angle, speed = phi_p + beta * h * h * acc, w_p + gamma * h * acc
        f_int = self.internal(d1, v1, speed, dk)
        return State(d1, v1, a1, f1, f_int, angle, speed, acc), total


class Saver:
    """Preallocated storage of the saved steps."""

    def __init__(self, n_steps: int, every: int, dofs: IntArray) -> None:
        idx = list(range(0, n_steps + 1, every))
        if idx[-1] != n_steps:
            idx.append(n_steps)
        m, k = len(idx), dofs.size
        self.dofs = dofs
        self.every = every
        self.n_steps = n_steps
        self.t = np.empty(m)
        self.d, self.v, self.a = np.empty((m, k)), np.empty((m, k)), np.empty((m, k))
        self.angle, self.speed = np.empty(m), np.empty(m)
        self.count = 0

    def save_times(self, k0: int, t: FloatArray, angle: FloatArray, speed: FloatArray, stopped: bool) -> None:
        """Store time, angle and speed of the saved steps among ``k0 .. k0 + len(t) - 1`` (the rows the
        compiled loop wrote); ``stopped``: the last of them ended the run and is kept."""
        if self.every == 1:  # every step saved
            i, j = self.count, self.count + t.size
            self.t[i:j], self.angle[i:j], self.speed[i:j] = t, angle, speed
            self.count = j
            return
        k = k0 + np.arange(t.size)
        keep = (k % self.every == 0) | (k == self.n_steps)
        if stopped:
            keep[-1] = True
        sel = np.nonzero(keep)[0]
        i, j = self.count, self.count + sel.size
        self.t[i:j], self.angle[i:j], self.speed[i:j] = t[sel], angle[sel], speed[sel]
        self.count = j

    def maybe_save(self, step: int, t: float, s: State, stopped: bool = False) -> None:
        """Store the state if ``step`` is a saved step (or ``stopped``: it ended the run)."""
        if step % self.every and step != self.n_steps and not stopped:
            return
        i = self.count
        self.t[i] = t
        self.d[i], self.v[i], self.a[i] = s.d[self.dofs], s.v[self.dofs], s.a[self.dofs]
        self.angle[i], self.speed[i] = s.angle, s.speed
        self.count += 1


def check(s: State, options: NewmarkOptions, its: int, displacement_map: FloatArray | None) -> int:
    """Status after a step: iteration, finiteness, divergence of the checked (physical) coordinates."""
    if its > options.max_iterations:
        return STATUS_NOT_CONVERGED
    checked = s.d if displacement_map is None else displacement_map @ s.d
    peak = float(np.max(np.abs(checked)))
    if not math.isfinite(peak) or not math.isfinite(s.angle):
        return STATUS_NON_FINITE
    if peak > options.max_displacement:
        return STATUS_DIVERGED
    return STATUS_SUCCESS


def initial_state(
    stepper: Stepper,
    load: LoadFunction,
    spin: PrescribedSpin | FreeSpin,
    d0: FloatArray,
    v0: FloatArray,
) -> State:
    """State at t = 0 with the acceleration from the equation of motion."""
    sys = stepper.sys
    if isinstance(spin, FreeSpin):
        angle, speed, acc = spin.initial_angle, spin.initial_speed, 0.0
    else:
        kin = spin.kinematics(np.zeros(1))
        angle, speed, acc = float(kin[0][0]), float(kin[1][0]), float(kin[2][0])
    dk = stepper.local_dk(angle, d0)
    f_int = stepper.internal(d0, v0, speed, dk)
    for _ in range(1 if not isinstance(spin, FreeSpin) else stepper.opt.max_iterations):
        f0 = load(np.zeros(1), np.array([angle]), np.array([speed]), np.array([acc]))[0]
        a0 = np.linalg.solve(sys.mass, f0 - f_int)
        if not isinstance(spin, FreeSpin):
            break
        acc_new = stepper.spin_acceleration(spin, 0.0, angle, speed, d0, a0)
        if abs(acc_new - acc) <= stepper.opt.rtol * max(abs(acc_new), 1e-300):
            acc = acc_new
            break
        acc = acc_new
    return State(d0, v0, a0, f0, f_int, angle, speed, acc)


def run_python(
    stepper: Stepper,
    load: LoadFunction,
    spin: PrescribedSpin | FreeSpin,
    state: State,
    saver: Saver,
    displacement_map: FloatArray | None,
    deadline: float,
) -> tuple[int, int]:
    """The stepping loop; returns (status, steps taken). ``deadline``: ``time.perf_counter()`` limit."""
    h, n_steps, opt = stepper.h, saver.n_steps, stepper.opt
    for k0 in range(1, n_steps + 1, CHUNK):
        k1 = min(k0 + CHUNK, n_steps + 1)
        t = h * np.arange(k0, k1, dtype=np.float64)
        if not isinstance(spin, FreeSpin):
            angle, speed, acc = spin.kinematics(t)
            forces = load(t, angle, speed, acc)
        for j, k in enumerate(range(k0, k1)):
            if isinstance(spin, FreeSpin):
                state, its = stepper.step_free(state, float(t[j]), spin, load)
            else:
                state, its = stepper.step_prescribed(state, forces[j], float(angle[j]), float(speed[j]), float(acc[j]))
            stepper.count(its)
            status = check(state, opt, its, displacement_map)
            if status == STATUS_SUCCESS and k < n_steps and time.perf_counter() > deadline:
                status = STATUS_TIME_BUDGET
            saver.maybe_save(k, float(t[j]), state, stopped=status != STATUS_SUCCESS)
            if status != STATUS_SUCCESS:
                return status, k
    return STATUS_SUCCESS, n_steps
