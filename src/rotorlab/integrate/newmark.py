r"""Newmark-beta / HHT-alpha integration of a rotor with a speed-dependent gyroscopic term and a local,
angle- and response-dependent stiffness (the breathing crack).

Equation of motion (see :class:`~rotorlab.integrate.system.SecondOrderSystem`):

.. math:: M\ddot q + (C + \Omega(t) G)\dot q + K(\varphi, q)\, q = F(t, \varphi, \Omega, \dot\Omega).

HHT-alpha (Hilber, Hughes & Taylor 1977, eq. 2.3) with :math:`\alpha \in [-1/3, 0]`,
:math:`\beta = (1-\alpha)^2/4`, :math:`\gamma = (1-2\alpha)/2`:

.. math:: M a_{n+1} + (1+\alpha)[C_{n+1} v_{n+1} + K_{n+1} d_{n+1}] - \alpha [C_n v_n + K_n d_n]
          = (1+\alpha) F_{n+1} - \alpha F_n,

with the Newmark (1959) updates :math:`d_{n+1} = \tilde d + \beta h^2 a_{n+1}`,
:math:`v_{n+1} = \tilde v + \gamma h a_{n+1}`. :math:`\alpha = 0` is the average-acceleration (trapezoidal)
rule: second-order accurate, unconditionally stable, no numerical damping, and it conserves the energy of an
undamped linear system exactly. :math:`\alpha < 0` damps the highest (spurious) modes while staying second
order.

Implicitness. The stiffness at the end of the step, :math:`K(\varphi_{n+1}, d_{n+1})`, is used in the step's
own equation (no one-step lag): for an angle-only crack with a prescribed drive it is known before the solve;
when it depends on the response, or the spin is a degree of freedom (torque drive), the step is a fixed-point
iteration on :math:`(d_{n+1}, \varphi_{n+1})` until the update is below ``rtol`` (relative) and ``atol``;
the iteration counts are reported.

Linear algebra. The effective matrix :math:`K^* = M/(\beta h^2) + (1+\alpha)[\gamma/(\beta h)(C + \Omega G) + K]`
is factorised once when it does not change; a local block :math:`L^T dK L` is handled with the
Sherman-Morrison-Woodbury identity on that factorisation (a ``p x p`` solve per step); when the speed varies
and ``G`` is non-zero the matrix is solved afresh at every step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import numpy.typing as npt
import scipy.linalg as sla

from rotorlab.integrate._newmark_kernel import initial_reference, refresh_sweeps, step_chunk, step_chunk_table
from rotorlab.integrate.system import FreeSpin, LoadFunction, SecondOrderSystem

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]

#: Status codes of :class:`NewmarkResult` (SciPy ``solve_ivp`` spirit).
STATUS_SUCCESS = 0
STATUS_DIVERGED = 1
STATUS_NOT_CONVERGED = 2
STATUS_NON_FINITE = 3

_MESSAGES = {
    STATUS_SUCCESS: "The integration reached the end of the interval.",
    STATUS_DIVERGED: "The response exceeded max_displacement: it grows without bound (unstable or captured).",
    STATUS_NOT_CONVERGED: "The step iteration did not converge within max_iterations.",
    STATUS_NON_FINITE: "The response became non-finite.",
}

#: Load-evaluation chunk for prescribed drives [steps]: bounds the memory of the precomputed loads.
_CHUNK = 2048


class PrescribedSpin(Protocol):
    """A drive whose angle, speed and acceleration are known functions of time."""

    def kinematics(self, t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Angle [rad], speed [rad/s] and angular acceleration [rad/s^2] at times ``t`` [s]."""
        ...


