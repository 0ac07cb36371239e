"""Floquet stability of a cracked FE rotor: monodromy over one revolution, stability map over speed x depth.

With a crack the stiffness of the cracked element depends on the shaft angle ``Phi = speed * t``
(``rotorlab.cracks.models``: open, Mayes, Gasch, weight-dominated, ...), so in the stationary frame

    M q'' + (C + speed G) q' + K(speed t) q = 0

has coefficients of period ``T = 2 pi / speed``. Floquet theory (e.g. Nayfeh & Mook, *Nonlinear
Oscillations*, Wiley 1979, sec. 5.2): the solution is stable when every eigenvalue (Floquet multiplier) of the
monodromy matrix ``Phi(T)`` (state transition over one period) has modulus < 1. This holds for anisotropic
supports as well, where the rotating-frame formulation is not time-invariant.

Numerics:

* the lateral DOFs are reduced onto a Ritz basis of the intact rotor (its ``n_modes`` lowest undamped modes
  plus static corrections ``K^-1 e_j`` at the cracked element's and the dampers' DOFs, modal truncation
  augmentation as in ``rotorlab.analyses.modal``); the crack's stiffness change
  ``dK(Phi) = K_crack(Phi) - K_intact`` is projected onto it after condensing the crack's coupling of
  bending with the axial and torsional DOFs quasi-statically (those modes are assumed much stiffer);
* the Ritz coordinates are ordered by frequency; the ``n_modes`` lowest are integrated, the others (the static
  corrections, far stiffer) are condensed statically at every angle, so the state has ``2 n_modes`` entries;
* the period is split into ``steps`` equal intervals and ``Phi(T)`` is the ordered product of the exact
  exponentials of ``A`` frozen at each interval's midpoint (exponential midpoint rule, second order in the
  step; exact for the time-invariant part at any step, so stiff high modes cost nothing). The exponentials of
  all speeds are computed and multiplied in time order in one compiled pass (``rotorlab.analyses._expm``).

The crack-angle samples do not depend on the speed (``Phi_k = 2 pi (k + 1/2) / steps``), so each depth needs
one evaluation of the crack model.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import scipy.linalg

from rotorlab.analyses._expm import monodromy_stack
from rotorlab.analyses.modal import ModalBlock
from rotorlab.models.fe_rotor import FERotor, assemble, crack_model

__all__ = [
    "RotatingFrameResult",
    "StabilityMapResult",
    "monodromy_multipliers",
    "run_rotating_frame",
    "run_stability_map",
]

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]
BoolArray = npt.NDArray[np.bool_]

# |multiplier| above 1 + this counts as unstable: the exponential midpoint product of an undamped stable
# system keeps |mu| = 1 to ~1e-12 (round-off of 64 products); 1e-9 separates growth from round-off.
UNSTABLE_MULTIPLIER_TOL = 1e-9
# Ritz vectors whose M-Gram eigenvalue is below this fraction of the largest are linearly dependent.
BASIS_DEPENDENCE_RTOL = 1e-12
_LATERAL_ELEMENT_DOF = np.array([0, 1, 3, 4, 6, 7, 9, 10])
_AXIAL_TORSION_ELEMENT_DOF = np.array([2, 5, 8, 11])


@dataclass(frozen=True, slots=True, kw_only=True)
class StabilityMapResult:
    """Floquet stability over a (depth, speed) grid.

    Attributes
    ----------
    speeds : ndarray, shape (n_speeds,)
        Spin speeds [rad/s].
    depth_ratios : ndarray, shape (n_depths,)
        Crack depths a / D [-].
    spectral_radius : ndarray, shape (n_depths, n_speeds)
        Largest Floquet multiplier modulus [-] (< 1 stable).
    growth_rate : ndarray, shape (n_depths, n_speeds)
        ``log(spectral_radius) / T`` [1/s], T = 2 pi / speed; > 0 unstable.
    unstable : ndarray of bool, shape (n_depths, n_speeds)
        ``spectral_radius > 1 + UNSTABLE_MULTIPLIER_TOL``.
    model : str
        Breathing model of the crack.
    """

    speeds: FloatArray
    depth_ratios: FloatArray
    spectral_radius: FloatArray
    growth_rate: FloatArray
    unstable: BoolArray
    model: str


def _lateral_block(rotor: FERotor, n_modes: int) -> ModalBlock:
    """Ritz-reduced intact lateral block: lowest modes + static corrections at the crack and the dampers.

    The corrections ``K^-1 e_j`` for the cracked element's lateral DOFs span the local kink the crack adds
    (exact for a quasi-static crack under loads carried by the modes), those for damped DOFs the local damper
    deformation. The basis is M-orthonormalised, so ``M_r = I``.
    """
    assert rotor.crack is not None
    system = assemble(dataclasses.replace(rotor, crack=None))
    if any(np.any(system.stiffness[np.ix_(system.families["lateral"], other)]) for other in
           (system.families["axial"], system.families["torsional"])):  # fmt: skip
        raise ValueError("run_stability_map: the lateral DOFs are coupled to the axial/torsional ones")
    dofs = system.families["lateral"]
    ix = np.ix_(dofs, dofs)
    m, k, c, g = system.mass[ix], system.stiffness[ix], system.damping[ix], system.gyroscopic[ix]
    k_sym = 0.5 * (k + k.T)
    try:
        _, modes = scipy.linalg.eigh(k_sym, m, subset_by_index=(0, min(n_modes, dofs.size) - 1))
        crack_dofs = np.intersect1d(dofs, 6 * rotor.crack.element + _LATERAL_ELEMENT_DOF)
        local = np.union1d(np.searchsorted(dofs, crack_dofs), np.nonzero(np.any(c != 0.0, axis=0))[0])
        loads = np.eye(dofs.size)[:, local]
        vecs = np.hstack([modes, scipy.linalg.solve(k_sym, loads, assume_a="sym")])
    except (np.linalg.LinAlgError, scipy.linalg.LinAlgWarning) as exc:
        raise ValueError("run_stability_map: the bearings must restrain the rotor laterally") from exc
    # M-orthonormalise, dropping directions the corrections duplicate (e.g. a crack at a disc node)
    vecs = vecs / np.sqrt(np.einsum("ij,ik,kj->j", vecs, m, vecs))
    gram, u = np.linalg.eigh(vecs.T @ m @ vecs)
    keep = gram > BASIS_DEPENDENCE_RTOL * gram.max()
    w = vecs @ (u[:, keep] / np.sqrt(gram[keep]))
    _, mixed = np.linalg.eigh(w.T @ k_sym @ w)
    basis = w @ mixed
    return ModalBlock(
        kind="lateral",
        dofs=dofs,
        basis=basis,
        minv_k=basis.T @ k @ basis,
        minv_c=basis.T @ c @ basis,
        minv_g=basis.T @ g @ basis,
    )


def _crack_rows(rotor: FERotor, block: ModalBlock) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """(positions in block.dofs, local lateral element DOF) of the cracked element's free lateral DOFs."""
    assert rotor.crack is not None
    glob = 6 * rotor.crack.element + _LATERAL_ELEMENT_DOF
    pos = np.searchsorted(block.dofs, glob)
    pos = np.minimum(pos, block.dofs.size - 1)
    present = block.dofs[pos] == glob
    return pos[present].astype(np.int64), _LATERAL_ELEMENT_DOF[present].astype(np.int64)


