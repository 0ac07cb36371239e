"""Driver of the compiled stepping loops (:mod:`rotorlab.integrate._newmark_kernel`).

Prescribed spin: per chunk of steps it evaluates the drive's kinematics, the loads and (angle-only block) the
local blocks vectorised, then hands the chunk to one numba call that also writes the saved rows. Torque drive
(:class:`~rotorlab.integrate.system.FreeSpin`): the angle is an unknown, so everything the step needs is data
evaluated in the kernel (a separable load, a trigonometric or tabulated block, a linear torque, an angle
reaction) and a chunk only returns the angles and speeds. The reference inverse and its products live in
arrays carried from chunk to chunk. Between chunks it checks the wall-time budget.
"""

from __future__ import annotations

import time

import numpy as np
import numpy.typing as npt

from rotorlab.integrate import _newmark_kernel as kern
from rotorlab.integrate._options import STATUS_SUCCESS, STATUS_TIME_BUDGET, NewmarkOptions, PrescribedSpin
from rotorlab.integrate._stepper import _ANGLE_STEP, CHUNK, Saver, State, Stepper
from rotorlab.integrate.system import (
    AngleReaction,
    FreeSpin,
    LinearTorque,
    LoadFunction,
    SecondOrderSystem,
    SeparableLoad,
    TrigonometricBlock,
)

FloatArray = npt.NDArray[np.float64]

#: Steps per kernel call when loads and block are evaluated in the kernel (else ``_stepper.CHUNK``).
_LONG_CHUNK = 4 * CHUNK


def compiled_applies(
    system: SecondOrderSystem, spin: PrescribedSpin | FreeSpin, opt: NewmarkOptions, load: LoadFunction
) -> bool:
    """True when a compiled loop can run this case.

    Prescribed spin: a block given as a batch (angle-only) or a table (response-dependent). Torque drive: a
    :class:`LinearTorque`, no reaction or an :class:`AngleReaction`, a :class:`SeparableLoad`, and no block, a
    :class:`TrigonometricBlock` or a table.
    """
    if not opt.compiled:
        return False
    if isinstance(spin, FreeSpin):
        return _free_spin_applies(system, spin, load)
    if system.response_dependent:
        return system.local_stiffness_table is not None
    return system.local_stiffness is None or system.local_stiffness_batch is not None


def _free_spin_applies(system: SecondOrderSystem, spin: FreeSpin, load: LoadFunction) -> bool:
    n = system.n
    p = 0 if system.local_map is None else system.local_map.shape[0]
    batch = system.local_stiffness_batch
    if system.local_stiffness is None:
        block = True
    elif system.response_dependent:
        block = system.local_stiffness_table is not None
    else:
        block = isinstance(batch, TrigonometricBlock) and batch.coefficients.shape == (7, p, p)
    reaction = spin.reaction is None or (
        isinstance(spin.reaction, AngleReaction) and spin.reaction.shapes.shape[1] == n
    )
    separable = isinstance(load, SeparableLoad) and load.shapes.shape == (7, n)
    return block and reaction and separable and isinstance(spin.torque, LinearTorque)


def _contiguous(a: FloatArray) -> FloatArray:
    """A writable C-contiguous float64 array: every kernel argument has one numba type (one compilation)."""
    out = np.ascontiguousarray(a, dtype=np.float64)
    return out if out.flags.writeable else out.copy()