@dataclass(frozen=True, slots=True, kw_only=True)
class NewmarkOptions:
    """Options of :func:`integrate_newmark`.

    Parameters
    ----------
    alpha : float
        HHT parameter [-] in ``[-1/3, 0]``; ``0`` is Newmark average acceleration. ``beta`` and ``gamma``
        follow from it (Hilber et al. 1977).
    rtol : float
        Relative tolerance of the step iteration [-] (on the max-norm of the displacement update).
    atol : float
        Absolute tolerance of the step iteration [m, rad].
    max_iterations : int
        Largest number of fixed-point iterations in one step.
    max_displacement : float
        The run stops with ``STATUS_DIVERGED`` when any saved or computed coordinate exceeds this [m, rad].
    save_every : int
        Keep every ``save_every``-th step in the result (the last step is always kept).
    compiled : bool
        Use the numba loop (:mod:`rotorlab.integrate._newmark_kernel`) when it applies: prescribed spin, and an
        angle-only block given as ``local_stiffness_batch`` or a response-dependent one given as
        ``local_stiffness_table``. Same equations.
    """

    alpha: float = 0.0
    rtol: float = 1e-10
    atol: float = 1e-15
    max_iterations: int = 50
    max_displacement: float = math.inf
    save_every: int = 1
    compiled: bool = True

    def __post_init__(self) -> None:
        if not (-1.0 / 3.0 <= self.alpha <= 0.0):
            raise ValueError(f"alpha must be in [-1/3, 0] [-], got {self.alpha!r}")
        if not (self.rtol > 0.0 and math.isfinite(self.rtol)):
            raise ValueError(f"rtol must be a finite number > 0 [-], got {self.rtol!r}")
        if not (self.atol >= 0.0 and math.isfinite(self.atol)):
            raise ValueError(f"atol must be a finite number >= 0 [m], got {self.atol!r}")
        if self.max_iterations < 1:
            raise ValueError(f"max_iterations must be >= 1, got {self.max_iterations!r}")
        if not self.max_displacement > 0.0:
            raise ValueError(f"max_displacement must be > 0 [m], got {self.max_displacement!r}")
        if self.save_every < 1:
            raise ValueError(f"save_every must be >= 1, got {self.save_every!r}")

    @property
    def beta(self) -> float:
        """Newmark beta [-] = (1 - alpha)^2 / 4."""
        return (1.0 - self.alpha) ** 2 / 4.0

    @property
    def gamma(self) -> float:
        """Newmark gamma [-] = 1/2 - alpha."""
        return 0.5 - self.alpha


@dataclass(frozen=True, slots=True, kw_only=True)
class NewmarkResult:
    """Result of :func:`integrate_newmark` (saved steps only).

    Attributes
    ----------
    t : ndarray, shape (m,)
        Times [s].
    displacement, velocity, acceleration : ndarray, shape (m, k)
        Saved coordinates ``q[dofs]`` [m, rad], their rates [m/s, rad/s] and accelerations [m/s^2, rad/s^2].
    dofs : ndarray, shape (k,)
        Indices of the saved coordinates.
    angle, speed : ndarray, shape (m,)
        Shaft angle [rad] and spin speed [rad/s].
    time_step : float
        Step used [s].
    n_steps, n_iterations, max_step_iterations, n_factorizations : int
        Steps taken, fixed-point iterations over all steps, largest count in one step, LU factorisations.
    status : int
        ``STATUS_SUCCESS`` (0), ``STATUS_DIVERGED`` (1), ``STATUS_NOT_CONVERGED`` (2), ``STATUS_NON_FINITE`` (3).
    message : str
        Human-readable reason of termination.
    """

    t: FloatArray
    displacement: FloatArray
    velocity: FloatArray
    acceleration: FloatArray
    dofs: IntArray
    angle: FloatArray
    speed: FloatArray
    time_step: float
    n_steps: int
    n_iterations: int
    max_step_iterations: int
    n_factorizations: int
    status: int
    message: str

    @property
    def success(self) -> bool:
        """True when the integration reached the end of the interval."""
        return self.status == STATUS_SUCCESS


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
class _State:
    """Mutable state at the start of a step (private to the stepping loop)."""

    d: FloatArray
    v: FloatArray
    a: FloatArray
    f_ext: FloatArray
    f_int: FloatArray
    angle: float
    speed: float
    spin_acc: float