def _crack_samples(rotor: FERotor, angles: FloatArray) -> FloatArray:
    """Stiffness change dK(Phi) = K_crack(Phi) - K_intact of the cracked element, shape (steps, 12, 12)."""
    model = crack_model(rotor)
    if model.response_dependent:
        k = np.stack([model.stiffness(float(a), None) for a in angles])
    else:
        k = np.asarray(model.stiffness(angles), dtype=np.float64)
    return np.asarray(k - model.intact_stiffness[None], dtype=np.float64)


def _axial_torsional_flexibility(rotor: FERotor) -> FloatArray:
    """Intact flexibility (4 x 4) of the whole rotor at the cracked element's uz, rz DOFs [m/N, rad/(N m)].

    Built from the axial and torsional families of the intact rotor; their rigid-body motions are held at
    node 0 (as in ``run_static``), which does not affect the flexibility between the crack's two nodes.
    """
    assert rotor.crack is not None
    system = assemble(dataclasses.replace(rotor, crack=None))
    other = np.union1d(system.families["axial"], system.families["torsional"])
    other = np.setdiff1d(other, [2, 5])
    k = system.stiffness[np.ix_(other, other)]
    crack = 6 * rotor.crack.element + _AXIAL_TORSION_ELEMENT_DOF
    flex = np.zeros((4, 4))
    present = np.isin(crack, other)
    pos = np.searchsorted(other, crack[present])
    rhs = np.eye(other.size)[:, pos]
    sol = scipy.linalg.solve(k, rhs, assume_a="sym")
    flex[np.ix_(present, present)] = sol[pos, :]
    return flex