class _Inputs:
    """The arrays of :func:`rotorlab.integrate._newmark_kernel.advance` that do not change between chunks."""

    def __init__(  # noqa: PLR0913
        self, stepper: Stepper, saver: Saver, displacement_map: FloatArray | None, dk0: FloatArray, load: LoadFunction
    ) -> None:
        sys, opt = stepper.sys, stepper.opt
        n = sys.n
        g = np.zeros((n, n)) if sys.gyroscopic is None else sys.gyroscopic
        c0, c1, ap = stepper.c0, stepper.c1, stepper.ap
        self.mats = _contiguous(np.stack([sys.mass, sys.damping_matrix, g, sys.stiffness, c0 * sys.mass,
                                          ap * sys.damping_matrix, ap * g]))  # fmt: skip
        self.base = _contiguous(stepper.solver.base)
        self.gyro_s = _contiguous(ap * c1 * g)
        self.lmap = np.zeros((1, n)) if sys.local_map is None else _contiguous(sys.local_map)
        p = self.lmap.shape[0]
        tab = sys.local_stiffness_table
        self.tab = (
            (np.zeros((3, 6, 6)), np.zeros((2, p)), np.arange(p, dtype=np.intp), np.zeros((6, 2)))
            if tab is None
            else (_contiguous(tab.table), _contiguous(tab.moment_map), tab.keep.astype(np.intp), _contiguous(tab.pairs))
        )
        self.coef = np.array([c0, c1, ap, opt.alpha, stepper.h, opt.beta, opt.gamma, opt.max_displacement,
                              kern.RHO_REFRESH, opt.rtol, opt.atol, float(opt.max_iterations)])  # fmt: skip
        uses = [sys.gyroscopic is not None, sys.local_map is not None, tab is not None, displacement_map is not None]
        unit_mass = bool(np.array_equal(sys.mass, np.eye(n)))
        batch = sys.local_stiffness_batch
        trig_load = isinstance(load, SeparableLoad) and load.shapes.shape == (7, n)
        trig_block = isinstance(batch, TrigonometricBlock) and batch.coefficients.shape == (7, p, p)
        self.trig = (
            _contiguous(load.shapes) if isinstance(load, SeparableLoad) and trig_load else np.zeros((7, n)),
            _contiguous(batch.coefficients)
            if isinstance(batch, TrigonometricBlock) and trig_block
            else np.zeros((7, p, p)),
        )
        free = 0  # set by run_compiled_free
        self.flags = np.array([*uses, saver.every, 0, saver.n_steps, unit_mass, trig_load, trig_block, free],
                              dtype=np.int64)  # fmt: skip
        if displacement_map is None:
            self.check = (np.ones(n), np.zeros((1, n)))
        else:
            tmat = _contiguous(displacement_map)
            self.check = (_contiguous(np.max(np.abs(tmat), axis=0)), tmat)
        self.ref = (np.empty((n, n)), np.empty((p, n)), np.empty((p, p)), np.empty((n, n)), np.empty((p, n)),
                    np.empty((p, p)))  # fmt: skip
        self.refs = np.zeros(2)
        self.dk0 = _contiguous(dk0)
        self.out = (saver.d, saver.v, saver.a, np.ascontiguousarray(saver.dofs, dtype=np.intp))

    def refresh(self, speed: float) -> None:
        """Reference inverse at the first step's speed and block."""
        kern.refresh(self.base, self.gyro_s, self.lmap, self.dk0, self.coef[kern.AP], speed, *self.ref, self.refs)


def _start(
    stepper: Stepper, load: LoadFunction, state: State, saver: Saver, displacement_map: FloatArray | None
) -> tuple[_Inputs, FloatArray, npt.NDArray[np.int64], int]:
    """The kernel's constant inputs, its state array (d, v, a, f_ext, f_int), the saved-row counter and the
    block size ``p`` (1 without a block)."""
    sys = stepper.sys
    p = 1 if sys.local_map is None else sys.local_map.shape[0]
    dk0 = stepper.local_dk(state.angle, state.d)
    inputs = _Inputs(stepper, saver, displacement_map, np.zeros((p, p)) if dk0 is None else dk0, load)
    st = _contiguous(np.stack([state.d, state.v, state.a, state.f_ext, state.f_int]))
    return inputs, st, np.array([saver.count], dtype=np.int64), p


def run_compiled(
    stepper: Stepper,
    load: LoadFunction,
    spin: PrescribedSpin,
    state: State,
    saver: Saver,
    displacement_map: FloatArray | None,
    deadline: float,
) -> tuple[int, int]:
    """The stepping loop through the numba kernel, chunk by chunk; returns (status, steps taken)."""
    sys, h, n_steps = stepper.sys, stepper.h, saver.n_steps
    inputs, st, count, p = _start(stepper, load, state, saver, displacement_map)
    no_blocks, no_forces = np.zeros((1, p, p)), np.zeros((1, sys.n))
    no_spin = (np.zeros(3), np.zeros(5), np.zeros((2, sys.n)), np.zeros(2))
    trig_load, trig_block = bool(inputs.flags[kern.TRIG_LOAD]), bool(inputs.flags[kern.TRIG_BLOCK])
    # Loads and block evaluated in the kernel: a chunk holds only angle, speed, acceleration (24 bytes a step),
    # so it can be longer; each chunk costs ~0.3 ms of Python and numba dispatch. 8192 steps of the 20-DOF
    # paper 001 model take ~12 ms, the wall-time budget's granularity.
    in_kernel = trig_load and (sys.local_stiffness_batch is None or trig_block)
    chunk = _LONG_CHUNK if in_kernel else CHUNK
    for k0 in range(1, n_steps + 1, chunk):
        k1 = min(k0 + chunk, n_steps + 1)
        t = h * np.arange(k0, k1, dtype=np.float64)
        angle, speed, acc = spin.kinematics(t)
        forces = no_forces if trig_load else _contiguous(load(t, angle, speed, acc))
        batch = sys.local_stiffness_batch
        dks = no_blocks if batch is None or trig_block else _contiguous(batch(angle))
        if k0 == 1:
            inputs.refresh(float(speed[0]))
            stepper.solver.n_factorizations += 1
        inputs.flags[kern.K0] = k0
        counts = kern.advance(
            inputs.mats, inputs.base, inputs.gyro_s, inputs.lmap, dks, inputs.tab, _contiguous(angle), forces,
            _contiguous(speed), _contiguous(acc), inputs.trig, st, inputs.coef, inputs.flags, inputs.check, inputs.ref,
            inputs.refs, inputs.out, count, no_spin,
        )  # fmt: skip
        status, last = _after_chunk(stepper, inputs, st, count, saver, deadline, k0, counts)
        done = int(counts[0])
        saver.save_times(k0, t[:done], angle[:done], speed[:done], stopped=status != STATUS_SUCCESS)
        if status != STATUS_SUCCESS:
            return status, last
    return STATUS_SUCCESS, n_steps