class _Stepper:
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

    def predictors(self, s: _State) -> tuple[FloatArray, FloatArray]:
        """Newmark predictors of displacement [m] and velocity [m/s]."""
        h, beta, gamma = self.h, self.opt.beta, self.opt.gamma
        return s.d + h * s.v + h * h * (0.5 - beta) * s.a, s.v + h * (1.0 - gamma) * s.a

    def solve_lateral(
        self, s: _State, f1: FloatArray, angle: float, speed: float, varying: bool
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
        self, s: _State, f1: FloatArray, angle: float, speed: float, spin_acc: float
    ) -> tuple[_State, int]:
        """Advance one step with a prescribed spin (angle [rad], speed [rad/s], acceleration [rad/s^2])."""
        d1, v1, a1, dk, its = self.solve_lateral(s, f1, angle, speed, varying=speed != s.speed)
        f_int = self.internal(d1, v1, speed, dk)
        return _State(d1, v1, a1, f1, f_int, angle, speed, spin_acc), its

    def step_free(self, s: _State, t1: float, spin: FreeSpin, load: LoadFunction) -> tuple[_State, int]:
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
            q = 0.0 if spin.reaction is None else spin.reaction(t1, angle, d1, a1)
            acc_new = (spin.torque(speed) + q) / spin.inertia
            spin_ok = beta * h * h * abs(acc_new - acc) <= self.opt.rtol * max(1.0, abs(h * speed))
            acc = acc_new
            if spin_ok and self._converged(d1, d_prev):
                break
            d_prev = d1
        else:
            total = max(total, self.opt.max_iterations + 1)
        angle, speed = phi_p + beta * h * h * acc, w_p + gamma * h * acc
        f_int = self.internal(d1, v1, speed, dk)
        return _State(d1, v1, a1, f1, f_int, angle, speed, acc), total


def suggest_time_step(
    system: SecondOrderSystem,
    max_speed: float,
    *,
    points_per_period: int = 20,
    n_harmonics: int = 3,
    frequency_limit: float = math.inf,
) -> float:
    """Time step [s] resolving the highest retained mode and the excitation harmonics.

    ``h = 2 pi / (points_per_period * max(omega_max, n_harmonics * max_speed))`` where ``omega_max`` [rad/s] is
    the highest undamped natural frequency of ``(K, M)`` below ``frequency_limit`` (modes above it are
    assumed not retained, e.g. after modal reduction, and are left to the unconditional stability of the
    scheme). 20 points per period keep the average-acceleration period error below 0.5 %
    (relative period elongation ~ (omega h)^2 / 12).

    Parameters
    ----------
    system : SecondOrderSystem
        The system to integrate.
    max_speed : float
        Largest spin speed of the run [rad/s].
    points_per_period : int
        Steps per period of the fastest resolved motion.
    n_harmonics : int
        Highest multiple of the spin speed to resolve (3 for the breathing crack's 3X).
    frequency_limit : float
        Natural frequencies above this are not resolved [rad/s].
    """
    if points_per_period < 2 or n_harmonics < 1:
        raise ValueError("points_per_period must be >= 2 and n_harmonics >= 1")
    eig = sla.eigh(system.stiffness, system.mass, eigvals_only=True)
    omegas = np.sqrt(np.clip(eig, 0.0, None))
    kept = omegas[omegas <= frequency_limit]
    omega_max = max(float(kept.max()) if kept.size else 0.0, n_harmonics * abs(max_speed))
    if omega_max <= 0.0:
        raise ValueError("cannot choose a time step: no resolved frequency; give time_step [s]")
    return 2.0 * math.pi / (points_per_period * omega_max)


class _Saver:
    """Preallocated storage of the saved steps."""

    def __init__(self, n_steps: int, every: int, dofs: IntArray) -> None:
        idx = list(range(0, n_steps + 1, every))
        if idx[-1] != n_steps:
            idx.append(n_steps)
        self.steps = np.asarray(idx)
        m, k = len(idx), dofs.size
        self.dofs = dofs
        self.every = every
        self.n_steps = n_steps
        self.t = np.empty(m)
        self.d, self.v, self.a = np.empty((m, k)), np.empty((m, k)), np.empty((m, k))
        self.angle, self.speed = np.empty(m), np.empty(m)
        self.count = 0

    def save_chunk(self, k0: int, t: FloatArray, hist: FloatArray, angle: FloatArray, speed: FloatArray) -> None:
        """Store the saved steps among ``k0 .. k0 + len(t) - 1`` from the histories ``hist = (d, v, a)``."""
        k = k0 + np.arange(t.size)
        sel = np.nonzero((k % self.every == 0) | (k == self.n_steps))[0]
        i, j = self.count, self.count + sel.size
        self.t[i:j] = t[sel]
        self.d[i:j], self.v[i:j], self.a[i:j] = (hist[q][np.ix_(sel, self.dofs)] for q in range(3))
        self.angle[i:j], self.speed[i:j] = angle[sel], speed[sel]
        self.count = j

    def maybe_save(self, step: int, t: float, s: _State) -> None:
        """Store the state if ``step`` is a saved step."""
        if step % self.every and step != self.n_steps:
            return
        i = self.count
        self.t[i] = t
        self.d[i], self.v[i], self.a[i] = s.d[self.dofs], s.v[self.dofs], s.a[self.dofs]
        self.angle[i], self.speed[i] = s.angle, s.speed
        self.count += 1


