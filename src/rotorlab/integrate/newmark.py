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

Modules. This one holds the public entry point; :mod:`rotorlab.integrate._options` the options, result and
status codes (re-exported here); :mod:`rotorlab.integrate._stepper` the readable Python step (every case,
including the torque drive and its spin equation); :mod:`rotorlab.integrate._compiled` and
:mod:`rotorlab.integrate._newmark_kernel` the compiled loops: a prescribed spin, and the torque drive when its
torque, reaction, load and block are data (``_compiled.compiled_applies``).

Budgets. ``NewmarkOptions.max_steps`` refuses a run longer than that many steps before any work (a
``ValueError`` naming the bound); ``NewmarkOptions.max_wall_time`` stops a run cleanly with
``STATUS_TIME_BUDGET`` and the history so far once the stepping has taken longer than that.
"""

from __future__ import annotations

import math
import time

import numpy as np
import numpy.typing as npt
import scipy.linalg as sla

from rotorlab.integrate._compiled import compiled_applies, run_compiled, run_compiled_free
from rotorlab.integrate._options import (
    MESSAGES,
    STATUS_DIVERGED,
    STATUS_NON_FINITE,
    STATUS_NOT_CONVERGED,
    STATUS_SUCCESS,
    STATUS_TIME_BUDGET,
    NewmarkOptions,
    NewmarkResult,
    PrescribedSpin,
)
from rotorlab.integrate._stepper import Saver, Stepper, run_python
from rotorlab.integrate._stepper import initial_state as _initial_state
from rotorlab.integrate.system import FreeSpin, LoadFunction, SecondOrderSystem, SeparableLoad

__all__ = [
    "STATUS_DIVERGED",
    "STATUS_NON_FINITE",
    "STATUS_NOT_CONVERGED",
    "STATUS_SUCCESS",
    "STATUS_TIME_BUDGET",
    "NewmarkOptions",
    "NewmarkResult",
    "PrescribedSpin",
    "integrate_newmark",
    "suggest_time_step",
]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]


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


def _as_vector(name: str, x: npt.ArrayLike | None, n: int) -> FloatArray:
    arr = np.zeros(n) if x is None else np.array(x, dtype=np.float64)
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite vector of length {n} [m, rad], got shape {arr.shape}")
    return arr


def _step_count(duration: float, time_step: float, max_steps: int) -> int:
    if not (math.isfinite(time_step) and time_step > 0.0):
        raise ValueError(f"time_step must be a finite number > 0 [s], got {time_step!r}")
    n_steps = max(1, math.ceil(duration / time_step - 1e-9))
    if n_steps > max_steps:
        raise ValueError(
            f"the run needs {n_steps} steps (duration {duration!r} s / time_step {time_step!r} s), more than "
            f"max_steps = {max_steps}: shorten the run, enlarge the time step or raise max_steps"
        )
    return n_steps


def _message(status: int, opt: NewmarkOptions, step: int, n_steps: int, h: float) -> str:
    if status != STATUS_TIME_BUDGET:
        return MESSAGES[status]
    return (f"The wall-time budget max_wall_time = {opt.max_wall_time} s was exceeded after {step} of {n_steps} "
            f"steps (t = {step * h:.6g} s): the run stopped early.")  # fmt: skip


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
        Scheme, tolerances, stopping criteria and budgets (``max_displacement`` applies to ``system.basis @ q``
        when the system has a basis).

    Returns
    -------
    NewmarkResult
        Saved history, counters, ``status`` and ``message``.

    Raises
    ------
    ValueError
        For invalid inputs, and when the run would need more than ``options.max_steps`` steps.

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
    n_steps = _step_count(duration, time_step, opt.max_steps)
    deadline = math.inf if opt.max_wall_time is None else time.perf_counter() + opt.max_wall_time
    h = duration / n_steps
    dofs = np.arange(n) if save_dofs is None else np.asarray(save_dofs, dtype=np.intp)
    stepper = Stepper(system, opt, h)
    state = _initial_state(stepper, load, spin, d0a, v0a)
    saver = Saver(n_steps, opt.save_every, dofs)
    saver.maybe_save(0, 0.0, state)
    if compiled_applies(system, spin, opt, load):
        if isinstance(spin, FreeSpin):
            assert isinstance(load, SeparableLoad)
            status, step = run_compiled_free(stepper, load, spin, state, saver, system.basis, deadline)
        else:
            status, step = run_compiled(stepper, load, spin, state, saver, system.basis, deadline)
    else:
        status, step = run_python(stepper, load, spin, state, saver, system.basis, deadline)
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
        message=_message(status, opt, step, n_steps, h),
    )
