"""Campbell diagram of an FE rotor: modes tracked across speed, critical speeds, unstable speeds.

Mode tracking: at each speed the candidate modes (the tracked count plus a margin) are matched to the tracked
modes of the previous speed by maximising the sum of the modal assurance criterion
``MAC(a, b) = |a^H b|^2 / (|a|^2 |b|^2)`` over complex mode shapes (Hungarian assignment,
``scipy.optimize.linear_sum_assignment``), so a track follows one physical mode through veering and crossings.

Critical speeds: a tracked mode of damped frequency ``w(speed)`` crosses the harmonic line ``h * speed`` where
``w(speed) - h * speed`` changes sign between two speeds of the grid; the crossing is refined by secant
iterations that re-solve the eigenproblem and follow the mode by MAC. Forward and backward crossings are both
returned (with the whirl of the mode there). Speed-independent (axial, torsional) modes are solved once.

A mode is flagged unstable where its damping ratio is below ``-UNSTABLE_ZETA_TOL``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.optimize import linear_sum_assignment

from rotorlab.analyses.modal import (
    ModalBlock,
    modal_quantities,
    prepare_blocks,
    solve_block,
    whirl_direction,
)
from rotorlab.models.fe_rotor import FERotor, assemble

__all__ = ["CampbellResult", "CriticalSpeed", "run_campbell"]

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]

# Round-off of the eigen-solution of an undamped gyroscopic system gives |zeta| ~ 1e-11; real instabilities
# of interest have zeta < -1e-4, so -1e-8 separates the two by three decades either side.
UNSTABLE_ZETA_TOL = 1e-8
# Extra candidate modes considered at each speed so a tracked mode can leave the lowest-n window.
TRACK_MARGIN = 6
# Secant refinement of a crossing stops when the speed changes by less than this fraction.
CRITICAL_SPEED_RTOL = 1e-10
MAX_SECANT_STEPS = 12


@dataclass(frozen=True, slots=True, kw_only=True)
class CriticalSpeed:
    """Crossing of a tracked mode with a harmonic line.

    Attributes
    ----------
    speed : float
        Critical spin speed [rad/s].
    frequency : float
        Damped natural frequency of the mode there, = harmonic * speed [rad/s].
    harmonic : int
        Harmonic order h of the excitation line w = h * speed [-].
    mode : int
        Track index (column of ``CampbellResult.frequencies``).
    whirl : int
        +1 forward, -1 backward, 0 mixed or not lateral.
    kind : str
        DOF family of the mode (lateral, axial, torsional, coupled).
    """

    speed: float
    frequency: float
    harmonic: int
    mode: int
    whirl: int
    kind: str


@dataclass(frozen=True, slots=True, kw_only=True)
class CampbellResult:
    """Tracked modes over a speed grid.

    Attributes
    ----------
    speeds : ndarray, shape (n_speeds,)
        Spin speeds [rad/s].
    frequencies : ndarray, shape (n_speeds, n_modes)
        Damped natural frequency of each tracked mode [rad/s].
    damping_ratios : ndarray, shape (n_speeds, n_modes)
        Damping ratio [-].
    log_decrements : ndarray, shape (n_speeds, n_modes)
        Logarithmic decrement [-].
    whirl : ndarray of int, shape (n_speeds, n_modes)
        +1 forward, -1 backward, 0 mixed or not lateral.
    kinds : tuple of str
        DOF family of each track.
    harmonics : tuple of int
        Harmonic orders of the excitation lines [-].
    critical_speeds : tuple of CriticalSpeed
        All crossings, ascending speed.
    unstable : ndarray of bool, shape (n_speeds, n_modes)
        True where the mode's damping ratio < -UNSTABLE_ZETA_TOL.
    """

    speeds: FloatArray
    frequencies: FloatArray
    damping_ratios: FloatArray
    log_decrements: FloatArray
    whirl: IntArray
    kinds: tuple[str, ...]
    harmonics: tuple[int, ...]
    critical_speeds: tuple[CriticalSpeed, ...]
    unstable: BoolArray

    @property
    def unstable_speeds(self) -> FloatArray:
        """Speeds of the grid at which at least one tracked mode is unstable [rad/s]."""
        return np.asarray(self.speeds[self.unstable.any(axis=1)], dtype=np.float64)


def _mac(a: ComplexArray, b: ComplexArray) -> FloatArray:
    """MAC matrix between the columns of a and b."""
    num = np.abs(a.conj().T @ b) ** 2
    den = np.outer(np.sum(np.abs(a) ** 2, axis=0), np.sum(np.abs(b) ** 2, axis=0))
    return np.asarray(num / np.where(den == 0.0, 1.0, den), dtype=np.float64)


@dataclass(frozen=True, slots=True)
class _Track:
    """Internal: eigenvalues (n_speeds, n_track) and last shapes of one speed-dependent block."""

    lam: ComplexArray
    shapes: list[ComplexArray]


def _track_block(block: ModalBlock, speeds: FloatArray, n_track: int) -> _Track:
    lam0, vec0 = solve_block(block, float(speeds[0]))
    n_track = min(n_track, lam0.size)
    lam = np.empty((speeds.size, n_track), dtype=np.complex128)
    lam[0], prev = lam0[:n_track], vec0[:, :n_track]
    shapes = [prev]
    for i in range(1, speeds.size):
        cand_lam, cand_vec = solve_block(block, float(speeds[i]))
        n_cand = min(n_track + TRACK_MARGIN, cand_lam.size)
        rows, cols = linear_sum_assignment(-_mac(prev, cand_vec[:, :n_cand]))
        pick = cols[np.argsort(rows)]
        lam[i], prev = cand_lam[pick], cand_vec[:, pick]
        shapes.append(prev)
    return _Track(lam=lam, shapes=shapes)


def _refine(
    block: ModalBlock, bracket: tuple[float, float], f: tuple[float, float], ref: ComplexArray, h: int
) -> float:
    """Secant iterations on w(speed) - h speed, following the mode closest (MAC) to ``ref``."""
    (s0, s1), (f0, f1) = bracket, f
    for _ in range(MAX_SECANT_STEPS):
        s2 = s1 - f1 * (s1 - s0) / (f1 - f0) if f1 != f0 else 0.5 * (s0 + s1)
        lam, vec = solve_block(block, s2)
        j = int(np.argmax(_mac(ref[:, None], vec)[0]))
        s0, f0, s1, f1 = s1, f1, s2, float(lam[j].imag) - h * s2
        if abs(s1 - s0) <= CRITICAL_SPEED_RTOL * max(abs(s1), 1.0):
            break
    return s1


def run_campbell(
    rotor: FERotor,
    speeds: npt.ArrayLike,
    harmonics: tuple[int, ...] = (1, 2, 3),
    *,
    n_modes: int = 12,
    refine: bool = True,
) -> CampbellResult:
    """Campbell diagram with mode tracking, critical speeds and instability flags.

    Parameters
    ----------
    rotor : FERotor
        The model.
    speeds : array_like, shape (n_speeds,)
        Increasing spin speeds [rad/s], n_speeds >= 2.
    harmonics : tuple of int
        Orders h >= 1 of the excitation lines w = h * speed [-].
    n_modes : int
        Number of modes tracked (the lowest at the first speed).
    refine : bool
        Refine each crossing by secant iterations (True) or interpolate linearly on the grid (False).

    Returns
    -------
    CampbellResult
    """
    grid = np.asarray(speeds, dtype=np.float64)
    if grid.ndim != 1 or grid.size < 2 or np.any(np.diff(grid) <= 0.0):
        raise ValueError("speeds must be a strictly increasing 1-D array of >= 2 values [rad/s]")
    if any(int(h) != h or h < 1 for h in harmonics):
        raise ValueError(f"harmonics must be integers >= 1 [-], got {harmonics!r}")
    blocks = prepare_blocks(assemble(rotor))
    lam_cols, kinds, owners = [], [], []
    shape_cols: list[list[ComplexArray]] = []
    for b_idx, block in enumerate(blocks):
        if block.speed_dependent:
            track = _track_block(block, grid, n_modes)
            lam_b, shp = track.lam, [np.zeros((rotor.n_dof, track.lam.shape[1]), complex) for _ in grid]
            for i, s in enumerate(track.shapes):
                shp[i][block.dofs] = s
        else:
            lam0, vec0 = solve_block(block, 0.0)
            lam_b = np.tile(lam0[:n_modes], (grid.size, 1))
            full = np.zeros((rotor.n_dof, lam_b.shape[1]), complex)
            full[block.dofs] = vec0[:, :n_modes]
            shp = [full] * grid.size
        lam_cols.append(lam_b)
        shape_cols.append(shp)
        kinds.extend([block.kind] * lam_b.shape[1])
        owners.extend([b_idx] * lam_b.shape[1])
    lam = np.concatenate(lam_cols, axis=1)
    order = np.argsort(lam[0].imag, kind="stable")[:n_modes]
    lam = lam[:, order]
    shapes = [np.concatenate([sc[i] for sc in shape_cols], axis=1)[:, order] for i in range(grid.size)]
    kinds_t = tuple(kinds[j] for j in order)
    nodes = np.arange(rotor.n_nodes)
    whirl = np.stack([whirl_direction(s, 6 * nodes, 6 * nodes + 1) for s in shapes])
    whirl[:, [k not in ("lateral", "coupled") for k in kinds_t]] = 0
    wd, _, zeta, logdec = modal_quantities(lam)
    crit = _critical_speeds(
        grid, wd, whirl, kinds_t, tuple(int(h) for h in harmonics), (blocks, [owners[j] for j in order], shapes), refine
    )
    return CampbellResult(
        speeds=grid,
        frequencies=wd,
        damping_ratios=zeta,
        log_decrements=logdec,
        whirl=whirl,
        kinds=kinds_t,
        harmonics=tuple(int(h) for h in harmonics),
        critical_speeds=crit,
        unstable=zeta < -UNSTABLE_ZETA_TOL,
    )


def _critical_speeds(
    grid: FloatArray,
    wd: FloatArray,
    whirl: IntArray,
    kinds: tuple[str, ...],
    harmonics: tuple[int, ...],
    context: tuple[list[ModalBlock], list[int], list[ComplexArray]],
    refine: bool,
) -> tuple[CriticalSpeed, ...]:
    blocks, owners, shapes = context
    out = []
    for h in harmonics:
        diff = wd - h * grid[:, None]
        for j in range(wd.shape[1]):
            for i in np.nonzero(np.sign(diff[:-1, j]) * np.sign(diff[1:, j]) <= 0)[0]:
                if diff[i, j] == 0.0 and i > 0:
                    continue
                f0, f1 = diff[i, j], diff[i + 1, j]
                speed = grid[i] - f0 * (grid[i + 1] - grid[i]) / (f1 - f0) if f1 != f0 else grid[i]
                block = blocks[owners[j]]
                if refine and block.speed_dependent and f0 != 0.0 and f1 != 0.0:
                    ref = shapes[i][block.dofs, j]
                    speed = _refine(block, (grid[i], grid[i + 1]), (f0, f1), ref, h)
                near = i if abs(speed - grid[i]) <= abs(speed - grid[i + 1]) else i + 1
                out.append(
                    CriticalSpeed(
                        speed=float(speed),
                        frequency=float(h * speed),
                        harmonic=h,
                        mode=j,
                        whirl=int(whirl[near, j]),
                        kind=kinds[j],
                    )
                )
    return tuple(sorted(out, key=lambda c: c.speed))