def _check(s: _State, options: NewmarkOptions, its: int) -> int:
    if its > options.max_iterations:
        return STATUS_NOT_CONVERGED
    peak = float(np.max(np.abs(s.d)))
    if not math.isfinite(peak) or not math.isfinite(s.angle):
        return STATUS_NON_FINITE
    if peak > options.max_displacement:
        return STATUS_DIVERGED
    return STATUS_SUCCESS


def _initial_state(
    stepper: _Stepper,
    load: LoadFunction,
    spin: PrescribedSpin | FreeSpin,
    d0: FloatArray,
    v0: FloatArray,
) -> _State:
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
        q = 0.0 if spin.reaction is None else spin.reaction(0.0, angle, d0, a0)
        acc_new = (spin.torque(speed) + q) / spin.inertia
        if abs(acc_new - acc) <= stepper.opt.rtol * max(abs(acc_new), 1e-300):
            acc = acc_new
            break
        acc = acc_new
    return _State(d0, v0, a0, f0, f_int, angle, speed, acc)


def _as_vector(name: str, x: npt.ArrayLike | None, n: int) -> FloatArray:
    arr = np.zeros(n) if x is None else np.array(x, dtype=np.float64)
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite vector of length {n} [m, rad], got shape {arr.shape}")
    return arr


def integrate_newmark(
    system: SecondOrderSystem,
    load: LoadFunction,
    spin: PrescribedSpin | FreeSpin,
    duration: float,
    *,
    initial_state: tuple[npt.ArrayLike, npt.ArrayLike] | None = None,
    time_step: float | None = None,
    save_dofs: npt.ArrayLike | None = None,
    options: NewmarkOptions | None = None,
) -> NewmarkResult:
    """Integrate ``M q'' + (C + speed G) q' + K(angle, q) q = F`` over ``[0, duration]`` by HHT-alpha.

    Parameters
    ----------
    system : SecondOrderSystem
        Matrices and the optional local (crack) stiffness.
    load : callable
        ``F(t, angle, speed, acceleration) -> (m, n)`` [N, N m], vectorised over ``m`` times.
    spin : PrescribedSpin or FreeSpin
        A drive with ``kinematics(t)`` (prescribed speed) or a :class:`FreeSpin` (torque drive).
    duration : float
        End time [s], ``> 0``.
    initial_state : (d0, v0), optional
        Initial displacement [m, rad] and velocity [m/s, rad/s]; zero if omitted.
    time_step : float, optional
        Step [s]; the interval is divided into ``ceil(duration / time_step)`` equal steps. If omitted,
        :func:`suggest_time_step` (free spin: from the initial speed and 3X) is used.
    save_dofs : array_like of int, optional
        Coordinates to keep in the result (all if omitted).
    options : NewmarkOptions, optional
        Scheme, tolerances and stopping criteria.

    Returns
    -------
    NewmarkResult
        Saved history, counters, ``status`` and ``message``.

    References
    ----------
    N. M. Newmark, "A method of computation for structural dynamics", J. Eng. Mech. Div. ASCE 85 (1959) 67-94.
    H. M. Hilber, T. J. R. Hughes, R. L. Taylor, "Improved numerical dissipation for time integration
    algorithms in structural dynamics", Earthq. Eng. Struct. Dyn. 5 (1977) 283-292, eq. (2.3).
    """
    opt = options or NewmarkOptions()
    if not (math.isfinite(duration) and duration > 0.0):
        raise ValueError(f"duration must be a finite number > 0 [s], got {duration!r}")
    n = system.n
    d0, v0 = (None, None) if initial_state is None else initial_state
    d0a, v0a = _as_vector("initial displacement", d0, n), _as_vector("initial velocity", v0, n)
    if time_step is None:
        w0 = (
            spin.initial_speed
            if isinstance(spin, FreeSpin)
            else float(np.max(np.abs(spin.kinematics(np.linspace(0.0, duration, 257))[1])))
        )
        time_step = suggest_time_step(system, w0)
    if not (math.isfinite(time_step) and time_step > 0.0):
        raise ValueError(f"time_step must be a finite number > 0 [s], got {time_step!r}")
    n_steps = max(1, math.ceil(duration / time_step - 1e-9))
    h = duration / n_steps
    dofs = np.arange(n) if save_dofs is None else np.asarray(save_dofs, dtype=np.intp)
    stepper = _Stepper(system, opt, h)
    state = _initial_state(stepper, load, spin, d0a, v0a)
    saver = _Saver(n_steps, opt.save_every, dofs)
    saver.maybe_save(0, 0.0, state)
    run = _run_compiled if _compiled_applies(system, spin, opt) else _run
    status, step = run(stepper, load, spin, state, saver)
    c = saver.count
    return NewmarkResult(
        t=saver.t[:c],
        displacement=saver.d[:c],
        velocity=saver.v[:c],
        acceleration=saver.a[:c],
        dofs=dofs,
        angle=saver.angle[:c],
        speed=saver.speed[:c],
        time_step=h,
        n_steps=step,
        n_iterations=stepper.n_iterations,
        max_step_iterations=stepper.max_step_iterations,
        n_factorizations=stepper.solver.n_factorizations,
        status=status,
        message=_MESSAGES[status],
    )


