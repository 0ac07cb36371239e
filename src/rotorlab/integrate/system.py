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


#: Highest harmonic of the shaft angle in :class:`TrigonometricBlock` (the cosine-weighted Mayes change has degree 3).
MAX_HARMONIC = 3
#: Number of :func:`load_features`.
N_LOAD_FEATURES = 7


def trig_columns(angles: npt.ArrayLike) -> FloatArray:
    """``[1, cos k a (k = 1..3), sin k a (k = 1..3)]`` per angle ``a`` [rad], shape (m, 7).

    The multiple angles by the addition theorems (one cos, one sin per angle); the compiled Newmark loop
    evaluates the same recurrence.
    """
    a = np.atleast_1d(np.asarray(angles, dtype=np.float64))
    out = np.empty((a.size, 2 * MAX_HARMONIC + 1))
    out[:, 0] = 1.0
    c, s = np.cos(a), np.sin(a)
    out[:, 1], out[:, 1 + MAX_HARMONIC] = c, s
    for k in range(2, MAX_HARMONIC + 1):
        ck, sk = out[:, k - 1], out[:, k - 1 + MAX_HARMONIC]
        out[:, k], out[:, k + MAX_HARMONIC] = ck * c - sk * s, sk * c + ck * s
    return out


def load_features(angle: npt.ArrayLike, speed: npt.ArrayLike, acceleration: npt.ArrayLike) -> FloatArray:
    """``[1, cos, sin, w^2 cos, w^2 sin, acc cos, acc sin]`` of the shaft angle, shape (m, 7).

    ``w`` the speed [rad/s], ``acc`` the angular acceleration [rad/s^2]: the time dependence of gravity, the
    residual bow and the unbalance loads with their angular-acceleration term.
    """
    a = np.atleast_1d(np.asarray(angle, dtype=np.float64))
    w = np.broadcast_to(np.asarray(speed, dtype=np.float64), a.shape)
    acc = np.broadcast_to(np.asarray(acceleration, dtype=np.float64), a.shape)
    out = np.empty((a.size, N_LOAD_FEATURES))
    c, s, w2 = np.cos(a), np.sin(a), w * w
    out[:, 0], out[:, 1], out[:, 2] = 1.0, c, s
    out[:, 3], out[:, 4], out[:, 5], out[:, 6] = w2 * c, w2 * s, acc * c, acc * s
    return out


@dataclass(frozen=True, slots=True, kw_only=True)
class TrigonometricBlock:
    """An angle-only local block that is a trigonometric polynomial of the shaft angle, ``sum_k c_k(a) A_k``.

    ``c(a) = trig_columns(a)`` (harmonics 0..3); called with angles (m,) it returns the blocks (m, p, p)
    [N/m, N, N m/rad], as a ``local_stiffness_batch``. The compiled Newmark loop evaluates it per step from
    ``coefficients`` instead of reading precomputed blocks.

    Parameters
    ----------
    coefficients : ndarray, shape (7, p, p)
        ``A_k`` in the order of :func:`trig_columns`.
    """

    coefficients: FloatArray

    def __call__(self, angles: FloatArray) -> FloatArray:
        c = self.coefficients
        out: FloatArray = (trig_columns(angles) @ c.reshape(c.shape[0], -1)).reshape(-1, *c.shape[1:])
        return out


@dataclass(frozen=True, slots=True, kw_only=True)
class SeparableLoad:
    """A load ``F = load_features(angle, speed, acceleration) @ shapes`` (a :data:`LoadFunction`).

    The compiled Newmark loop evaluates it per step from ``shapes`` instead of reading precomputed loads.

    Parameters
    ----------
    shapes : ndarray, shape (7, n)
        Load vector of each feature [N, N m] (per rad/s^2 for the speed and acceleration features).
    """

    shapes: FloatArray

    def __call__(self, t: FloatArray, angle: FloatArray, speed: FloatArray, acceleration: FloatArray) -> FloatArray:
        return np.asarray(load_features(angle, speed, acceleration) @ self.shapes, dtype=np.float64)


#: Lateral coordinate pairs of a shaft element (12) or of one node (6), rotated by the shaft angle.
_ELEMENT_PAIRS = {12: ((0, 1), (3, 4), (6, 7), (9, 10)), 6: ((0, 1), (3, 4))}