def run_compiled_free(
    stepper: Stepper,
    load: SeparableLoad,
    spin: FreeSpin,
    state: State,
    saver: Saver,
    displacement_map: FloatArray | None,
    deadline: float,
) -> tuple[int, int]:
    """The torque drive's stepping loop through the numba kernel, chunk by chunk; returns (status, steps taken).

    Requires :func:`compiled_applies`.
    """
    sys, h, n_steps = stepper.sys, stepper.h, saver.n_steps
    inputs, st, count, p = _start(stepper, load, state, saver, displacement_map)
    torque, reaction = spin.torque, spin.reaction
    assert isinstance(torque, LinearTorque) and (reaction is None or isinstance(reaction, AngleReaction))
    spin_coef = np.array([spin.inertia, torque.at_rest, torque.slope, float(spin.coupling_torques), _ANGLE_STEP])
    shapes, constants = (
        (np.zeros((2, sys.n)), np.zeros(2))
        if reaction is None
        else (_contiguous(reaction.shapes), _contiguous(reaction.constants))
    )
    spin_data = (np.array([state.angle, state.speed, state.spin_acc]), spin_coef, shapes, constants)
    angles, speeds, no_accs = np.empty(_LONG_CHUNK), np.empty(_LONG_CHUNK), np.zeros(_LONG_CHUNK)
    no_blocks, no_forces = np.zeros((1, p, p)), np.zeros((1, sys.n))
    inputs.flags[kern.FREE] = 1
    inputs.refresh(state.speed)
    stepper.solver.n_factorizations += 1
    for k0 in range(1, n_steps + 1, _LONG_CHUNK):
        k1 = min(k0 + _LONG_CHUNK, n_steps + 1)
        m = k1 - k0
        inputs.flags[kern.K0] = k0
        counts = kern.advance(
            inputs.mats, inputs.base, inputs.gyro_s, inputs.lmap, no_blocks, inputs.tab, angles[:m], no_forces,
            speeds[:m], no_accs[:m], inputs.trig, st, inputs.coef, inputs.flags, inputs.check, inputs.ref, inputs.refs,
            inputs.out, count, spin_data,
        )  # fmt: skip
        status, last = _after_chunk(stepper, inputs, st, count, saver, deadline, k0, counts)
        done = int(counts[0])
        t = h * np.arange(k0, k0 + done, dtype=np.float64)
        saver.save_times(k0, t, angles[:done], speeds[:done], stopped=status != STATUS_SUCCESS)  # copied there
        if status != STATUS_SUCCESS:
            return status, last
    return STATUS_SUCCESS, n_steps


def _after_chunk(  # noqa: PLR0913
    stepper: Stepper,
    inputs: _Inputs,
    st: FloatArray,
    count: npt.NDArray[np.int64],
    saver: Saver,
    deadline: float,
    k0: int,
    counts: tuple[int, int, int, int, int],
) -> tuple[int, int]:
    """Add a kernel call's counters to the stepper's; (status, last step done), the budget checked."""
    done, status, refreshes, its, top = (int(c) for c in counts)
    stepper.solver.n_factorizations += refreshes
    stepper.n_iterations += its
    stepper.max_step_iterations = max(stepper.max_step_iterations, top)
    last = k0 + done - 1
    if status == STATUS_SUCCESS and last < saver.n_steps and time.perf_counter() > deadline:
        status = STATUS_TIME_BUDGET
        _keep_last_row(inputs, st, count, saver, last)
    return status, last


def _keep_last_row(inputs: _Inputs, st: FloatArray, count: npt.NDArray[np.int64], saver: Saver, last: int) -> None:
    """The budget stopped the run after step ``last``: keep that step's state if the kernel did not save it."""
    if last % saver.every == 0:
        return
    r, dofs = int(count[0]), inputs.out[3]
    saver.d[r], saver.v[r], saver.a[r] = st[0][dofs], st[1][dofs], st[2][dofs]
    count[0] = r + 1