def _condensed_change(dk: FloatArray, flex: FloatArray) -> FloatArray:
    """Lateral stiffness change with the crack's axial/torsional coupling condensed quasi-statically.

    ``dK_eff = dK_ll - dK_lo (F^-1 + dK_oo)^-1 dK_ol`` (Woodbury on the intact flexibility ``F`` at the
    element's uz, rz DOFs), exact for axial and torsional modes much stiffer than the bending ones. DOFs held
    by the supports (F = 0 rows) are rigid: their coupling carries no motion and is dropped.
    """
    lat, oth = _LATERAL_ELEMENT_DOF, _AXIAL_TORSION_ELEMENT_DOF
    d_ll = dk[:, lat[:, None], lat[None, :]]
    d_lo = dk[:, lat[:, None], oth[None, :]]
    d_oo = dk[:, oth[:, None], oth[None, :]]
    free = np.abs(np.diag(flex)) > 0.0
    if not free.any():
        return np.asarray(d_ll, dtype=np.float64)
    f_inv = np.linalg.inv(flex[np.ix_(free, free)])
    inner = np.linalg.inv(f_inv[None] + d_oo[:, free][:, :, free])
    coupling = d_lo[:, :, free] @ inner @ np.swapaxes(d_lo[:, :, free], 1, 2)
    return np.asarray(d_ll - coupling, dtype=np.float64)


def _reduced_crack_change(rotor: FERotor, block: ModalBlock, flex: FloatArray, angles: FloatArray) -> FloatArray:
    """V^T dK_eff(Phi_k) V (= M_r^-1 dK_r, the basis being M-orthonormal) per angle, shape (steps, r, r)."""
    rows, local = _crack_rows(rotor, block)
    dk = _condensed_change(_crack_samples(rotor, angles), flex)
    lateral_pos = np.searchsorted(_LATERAL_ELEMENT_DOF, local)
    dk = dk[:, lateral_pos[:, None], lateral_pos[None, :]]
    basis = block.basis[rows, :]
    return np.asarray(basis.T @ dk @ basis, dtype=np.float64)  # per angle (a 3-operand einsum was 30x slower)


def monodromy_multipliers(
    stiffness: FloatArray, damping: FloatArray, gyroscopic: FloatArray, speeds: FloatArray
) -> ComplexArray:
    """Floquet multipliers (n_speeds, 2n) of ``p'' + (D + speed H) p' + S(Phi) p = 0`` over one revolution.

    Parameters
    ----------
    stiffness : ndarray, shape (steps, n, n)
        Mass-normalised stiffness ``S`` at the interval midpoints ``Phi_k = 2 pi (k + 1/2) / steps`` [1/s^2].
    damping, gyroscopic : ndarray, shape (n, n)
        Mass-normalised damping [1/s] and gyroscopic matrix per unit speed [-].
    speeds : ndarray, shape (n_speeds,)
        Spin speeds [rad/s], > 0.
    """
    return np.asarray(np.linalg.eigvals(monodromy_stack(stiffness, damping, gyroscopic, speeds)), dtype=np.complex128)


def _slow_stiffness(block: ModalBlock, change: FloatArray, n_slow: int) -> FloatArray:
    """Stiffness of the n_slow lowest Ritz coordinates with the fast ones condensed statically, per angle.

    The fast coordinates (static corrections, frequencies far above the slow modes) carry the crack's local
    kink; treating them as massless gives ``S = T_ss - T_sf T_ff^-1 T_fs`` with ``T = K_r + dK_r(Phi)``.
    """
    total = block.minv_k[None] + change
    s, f = slice(0, n_slow), slice(n_slow, None)
    if total.shape[1] == n_slow:
        return total
    correction = total[:, s, f] @ np.linalg.solve(total[:, f, f], total[:, f, s])
    return np.asarray(total[:, s, s] - correction, dtype=np.float64)


