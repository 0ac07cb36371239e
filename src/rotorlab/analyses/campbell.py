"""Campbell diagram of an FE rotor: modes tracked across speed, critical speeds, unstable speeds.

Mode tracking: at each speed the candidate modes (the tracked count plus a margin) are matched to the tracked
modes of the previous speed by maximising the sum of the modal assurance criterion
``MAC(a, b) = |a^H b|^2 / (|a|^2 |b|^2)`` over complex mode shapes (Hungarian assignment,
``scipy.optimize.linear_sum_assignment``), so a track follows one physical mode through veering and crossings.

Critical speeds: a tracked mode of damped frequency ``w(speed)`` crosses the harmonic line ``h * speed`` where
``w(speed) - h * speed`` changes sign between two speeds of the grid; the crossing is taken from a quadratic
through three grid points when that agrees with the linear interpolation, else refined by secant iterations
that re-solve the eigenproblem (inverse iteration from the tracked mode). Forward and backward crossings are both
returned (with the whirl of the mode there). Speed-independent (axial, torsional) modes are solved once.

A mode is flagged unstable where its damping ratio is below ``-UNSTABLE_ZETA_TOL``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.optimize import linear_sum_assignment

from rotorlab.analyses.modal import (
    ModalBlock,
    modal_quantities,
    prepare_blocks,
    ritz_basis_size,
    solve_block_reduced,
    solve_block_reduced_at,
    state_matrix,
    undamped_frequencies,
    whirl_direction,
)
from rotorlab.models.fe_rotor import FERotor, assemble

__all__ = ["CampbellResult", "CriticalSpeed", "material_speed_limit", "run_campbell"]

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
# Without refinement of a crossing when the quadratic and linear interpolations of w - h speed on the grid
# agree to this fraction: the quadratic's own error is then smaller still (O(h^3) against O(h^2)).
REFINE_SKIP_RTOL = 1e-9
# Inverse-iteration steps per refinement point: the start is the linear extrapolation of the eigenvalue, and
# each step gains ~ |lambda - guess| / gap; two keep each refined crossing within 1e-8 of the re-solved
# eigenvalue (tests/unit/test_fe_campbell.py).
INVERSE_ITERATIONS = 2
# Fewest modes tracked under a frequency ceiling (max_frequency): one bending pair.
MIN_TRACKED = 2


def material_speed_limit(rotor: FERotor) -> float:
    """Highest spin speed ``run_campbell`` accepts: the surface of a shaft element reaches its bar-wave speed [rad/s].

    ``omega_max = min over elements of sqrt(E / rho) / r_outer``. At that speed the centrifugal hoop stress at
    the axis of a solid shaft, ``(3 + nu) / 8 rho omega^2 r^2`` (Timoshenko & Goodier, rotating disc), is ~0.4 E:
    a strain of 40 %, some 200 x the yield strain of steel, so every real rotor has burst long before, and the
    bound is generous (2.1e5 rad/s, 2 million rpm, for the 50 mm steel shaft of the two-disk preset; the app
    asks at most 628 rad/s). It also keeps ``speed^2`` and ``speed * G`` far from floating-point overflow,
    where the eigen-solutions turn into NaN (near 1.3e154 rad/s). Disks carry no radius or material in the
    model and are not included.
    """
    return min(
        math.sqrt(seg.material.youngs_modulus / seg.material.density) / (0.5 * seg.outer_diameter)
        for seg in rotor.shaft
    )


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
    """Internal: tracked eigenvalues (n_speeds, n_track) and reduced state vectors per speed of one block."""

    lam: ComplexArray
    states: list[ComplexArray]


def _track_block(block: ModalBlock, speeds: FloatArray, n_track: int) -> _Track:
    solved = solve_block_reduced_at(block, speeds)
    lam0, vec0 = solved[0]
    n_track = min(n_track, lam0.size)
    r = block.minv_k.shape[0]
    lam = np.empty((speeds.size, n_track), dtype=np.complex128)
    lam[0], prev = lam0[:n_track], vec0[:, :n_track]
    states = [prev]
    for i in range(1, speeds.size):
        cand_lam, cand_vec = solved[i]
        n_cand = min(n_track + TRACK_MARGIN, cand_lam.size)
        rows, cols = linear_sum_assignment(-_mac(prev[:r], cand_vec[:r, :n_cand]))
        pick = cols[np.argsort(rows)]
        lam[i], prev = cand_lam[pick], cand_vec[:, pick]
        states.append(prev)
    return _Track(lam=lam, states=states)


def _eigen_near(block: ModalBlock, speed: float, guess: complex, vec: ComplexArray) -> tuple[complex, ComplexArray]:
    """Eigenpair of A(speed) nearest ``guess`` by shifted inverse iteration with Rayleigh-quotient updates."""
    a = state_matrix(block, speed).astype(np.complex128)
    eye = np.eye(a.shape[0])
    x = vec / np.linalg.norm(vec)
    lam = guess
    for _ in range(INVERSE_ITERATIONS):
        # a tiny offset keeps the shifted matrix regular once lam has converged to the eigenvalue
        shift = lam * (1.0 + 1e-13) + 1e-13j * abs(lam)
        x = np.linalg.solve(a - shift * eye, x)
        x /= np.linalg.norm(x)
        lam = complex(np.vdot(x, a @ x))
    return lam, x


def _refine(
    block: ModalBlock, grid: tuple[float, float], lam: tuple[complex, complex], vec: ComplexArray, h: int
) -> float:
    """Secant iterations on w(speed) - h speed along one mode, each point by inverse iteration."""
    (s0, s1), (l0, l1) = grid, lam
    f0, f1 = l0.imag - h * s0, l1.imag - h * s1
    x = vec
    for _ in range(MAX_SECANT_STEPS):
        s2 = s1 - f1 * (s1 - s0) / (f1 - f0) if f1 != f0 else 0.5 * (s0 + s1)
        guess = l1 + (l1 - l0) * (s2 - s1) / (s1 - s0) if s1 != s0 else l1
        l2, x = _eigen_near(block, s2, guess, x)
        s0, f0, l0, s1, f1, l1 = s1, f1, l1, s2, l2.imag - h * s2, l2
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
    basis_modes: int | None = -1,
    crack_angle: float = 0.0,
    max_frequency: float | None = None,
) -> CampbellResult:
    """Campbell diagram with mode tracking, critical speeds and instability flags.

    Parameters
    ----------
    rotor : FERotor
        The model.
    speeds : array_like, shape (n_speeds,)
        Increasing spin speeds [rad/s], n_speeds >= 2, finite and of magnitude at most ``material_speed_limit(rotor)``
        (the shaft surface below its bar-wave speed).
    harmonics : tuple of int
        Orders h >= 1 of the excitation lines w = h * speed [-].
    n_modes : int
        Number of modes tracked (the lowest at the first speed).
    refine : bool
        Crossings the grid does not resolve (quadratic and linear interpolation differ by more than
        ``REFINE_SKIP_RTOL``) are refined by secant iterations (True) or left at the linear interpolation
        (False); resolved crossings take the quadratic interpolation either way.
    basis_modes : int or None
        Ritz reduction of each DOF family onto its lowest undamped non-rotating modes plus static corrections
        at the dampers before the speed loop (see ``prepare_blocks``). -1 (default): ``ritz_basis_size``
        modes (those below 3x the highest tracked one's frequency at rest, at least ``n_modes + 4``); None:
        exact, no reduction. On the paper 001 rotor the default changes the tracked frequencies and damping
        ratios by ~1e-10 relative (bound 1e-6 in tests/unit/test_fe_campbell.py), on the two-disk preset at
        6000 rpm by < 7e-5; use None when exactness matters more than speed.

    crack_angle : float
        Shaft angle [rad] at which a crack is frozen (see ``run_modal``).
    max_frequency : float or None
        Frequency ceiling [rad/s], > 0: only the modes whose undamped natural frequency at rest
        (``undamped_frequencies``) is below it are tracked, at most ``n_modes`` and at least ``MIN_TRACKED``
        (and the default Ritz basis shrinks with them). A view that shows frequencies up to f needs the modes
        that can come down into it: a backward mode falls with speed, so a ceiling of a few times f keeps it.
        None (default): ``n_modes``.

    Returns
    -------
    CampbellResult
    """
    grid = np.asarray(speeds, dtype=np.float64)
    if grid.ndim != 1 or grid.size < 2 or np.any(np.diff(grid) <= 0.0):
        raise ValueError("speeds must be a strictly increasing 1-D array of >= 2 values [rad/s]")
    limit = material_speed_limit(rotor)
    if not (np.all(np.isfinite(grid)) and np.max(np.abs(grid)) <= limit):
        raise ValueError(
            f"speeds must be finite and within +-{limit:.6g} [rad/s] (the shaft surface at its bar-wave speed "
            f"sqrt(E / rho)), got {grid[0]!r} to {grid[-1]!r}"
        )
    if any(int(h) != h or h < 1 for h in harmonics):
        raise ValueError(f"harmonics must be integers >= 1 [-], got {harmonics!r}")
    if max_frequency is not None and not (math.isfinite(max_frequency) and max_frequency > 0.0):
        raise ValueError(f"max_frequency must be finite and > 0 [rad/s] or None, got {max_frequency!r}")
    system = assemble(rotor, crack_angle=crack_angle)
    if max_frequency is not None or basis_modes == -1:
        rest = undamped_frequencies(system)
        if max_frequency is not None:
            n_modes = min(n_modes, max(int(np.count_nonzero(rest < max_frequency)), MIN_TRACKED))
        if basis_modes == -1:
            basis_modes = ritz_basis_size(rest, n_modes)
    if basis_modes is not None and basis_modes < n_modes:
        raise ValueError(f"basis_modes must be >= n_modes = {n_modes} [-] or None, got {basis_modes}")
    blocks = prepare_blocks(system, basis_modes=basis_modes)
    tracks = [_block_track(block, grid, n_modes) for block in blocks]
    columns = [(b, c) for b, t in enumerate(tracks) for c in range(t.lam.shape[1])]
    lam = np.concatenate([t.lam for t in tracks], axis=1)
    # tracks ordered by frequency at the first speed; degenerate pairs (isotropic rotor at rest) by the last
    first = np.round(lam[0].imag / np.abs(lam[0]).max(), 9)
    order = np.lexsort((lam[-1].imag, first))[:n_modes]
    lam, columns = lam[:, order], [columns[j] for j in order]
    kinds = tuple(blocks[b].kind for b, _ in columns)
    whirl = _whirl(blocks, tracks, columns, rotor.n_dof, rotor.n_nodes)
    wd, _, zeta, logdec = modal_quantities(lam)
    h_int = tuple(int(h) for h in harmonics)
    crit = _critical_speeds(grid, lam, whirl, kinds, h_int, (blocks, tracks, columns), refine)
    return CampbellResult(
        speeds=grid,
        frequencies=wd,
        damping_ratios=zeta,
        log_decrements=logdec,
        whirl=whirl,
        kinds=kinds,
        harmonics=h_int,
        critical_speeds=crit,
        unstable=zeta < -UNSTABLE_ZETA_TOL,
    )


def _block_track(block: ModalBlock, grid: FloatArray, n_modes: int) -> _Track:
    """Tracked modes of a speed-dependent block; a speed-independent block is solved once."""
    if block.speed_dependent:
        return _track_block(block, grid, n_modes)
    lam0, vec0 = solve_block_reduced(block, 0.0)
    lam0, vec0 = lam0[:n_modes], vec0[:, :n_modes]
    return _Track(lam=np.tile(lam0, (grid.size, 1)), states=[vec0] * grid.size)


def _whirl(
    blocks: list[ModalBlock], tracks: list[_Track], columns: list[tuple[int, int]], n_dof: int, n_nodes: int
) -> IntArray:
    """Whirl of every tracked mode at every speed (0 for axial and torsional families)."""
    n_speeds = tracks[0].lam.shape[0]
    out = np.zeros((n_speeds, len(columns)), dtype=np.int64)
    nodes = np.arange(n_nodes)
    for b, block in enumerate(blocks):
        if block.kind not in ("lateral", "coupled"):
            continue
        sel = [j for j, (bb, _) in enumerate(columns) if bb == b]
        local = [columns[j][1] for j in sel]
        r = block.minv_k.shape[0]
        for i in range(n_speeds):
            full = np.zeros((n_dof, len(sel)), dtype=np.complex128)
            full[block.dofs] = block.basis @ tracks[b].states[i][:r, local]
            out[i, sel] = whirl_direction(full, 6 * nodes, 6 * nodes + 1)
    return out


def _quadratic_root(grid: FloatArray, diff: FloatArray, i: int, linear: float) -> float | None:
    """Root in [grid[i], grid[i+1]] of the parabola through three grid points around the bracket, or None."""
    k = i - 1 if i > 0 else i
    if k + 2 >= grid.size:
        k = grid.size - 3
    if k < 0:
        return None
    coeff = np.polyfit(grid[k : k + 3] - linear, diff[k : k + 3], 2)
    roots = np.roots(coeff) + linear
    real = roots[np.isreal(roots)].real
    inside = real[(real >= grid[i]) & (real <= grid[i + 1])]
    return float(inside[np.argmin(np.abs(inside - linear))]) if inside.size else None


def _critical_speeds(
    grid: FloatArray,
    lam: ComplexArray,
    whirl: IntArray,
    kinds: tuple[str, ...],
    harmonics: tuple[int, ...],
    context: tuple[list[ModalBlock], list[_Track], list[tuple[int, int]]],
    refine: bool,
) -> tuple[CriticalSpeed, ...]:
    """Sign changes of w - h speed on the grid, optionally refined (see module docstring)."""
    blocks, tracks, columns = context
    out = []
    for h in harmonics:
        diff = lam.imag - h * grid[:, None]
        for j in range(lam.shape[1]):
            b, col = columns[j]
            for i in np.nonzero(np.sign(diff[:-1, j]) * np.sign(diff[1:, j]) <= 0)[0]:
                f0, f1 = diff[i, j], diff[i + 1, j]
                if f0 == 0.0 and i > 0:
                    continue
                speed = grid[i] - f0 * (grid[i + 1] - grid[i]) / (f1 - f0) if f1 != f0 else grid[i]
                quadratic = _quadratic_root(grid, diff[:, j], int(i), speed)
                if quadratic is not None and abs(quadratic - speed) <= REFINE_SKIP_RTOL * abs(speed):
                    speed = quadratic  # the grid already resolves the crossing: no eigen-solution needed
                elif refine and blocks[b].speed_dependent and f0 != 0.0 and f1 != 0.0:
                    bracket = (float(grid[i]), float(grid[i + 1]))
                    vec = tracks[b].states[i + 1][:, col]
                    speed = _refine(blocks[b], bracket, (complex(lam[i, j]), complex(lam[i + 1, j])), vec, h)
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
