"""Damped complex modal analysis of an FE rotor at a given spin speed.

The first-order form of ``M q'' + (C + speed G) q' + K q = 0`` is ``x' = A x`` with ``x = [q, q']`` and

    A = [[0, I], [-M^-1 K, -M^-1 (C + speed G)]]

(e.g. Friswell, Penny, Garvey & Lees, *Dynamics of Rotating Machines*, CUP 2010, sec. 3.4). An eigenvalue
``lambda = -zeta w_n + i w_d`` gives the damped natural frequency ``w_d = Im lambda`` [rad/s], the damping
ratio ``zeta = -Re lambda / |lambda|`` and the logarithmic decrement ``delta = 2 pi (-Re lambda) / Im lambda``.
Only oscillatory modes (``Im lambda > 0``) are reported; over-damped (real) eigenvalues are dropped.

Whirl direction from the mode's orbit at each node: with complex amplitudes ``a`` (ux) and ``b`` (uy), the
orbit ``Re(a e^{i w t}), Re(b e^{i w t})`` turns from +X towards +Y (the spin direction, +Z) when
``Im(a conj(b)) > 0``. The normalised value ``2 Im(a conj(b)) / (|a|^2 + |b|^2)`` is +1 for a circular forward
orbit and -1 for a circular backward one; a mode is forward (+1) or backward (-1) when every node with a
significant amplitude agrees, else mixed (0). Axial and torsional modes have whirl 0.

Rigid-body motions (zero-stiffness directions of a DOF family, e.g. the free spin) are removed by an
M-orthogonal projection before the eigen-solution, see :mod:`rotorlab.models.fe_rotor`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import scipy.linalg

from rotorlab.models.fe_rotor import FERotor, FESystem, assemble

__all__ = [
    "ModalBlock", "ModalResult", "prepare_blocks", "ritz_basis_size", "run_modal", "solve_block",
    "undamped_frequencies",
]  # fmt: skip

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]
IntArray = npt.NDArray[np.int64]

# Eigenvalues of K below this fraction of the largest are rigid-body directions (K entries span ~1e12,
# rigid-body round-off is ~1e-16 relative).
RIGID_BODY_RTOL = 1e-10
# |Im lambda| below this fraction of |lambda| counts as a real (non-oscillatory) eigenvalue.
OSCILLATORY_RTOL = 1e-9
# Nodes whose orbit amplitude is below this fraction of the largest do not vote on the whirl direction.
WHIRL_AMPLITUDE_FRACTION = 0.05
# Normalised orbit sense |h| below this is planar/ambiguous.
WHIRL_PLANAR_TOL = 1e-3
# Ritz basis of n wanted modes (``ritz_basis_size``): every undamped mode at rest below BASIS_FREQUENCY_FACTOR
# times the n-th one's frequency, and at least n + BASIS_MARGIN modes. Each damped gyroscopic mode grows out of
# one planar undamped mode, and spin mixes in the modes above it: on the two-disk preset at 6000 rpm a basis of
# n + 4 modes left its 9th-12th tracked frequencies 1.2e-3 (relative) from the exact ones, 3x the frequency
# 1.7e-5 (2x: 1.2e-3; the paper 001 rotor ~1e-10 with either). The margin adds the X/Y partner of the last
# pair and the modes just above it.
BASIS_FREQUENCY_FACTOR = 3.0
BASIS_MARGIN = 4


@dataclass(frozen=True, slots=True, kw_only=True)
class ModalBlock:
    """One independent DOF family prepared for repeated eigen-solutions (internal to analyses).

    Attributes
    ----------
    kind : str
        ``"lateral"``, ``"axial"``, ``"torsional"`` or ``"coupled"``.
    dofs : ndarray of int
        Global DOF indices of the block.
    basis : ndarray, shape (len(dofs), r)
        Reduced coordinates ``q_block = basis @ p`` with rigid-body motions removed.
    minv_k, minv_c, minv_g : ndarray, shape (r, r)
        ``M_r^-1 K_r``, ``M_r^-1 C_r``, ``M_r^-1 G_r`` in reduced coordinates.
    """

    kind: str
    dofs: IntArray
    basis: FloatArray
    minv_k: FloatArray
    minv_c: FloatArray
    minv_g: FloatArray

    @property
    def speed_dependent(self) -> bool:
        """True when the block has gyroscopic terms."""
        return bool(np.any(self.minv_g))


def _families(system: FESystem) -> list[tuple[str, IntArray]]:
    """Independent DOF families; coupled families are merged."""
    groups = [(name, idx) for name, idx in system.families.items() if idx.size]
    mats = (system.mass, system.stiffness, system.damping, system.gyroscopic)
    merged = True
    while merged and len(groups) > 1:
        merged = False
        for a in range(len(groups)):
            for b in range(a + 1, len(groups)):
                ia, ib = groups[a][1], groups[b][1]
                if any(np.any(mat[np.ix_(ia, ib)]) or np.any(mat[np.ix_(ib, ia)]) for mat in mats):
                    groups[a] = ("coupled", np.sort(np.concatenate([ia, ib])))
                    del groups[b]
                    merged = True
                    break
            if merged:
                break
    return groups


def _rigid_free_basis(m: FloatArray, k: FloatArray) -> FloatArray:
    """Basis of the M-orthogonal complement of the null space of K (identity when K is regular)."""
    vals, vecs = np.linalg.eigh(k)
    rigid = vecs[:, np.abs(vals) <= RIGID_BODY_RTOL * np.abs(vals).max()]
    if rigid.shape[1] == 0:
        return np.eye(k.shape[0])
    return np.asarray(scipy.linalg.null_space((m @ rigid).T), dtype=np.float64)


def _ritz_basis(basis: FloatArray, m: FloatArray, k: FloatArray, c: FloatArray, n_modes: int) -> FloatArray:
    """Lowest undamped modes augmented with static corrections for the localised damping.

    The ``n_modes`` lowest modes of the symmetric parts of (K, M) are augmented by ``K^-1 e_j`` for every DOF
    ``j`` touched by a localised damper (bearings; at most ``n_modes`` of them, proportional damping needs
    none), which captures the local damper deformation that the low modes miss (modal truncation
    augmentation, Dickens, Nakagawa & Wittbrodt, Comput. Struct. 62 (1997) 985-998). The result is
    M-orthonormalised by solving the projected eigenproblem.
    """
    k_sym = basis.T @ (0.5 * (k + k.T)) @ basis
    m_r = basis.T @ m @ basis
    _, vecs = scipy.linalg.eigh(k_sym, m_r, subset_by_index=(0, n_modes - 1))
    dampers = np.nonzero(np.any(np.abs(c) > 0.0, axis=0))[0]
    if 0 < dampers.size <= n_modes:
        loads = basis.T[:, dampers]
        vecs = np.hstack([vecs, scipy.linalg.solve(k_sym, loads, assume_a="sym")])
        _, mixed = scipy.linalg.eigh(vecs.T @ k_sym @ vecs, vecs.T @ m_r @ vecs)
        vecs = vecs @ mixed
    return np.asarray(basis @ vecs, dtype=np.float64)


def prepare_blocks(system: FESystem, *, basis_modes: int | None = None) -> list[ModalBlock]:
    """Split an assembled system into independent blocks in reduced (rigid-body-free) coordinates.

    Parameters
    ----------
    system : FESystem
        Assembled matrices.
    basis_modes : int or None
        None: exact (all coordinates). An integer m: Ritz reduction of every larger block onto its m lowest
        undamped, non-rotating modes (eigenvectors of the symmetric parts of K and M) plus static corrections
        at the damped DOFs (``_ritz_basis``); the low modes of the damped gyroscopic system are then
        approximated, see ``run_campbell``.
    """
    blocks = []
    for kind, dofs in _families(system):
        ix = np.ix_(dofs, dofs)
        m, k = system.mass[ix], system.stiffness[ix]
        basis = _rigid_free_basis(m, k)
        if basis.shape[1] == 0:
            continue
        if basis_modes is not None and basis_modes < basis.shape[1]:
            basis = _ritz_basis(basis, m, k, system.damping[ix], basis_modes)
        mr = basis.T @ m @ basis
        lu = scipy.linalg.lu_factor(mr)
        blocks.append(
            ModalBlock(
                kind=kind,
                dofs=dofs.astype(np.int64),
                basis=basis,
                minv_k=scipy.linalg.lu_solve(lu, basis.T @ k @ basis),
                minv_c=scipy.linalg.lu_solve(lu, basis.T @ system.damping[ix] @ basis),
                minv_g=scipy.linalg.lu_solve(lu, basis.T @ system.gyroscopic[ix] @ basis),
            )
        )
    return blocks


def undamped_frequencies(system: FESystem) -> FloatArray:
    """Undamped natural frequencies at rest, rigid-body motions left out, ascending [rad/s].

    The square roots of the eigenvalues ``w^2`` of the symmetric parts of (K, M) on the free DOFs (no damping,
    no spin, ``FERotor.constraints`` held): the planar modes the damped gyroscopic modes of ``run_modal`` and
    ``run_campbell`` grow out of. A bending pair of an isotropic rotor appears twice. The DOF families are not
    split (the eigenvalues of a block-diagonal problem are those of its blocks); a ``w^2`` at most
    ``RIGID_BODY_RTOL`` of the largest is a rigid-body motion (the free spin) and is left out.
    """
    free = np.sort(np.concatenate([np.zeros(0, dtype=np.int64), *system.families.values()]))
    if free.size == 0:
        return np.zeros(0)
    ix = np.ix_(free, free)
    k = system.stiffness[ix]
    w2 = scipy.linalg.eigh(0.5 * (k + k.T), system.mass[ix], eigvals_only=True, check_finite=False)
    return np.asarray(np.sqrt(w2[w2 > RIGID_BODY_RTOL * np.abs(w2).max()]), dtype=np.float64)


def ritz_basis_size(frequencies: FloatArray, n_modes: int) -> int:
    """Modes of the Ritz basis for the ``n_modes`` lowest modes [-]: those of the undamped ``frequencies`` at
    rest [rad/s] (``undamped_frequencies``) below ``BASIS_FREQUENCY_FACTOR`` times the ``n_modes``-th, at least
    ``n_modes + BASIS_MARGIN``."""
    w = np.sort(np.asarray(frequencies, dtype=np.float64))
    if w.size == 0 or n_modes < 1:
        return n_modes + BASIS_MARGIN
    highest = w[min(n_modes, w.size) - 1]
    return max(n_modes + BASIS_MARGIN, int(np.count_nonzero(w < BASIS_FREQUENCY_FACTOR * highest)))


def state_matrix(block: ModalBlock, speed: float) -> FloatArray:
    """First-order matrix A(speed) of a block in reduced coordinates, state ``[p, p']``."""
    r = block.minv_k.shape[0]
    a = np.zeros((2 * r, 2 * r))
    a[:r, r:] = np.eye(r)
    a[r:, :r] = -block.minv_k
    a[r:, r:] = -(block.minv_c + speed * block.minv_g)
    return a


def _oscillatory(lam: ComplexArray, vec: ComplexArray) -> tuple[ComplexArray, ComplexArray]:
    """The oscillatory eigenpairs (Im lambda > 0) in ascending Im lambda."""
    keep = lam.imag > OSCILLATORY_RTOL * np.abs(lam)
    lam, vec = lam[keep], vec[:, keep]
    order = np.argsort(lam.imag, kind="stable")
    return lam[order], vec[:, order]


def solve_block_reduced(block: ModalBlock, speed: float) -> tuple[ComplexArray, ComplexArray]:
    """Oscillatory eigenvalues (ascending Im) and reduced state eigenvectors (columns, 2r rows)."""
    lam, vec = scipy.linalg.eig(state_matrix(block, speed), check_finite=False, overwrite_a=True)
    return _oscillatory(lam, vec)


def solve_block_reduced_at(block: ModalBlock, speeds: FloatArray) -> list[tuple[ComplexArray, ComplexArray]]:
    """:func:`solve_block_reduced` at each of ``speeds`` [rad/s], the eigenproblems solved as one stack.

    One ``numpy.linalg.eig`` call over the stacked matrices A(speed) (the same LAPACK ``geev``, unit-norm
    eigenvectors) saves the per-call overhead of a loop: on the 20-coordinate block of the cracked paper 001
    rotor, 40 speeds took 13 ms against 18 ms in a loop of ``scipy.linalg.eig`` (one thread, this machine).
    A stack holding a non-finite entry is solved speed by speed, as before (numpy refuses it whole).
    """
    grid = np.asarray(speeds, dtype=np.float64)
    a = np.stack([state_matrix(block, float(s)) for s in grid])
    if not np.isfinite(a).all():
        return [solve_block_reduced(block, float(s)) for s in grid]
    lam, vec = np.linalg.eig(a)
    lam, vec = lam.astype(np.complex128, copy=False), vec.astype(np.complex128, copy=False)
    return [_oscillatory(lam[i], vec[i]) for i in range(grid.size)]


def solve_block(block: ModalBlock, speed: float) -> tuple[ComplexArray, ComplexArray]:
    """Oscillatory eigenvalues (ascending Im) and block-DOF mode shapes (columns) at ``speed`` [rad/s]."""
    lam, vec = solve_block_reduced(block, speed)
    r = block.minv_k.shape[0]
    return lam, block.basis @ vec[:r]


def whirl_direction(shapes: ComplexArray, ux: IntArray, uy: IntArray) -> IntArray:
    """Whirl sense of each mode (+1 forward, -1 backward, 0 mixed/none); shapes are columns over full DOFs."""
    a, b = shapes[ux, :], shapes[uy, :]
    amp = np.abs(a) ** 2 + np.abs(b) ** 2
    peak = amp.max(axis=0)
    vote = (amp >= WHIRL_AMPLITUDE_FRACTION * peak) & (peak > 0.0)
    h = 2.0 * np.imag(a * np.conj(b)) / np.where(amp > 0.0, amp, 1.0)
    low = np.where(vote, h, np.inf).min(axis=0)
    high = np.where(vote, h, -np.inf).max(axis=0)
    out = np.zeros(shapes.shape[1], dtype=np.int64)
    out[low > WHIRL_PLANAR_TOL] = 1
    out[high < -WHIRL_PLANAR_TOL] = -1
    return out


def normalise_shapes(shapes: ComplexArray) -> ComplexArray:
    """Scale each column so that its largest translational-or-rotational entry is 1 + 0j."""
    idx = np.argmax(np.abs(shapes), axis=0)
    peak = shapes[idx, np.arange(shapes.shape[1])]
    return np.asarray(shapes / np.where(peak == 0, 1.0, peak), dtype=np.complex128)


@dataclass(frozen=True, slots=True, kw_only=True)
class ModalResult:
    """Modes of an FE rotor at one spin speed, ascending damped natural frequency.

    Attributes
    ----------
    speed : float
        Spin speed [rad/s].
    eigenvalues : ndarray of complex, shape (n_modes,)
        lambda = -zeta w_n + i w_d [rad/s].
    natural_frequencies : ndarray, shape (n_modes,)
        Damped natural frequencies w_d = Im lambda [rad/s].
    undamped_natural_frequencies : ndarray, shape (n_modes,)
        |lambda| [rad/s].
    damping_ratios : ndarray, shape (n_modes,)
        zeta [-]; negative for an unstable mode.
    log_decrements : ndarray, shape (n_modes,)
        2 pi (-Re lambda) / Im lambda [-].
    whirl : ndarray of int, shape (n_modes,)
        +1 forward, -1 backward, 0 mixed or not lateral.
    kinds : tuple of str
        DOF family of each mode: lateral, axial, torsional or coupled.
    mode_shapes : ndarray of complex, shape (n_modes, n_dof)
        Complex mode shapes in global DOF order [m, rad], largest entry scaled to 1.
    node_positions : ndarray, shape (n_nodes,)
        Axial node coordinates [m].
    """

    speed: float
    eigenvalues: ComplexArray
    natural_frequencies: FloatArray
    undamped_natural_frequencies: FloatArray
    damping_ratios: FloatArray
    log_decrements: FloatArray
    whirl: IntArray
    kinds: tuple[str, ...]
    mode_shapes: ComplexArray
    node_positions: FloatArray

    @property
    def whirl_names(self) -> tuple[str, ...]:
        """``"forward"``, ``"backward"`` or ``"mixed"`` per mode."""
        names = {1: "forward", -1: "backward", 0: "mixed"}
        return tuple(names[int(w)] for w in self.whirl)


def modes_at_speed(
    blocks: list[ModalBlock], n_dof: int, speed: float
) -> tuple[ComplexArray, ComplexArray, tuple[str, ...]]:
    """All oscillatory modes of all blocks, sorted by damped frequency: (eigenvalues, full shapes, kinds)."""
    lams, shapes, kinds = [], [], []
    for block in blocks:
        lam, vec = solve_block(block, speed)
        full = np.zeros((n_dof, lam.size), dtype=np.complex128)
        full[block.dofs, :] = vec
        lams.append(lam)
        shapes.append(full)
        kinds.extend([block.kind] * lam.size)
    lam_all = np.concatenate(lams)
    shape_all = np.concatenate(shapes, axis=1)
    order = np.argsort(lam_all.imag, kind="stable")
    return lam_all[order], shape_all[:, order], tuple(kinds[i] for i in order)


def modal_quantities(lam: ComplexArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """(w_d [rad/s], |lambda| [rad/s], zeta [-], log decrement [-]) of oscillatory eigenvalues."""
    wn = np.abs(lam)
    return lam.imag.copy(), wn, -lam.real / wn, 2.0 * np.pi * (-lam.real) / lam.imag


def run_modal(
    rotor: FERotor, speed: float, *, n_modes: int = 12, crack_angle: float = 0.0, basis_modes: int | None = None
) -> ModalResult:
    """Damped natural frequencies, damping, whirl and mode shapes of an FE rotor.

    Parameters
    ----------
    rotor : FERotor
        The model.
    speed : float
        Spin speed [rad/s].
    n_modes : int
        Number of lowest oscillatory modes returned (fewer if the model has fewer).
    crack_angle : float
        Shaft angle [rad] at which a crack is frozen (stationary-frame analysis of the non-rotating cracked
        shaft; exact at speed 0, the rotating crack makes the system periodic otherwise).
    basis_modes : int or None
        None (default): exact, all coordinates. -1: Ritz reduction of each DOF family onto its
        ``ritz_basis_size`` lowest undamped modes at rest plus static corrections at the dampers (see
        ``prepare_blocks``), as ``run_campbell`` does by default; an integer >= ``n_modes``: that many modes.
        On the cracked paper 001 rotor, -1 changes the 8 lowest frequencies by ~5e-9 relative and their mode
        shapes by ~6e-5 of their largest entry (tests/unit/test_fe_campbell.py), in half the time.

    Returns
    -------
    ModalResult
        Modes sorted by damped natural frequency.
    """
    if n_modes < 1:
        raise ValueError(f"n_modes must be >= 1 [-], got {n_modes}")
    if basis_modes is not None and basis_modes != -1 and basis_modes < n_modes:
        raise ValueError(f"basis_modes must be >= n_modes = {n_modes} [-], -1 or None, got {basis_modes}")
    system = assemble(rotor, crack_angle=crack_angle)
    if basis_modes == -1:
        basis_modes = ritz_basis_size(undamped_frequencies(system), n_modes)
    blocks = prepare_blocks(system, basis_modes=basis_modes)
    lam, shapes, kinds = modes_at_speed(blocks, rotor.n_dof, float(speed))
    lam, shapes, kinds = lam[:n_modes], shapes[:, :n_modes], kinds[:n_modes]
    nodes = np.arange(rotor.n_nodes)
    whirl = whirl_direction(shapes, 6 * nodes, 6 * nodes + 1)
    whirl[[k not in ("lateral", "coupled") for k in kinds]] = 0
    wd, wn, zeta, logdec = modal_quantities(lam)
    return ModalResult(
        speed=float(speed),
        eigenvalues=lam,
        natural_frequencies=wd,
        undamped_natural_frequencies=wn,
        damping_ratios=zeta,
        log_decrements=logdec,
        whirl=whirl,
        kinds=kinds,
        mode_shapes=normalise_shapes(shapes).T.copy(),
        node_positions=system.node_positions,
    )
