"""Transient response of an FE rotor: run-up and run-down through critical speeds, torque drive, crack.

``run_transient(rotor, drive, duration, *, outputs=..., options=..., crack=...)`` integrates

    M q'' + (C + phi' G) q' + K(phi, q) q = F(t, phi, phi', phi'')

by Newmark-beta / HHT-alpha (:mod:`rotorlab.integrate.newmark`) on the lateral and axial DOFs of the
:class:`~rotorlab.models.fe_rotor.FERotor` (the torsional DOFs are left out: the spin is the drive's rigid
rotation ``phi``, prescribed or, with a :class:`~rotorlab.analyses.drives.TorqueDrive`, a degree of freedom
with the rotor's polar inertia). Loads: the rotor's unbalances (with the angular-acceleration term), gravity
along +X (shaft and disc weight), a residual bow in the shape of the first bending mode. The run starts from the
static equilibrium under gravity (and bow, at the initial angle), so there is no step load at ``t = 0``.

A breathing crack enters as a local change of the stiffness of one element (``crack``, see
:class:`ElementCrack`): the integrator treats it implicitly within the step. Only its stiffness changes
(an area-moment element's modified inertia is not applied). With a torque drive the spin equation is
Lagrange's for the spin angle (paper 001 eq. 1; :mod:`rotorlab.integrate._stepper`):
``(J + J_extra) phi'' = T_motor - drag phi' + Q_unbalance - q^T dK/dphi q / 2 - q''^T G q / 2``, i.e. the
motor, drag, the unbalance reaction (with its weight), the torque of the breathing crack's stiffness
variation and the gyroscopic reaction. The matching lateral term ``phi'' (G/2) q`` is not included (relative
size ``phi'' / (2 phi' omega)``, ~1e-3 on the paper 001 run-up), as for the prescribed drives.

Paper: Mehralian, Firouz-Abadi & Yousefi, "Effect of support parameters on the vibrations of a cracked rotor
passing through critical speed" (paper 001), eq. (1) and section 4 (Newmark integration of the start-up).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import scipy.linalg as sla

from rotorlab.analyses._transient_loads import make_load, unbalance_reaction
from rotorlab.analyses.drives import Drive, TorqueDrive
from rotorlab.analyses.static import STANDARD_GRAVITY
from rotorlab.cracks.models import CrackModel, ResponseDependentCrack
from rotorlab.integrate._options import DEFAULT_MAX_STEPS, check_budget
from rotorlab.integrate.newmark import NewmarkOptions, NewmarkResult, integrate_newmark, suggest_time_step
from rotorlab.integrate.system import (
    MAX_HARMONIC,
    AngleReaction,
    DirectionTable,
    FreeSpin,
    LinearTorque,
    LoadFunction,
    SecondOrderSystem,
    SeparableLoad,
    TrigonometricBlock,
    load_features,
    trig_columns,
)
from rotorlab.models.fe_rotor import FERotor, _element_matrices, assemble, crack_model

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]


@dataclass(frozen=True, slots=True, kw_only=True)
class ElementCrack:
    """A breathing crack in one shaft element of the FE rotor.

    Parameters
    ----------
    element : int
        Index of the cracked element; the rotor's element there must be the model's intact element.
    model : CrackModel
        Breathing model (:mod:`rotorlab.cracks.models`): its ``stiffness_change(angle, q_element)`` is the
        local stiffness block the integrator treats implicitly.
    """

    element: int
    model: CrackModel

    def __post_init__(self) -> None:
        if self.element < 0:
            raise ValueError(f"element must be >= 0, got {self.element!r}")
        if not isinstance(self.model, CrackModel):
            raise ValueError(f"model must implement CrackModel, got {type(self.model).__name__}")


@dataclass(frozen=True, slots=True, kw_only=True)
class TransientOutputs:
    """What to keep from a transient run.

    Parameters
    ----------
    nodes : tuple of int, optional
        Nodes whose displacements and rotations are returned (all nodes if omitted).
    save_every : int
        Keep every ``save_every``-th time step.
    """

    nodes: tuple[int, ...] | None = None
    save_every: int = 1

    def __post_init__(self) -> None:
        if self.save_every < 1:
            raise ValueError(f"save_every must be >= 1, got {self.save_every!r}")


@dataclass(frozen=True, slots=True, kw_only=True)
class TransientOptions:
    """Options of :func:`run_transient`.

    Parameters
    ----------
    time_step : float, optional
        Time step [s]; chosen from the highest retained mode and 3X of the top speed if omitted.
    gravity : float
        Acceleration of gravity along +X [m/s^2]; 0 switches the weight off.
    bow_amplitude : float
        Largest lateral offset of the residual bow (first bending mode shape) [m], >= 0.
    bow_phase : float
        Angle of the bow's high point from the shaft reference [rad].
    start_from_static : bool
        Start from the static equilibrium under gravity and bow (else from rest at q = 0).
    n_modes : int, optional
        Modal reduction: keep this many undamped modes plus a static correction for each load shape.
    max_displacement : float
        Stop with a "diverged" status beyond this displacement [m, rad] of any retained physical coordinate
        (with modal reduction: of ``T q``, ``T`` the basis; checked exactly, through a cheap bound first).
    newmark : NewmarkOptions
        Scheme (HHT alpha) and iteration tolerances (its own ``max_displacement``, ``save_every``,
        ``max_wall_time`` and ``max_steps`` are replaced by the fields here and in the outputs).
    max_wall_time : float, optional
        Wall-clock budget of the time stepping [s]; when exceeded the run stops cleanly with ``status = 4``,
        ``success = False``, a message saying so and the history so far. None: no budget.
    max_steps : int
        Largest number of time steps (``duration / time_step``); a longer run raises ``ValueError`` naming
        this bound before any work is done.
    """

    time_step: float | None = None
    gravity: float = STANDARD_GRAVITY
    bow_amplitude: float = 0.0
    bow_phase: float = 0.0
    start_from_static: bool = True
    n_modes: int | None = None
    max_displacement: float = 1.0
    newmark: NewmarkOptions = field(default_factory=NewmarkOptions)
    max_wall_time: float | None = None
    max_steps: int = DEFAULT_MAX_STEPS

    def __post_init__(self) -> None:
        if self.time_step is not None and not (math.isfinite(self.time_step) and self.time_step > 0.0):
            raise ValueError(f"time_step must be a finite number > 0 [s], got {self.time_step!r}")
        if not math.isfinite(self.gravity):
            raise ValueError(f"gravity must be finite [m/s^2], got {self.gravity!r}")
        if not (math.isfinite(self.bow_amplitude) and self.bow_amplitude >= 0.0):
            raise ValueError(f"bow_amplitude must be a finite number >= 0 [m], got {self.bow_amplitude!r}")
        if self.n_modes is not None and self.n_modes < 1:
            raise ValueError(f"n_modes must be >= 1, got {self.n_modes!r}")
        if not self.max_displacement > 0.0:
            raise ValueError(f"max_displacement must be > 0 [m], got {self.max_displacement!r}")
        check_budget(self.max_wall_time, self.max_steps)


@dataclass(frozen=True, slots=True, kw_only=True)
class TransientResult:
    """Transient response at the requested nodes (stationary frame).

    Attributes
    ----------
    t : ndarray, shape (m,)
        Times [s].
    angle, speed : ndarray, shape (m,)
        Shaft angle [rad] and spin speed [rad/s].
    nodes : ndarray of int, shape (k,)
        Node indices of the columns below; ``node_positions`` their axial coordinates [m].
    x, y, z : ndarray, shape (m, k)
        Displacements along X (vertical), Y and the axis Z [m].
    rx, ry : ndarray, shape (m, k)
        Rotations about X and Y [rad].
    time_step : float
        Step used [s].
    n_steps, n_iterations, n_factorizations : int
        Integrator counters.
    max_step_iterations : int
        Largest fixed-point iteration count of one step (1 when the step is not iterated).
    status : int
        0 success, 1 diverged (unbounded growth), 2 iteration not converged, 3 non-finite, 4 wall-time budget
        exceeded.
    message : str
        Reason of termination.
    """

    t: FloatArray
    angle: FloatArray
    speed: FloatArray
    nodes: IntArray
    node_positions: FloatArray
    x: FloatArray
    y: FloatArray
    z: FloatArray
    rx: FloatArray
    ry: FloatArray
    time_step: float
    n_steps: int
    n_iterations: int
    n_factorizations: int
    status: int
    message: str
    max_step_iterations: int = 1

    @property
    def success(self) -> bool:
        """True when the run reached the requested duration."""
        return self.status == 0


#: Local node DOFs kept by the transient model: ux, uy, uz, rx, ry (torsion rz is the drive's rigid spin).
_KEPT_LOCAL = (0, 1, 2, 3, 4)


def _kept_dofs(rotor: FERotor) -> IntArray:
    nodes = np.arange(rotor.n_nodes)
    shaft = (6 * nodes[:, None] + np.array(_KEPT_LOCAL)).ravel()
    pedestals = np.arange(6 * rotor.n_nodes, rotor.n_dof)
    return np.concatenate([shaft, pedestals]).astype(np.intp)


@dataclass(frozen=True, slots=True)
class _Model:
    """The retained-DOF system, its basis (None: full) and the global index of each retained DOF."""

    system: SecondOrderSystem
    dofs: IntArray
    basis: FloatArray | None
    polar_inertia: float


#: The rotor's element and the crack model's intact element must agree to this relative tolerance.
_INTACT_RTOL = 1e-6


def _crack_block(
    rotor: FERotor, crack: ElementCrack, dofs: IntArray
) -> tuple[FloatArray, object, object, DirectionTable | None]:
    """Selection map of the cracked element's retained DOFs, the restricted dK callable, its batch form (angle
    only) or its direction table (tabulated response-dependent crack)."""
    if crack.element >= len(rotor.shaft):
        raise ValueError(f"crack.element must be in [0, {len(rotor.shaft) - 1}], got {crack.element}")
    k_rotor = _element_matrices(rotor)[crack.element].stiffness
    k_model = np.asarray(crack.model.intact_stiffness)
    if not np.allclose(k_rotor, k_model, rtol=_INTACT_RTOL, atol=_INTACT_RTOL * float(np.abs(k_model).max())):
        raise ValueError(
            f"crack.model's intact element differs from the rotor's element {crack.element} "
            "(length, diameter, material, Timoshenko flag must match)"
        )
    model = crack.model
    pos = {int(d): i for i, d in enumerate(dofs)}
    glob = 6 * crack.element + np.arange(12)
    keep12 = np.array([j for j in range(12) if int(glob[j]) in pos], dtype=np.intp)
    lmap = np.zeros((keep12.size, dofs.size))
    lmap[np.arange(keep12.size), [pos[int(glob[j])] for j in keep12]] = 1.0
    if _rigid_body_free(model):
        return _node2_block(model, keep12, lmap)
    sel = np.ix_(keep12, keep12)

    def local(angle: float, q_local: FloatArray) -> FloatArray:
        q12 = np.zeros(12)
        q12[keep12] = q_local
        return np.asarray(model.stiffness_change(angle, q12)[sel], dtype=np.float64)

    if model.response_dependent:
        return lmap, local, None, None
    k_intact = np.asarray(model.intact_stiffness)[sel]

    def batch(angles: FloatArray) -> FloatArray:
        return np.asarray(model.stiffness(angles)[:, keep12][:, :, keep12] - k_intact, dtype=np.float64)

    return lmap, local, batch, None


#: ``dK = G^T dK[6:, 6:] G`` must hold to this relative tolerance for the 6x6 form of the block (rounding).
_RIGID_RTOL = 1e-9


def _rigid_body_free(model: CrackModel) -> bool:
    """True when the model's change of stiffness does no work on rigid-body motions, ``dK = G^T dK22 G``.

    Every element stiffness (intact or cracked) annihilates the element's rigid-body motions, so this holds
    for all the library's models; it is checked once, on a sample state, before it is relied on.
    """
    g = model.shaft.rigid_transfer
    q = np.linspace(1e-4, 1.2e-3, 12) * np.array([1, -1, 1, 1, -1, 1, -1, 1, 1, -1, 1, 1])
    dk = np.asarray(model.stiffness_change(0.7, q))
    scale = float(np.abs(dk).max())
    return scale == 0.0 or bool(np.abs(g.T @ dk[6:, 6:] @ g - dk).max() <= _RIGID_RTOL * scale)


def _node2_block(
    model: CrackModel, keep12: IntArray, lmap12: FloatArray
) -> tuple[FloatArray, object, object, DirectionTable | None]:
    """The crack block as a 6x6 on the node-2 displacement relative to node 1's rigid motion, ``L = G L12``.

    Half the rank of the 12x12 form, so a quarter of the integrator's work per step on the block (Woodbury
    capacitance ``p^3``). ``L12`` has zero rows for the element coordinates the model does not keep (fixed).
    """
    full = np.zeros((12, lmap12.shape[1]))
    full[keep12] = lmap12
    lmap = model.shaft.rigid_transfer @ full
    k22 = np.asarray(model.intact_stiffness)[6:, 6:]

    def local(angle: float, q6: FloatArray) -> FloatArray:
        q12 = np.zeros(12)
        q12[6:] = q6  # node 1 at rest: G q12 = q6
        return np.asarray(model.stiffness_change(angle, q12)[6:, 6:], dtype=np.float64)

    if isinstance(model, ResponseDependentCrack) and model.tabulated and model.shaft.depth_ratio > 0.0:
        table = DirectionTable(table=model.direction_table[:, 6:, 6:], moment_map=model.moment_map[:, 6:],
                               keep=np.arange(6))  # fmt: skip
        return lmap, local, None, table
    if model.response_dependent:
        return lmap, local, None, None

    # The node-2 coordinates the retained DOFs never move (the torsion rz: a zero row of L) do no work: they
    # are dropped from the angle-only block (p = 5, Woodbury capacitance 5^3 instead of 6^3 per step).
    live = np.flatnonzero(np.abs(lmap).max(axis=1) > 0.0)
    sel = np.ix_(live, live)

    def batch(angles: FloatArray) -> FloatArray:
        dk = np.asarray(model.stiffness(angles)[:, 6:, 6:] - k22, dtype=np.float64)
        return np.ascontiguousarray(dk[:, live][:, :, live])

    def local_live(angle: float, q_live: FloatArray) -> FloatArray:
        q6 = np.zeros(6)
        q6[live] = q_live
        return local(angle, q6)[sel]

    return lmap[live], local_live, _trigonometric_batch(batch) or batch, None


#: The fitted trigonometric polynomial must reproduce the block to this relative error (rounding) to be used.
_TRIG_RTOL = 1e-12


def _trigonometric_batch(batch: Callable[[FloatArray], FloatArray]) -> TrigonometricBlock | None:
    """The block as ``sum_k w_k(angle) A_k`` over harmonics ``0..3`` when it is exactly such a polynomial.

    The Mayes and open models are (``Q^T D Q`` has degree 2, the Mayes weight adds 1): the run-up then costs a
    ``(m, 7) @ (7, p^2)`` product per chunk instead of ``m`` evaluations of the model. The coefficients are
    the discrete Fourier coefficients on 2 * 3 + 2 equally spaced angles (exact for degree 3), checked at
    other angles; None if the check fails (e.g. the tabulated weight-dominated model).
    """
    n = 2 * MAX_HARMONIC + 2
    grid = 2.0 * np.pi * np.arange(n) / n
    samples = batch(grid)
    p = samples.shape[-1]
    coef = np.linalg.lstsq(trig_columns(grid), samples.reshape(n, p * p), rcond=None)[0]
    probe = np.array([0.3141, 1.234, 2.718, 4.0, 5.55])
    exact = batch(probe).reshape(probe.size, p * p)
    scale = float(np.abs(samples).max())
    if scale == 0.0 or np.abs(trig_columns(probe) @ coef - exact).max() > _TRIG_RTOL * scale:
        return None

    return TrigonometricBlock(coefficients=np.ascontiguousarray(coef.reshape(-1, p, p), dtype=np.float64))


#: Probe points (t [s], angle [rad], speed [rad/s], acceleration [rad/s^2]) of the separable-load fit and check.
_LOAD_PROBES = np.array([[0.0, 0.0, 0.0, 0.0], [0.1, 0.5 * math.pi, 0.0, 0.0], [0.2, math.pi, 3.0, 0.0],
                         [0.3, 0.7, 2.0, 5.0], [0.4, 2.1, -4.0, 1.0], [0.5, 4.0, 1.5, -3.0], [0.6, 5.5, 7.0, 2.0],
                         [0.7, 1.3, 0.5, 6.0], [0.8, 3.3, 9.0, -1.0], [0.9, -2.0, 4.0, 4.0],
                         [1.7, 0.31, 11.0, -7.0], [2.3, 2.9, -6.0, 3.5], [3.1, 4.7, 2.5, 9.0]])  # fmt: skip
#: The separable form must reproduce the load to this relative error (rounding) to be used.
_LOAD_RTOL = 1e-12


def _separable_load(load: LoadFunction, basis: FloatArray | None) -> SeparableLoad | None:
    """The load as ``features(angle, speed, acc) @ shapes`` (projected on ``basis``) when it is of that form.

    Gravity, the residual bow and the unbalances with their angular-acceleration term are (see
    ``_transient_loads``); the shapes are fitted on 10 probe points and checked on 3 others, so a load of
    another form (an explicit time dependence, say) is detected and kept as it is (None).
    """
    p = _LOAD_PROBES
    full = load(p[:, 0], p[:, 1], p[:, 2], p[:, 3])
    feats = load_features(p[:, 1], p[:, 2], p[:, 3])
    shapes = np.linalg.lstsq(feats[:10], full[:10], rcond=None)[0]
    scale = float(np.abs(full).max())
    if scale > 0.0 and np.abs(feats @ shapes - full).max() > _LOAD_RTOL * scale:
        return None
    reduced = shapes if basis is None else shapes @ basis
    return SeparableLoad(shapes=np.ascontiguousarray(reduced, dtype=np.float64))


def _full_model(rotor: FERotor, crack: ElementCrack | None) -> _Model:
    fe = assemble(rotor)
    dofs = _kept_dofs(rotor)
    ix = np.ix_(dofs, dofs)
    spin = np.zeros(rotor.n_dof)
    spin[5 : 6 * rotor.n_nodes : 6] = 1.0
    inertia = float(spin @ fe.mass @ spin)
    lmap, local, batch, table = (None, None, None, None) if crack is None else _crack_block(rotor, crack, dofs)
    system = SecondOrderSystem(
        mass=fe.mass[ix],
        stiffness=fe.stiffness[ix],
        damping=fe.damping[ix],
        gyroscopic=fe.gyroscopic[ix],
        local_map=lmap,
        local_stiffness=local,  # type: ignore[arg-type]
        response_dependent=False if crack is None else bool(crack.model.response_dependent),
        local_stiffness_batch=batch,  # type: ignore[arg-type]
        local_stiffness_table=table,
    )
    return _Model(system=system, dofs=dofs, basis=None, polar_inertia=inertia)


def _reduction_basis(system: SecondOrderSystem, n_modes: int, shapes: FloatArray) -> FloatArray:
    """Mass-normalised modes plus M-orthonormal static-correction vectors of the load ``shapes`` (columns).

    The corrections are M-orthogonalised against the modes as a block (twice, for round-off) and then one by
    one against each other (Gram-Schmidt, twice); a correction already in the span (relative M-norm left
    <= 1e-8) is dropped.
    """
    mass = system.mass
    lam, phi = sla.eigh(system.stiffness, mass)
    phi = phi[:, :n_modes]
    shift = 1e-6 * max(float(np.abs(lam[:n_modes]).max()), 1.0)
    attach = np.linalg.solve(system.stiffness + shift * mass, shapes)
    ref = np.sqrt(np.maximum(np.einsum("ij,ij->j", attach, mass @ attach), 0.0))
    v_all = attach.copy()
    for _ in range(2):
        v_all -= phi @ (phi.T @ (mass @ v_all))
    kept: list[FloatArray] = []
    for j in range(v_all.shape[1]):
        v = v_all[:, j]
        for _ in range(2):  # twice: re-orthogonalisation for round-off
            for b in kept:
                v = v - (b @ (mass @ v)) * b
            if kept:
                v = v - phi @ (phi.T @ (mass @ v))
        norm = math.sqrt(max(float(v @ mass @ v), 0.0))
        if norm > 1e-8 * ref[j]:
            kept.append(np.asarray(v / norm, dtype=np.float64))
    return np.concatenate([phi, np.stack(kept, axis=1)], axis=1) if kept else phi


#: The projected mass ``T^T M T`` of the M-orthonormal basis is taken as exactly ``I`` within this (rounding, measured
#: 2e-15 on the paper 001 rotor); the compiled loop then scales by ``c0`` instead of a mass product per step.
_UNIT_MASS_ATOL = 1e-12


def _reduce(model: _Model, n_modes: int, load_shapes: FloatArray) -> _Model:
    """Project on ``n_modes`` modes plus static corrections (also for the crack block's DOFs)."""
    s = model.system
    shapes = load_shapes if s.local_map is None else np.concatenate([load_shapes, s.local_map.T], axis=1)
    t = _reduction_basis(s, min(n_modes, s.n), shapes)

    def project(a: FloatArray | None) -> FloatArray | None:
        return None if a is None else t.T @ a @ t

    mass = t.T @ s.mass @ t
    if np.abs(mass - np.eye(t.shape[1])).max() <= _UNIT_MASS_ATOL:
        mass = np.eye(t.shape[1])  # M-orthonormal by construction: the rounding residue (~1e-15) dropped
    reduced = SecondOrderSystem(
        mass=mass,
        stiffness=t.T @ s.stiffness @ t,
        damping=project(s.damping),
        gyroscopic=project(s.gyroscopic),
        local_map=None if s.local_map is None else s.local_map @ t,
        local_stiffness=s.local_stiffness,
        response_dependent=s.response_dependent,
        local_stiffness_batch=s.local_stiffness_batch,
        local_stiffness_table=s.local_stiffness_table,
        basis=t,
    )
    return _Model(system=reduced, dofs=model.dofs, basis=t, polar_inertia=model.polar_inertia)


def _static_start(system: SecondOrderSystem, f0: FloatArray, angle: float, iterations: int = 50) -> FloatArray:
    """Equilibrium ``K(angle, q) q = f0`` [m, rad] (least squares: rigid axial motion, if free, stays 0)."""
    q = np.zeros(system.n)
    for _ in range(iterations):
        k = system.stiffness.copy()
        if system.local_stiffness is not None and system.local_map is not None:
            lm = system.local_map
            k += lm.T @ system.local_stiffness(angle, lm @ q) @ lm
        q_new = np.asarray(sla.lstsq(k, f0)[0], dtype=np.float64)
        done = not system.response_dependent or np.max(np.abs(q_new - q)) <= 1e-12 * np.max(np.abs(q_new))
        q = q_new
        if done:
            break
    return q


def _spin(drive: Drive, rotor: FERotor, model: _Model, gravity: float) -> object:
    """The drive as the integrator takes it: a prescribed drive itself, a torque drive as a :class:`FreeSpin`
    whose torque line and unbalance reaction are data (the compiled loop evaluates them)."""
    if not isinstance(drive, TorqueDrive):
        return drive
    react = unbalance_reaction(rotor, model.dofs, gravity)
    if model.basis is not None:  # q_full = T q, so s . q_full'' = (s T) . q''
        react = AngleReaction(shapes=react.shapes @ model.basis, constants=react.constants)
    return FreeSpin(
        inertia=model.polar_inertia + drive.extra_inertia,
        torque=LinearTorque(at_rest=drive.torque_at(0.0), slope=drive.motor.slope() - drive.drag),
        reaction=react,
        initial_angle=drive.initial_angle,
        initial_speed=drive.initial_speed,
    )


def _load_shapes(rotor: FERotor, model: _Model, load: object) -> FloatArray:
    """Load vectors spanning the loads (static part, cos/sin of the angle, unbalance X/Y per node)."""
    n = model.dofs.size
    pos = {int(d): i for i, d in enumerate(model.dofs)}
    f = load(np.zeros(2), np.array([0.0, 0.5 * math.pi]), np.zeros(2), np.zeros(2))  # type: ignore[operator]
    cols = [f[0], f[1]]
    for u in rotor.unbalances:
        for local in (0, 1):
            e = np.zeros(n)
            e[pos[6 * u.node + local]] = 1.0
            cols.append(e)
    shapes = np.stack(cols, axis=1)
    return shapes[:, np.linalg.norm(shapes, axis=0) > 0.0]


def _top_speed(drive: Drive, duration: float) -> float:
    if isinstance(drive, TorqueDrive):
        motor = drive.motor
        return max(abs(drive.initial_speed), getattr(motor, "no_load_speed", 0.0))
    return drive.max_speed(duration)


def _time_step(model: _Model, full: _Model, drive: Drive, duration: float, n_modes: int | None) -> float:
    limit = math.inf
    if n_modes is not None:
        lam = sla.eigh(full.system.stiffness, full.system.mass, eigvals_only=True)
        limit = 1.01 * math.sqrt(max(float(lam[min(n_modes, lam.size) - 1]), 0.0))
    return suggest_time_step(model.system, _top_speed(drive, duration), frequency_limit=limit)


def _breathing_crack(rotor: FERotor, crack: ElementCrack | None) -> tuple[FERotor, ElementCrack | None]:
    """The intact rotor and its breathing crack: the rotor's ``[crack]`` moves from the frozen assembly
    (``assemble`` holds it at one angle) into the time-varying local stiffness."""
    if rotor.crack is None:
        return rotor, crack
    if crack is not None:
        raise ValueError("the rotor already has a crack (its [crack] section); pass `crack` only for an intact rotor")
    breathing = ElementCrack(element=rotor.crack.element, model=crack_model(rotor))
    return dataclasses.replace(rotor, crack=None), breathing


def run_transient(
    rotor: FERotor,
    drive: Drive,
    duration: float,
    *,
    outputs: TransientOutputs | None = None,
    options: TransientOptions | None = None,
    crack: ElementCrack | None = None,
) -> TransientResult:
    """Time response of an FE rotor driven through (or captured at) its critical speeds.

    Parameters
    ----------
    rotor : FERotor
        The model, with its unbalances (``rotor.unbalances``).
    drive : ConstantSpeed, SpeedRamp, SpeedSchedule or TorqueDrive
        Prescribed speed or torque drive.
    duration : float
        Simulated time [s].
    outputs : TransientOutputs, optional
        Nodes to return and decimation.
    options : TransientOptions, optional
        Step, gravity, bow, modal reduction, integrator options.
    crack : ElementCrack, optional
        Breathing crack in one element (a local stiffness change, implicit in the step). When omitted, the
        rotor's own ``crack`` (the ``[crack]`` of its rotor file) breathes with its model; passing both is an
        error, since the crack would be counted twice.

    Returns
    -------
    TransientResult
        Displacements at the requested nodes, spin angle and speed, counters and status. A run that grows
        without bound stops with ``status = 1`` and the history up to that point.
    """
    out = outputs or TransientOutputs()
    opt = options or TransientOptions()
    rotor, crack = _breathing_crack(rotor, crack)
    full = _full_model(rotor, crack)
    load = make_load(rotor, full.dofs, opt.gravity, (opt.bow_amplitude, opt.bow_phase))
    model = full if opt.n_modes is None else _reduce(full, opt.n_modes, _load_shapes(rotor, full, load))
    separable = _separable_load(load, model.basis)
    if separable is not None:
        load = separable
    elif model.basis is not None:
        basis, full_load = model.basis, load

        def load(t: FloatArray, a: FloatArray, w: FloatArray, acc: FloatArray) -> FloatArray:
            return np.asarray(full_load(t, a, w, acc) @ basis, dtype=np.float64)

    spin = _spin(drive, rotor, model, opt.gravity)
    angle0 = spin.initial_angle if isinstance(spin, FreeSpin) else float(drive.angle(0.0))  # type: ignore[union-attr]
    q0 = np.zeros(model.system.n)
    if opt.start_from_static:
        f0 = load(np.zeros(1), np.array([angle0]), np.zeros(1), np.zeros(1))[0]
        q0 = _static_start(model.system, f0, angle0)
    h = opt.time_step or _time_step(model, full, drive, duration, opt.n_modes)
    save = None if model.basis is not None else _output_positions(rotor, model, out.nodes).ravel()
    nm = dataclasses.replace(
        opt.newmark, max_displacement=opt.max_displacement, save_every=out.save_every,
        max_wall_time=opt.max_wall_time, max_steps=opt.max_steps,
    )  # fmt: skip
    res = integrate_newmark(
        model.system, load, spin, duration, initial_state=(q0, np.zeros_like(q0)), time_step=h,  # type: ignore[arg-type]
        save_dofs=save, options=nm,
    )  # fmt: skip
    return _to_result(rotor, model, out.nodes, res)


def _output_positions(rotor: FERotor, model: _Model, nodes: tuple[int, ...] | None) -> IntArray:
    """(k, 5) positions in the retained DOFs of (ux, uy, uz, rx, ry) of each requested node."""
    sel = np.arange(rotor.n_nodes) if nodes is None else np.asarray(nodes, dtype=np.intp)
    if np.any(sel < 0) or np.any(sel >= rotor.n_nodes):
        raise ValueError(f"outputs.nodes must be in [0, {rotor.n_nodes - 1}], got {sel}")
    pos = {int(d): i for i, d in enumerate(model.dofs)}
    return np.array([[pos[6 * int(i) + j] for j in _KEPT_LOCAL] for i in sel], dtype=np.intp)


def _to_result(rotor: FERotor, model: _Model, nodes: tuple[int, ...] | None, res: NewmarkResult) -> TransientResult:
    positions = _output_positions(rotor, model, nodes)
    k = positions.shape[0]
    if model.basis is None:
        q = res.displacement.reshape(-1, k, 5)
    else:
        q = (res.displacement @ model.basis[positions.ravel()].T).reshape(-1, k, 5)
    sel = np.arange(rotor.n_nodes) if nodes is None else np.asarray(nodes, dtype=np.intp)
    return TransientResult(
        t=res.t, angle=res.angle, speed=res.speed, nodes=sel, node_positions=rotor.node_positions[sel],
        x=q[:, :, 0], y=q[:, :, 1], z=q[:, :, 2], rx=q[:, :, 3], ry=q[:, :, 4], time_step=res.time_step,
        n_steps=res.n_steps, n_iterations=res.n_iterations, n_factorizations=res.n_factorizations,
        status=res.status, message=res.message, max_step_iterations=res.max_step_iterations,
    )  # fmt: skip