def _run(
    stepper: _Stepper, load: LoadFunction, spin: PrescribedSpin | FreeSpin, state: _State, saver: _Saver
) -> tuple[int, int]:
    """The stepping loop; returns (status, steps taken)."""
    h, n_steps, opt = stepper.h, saver.n_steps, stepper.opt
    for k0 in range(1, n_steps + 1, _CHUNK):
        k1 = min(k0 + _CHUNK, n_steps + 1)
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
            status = _check(state, opt, its)
            if status != STATUS_SUCCESS:
                saver.n_steps = k
                saver.maybe_save(k, float(t[j]), state)
                return status, k
            saver.maybe_save(k, float(t[j]), state)
    return STATUS_SUCCESS, n_steps


def _compiled_applies(system: SecondOrderSystem, spin: PrescribedSpin | FreeSpin, opt: NewmarkOptions) -> bool:
    if not opt.compiled or isinstance(spin, FreeSpin):
        return False
    if system.response_dependent:
        return system.local_stiffness_table is not None
    return system.local_stiffness is None or system.local_stiffness_batch is not None


def _kernel_inputs(stepper: _Stepper) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Stacked matrices, local map and coefficients for the compiled loop."""
    sys, opt = stepper.sys, stepper.opt
    n = sys.n
    g = np.zeros((n, n)) if sys.gyroscopic is None else sys.gyroscopic
    base = stepper.solver.base
    gyro_s = stepper.ap * stepper.c1 * g
    mats = np.ascontiguousarray(np.stack([sys.mass, sys.damping_matrix, g, sys.stiffness, base, gyro_s]))
    lmap = np.zeros((1, n)) if sys.local_map is None else np.ascontiguousarray(sys.local_map)
    coef = np.array([stepper.c0, stepper.c1, stepper.ap, opt.alpha, stepper.h, opt.beta, opt.gamma,
                     opt.max_displacement, refresh_sweeps(n)])  # fmt: skip
    return mats, lmap, coef


def _run_compiled(
    stepper: _Stepper, load: LoadFunction, spin: PrescribedSpin | FreeSpin, state: _State, saver: _Saver
) -> tuple[int, int]:
    """The stepping loop through the numba kernel, chunk by chunk; returns (status, steps taken)."""
    assert not isinstance(spin, FreeSpin)
    if stepper.sys.local_stiffness_table is not None:
        return _run_compiled_table(stepper, load, spin, state, saver)
    sys, h, n_steps = stepper.sys, stepper.h, saver.n_steps
    mats, lmap, coef = _kernel_inputs(stepper)
    flags = np.array([sys.gyroscopic is not None, sys.local_map is not None])
    st = np.ascontiguousarray(np.stack([state.d, state.v, state.a, state.f_ext, state.f_int]))
    ref = None
    for k0 in range(1, n_steps + 1, _CHUNK):
        k1 = min(k0 + _CHUNK, n_steps + 1)
        t = h * np.arange(k0, k1, dtype=np.float64)
        angle, speed, acc = spin.kinematics(t)
        forces = np.ascontiguousarray(load(t, angle, speed, acc), dtype=np.float64)
        if sys.local_stiffness_batch is not None:
            dks = np.ascontiguousarray(sys.local_stiffness_batch(angle), dtype=np.float64)
        else:
            dks = np.zeros((t.size, 1, 1))
        hist = np.empty((3, t.size, sys.n))
        if ref is None:
            ref = initial_reference(mats, lmap, dks[0], stepper.ap, float(speed[0]))
            stepper.solver.n_factorizations += 1
        done, status, refreshes, _, ref = step_chunk(mats, lmap, dks, forces, np.ascontiguousarray(speed), st,
                                                     coef, flags, hist[0], hist[1], hist[2], ref)  # fmt: skip
        stepper.solver.n_factorizations += int(refreshes)
        stepper.n_iterations += int(done)  # one solve per step: the angle-only step is not iterated
        stepper.max_step_iterations = max(stepper.max_step_iterations, 1)
        if status != STATUS_SUCCESS:
            saver.n_steps = k0 + int(done) - 1
        saver.save_chunk(k0, t[:done], hist[:, :done], angle[:done], speed[:done])
        if status != STATUS_SUCCESS:
            return int(status), k0 + int(done) - 1
    return STATUS_SUCCESS, n_steps


def _run_compiled_table(
    stepper: _Stepper, load: LoadFunction, spin: PrescribedSpin, state: _State, saver: _Saver
) -> tuple[int, int]:
    """The compiled loop with a tabulated response-dependent block (:class:`DirectionTable`)."""
    sys, h, n_steps, opt = stepper.sys, stepper.h, saver.n_steps, stepper.opt
    tab = sys.local_stiffness_table
    assert tab is not None and sys.local_map is not None
    mats, lmap, coef = _kernel_inputs(stepper)
    tables = (tab.table, tab.moment_map, tab.keep, tab.pairs)
    tol = np.array([opt.rtol, opt.atol, float(opt.max_iterations)])
    st = np.ascontiguousarray(np.stack([state.d, state.v, state.a, state.f_ext, state.f_int]))
    dk0 = stepper.local_dk(state.angle, state.d)
    assert dk0 is not None
    ref = initial_reference(mats, lmap, np.ascontiguousarray(dk0), stepper.ap, state.speed)
    stepper.solver.n_factorizations += 1
    for k0 in range(1, n_steps + 1, _CHUNK):
        k1 = min(k0 + _CHUNK, n_steps + 1)
        t = h * np.arange(k0, k1, dtype=np.float64)
        angle, speed, acc = spin.kinematics(t)
        forces = np.ascontiguousarray(load(t, angle, speed, acc), dtype=np.float64)
        hist = np.empty((3, t.size, sys.n))
        done, status, refreshes, its, top, ref = step_chunk_table(
            mats, lmap, tables, np.ascontiguousarray(angle), forces, np.ascontiguousarray(speed), st, coef, tol,
            sys.gyroscopic is not None, hist[0], hist[1], hist[2], ref,
        )  # fmt: skip
        stepper.solver.n_factorizations += int(refreshes)
        stepper.n_iterations += int(its)
        stepper.max_step_iterations = max(stepper.max_step_iterations, int(top))
        if status != STATUS_SUCCESS:
            saver.n_steps = k0 + int(done) - 1
        saver.save_chunk(k0, t[:done], hist[:, :done], angle[:done], speed[:done])
        if status != STATUS_SUCCESS:
            return int(status), k0 + int(done) - 1
    return STATUS_SUCCESS, n_steps
