"""Options, result and status codes of :func:`rotorlab.integrate.newmark.integrate_newmark`.

Kept apart from the stepping loops (:mod:`rotorlab.integrate._stepper`, :mod:`rotorlab.integrate._compiled`) so
that both can use them; :mod:`rotorlab.integrate.newmark` re-exports every public name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]

#: Status codes of :class:`NewmarkResult` (SciPy ``solve_ivp`` spirit).
STATUS_SUCCESS = 0
STATUS_DIVERGED = 1
STATUS_NOT_CONVERGED = 2
STATUS_NON_FINITE = 3
STATUS_TIME_BUDGET = 4

MESSAGES = {
    STATUS_SUCCESS: "The integration reached the end of the interval.",
    STATUS_DIVERGED: "The response exceeded max_displacement: it grows without bound (unstable or captured).",
    STATUS_NOT_CONVERGED: "The step iteration did not converge within max_iterations.",
    STATUS_NON_FINITE: "The response became non-finite.",
    STATUS_TIME_BUDGET: "The wall-time budget max_wall_time was exceeded: the run stopped early.",
}

#: Default bound on the number of steps of one run: 2e6 steps (e.g. 20 s at 1e-5 s) keep a saved history of
#: 65 coordinates with rates under ~3 GB; a larger run is refused before it starts.
DEFAULT_MAX_STEPS = 2_000_000


class PrescribedSpin(Protocol):
    """A drive whose angle, speed and acceleration are known functions of time."""

    def kinematics(self, t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Angle [rad], speed [rad/s] and angular acceleration [rad/s^2] at times ``t`` [s]."""
        ...


@dataclass(frozen=True, slots=True, kw_only=True)
class NewmarkOptions:
    """Options of :func:`~rotorlab.integrate.newmark.integrate_newmark`.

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
        The run stops with ``STATUS_DIVERGED`` when a checked coordinate exceeds this [m, rad] (the
        integrated coordinates, or their physical images ``system.basis @ q``).
    save_every : int
        Keep every ``save_every``-th step in the result (the last step is always kept).
    compiled : bool
        Use the numba loop (:mod:`rotorlab.integrate._newmark_kernel`) when it applies: prescribed spin, and an
        angle-only block given as ``local_stiffness_batch`` or a response-dependent one given as
        ``local_stiffness_table``; or a torque drive whose torque, reaction, load and block are data
        (``rotorlab.integrate._compiled.compiled_applies``). Same equations.
    max_wall_time : float, optional
        Wall-clock budget of the stepping [s], ``> 0``; when it is exceeded the run stops with
        ``STATUS_TIME_BUDGET`` and the history so far (checked every step in the Python loop, every chunk of
        2048 steps in the compiled one). None: no budget.
    max_steps : int
        Largest number of steps a run may take; a longer run (``duration / time_step``) is refused with a
        ``ValueError`` naming this bound before any work is done.
    """

    alpha: float = 0.0
    rtol: float = 1e-10
    atol: float = 1e-15
    max_iterations: int = 50
    max_displacement: float = math.inf
    save_every: int = 1
    compiled: bool = True
    max_wall_time: float | None = None
    max_steps: int = DEFAULT_MAX_STEPS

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
        check_budget(self.max_wall_time, self.max_steps)

    @property
    def beta(self) -> float:
        """Newmark beta [-] = (1 - alpha)^2 / 4."""
        return (1.0 - self.alpha) ** 2 / 4.0

    @property
    def gamma(self) -> float:
        """Newmark gamma [-] = 1/2 - alpha."""
        return 0.5 - self.alpha


def check_budget(max_wall_time: float | None, max_steps: int) -> None:
    """Validate a wall-time budget [s] and a step bound (shared with ``TransientOptions``)."""
    if max_wall_time is not None and not (math.isfinite(max_wall_time) and max_wall_time > 0.0):
        raise ValueError(f"max_wall_time must be None or a finite number > 0 [s], got {max_wall_time!r}")
    if not (isinstance(max_steps, int) and max_steps >= 1):
        raise ValueError(f"max_steps must be an integer >= 1, got {max_steps!r}")


@dataclass(frozen=True, slots=True, kw_only=True)
class NewmarkResult:
    """Result of :func:`~rotorlab.integrate.newmark.integrate_newmark` (saved steps only).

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
        ``STATUS_SUCCESS`` (0), ``STATUS_DIVERGED`` (1), ``STATUS_NOT_CONVERGED`` (2), ``STATUS_NON_FINITE`` (3),
        ``STATUS_TIME_BUDGET`` (4).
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