def run_stability_map(
    rotor: FERotor,
    speeds: npt.ArrayLike,
    depth_ratios: npt.ArrayLike,
    *,
    n_modes: int = 4,
    steps: int = 48,
) -> StabilityMapResult:
    """Floquet stability map of a cracked rotor over spin speed x crack depth.

    Parameters
    ----------
    rotor : FERotor
        Model with a ``crack`` (its position, model and element kind are used; its depth is replaced).
    speeds : array_like, shape (n_speeds,)
        Spin speeds [rad/s], all > 0.
    depth_ratios : array_like, shape (n_depths,)
        Crack depths a / D [-] within the crack element's limit.
    n_modes : int
        Undamped intact modes in the Ritz basis (even: X/Y pairs of an isotropic rotor), >= 2.
    steps : int
        Exponential-midpoint intervals per revolution, >= 4.

    Returns
    -------
    StabilityMapResult
    """
    if rotor.crack is None:
        raise ValueError("run_stability_map needs a rotor with a crack (FERotor.crack)")
    grid = np.asarray(speeds, dtype=np.float64)
    depths = np.asarray(depth_ratios, dtype=np.float64)
    if grid.ndim != 1 or grid.size == 0 or np.any(grid <= 0.0):
        raise ValueError("speeds must be a non-empty 1-D array of values > 0 [rad/s]")
    if depths.ndim != 1 or depths.size == 0:
        raise ValueError("depth_ratios must be a non-empty 1-D array [-]")
    if n_modes < 2 or steps < 4:
        raise ValueError(f"n_modes must be >= 2 and steps >= 4 [-], got {n_modes}, {steps}")
    block = _lateral_block(rotor, n_modes)
    flex = _axial_torsional_flexibility(rotor)
    n_slow = min(n_modes, block.basis.shape[1])
    damping = block.minv_c[:n_slow, :n_slow]
    gyroscopic = block.minv_g[:n_slow, :n_slow]
    angles = 2.0 * np.pi * (np.arange(steps) + 0.5) / steps
    radius = np.empty((depths.size, grid.size))
    for i, depth in enumerate(depths):
        cracked = dataclasses.replace(rotor, crack=dataclasses.replace(rotor.crack, depth_ratio=float(depth)))
        change = _reduced_crack_change(cracked, block, flex, angles)
        stiffness = _slow_stiffness(block, change, n_slow)
        radius[i] = np.abs(monodromy_multipliers(stiffness, damping, gyroscopic, grid)).max(axis=1)
    growth = np.log(radius) * grid[None, :] / (2.0 * np.pi)
    return StabilityMapResult(
        speeds=grid,
        depth_ratios=depths,
        spectral_radius=radius,
        growth_rate=growth,
        unstable=radius > 1.0 + UNSTABLE_MULTIPLIER_TOL,
        model=rotor.crack.model,
    )


@dataclass(frozen=True, slots=True, kw_only=True)
class RotatingFrameResult:
    """Eigenvalues of an open-crack rotor on isotropic supports in the rotating (shaft-fixed) frame.

    Attributes
    ----------
    speeds : ndarray, shape (n_speeds,)
        Spin speeds [rad/s].
    eigenvalues : ndarray of complex, shape (n_speeds, n_modes)
        Rotating-frame eigenvalues with Im >= 0, ascending |lambda| [rad/s]; real ones (the static
        divergence inside an undamped instability band) are included.
    max_real_part : ndarray, shape (n_speeds,)
        Largest real part over all eigenvalues [1/s] (> 0 unstable); equals the Floquet growth rate.
    unstable : ndarray of bool, shape (n_speeds,)
        ``max_real_part > UNSTABLE_REAL_RTOL * max |lambda|``.
    """

    speeds: FloatArray
    eigenvalues: ComplexArray
    max_real_part: FloatArray
    unstable: BoolArray


# Relative real part (to the largest |lambda| of the model) above which a rotating-frame eigenvalue is
# unstable; the eigen-solver's round-off on the undamped system is ~1e-13 of the largest eigenvalue.
UNSTABLE_REAL_RTOL = 1e-10


def _spin_generator(rotor: FERotor) -> FloatArray:
    """S (n_dof x n_dof): d/dPhi of the rotation Q(Phi) of every lateral pair (ux, uy), (rx, ry), pedestals."""
    n = rotor.n_dof
    s = np.zeros((n, n))
    pairs = [(6 * i + a, 6 * i + b) for i in range(rotor.n_nodes) for a, b in ((0, 1), (3, 4))]
    pairs += [(d, d + 1) for d in range(6 * rotor.n_nodes, n, 2)]
    for i, j in pairs:
        s[i, j], s[j, i] = 1.0, -1.0
    return s


