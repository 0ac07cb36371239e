"""The second-order system integrated by :mod:`rotorlab.integrate.newmark`.

    M q'' + (C + speed(t) G) q' + (K + L^T dK(angle, L q) L) q = F(t, angle, speed, acceleration)

``M, C, G, K`` are constant ``(n, n)`` matrices; the optional *local stiffness* ``dK`` is a small ``(p, p)``
block (the cracked element's 12x12 change of stiffness) acting through the ``(p, n)`` map ``L`` (a DOF
selection for a full model, the modal rows for a reduced one). It may depend on the shaft angle (breathing
by angle: Mayes, Gasch) and on the local response ``L q`` (response-dependent breathing); the integrator
treats it implicitly within the step.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

#: ``dK(angle [rad], q_local [m, rad]) -> (p, p)`` stiffness change [N/m, N, N m/rad].
LocalStiffness = Callable[[float, FloatArray], FloatArray]
#: ``F(t [s], angle [rad], speed [rad/s], acceleration [rad/s^2]) -> (m, n)`` load [N, N m] for ``m`` times.
LoadFunction = Callable[[FloatArray, FloatArray, FloatArray, FloatArray], FloatArray]
#: ``Q(t [s], angle [rad], q [m], q'' [m/s^2]) -> float``: generalised torque [N m] of the loads on the spin.
SpinReaction = Callable[[float, float, FloatArray, FloatArray], float]


def _square(name: str, a: FloatArray, n: int) -> FloatArray:
    arr = np.array(a, dtype=np.float64)
    if arr.shape != (n, n):
        raise ValueError(f"{name} must have shape ({n}, {n}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, slots=True, kw_only=True)
class SecondOrderSystem:
    """Matrices of ``M q'' + (C + speed G) q' + (K + L^T dK L) q = F``.

    Parameters
    ----------
    mass : ndarray, shape (n, n)
        Mass matrix ``M`` [kg, kg m^2]; symmetric positive definite.
    stiffness : ndarray, shape (n, n)
        Constant stiffness ``K`` [N/m, N, N m/rad].
    damping : ndarray, shape (n, n), optional
        Damping ``C`` [N s/m, ...]; zero if omitted.
    gyroscopic : ndarray, shape (n, n), optional
        Gyroscopic matrix ``G`` per unit spin speed [kg m^2]; multiplied by the speed [rad/s]. Zero if omitted.
    local_map : ndarray, shape (p, n), optional
        Map ``L`` from the global coordinates to the local block's coordinates [-].
    local_stiffness : callable, optional
        ``dK(angle, L q) -> (p, p)`` stiffness change of the local block [N/m, N, N m/rad].
    response_dependent : bool
        True when ``dK`` depends on ``L q`` (the step then iterates to convergence).
    local_stiffness_batch : callable, optional
        Vectorised ``dK`` of an angle-only block: ``angles (m,) [rad] -> (m, p, p)``; lets the integrator
        precompute a chunk of steps and run its compiled loop. Must agree with ``local_stiffness``.
    """

    mass: FloatArray
    stiffness: FloatArray
    damping: FloatArray | None = None
    gyroscopic: FloatArray | None = None
    local_map: FloatArray | None = None
    local_stiffness: LocalStiffness | None = None
    response_dependent: bool = False
    local_stiffness_batch: Callable[[FloatArray], FloatArray] | None = None
    n: int = field(init=False)

    def __post_init__(self) -> None:
        m = np.asarray(self.mass)
        if m.ndim != 2 or m.shape[0] != m.shape[1] or m.shape[0] == 0:
            raise ValueError(f"mass must be a non-empty square matrix [kg], got shape {m.shape}")
        n = m.shape[0]
        object.__setattr__(self, "n", n)
        object.__setattr__(self, "mass", _square("mass", self.mass, n))
        object.__setattr__(self, "stiffness", _square("stiffness", self.stiffness, n))
        damping = np.zeros((n, n)) if self.damping is None else self.damping
        object.__setattr__(self, "damping", _square("damping", damping, n))
        if self.gyroscopic is not None:
            object.__setattr__(self, "gyroscopic", _square("gyroscopic", self.gyroscopic, n))
        if (self.local_map is None) != (self.local_stiffness is None):
            raise ValueError("local_map and local_stiffness must be given together")
        if self.local_map is not None:
            lm = np.array(self.local_map, dtype=np.float64)
            if lm.ndim != 2 or lm.shape[1] != n:
                raise ValueError(f"local_map must have shape (p, {n}), got {lm.shape}")
            lm.setflags(write=False)
            object.__setattr__(self, "local_map", lm)
        if self.response_dependent and self.local_stiffness is None:
            raise ValueError("response_dependent requires local_stiffness")
        if self.local_stiffness_batch is not None and (self.local_stiffness is None or self.response_dependent):
            raise ValueError("local_stiffness_batch needs an angle-only local_stiffness")

    @property
    def damping_matrix(self) -> FloatArray:
        """Damping ``C`` [N s/m] (zeros if none was given)."""
        assert self.damping is not None
        return self.damping


def selection_map(dofs: npt.ArrayLike, n: int) -> FloatArray:
    """``(p, n)`` matrix selecting the global DOFs ``dofs`` (the ``L`` of a full model) [-]."""
    idx = np.asarray(dofs, dtype=np.intp)
    if idx.ndim != 1 or np.any(idx < 0) or np.any(idx >= n) or np.unique(idx).size != idx.size:
        raise ValueError(f"dofs must be distinct indices in [0, {n}), got {idx}")
    lm = np.zeros((idx.size, n))
    lm[np.arange(idx.size), idx] = 1.0
    return lm


@dataclass(frozen=True, slots=True, kw_only=True)
class FreeSpin:
    """Spin angle as a degree of freedom (torque drive) for the integrator.

    Parameters
    ----------
    inertia : float
        Polar moment of inertia of the spinning parts [kg m^2], ``> 0``.
    torque : callable
        Net driving torque (motor minus drag) versus spin speed, ``T(speed [rad/s]) -> [N m]``.
    reaction : callable, optional
        Generalised torque of the rotor loads on the spin, ``Q(t, angle, q, q'') -> [N m]`` (the unbalance
        reaction and its weight). Zero if omitted.
    initial_angle : float
        Shaft angle at the start [rad].
    initial_speed : float
        Spin speed at the start [rad/s].
    """

    inertia: float
    torque: Callable[[float], float]
    reaction: SpinReaction | None = None
    initial_angle: float = 0.0
    initial_speed: float = 0.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.inertia) and self.inertia > 0.0):
            raise ValueError(f"inertia must be a finite number > 0 [kg m^2], got {self.inertia!r}")
        for name in ("initial_angle", "initial_speed"):
            if not np.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be finite, got {getattr(self, name)!r}")