@dataclass(frozen=True, slots=True, kw_only=True)
class DirectionTable:
    """A response-dependent element block tabulated over the direction of its bending moment.

    ``dK(phi, q_l) = [Q(phi)^T D(psi) Q(phi)][keep, keep]`` with ``(M_X, M_Y) = W q_l``,
    ``P4 = cos(phi) M_X + sin(phi) M_Y``, ``P5 = sin(phi) M_X - cos(phi) M_Y``, ``psi = atan2(P4, P5)``, ``D``
    linear between the rows of ``table`` on ``psi_k = -pi + 2 pi k / N``; ``dK = 0`` for zero moments. ``Q`` is
    the rotation of the lateral pairs (0, 1), (3, 4) (and (6, 7), (9, 10) for a 12x12 element block; a 6x6 is
    one node's block, e.g. the node-2 block relative to node 1); this is the breathing crack of
    :class:`rotorlab.cracks.models.ResponseDependentCrack`, which the compiled Newmark loop evaluates inside
    its step iteration.

    Parameters
    ----------
    table : ndarray, shape (N + 1, m, m), m = 12 or 6
        ``D(psi_k)`` [N/m, N, N m/rad]; the last row equals the first (periodic).
    moment_map : ndarray, shape (2, p)
        ``W`` [N m per m, rad], acting on the block's coordinates.
    keep : ndarray of int, shape (p,)
        Coordinates (0..m-1) of the block's rows.
    """

    table: FloatArray
    moment_map: FloatArray
    keep: npt.NDArray[np.intp]
    pairs: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        tab = np.ascontiguousarray(self.table, dtype=np.float64)
        keep = np.ascontiguousarray(self.keep, dtype=np.intp)
        if tab.ndim != 3 or tab.shape[1] != tab.shape[2] or tab.shape[1] not in _ELEMENT_PAIRS or tab.shape[0] < 3:
            raise ValueError(f"table must have shape (N + 1, m, m), m = 12 or 6, N >= 2, got {tab.shape}")
        m = tab.shape[1]
        if keep.ndim != 1 or np.any(keep < 0) or np.any(keep >= m) or np.unique(keep).size != keep.size:
            raise ValueError(f"keep must be distinct coordinates in [0, {m - 1}], got {keep}")
        wmap = np.ascontiguousarray(self.moment_map, dtype=np.float64)
        if wmap.shape != (2, keep.size):
            raise ValueError(f"moment_map must have shape (2, {keep.size}), got {wmap.shape}")
        pairs = np.array([[a, 0.0] for a in range(m)])
        for i, j in _ELEMENT_PAIRS[m]:
            pairs[i], pairs[j] = (j, -1.0), (i, 1.0)
        for name, arr in (("table", tab), ("keep", keep), ("moment_map", wmap), ("pairs", pairs)):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)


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
    local_stiffness_table : DirectionTable, optional
        The same response-dependent ``dK`` as data, for the compiled loop. Must agree with ``local_stiffness``.
    basis : ndarray, shape (k, n), optional
        Physical coordinates ``u = T q`` [-] of the integrated ones (the basis of a reduced model): the
        divergence limit ``max_displacement`` applies to ``u``. The integrated coordinates if omitted.
    """

    mass: FloatArray
    stiffness: FloatArray
    damping: FloatArray | None = None
    gyroscopic: FloatArray | None = None
    local_map: FloatArray | None = None
    local_stiffness: LocalStiffness | None = None
    response_dependent: bool = False
    local_stiffness_batch: Callable[[FloatArray], FloatArray] | None = None
    local_stiffness_table: DirectionTable | None = None
    basis: FloatArray | None = None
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
        tab = self.local_stiffness_table
        if tab is not None and not (self.response_dependent and self.local_map is not None):
            raise ValueError("local_stiffness_table needs a response-dependent local_stiffness")
        if tab is not None and self.local_map is not None and tab.keep.size != self.local_map.shape[0]:
            raise ValueError(f"local_stiffness_table.keep must have {self.local_map.shape[0]} entries")
        if self.basis is not None:
            t = np.array(self.basis, dtype=np.float64)
            if t.ndim != 2 or t.shape[1] != n or t.shape[0] == 0 or not np.all(np.isfinite(t)):
                raise ValueError(f"basis must be a finite (k, {n}) matrix [-], got shape {t.shape}")
            t.setflags(write=False)
            object.__setattr__(self, "basis", t)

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
class LinearTorque:
    """A driving torque linear in the spin speed, ``T(w) = at_rest + slope w`` [N m] (a ``FreeSpin.torque``).

    A constant or linear DC motor less a viscous drag is of this form (``analyses.transient``); the compiled
    Newmark loop evaluates it from its two numbers.

    Parameters
    ----------
    at_rest : float
        Torque at zero speed [N m].
    slope : float
        ``dT/dw`` [N m s/rad].
    """

    at_rest: float
    slope: float

    def __post_init__(self) -> None:
        for name in ("at_rest", "slope"):
            if not np.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be finite, got {getattr(self, name)!r}")

    def __call__(self, speed: float) -> float:
        return self.at_rest + self.slope * speed


@dataclass(frozen=True, slots=True, kw_only=True)
class AngleReaction:
    """A generalised torque on the spin linear in the acceleration, in the first harmonic of the angle.

    ``Q(t, phi, q, q'') = cos(phi) (s_c . q'' + k_c) + sin(phi) (s_s . q'' + k_s)`` [N m] (a
    ``FreeSpin.reaction``): the unbalance reaction with its weight (``analyses._transient_loads``). The
    compiled Newmark loop evaluates it from ``shapes`` and ``constants``.

    Parameters
    ----------
    shapes : ndarray, shape (2, n)
        ``s_c, s_s`` [kg m, kg m^2 for rotations].
    constants : ndarray, shape (2,)
        ``k_c, k_s`` [N m].
    """

    shapes: FloatArray
    constants: FloatArray

    def __post_init__(self) -> None:
        shapes = np.array(self.shapes, dtype=np.float64)
        constants = np.array(self.constants, dtype=np.float64)
        if shapes.ndim != 2 or shapes.shape[0] != 2 or constants.shape != (2,):
            raise ValueError(f"shapes must be (2, n) and constants (2,), got {shapes.shape} and {constants.shape}")
        if not (np.all(np.isfinite(shapes)) and np.all(np.isfinite(constants))):
            raise ValueError("shapes and constants must be finite")
        for name, arr in (("shapes", shapes), ("constants", constants)):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    def __call__(self, t: float, angle: float, q: FloatArray, qdd: FloatArray) -> float:
        c, s = np.cos(angle), np.sin(angle)
        return float(c * (self.shapes[0] @ qdd + self.constants[0]) + s * (self.shapes[1] @ qdd + self.constants[1]))


@dataclass(frozen=True, slots=True, kw_only=True)
class FreeSpin:
    """Spin angle as a degree of freedom (torque drive) for the integrator.

    Parameters
    ----------
    inertia : float
        Polar moment of inertia of the spinning parts [kg m^2], ``> 0``.
    torque : callable
        Net driving torque (motor minus drag) versus spin speed, ``T(speed [rad/s]) -> [N m]``. A
        :class:`LinearTorque` (with a :class:`AngleReaction` or no reaction, a :class:`SeparableLoad` and an
        angle block that is none, a :class:`TrigonometricBlock` or a :class:`DirectionTable`) lets the compiled
        loop run the torque drive.
    reaction : callable, optional
        Generalised torque of the rotor loads on the spin, ``Q(t, angle, q, q'') -> [N m]`` (the unbalance
        reaction and its weight). Zero if omitted.
    initial_angle : float
        Shaft angle at the start [rad].
    initial_speed : float
        Spin speed at the start [rad/s].
    coupling_torques : bool
        Include the torques of the system's own terms on the spin: the stiffness variation of the local
        block, ``-1/2 q^T L^T (d dK / d angle) L q``, and the gyroscopic reaction ``-1/2 q''^T G q``
        (Lagrange's equation for the spin angle, :mod:`rotorlab.integrate._stepper`).
    """

    inertia: float
    torque: Callable[[float], float]
    reaction: SpinReaction | None = None
    initial_angle: float = 0.0
    initial_speed: float = 0.0
    coupling_torques: bool = True

    def __post_init__(self) -> None:
        if not (np.isfinite(self.inertia) and self.inertia > 0.0):
            raise ValueError(f"inertia must be a finite number > 0 [kg m^2], got {self.inertia!r}")
        for name in ("initial_angle", "initial_speed"):
            if not np.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be finite, got {getattr(self, name)!r}")