def _check_isotropic(mats: tuple[FloatArray, ...], spin: FloatArray, free: npt.NDArray[np.int64]) -> None:
    """Every matrix must commute with the rotation about the axis (isotropic supports and sections)."""
    for mat in mats:
        commutator = (spin @ mat - mat @ spin)[np.ix_(free, free)]
        if np.abs(commutator).max() > 1e-9 * max(np.abs(mat).max(), 1e-300):
            raise ValueError(
                "run_rotating_frame: the rotor is not isotropic (anisotropic bearings, pedestals or sections); "
                "use run_stability_map (Floquet) instead"
            )


def run_rotating_frame(rotor: FERotor, speeds: npt.ArrayLike, *, n_modes: int = 12) -> RotatingFrameResult:
    """Exact stability of an open-crack rotor on isotropic supports, in the rotating frame.

    With ``q = Q(Phi)^T p`` (Q rotates every lateral pair by the shaft angle, ``Q' = Q S``) an isotropic
    rotor whose only anisotropy is an always-open crack, ``K(Phi) = K_iso + Q^T dK_0 Q``, becomes
    time-invariant (Genta, *Dynamics of Rotating Systems*, 2005, sec. 6.4, for the Jeffcott case):

        M p'' + (C + W G - 2 W M S) p' + (K_iso + dK_0 + W^2 M S^2 - W C S - W^2 G S) p = 0,  W = speed,

    so its stability follows from one eigenproblem per speed. Rigid-body motions are removed as in
    ``run_modal``. A breathing crack or anisotropic supports need ``run_stability_map``.

    Parameters
    ----------
    rotor : FERotor
        Model with an ``open`` crack (or none) on isotropic supports.
    speeds : array_like, shape (n_speeds,)
        Spin speeds [rad/s].
    n_modes : int
        Number of eigenvalues (Im >= 0, lowest |lambda|) returned per speed.
    """
    from rotorlab.analyses.modal import _rigid_free_basis

    if rotor.crack is not None and rotor.crack.model != "open":
        raise ValueError(f"run_rotating_frame needs an open crack, got model {rotor.crack.model!r}")
    grid = np.asarray(speeds, dtype=np.float64).ravel()
    system = assemble(rotor, crack_angle=0.0)
    intact = assemble(dataclasses.replace(rotor, crack=None))
    spin = _spin_generator(rotor)
    free = np.setdiff1d(np.arange(rotor.n_dof), system.constrained).astype(np.int64)
    _check_isotropic((intact.mass, intact.stiffness, intact.damping, intact.gyroscopic), spin, free)
    ix = np.ix_(free, free)
    m, k, c, g, s = system.mass[ix], system.stiffness[ix], system.damping[ix], system.gyroscopic[ix], spin[ix]
    basis = _rigid_free_basis(m, k)
    proj = [basis.T @ mat @ basis for mat in (m, k, c, g, m @ s, m @ s @ s, c @ s, g @ s)]
    m_r, k_r, c_r, g_r, ms, mss, cs, gs = proj
    r = m_r.shape[0]
    lams = np.empty((grid.size, min(n_modes, r)), dtype=np.complex128)
    max_real = np.empty(grid.size)
    scale = 0.0
    for i, w in enumerate(grid):
        damp = np.linalg.solve(m_r, c_r + w * g_r - 2.0 * w * ms)
        stiff = np.linalg.solve(m_r, k_r + w * w * mss - w * cs - w * w * gs)
        a = np.block([[np.zeros((r, r)), np.eye(r)], [-stiff, -damp]])
        lam = scipy.linalg.eigvals(a, check_finite=False)
        max_real[i] = lam.real.max()
        scale = max(scale, float(np.abs(lam).max()))
        upper = lam[lam.imag >= -1e-12 * np.abs(lam)]
        lams[i] = upper[np.argsort(np.abs(upper))][: lams.shape[1]]
    return RotatingFrameResult(
        speeds=grid,
        eigenvalues=lams,
        max_real_part=max_real,
        unstable=max_real > UNSTABLE_REAL_RTOL * scale,
    )
