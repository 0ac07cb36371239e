"""Free vibration, forced response and time response of the cracked de Laval rotor (paper 000).

All three analyses work on the rotating-frame equations of motion (paper eqs. 3.2 and 4.1)

    M q'' + D(omega) q' + S(omega) q = m eps omega^2 + Re(F e^{-i omega t}),     q = (xi, eta, u),

whose coefficients are constant for an open crack at constant speed (``DeLavalRotor.rotating_frame_matrices``).

References
----------
C. A. Papadopoulos, A. D. Dimarogonas, J. Sound Vib. 117(1) (1987) 81-93: eqs. (3.3)-(3.6) free vibration and
Figure 4; (3.7)-(3.8) unbalance response, Figure 5; (3.9)-(3.13) disc-weight response, Figure 6; (4.1)-(4.4)
damped time response, Figure 7. A. Tondl, "Some problems of rotor dynamics" (1965): the instability of the
second kind between the two principal critical speeds of an asymmetric shaft.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import numpy.typing as npt
import scipy.linalg
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

from rotorlab.analyses._small_eig import polynomial_extremes, polynomial_extremes_at
from rotorlab.models.delaval import DeLavalRotor

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]

#: A growth rate counts as unstable above this fraction of the largest |eigenvalue|. Round-off in the 6x6
#: eigenproblem is ~1e-13 relative. Inside the band the growth is ~sqrt((omega - w1)(w2 - omega)), so the
#: threshold moves each edge inwards by (1e-7 |lambda|)^2 / (w2 - w1): 4e-10 relative at a/D = 0.5, 3e-7 at
#: a/D = 0.02 (tests/unit/test_delaval_search.py).
UNSTABLE_RELATIVE_GROWTH = 1e-7
#: Half-width of the local search windows around the predicted axial-bending resonances [-, relative], and
#: their points [-].
AXIAL_SEARCH_HALF_WIDTH, AXIAL_SEARCH_POINTS = 0.05, 129
#: Points across the gap between the two principal critical speeds (plus the same again over that gap widened
#: by BAND_MARGIN on each side) [-]. The band search looks at these windows and at the analysis's own speeds
#: (:func:`_bands`); in a window a band narrower than its spacing is still found: every local maximum of the
#: growth rate on a window's grid that is not unstable is refined by a bounded scalar maximization (_peaks).
BAND_GAP_POINTS, BAND_MARGIN = 65, 0.05
#: Absolute tolerance of that maximization, relative to the speed [-]: the growth is flat (quadratic) at its
#: maximum, so the maximum's value is found to ~(1e-9)^2 relative of its curvature scale.
PEAK_XTOL = 1e-9
#: Local maxima refined per window, the highest first [-]: the growth is smooth, with one or two maxima in a
#: window (the band's hump, a branch crossing), so this only bounds the cost of an unforeseen wiggly case.
PEAKS_PER_WINDOW = 4
#: Round-off of a growth rate, relative to the largest |eigenvalue| [-]: the 6x6 eigenproblem's ~1e-13, with a
#: margin. Undamped, the growth minus the threshold is flat within it, and its wiggles are not refined; the hump
#: of a band about to close rises above its neighbours by ~1e-3 of its height (a 65-point gap window).
GROWTH_ROUND_OFF = 1e-11
#: Line-crossing search: points of the coarse grid over the range, and of the window around each root of the
#: crossing cubic, whose half-width (relative) is CROSSING_WINDOW (see _crossing_grid) [-].
CROSSING_COARSE_POINTS, CROSSING_WINDOW_POINTS, CROSSING_WINDOW = 201, 41, 1e-3
#: Relative bisection tolerance for band edges and critical speeds.
EDGE_RTOL = 1e-10
#: Condition number above which a forced-response system counts as singular (an undamped resonance hit exactly).
SINGULAR_CONDITION = 1e14


def _check_speeds(rotor: DeLavalRotor, speeds: npt.ArrayLike) -> FloatArray:
    arr = np.asarray(speeds, dtype=np.float64)
    if arr.ndim != 1 or arr.size < 2:
        raise ValueError("speeds must be a 1-D array of at least two spin speeds [rad/s]")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0.0):
        raise ValueError("speeds must be finite and >= 0 [rad/s]")
    rotor.check_speed("speeds", float(arr.max()))  # the model's bound (DeLavalRotor.speed_limit)
    if np.any(np.diff(arr) <= 0.0):
        raise ValueError("speeds must be strictly increasing [rad/s]")
    return arr


def _speed_polynomials(rotor: DeLavalRotor) -> tuple[FloatArray, FloatArray]:
    """Coefficients of the velocity and displacement matrices of ``rotating_frame_matrices`` in the speed.

    ``D(omega) = D_0 + omega D_1`` (damping; Coriolis ``2 m omega``) and ``S(omega) = S_0 + omega S_1 +
    omega^2 S_2`` (stiffness; circulatory ``c_i omega``; centrifugal ``-m omega^2`` of the two bending
    directions): shapes (2, 3, 3) [N s/m, kg] and (3, 3, 3) [N/m, N s/m, kg].
    """
    m, c = rotor.mass, rotor.damping_coefficients()
    d = np.zeros((2, 3, 3))
    d[0] = np.diag(c)
    d[1, 0, 1], d[1, 1, 0] = -2.0 * m, 2.0 * m
    s = np.zeros((3, 3, 3))
    s[0] = rotor.stiffness_matrix()
    s[1, 0, 1], s[1, 1, 0] = -c[0], c[1]
    s[2, 0, 0] = s[2, 1, 1] = -m
    return d, s


def _dynamic_stack(rotor: DeLavalRotor, speeds: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Velocity and displacement matrices ``D, S`` of ``rotating_frame_matrices`` for many speeds, (n, 3, 3)."""
    d, s = _speed_polynomials(rotor)
    w = np.asarray(speeds, dtype=float)[:, None, None]
    return d[0] + w * d[1], s[0] + w * (s[1] + w * s[2])


def _state_polynomial(rotor: DeLavalRotor) -> FloatArray:
    """``A_0, A_1, A_2`` of the state matrix of paper eq. (4.4), ``A(omega) = A_0 + omega A_1 + omega^2 A_2``.

    With ``M = m I``, ``A = [[0, I], [-S/m, -D/m]]`` of the polynomials of :func:`_speed_polynomials`. Shape
    (3, 6, 6) (the coefficients of ``omega^0, omega^1, omega^2``).
    """
    d, s = _speed_polynomials(rotor)
    a = np.zeros((3, 6, 6))
    a[0, :3, 3:] = np.eye(3)
    a[:, 3:, :3] = -s / rotor.mass
    a[:2, 3:, 3:] = -d / rotor.mass
    return a


def _state_matrices(rotor: DeLavalRotor, speeds: FloatArray) -> FloatArray:
    """First-order state matrices of paper eq. (4.4), shape (n, 6, 6) [1/s, 1/s^2]."""
    a = _state_polynomial(rotor)
    w = np.asarray(speeds, dtype=float)[:, None, None]
    out: FloatArray = a[0] + w * (a[1] + w * a[2])
    return out


def _above_threshold(real: Any, modulus: Any) -> Any:
    """Largest growth rate ``real`` minus the instability threshold, from the largest ``|eigenvalue|``
    ``modulus`` (> 0: unstable) [1/s]; scalars or arrays."""
    return real - UNSTABLE_RELATIVE_GROWTH * modulus


def _growth_of(lam: npt.NDArray[np.inexact[Any]]) -> FloatArray:
    """:func:`_above_threshold` of eigenvalues ``lam`` (..., 6) [1/s]."""
    out: FloatArray = _above_threshold(lam.real.max(axis=-1), np.abs(lam).max(axis=-1))
    return out


def _extremes(rotor: DeLavalRotor, speeds: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Largest real part and largest modulus of the eigenvalues of the state matrices, per speed [1/s].

    The eigenvalues come from the compiled small-matrix solver (``rotorlab.analyses._small_eig``: ~2 us per
    6 x 6 against ~7 us for LAPACK through numpy), which evaluates ``A(omega)`` itself.
    """
    return polynomial_extremes(_state_polynomial(rotor), speeds)


def _growth(rotor: DeLavalRotor, speeds: FloatArray) -> FloatArray:
    """:func:`_above_threshold` per speed (> 0: unstable) [1/s]."""
    out: FloatArray = _above_threshold(*_extremes(rotor, speeds))
    return out


def _growth_at(poly: FloatArray) -> Callable[[float], float]:
    """The growth at one speed (:func:`_growth`) of the state polynomial ``poly`` (:func:`_state_polynomial`),
    for the searches that evaluate it at many single speeds."""
    extremes = polynomial_extremes_at(poly)

    def growth(speed: float) -> float:
        return float(_above_threshold(*extremes(speed)))

    return growth


# ----------------------------------------------------------------------------------------------- free vibration
@dataclass(frozen=True, slots=True, kw_only=True)
class DeLavalEigenResult:
    """Eigenvalues of the cracked de Laval rotor versus spin speed (paper 000, Figure 4).

    Attributes
    ----------
    speeds : ndarray, shape (n,)
        Spin speeds ``omega`` [rad/s].
    rotating : ndarray of complex, shape (n, 6)
        Rotating-frame eigenvalues ``growth + i lambda_0``, sorted by ``lambda_0`` [rad/s].
    stationary_frequencies : ndarray, shape (n, 6)
        ``lambda = lambda_0 + omega``, the frequencies seen in the stationary frame (Tondl-Dimentberg form) [rad/s].
    growth_rates : ndarray, shape (n, 6)
        Real parts of the eigenvalues [1/s]; positive means unstable.
    unstable : ndarray of bool, shape (n,)
        Whether any eigenvalue grows at that speed.
    physical_branch : ndarray of bool, shape (n, 6)
        True where the curve is the physical whirl of its mode; False on its mirror image (each real mode
        appears twice, at ``+lambda_0`` and ``-lambda_0``; the mirror's stationary frequency is not observed).
    axial_mode : ndarray of bool, shape (n, 6)
        True where the mode is mostly axial (its stationary-frame frequency is ``|lambda_0|``, not
        ``lambda_0 + omega``, since axial motion does not whirl).
    bands : tuple of (float, float)
        Unstable speed intervals within ``[speeds[0], speeds[-1]]`` [rad/s], edges refined by bisection.
    critical_speeds : tuple of float
        Forward critical speeds: crossings of the curves with ``lambda = omega`` (undamped) [rad/s].
    backward_critical_speeds : tuple of float
        Crossings with ``lambda = -omega`` (undamped) [rad/s].
    longitudinal_frequency : float
        Natural frequency of the (mostly) axial mode at rest [rad/s] (paper: 4562 rad/s).
    """

    speeds: FloatArray
    rotating: ComplexArray
    stationary_frequencies: FloatArray
    growth_rates: FloatArray
    unstable: npt.NDArray[np.bool_]
    physical_branch: npt.NDArray[np.bool_]
    axial_mode: npt.NDArray[np.bool_]
    bands: tuple[tuple[float, float], ...]
    critical_speeds: tuple[float, ...]
    backward_critical_speeds: tuple[float, ...]
    longitudinal_frequency: float


def _runs(flags: npt.NDArray[np.bool_]) -> list[tuple[int, int]]:
    """Index ranges ``(first, last)`` of the consecutive True runs of ``flags``."""
    padded = np.concatenate([[False], flags, [False]]).astype(np.int8)
    change = np.flatnonzero(np.diff(padded))
    return [(int(i), int(j) - 1) for i, j in zip(change[::2], change[1::2], strict=True)]


def _band_windows(rotor: DeLavalRotor, lo: float, hi: float) -> list[FloatArray]:
    """The speeds of the windows where the bands of this model open, within ``[lo, hi]`` [rad/s].

    The instability of the second kind lies between the two principal critical speeds (its exact undamped
    edges; external damping narrows it from inside), so one window spans that gap (and one the gap widened by
    BAND_MARGIN), at any crack depth however narrow the gap; the combination resonances with the axial mode
    (``axial -+ bending`` and half the axial frequency) get windows of their own. :func:`_peaks` refines the
    local maxima of each window.
    """
    w1, w2 = principal_critical_speeds(rotor)
    spans = [(w1, w2, BAND_GAP_POINTS), (w1 * (1 - BAND_MARGIN), w2 * (1 + BAND_MARGIN), BAND_GAP_POINTS)]
    axial = longitudinal_frequency(rotor)
    for centre in sorted({axial - w1, axial + w1, axial - w2, axial + w2, 0.5 * axial}):
        half = AXIAL_SEARCH_HALF_WIDTH * centre
        spans.append((centre - half, centre + half, AXIAL_SEARCH_POINTS))
    windows = []
    for a, b, n in spans:
        a, b = max(lo, a), min(hi, b)
        if b > a:
            windows.append(np.linspace(a, b, n))
    return windows


def _peaks(
    rotor: DeLavalRotor,
    windows: list[FloatArray],
    grid: FloatArray,
    growth: FloatArray,
    growth_at: Callable[[float], float],
) -> list[tuple[float, float]]:
    """Unstable speeds that the grid steps over: the local maxima of the growth within each window, refined.

    A band that has nearly closed (a damping just below the one that suppresses it, or a shallow crack's narrow
    combination resonance) can be narrower than a window's spacing: then none of its grid points is unstable,
    but the growth has a local maximum on the grid next to it. The PEAKS_PER_WINDOW highest local maxima of
    each window that are not unstable (and rise above round-off) are refined by a bounded maximization between
    their neighbours.

    Returns
    -------
    list of (float, float)
        The unstable maxima found: speed [rad/s] and growth above the threshold [1/s] (> 0), where
        ``growth_at`` is ``rotor``'s (:func:`_growth_at` of its state polynomial).
    """
    found = []
    noise = GROWTH_ROUND_OFF * (longitudinal_frequency(rotor) + float(grid[-1]))  # ~ the largest |eigenvalue|
    for window in windows:
        inside = np.flatnonzero((grid >= window[0]) & (grid <= window[-1]))
        g = growth[inside]
        mid, left, right = g[1:-1], g[:-2], g[2:]
        rises = mid - np.minimum(left, right) > noise  # not a wiggle of round-off on a flat stretch
        maxima = np.flatnonzero((mid > left) & (mid >= right) & (mid <= 0.0) & rises) + 1
        for k in maxima[np.argsort(g[maxima])[::-1][:PEAKS_PER_WINDOW]]:
            a, b = float(grid[inside[k - 1]]), float(grid[inside[k + 1]])
            best = minimize_scalar(
                lambda w: -growth_at(w), bounds=(a, b), method="bounded", options={"xatol": PEAK_XTOL * b}
            )
            if -best.fun > 0.0:
                found.append((float(best.x), float(-best.fun)))
    return found


def _bands(rotor: DeLavalRotor, speeds: FloatArray, growth: FloatArray) -> tuple[tuple[float, float], ...]:
    """The unstable speed ranges within ``[speeds[0], speeds[-1]]``, edges by bisection [rad/s].

    The search looks at the analysis's own ``speeds`` (whose :func:`_growth` the caller has, ``growth``: a band
    as wide as their spacing shows on them) and at the windows of :func:`_band_windows`, where a band of this
    model opens however narrow it is (refined by :func:`_peaks`).
    """
    lo, hi = float(speeds[0]), float(speeds[-1])
    windows = _band_windows(rotor, lo, hi)
    extra = np.setdiff1d(np.concatenate([speeds[:0], *windows]), speeds)  # window speeds not already solved
    poly = _state_polynomial(rotor)
    grid = np.concatenate([speeds, extra])
    growth = np.concatenate([growth, _above_threshold(*polynomial_extremes(poly, extra))])
    order = np.argsort(grid, kind="stable")
    grid, growth = grid[order], growth[order]
    growth_at = _growth_at(poly)
    peaks = _peaks(rotor, windows, grid, growth, growth_at)
    if peaks:
        at, values = zip(*peaks, strict=True)
        grid, growth = np.concatenate([grid, at]), np.concatenate([growth, values])
        order = np.argsort(grid, kind="stable")
        grid, growth = grid[order], growth[order]
    bands = []
    for i, j in _runs(growth > 0.0):
        left = lo if i == 0 else _bisect(growth_at, grid[i - 1], grid[i])
        right = hi if j == grid.size - 1 else _bisect(growth_at, grid[j], grid[j + 1])
        bands.append((left, right))
    return tuple(bands)


def _bisect(f: Callable[[float], float], a: float, b: float) -> float:
    return float(brentq(f, float(a), float(b), rtol=EDGE_RTOL, xtol=1e-12))


def _line_matrices(rotor: DeLavalRotor, speeds: FloatArray, order: float) -> ComplexArray:
    """Undamped dynamic matrices for a stationary-frame whirl at ``order * speed``, (n, 3, 3) [N/m].

    The rotating-frame frequency is ``lambda_0 = (order - 1) omega``; the matrices are Hermitian, so their
    determinants are real.
    """
    velocity, displacement = _dynamic_stack(rotor, speeds)
    s = (1j * (order - 1.0) * speeds)[:, None, None]
    return np.asarray(rotor.mass * np.eye(3) * s**2 + velocity * s + displacement, dtype=np.complex128)


def _whirls_as(rotor: DeLavalRotor, speed: float, order: float) -> bool:
    """Whether the null vector at a line crossing whirls as a bending mode at ``order * speed``.

    A real motion ``Re(v e^{st})`` has the complex lateral coordinate ``xi + i eta`` made of ``(v_xi + i v_eta)
    e^{st}`` and ``(v_xi - i v_eta)^* e^{s^* t}``; the crossing is physical when the first part dominates (the
    second is the mirror branch of the Tondl-Dimentberg diagram) and the mode is not mostly axial.
    """
    if order == 1.0:  # static in the rotating frame = synchronous forward whirl, whatever the vector
        return True
    _, _, vh = np.linalg.svd(_line_matrices(rotor, np.array([speed]), order)[0])
    v = vh[-1].conj()
    own, mirror = abs(v[0] + 1j * v[1]), abs(v[0] - 1j * v[1])
    return bool(own > mirror and own**2 + mirror**2 > abs(v[2]) ** 2)


def line_crossings(
    rotor: DeLavalRotor, order: float, lo: float, hi: float, *, bending_only: bool = True
) -> tuple[float, ...]:
    """Speeds in ``[lo, hi]`` where an undamped eigenvalue curve crosses ``lambda = order * omega`` [rad/s].

    Parameters
    ----------
    rotor : DeLavalRotor
        The rotor; its damping is ignored (crossings of the undamped curves, the usual critical-speed definition).
    order : float
        Harmonic line in the stationary frame, e.g. 1 (forward 1X), -1 (backward 1X), 2 (forward 2X), 0 (a static
        load such as the disc weight) [-].
    lo, hi : float
        Speed range [rad/s].
    bending_only : bool
        Keep only crossings of physical bending whirls (leave out mirror branches and the axial mode), as for
        critical speeds; False keeps every speed where the response to an ``order``-X load is unbounded.

    Returns
    -------
    tuple of float
        Crossing speeds, ascending [rad/s].
    """
    undamped = dataclasses.replace(rotor, damping_ratio=0.0)
    grid = _crossing_grid(undamped, order, lo, hi)
    # Track the sorted eigenvalues of the Hermitian matrices rather than their determinant, so that a double
    # root (the isotropic rotor's two coincident critical speeds) is found as two sign changes, not missed.
    vals = np.linalg.eigvalsh(_line_matrices(undamped, grid, order))
    roots: list[float] = []
    for col in range(3):

        def f(w: float, col: int = col) -> float:
            return float(np.linalg.eigvalsh(_line_matrices(undamped, np.array([w]), order)[0])[col])

        v = vals[:, col]
        roots.extend(_bisect(f, grid[k], grid[k + 1]) for k in np.flatnonzero(v[:-1] * v[1:] < 0))
        roots.extend(float(grid[k]) for k in np.flatnonzero(v == 0.0))
    kept = sorted(r for r in roots if r > 0.0 and (not bending_only or _whirls_as(undamped, r, order)))
    unique = [r for i, r in enumerate(kept) if i == 0 or r - kept[i - 1] > 1e-9 * r]
    return tuple(unique)


def _crossing_grid(undamped: DeLavalRotor, order: float, lo: float, hi: float) -> FloatArray:
    """Speeds at which :func:`line_crossings` looks for sign changes: a coarse grid plus a dense window around
    each root of the crossing cubic, instead of a dense grid over the whole range.

    Undamped, every entry of ``H = m s^2 I + D s + S`` with ``s = i (order - 1) omega`` is affine in ``omega^2``
    (``s^2`` and the Coriolis term ``D s`` are, ``S = K - m omega^2 diag(1, 1, 0)`` is), so ``det H`` is a real
    cubic in ``omega^2``: four determinants give its coefficients and its roots locate every crossing. Round-off
    moves a root by up to ~1e-6 relative (a double root splits into a pair, possibly complex), so the roots only
    centre windows of CROSSING_WINDOW half-width; the crossings themselves are the sign changes of the
    eigenvalues on the grid, refined by bisection, as exact as before.
    """
    grid = [np.linspace(lo, hi, CROSSING_COARSE_POINTS)]
    scale = max(hi, 1e-12) ** 2  # omega^2 = scale * t, t in [0, 1] over the range: coefficients of similar size
    nodes = np.array([0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0])
    speeds = np.sqrt(nodes * scale)
    values = np.linalg.det(_line_matrices(undamped, speeds, order)).real
    coeffs = np.linalg.solve(np.vander(nodes, 4), values)  # highest power first
    coeffs[np.abs(coeffs) < 1e-13 * np.abs(coeffs).max(initial=0.0)] = 0.0  # e.g. the forward line: a quadratic
    nonzero = np.flatnonzero(coeffs)
    if nonzero.size and nonzero[0] < 3:
        for root in np.roots(coeffs[nonzero[0] :]):
            if root.real > 0.0 and abs(root.imag) <= CROSSING_WINDOW * root.real:
                centre = math.sqrt(root.real * scale)
                a, b = max(lo, centre * (1 - CROSSING_WINDOW)), min(hi, centre * (1 + CROSSING_WINDOW))
                if b > a:
                    grid.append(np.linspace(a, b, CROSSING_WINDOW_POINTS))
    return np.unique(np.concatenate(grid))


def principal_critical_speeds(rotor: DeLavalRotor) -> FloatArray:
    """The two forward critical speeds ``sqrt(k_i / m)`` of the condensed bending stiffness [rad/s].

    At a forward critical speed the rotating-frame eigenvalue is zero, so the axial inertia drops out and the axial
    DOF condenses statically: ``K_b = K_bb - K_bu K_uu^-1 K_ub``. These are also the exact edges of the undamped
    instability of the second kind (Tondl).
    """
    k = rotor.stiffness_matrix()
    condensed = k[:2, :2] - np.outer(k[:2, 2], k[2, :2]) / k[2, 2]
    return np.sqrt(np.linalg.eigvalsh(condensed) / rotor.mass)


def longitudinal_frequency(rotor: DeLavalRotor) -> float:
    """Natural frequency of the axial mode of the non-rotating rotor, ``sqrt(max eig(K) / m)`` [rad/s]."""
    return float(np.sqrt(np.linalg.eigvalsh(rotor.stiffness_matrix())[-1] / rotor.mass))


def run_delaval_eigen(rotor: DeLavalRotor, speeds: npt.ArrayLike) -> DeLavalEigenResult:
    """Eigenvalues versus speed, instability bands and critical speeds (paper 000 eqs. 3.3-3.6, Figure 4).

    Parameters
    ----------
    rotor : DeLavalRotor
        The rotor (its damping, if any, is included in the eigenvalues and the bands).
    speeds : array_like, shape (n,)
        Strictly increasing spin speeds [rad/s], n >= 2, within ``[0, rotor.speed_limit]``.

    Returns
    -------
    DeLavalEigenResult

    Examples
    --------
    >>> from rotorlab.models.delaval import DeLavalRotor
    >>> res = run_delaval_eigen(DeLavalRotor(crack_depth=0.5), [0.0, 100.0, 150.0, 200.0])
    >>> lo, hi = res.bands[0]
    >>> bool(140 < lo < hi < 160)
    True
    """
    w = _check_speeds(rotor, speeds)
    lam, vec = np.linalg.eig(_state_matrices(rotor, w))
    order = np.argsort(lam.imag + 1e-9 * lam.real, axis=1)
    lam = np.take_along_axis(lam, order, axis=1)
    vec = np.take_along_axis(vec, order[:, None, :], axis=2)
    own = np.abs(vec[:, 0] + 1j * vec[:, 1])  # lateral part whirling at +lambda_0 in the rotating frame
    mirror = np.abs(vec[:, 0] - 1j * vec[:, 1])
    growth = lam.real.copy()
    above = _growth_of(lam)  # an eigenvalue grows faster than the threshold where this is > 0
    lo, hi = float(w[0]), float(w[-1])
    return DeLavalEigenResult(
        speeds=w,
        rotating=lam,
        stationary_frequencies=lam.imag + w[:, None],
        growth_rates=growth,
        unstable=above > 0.0,
        physical_branch=own >= mirror,
        axial_mode=np.abs(vec[:, 2]) ** 2 > own**2 + mirror**2,
        bands=_bands(rotor, w, above),
        critical_speeds=line_crossings(rotor, 1.0, lo, hi),
        backward_critical_speeds=line_crossings(rotor, -1.0, lo, hi),
        longitudinal_frequency=longitudinal_frequency(rotor),
    )


def run_delaval_stability(
    rotor: DeLavalRotor, speeds: npt.ArrayLike
) -> tuple[FloatArray, tuple[tuple[float, float], ...]]:
    """What a stability map needs of :func:`run_delaval_eigen`, at about a fifth of its cost.

    Parameters
    ----------
    rotor : DeLavalRotor
        The rotor (crack depth, damping).
    speeds : array_like
        Spin speeds, ascending [rad/s].

    Returns
    -------
    growth : ndarray, shape (n,)
        Largest real part of the eigenvalues at each speed [1/s]; equals
        ``run_delaval_eigen(rotor, speeds).growth_rates.max(axis=1)`` to round-off (eigenvalues without
        eigenvectors, from the compiled small-matrix solver; ~1e-16 of the largest ``|lambda|``).
    bands : tuple of (float, float)
        Unstable speed ranges [rad/s], as ``run_delaval_eigen(...).bands`` (edges by bisection). The critical
        speeds, the branch classification and the longitudinal eigenvalue are not computed.
    """
    w = _check_speeds(rotor, speeds)
    growth, modulus = _extremes(rotor, w)
    return growth, _bands(rotor, w, _above_threshold(growth, modulus))


# ----------------------------------------------------------------------------------------------- forced response
@dataclass(frozen=True, slots=True, kw_only=True)
class DeLavalForcedResult:
    """Steady unbalance and disc-weight response versus speed (paper 000, Figures 5 and 6).

    Attributes
    ----------
    speeds : ndarray, shape (n,)
        Spin speeds [rad/s].
    unbalance : ndarray, shape (n, 3)
        Amplitudes of ``(xi, eta, u)`` under unbalance alone [m] (constant in the rotating frame, eq. 3.8:
        a circular forward whirl plus a static axial offset in the stationary frame).
    gravity : ndarray, shape (n, 3)
        Amplitudes of ``(xi, eta, u)`` under the disc weight alone [m] (harmonic at ``omega`` in the rotating
        frame, eqs. 3.10-3.11); zero when the rotor's ``gravity`` is off.
    unbalance_phasor, gravity_phasor : ndarray of complex, shape (n, 3)
        The complex responses themselves [m].
    subcritical_speed : float
        ``omega_s = w1 w2 / sqrt(2 (w1^2 + w2^2))`` of eq. (3.13) from the principal critical speeds [rad/s]
        (exact for the two bending DOF; the axial coupling moves the true resonance by ~1e-6 relative).
    longitudinal_speed : float
        Speed of the second gravity resonance, caused by the coupling: the axial mode, with the bending DOF
        responding quasi-statically, meets the rotating-frame forcing frequency omega [rad/s]. Slightly below the
        longitudinal eigenvalue at rest (0.15 % for the paper's rotor).
    gravity_resonances : tuple of float
        All speeds up to 1.2 x the longitudinal eigenvalue where the undamped disc-weight response is unbounded
        [rad/s].
    unstable : ndarray of bool, shape (n,)
        Speeds where the rotor is unstable: the free vibration grows, so the steady amplitudes there are formal
        solutions that the rotor never settles on (the shaded bands of the eigenvalue diagram).
    """

    speeds: FloatArray
    unbalance: FloatArray
    gravity: FloatArray
    unbalance_phasor: ComplexArray
    gravity_phasor: ComplexArray
    subcritical_speed: float
    longitudinal_speed: float
    gravity_resonances: tuple[float, ...]
    unstable: npt.NDArray[np.bool_]


def run_delaval_forced(rotor: DeLavalRotor, speeds: npt.ArrayLike) -> DeLavalForcedResult:
    """Unbalance (eqs. 3.7-3.8) and disc-weight (eqs. 3.9-3.12) response amplitudes versus speed.

    At an undamped resonance the response is unbounded; such speeds give ``inf`` amplitudes rather than raising.

    Parameters
    ----------
    rotor : DeLavalRotor
        The rotor (damping included, paper eq. 4.1).
    speeds : array_like, shape (n,)
        Strictly increasing spin speeds [rad/s], within ``[0, rotor.speed_limit]``.

    Returns
    -------
    DeLavalForcedResult
    """
    w = _check_speeds(rotor, speeds)
    velocity, displacement = _dynamic_stack(rotor, w)
    eps1, eps2 = rotor.eccentricities
    f_unb = rotor.mass * w[:, None] ** 2 * np.array([eps1, eps2, 0.0])
    unb = _solve_stack(displacement.astype(np.complex128), f_unb)
    s = (-1j * w)[:, None, None]
    dynamic = np.asarray(rotor.mass * np.eye(3) * s**2 + velocity * s + displacement, dtype=np.complex128)
    grav = _solve_stack(dynamic, rotor.gravity_phasor())
    w1, w2 = principal_critical_speeds(rotor)
    w_axial = longitudinal_frequency(rotor)
    resonances = line_crossings(rotor, 0.0, 1e-6 * w_axial, 1.2 * w_axial, bending_only=False)
    return DeLavalForcedResult(
        speeds=w,
        unbalance=np.abs(unb),
        gravity=np.abs(grav),
        unbalance_phasor=unb,
        gravity_phasor=grav,
        subcritical_speed=float(w1 * w2 / math.sqrt(2.0 * (w1**2 + w2**2))),
        longitudinal_speed=min(resonances, key=lambda r: abs(r - w_axial), default=w_axial),
        gravity_resonances=resonances,
        unstable=_growth(rotor, w) > 0.0,
    )


def _solve(matrix: npt.ArrayLike, rhs: npt.ArrayLike) -> ComplexArray:
    """Solve one 3x3 system; ``inf`` where it is singular (an undamped resonance) [m]."""
    out: ComplexArray = _solve_stack(np.asarray(matrix, dtype=np.complex128)[None], np.asarray(rhs))[0]
    return out


def _solve_stack(matrices: ComplexArray, rhs: npt.ArrayLike) -> ComplexArray:
    """Solve ``A_k x_k = b_k`` for a stack (n, 3, 3); rows whose matrix is singular to round-off give ``inf``."""
    b = np.broadcast_to(np.asarray(rhs, dtype=np.complex128), matrices.shape[:2]).copy()
    out = np.zeros_like(b)
    nonzero = np.any(b != 0.0, axis=1)
    if not nonzero.any():
        return out
    cond = np.linalg.cond(matrices[nonzero])
    ok = np.zeros_like(nonzero)
    ok[nonzero] = cond < SINGULAR_CONDITION
    out[ok] = np.linalg.solve(matrices[ok], b[ok][..., None])[..., 0]
    out[nonzero & ~ok] = np.inf
    return out


# ----------------------------------------------------------------------------------------------- time response
@dataclass(frozen=True, slots=True, kw_only=True)
class DeLavalTimeResult:
    """Damped time response of the disc centre (paper 000 eqs. 4.1-4.4, Figure 7).

    Attributes
    ----------
    t : ndarray, shape (m,)
        Time [s].
    xi, eta, u : ndarray, shape (m,)
        Rotating-frame displacements [m].
    x, y, z : ndarray, shape (m,)
        Stationary-frame displacements of the disc centre [m]: ``x`` along gravity, ``z = u`` axial.
    speed : float
        Spin speed [rad/s].
    unstable : bool
        Whether the rotor is unstable at this speed (the response grows without bound).
    method : str
        ``"exact"`` (matrix exponential of the augmented linear system) or the scipy Runge-Kutta method used.
    """

    t: FloatArray
    xi: FloatArray
    eta: FloatArray
    u: FloatArray
    x: FloatArray
    y: FloatArray
    z: FloatArray
    speed: float
    unstable: bool
    method: str


TimeMethod = Literal["exact", "RK45", "DOP853"]


def _augmented_matrix(rotor: DeLavalRotor, speed: float) -> FloatArray:
    """9x9 generator of ``z = (q, q', 1, cos wt, sin wt)``: forcing becomes part of a homogeneous linear system."""
    f0 = rotor.unbalance_force(speed) / rotor.mass
    fg = rotor.gravity_phasor() / rotor.mass  # Re(F e^{-iwt}) = Re(F) cos wt + Im(F) sin wt
    z = np.zeros((9, 9))
    z[:6, :6] = _state_matrices(rotor, np.array([speed]))[0]
    z[3:6, 6] = f0
    z[3:6, 7] = fg.real
    z[3:6, 8] = fg.imag
    z[7, 8] = -speed
    z[8, 7] = speed
    return z


def _integrate_exact(rotor: DeLavalRotor, speed: float, t: FloatArray, x0: FloatArray) -> FloatArray:
    step = scipy.linalg.expm(_augmented_matrix(rotor, speed) * (t[1] - t[0]))
    out = np.empty((t.size, 9))
    out[0] = np.concatenate([x0, [1.0, 1.0, 0.0]])
    for k in range(1, t.size):
        out[k] = step @ out[k - 1]
    return out[:, :6]


def _integrate_rk(
    rotor: DeLavalRotor, speed: float, t: FloatArray, x0: FloatArray, method: str, rtol: float
) -> FloatArray:
    gen = _augmented_matrix(rotor, speed)
    a, b0, bc, bs = gen[:6, :6], gen[:6, 6], gen[:6, 7], gen[:6, 8]

    def rhs(time: float, x: FloatArray) -> FloatArray:
        out: FloatArray = a @ x + b0 + bc * math.cos(speed * time) + bs * math.sin(speed * time)
        return out

    scale = max(float(np.abs(x0).max()), 1e-12)
    sol = solve_ivp(rhs, (t[0], t[-1]), x0, method=method, t_eval=t, rtol=rtol, atol=rtol * scale * 1e-3)
    if not sol.success:
        raise RuntimeError(f"time integration failed: {sol.message}")
    y: FloatArray = sol.y.T
    return y


def steady_state(rotor: DeLavalRotor, speed: float) -> FloatArray:
    """Rotating-frame state ``(q, q')`` at ``t = 0`` of the periodic steady response [m, m/s].

    Raises
    ------
    ValueError
        At an undamped resonance, where no bounded steady state exists, or for a speed outside
        ``[0, rotor.speed_limit]``.
    """
    rotor.check_speed("speed", speed)
    mass, velocity, displacement = rotor.rotating_frame_matrices(speed)
    q_unb = _solve(displacement, rotor.unbalance_force(speed))
    s = -1j * speed
    q_g = _solve(mass * s**2 + velocity * s + displacement, rotor.gravity_phasor())
    q = q_unb + q_g
    if not np.all(np.isfinite(q)):
        raise ValueError(f"no bounded steady state at speed {speed} rad/s (undamped resonance)")
    return np.concatenate([q.real, (s * q_g).real])


def run_delaval_time(
    rotor: DeLavalRotor,
    speed: float,
    duration: float,
    *,
    n_samples: int = 2001,
    start: Literal["rest", "steady"] = "rest",
    method: TimeMethod = "exact",
    rtol: float = 1e-9,
) -> DeLavalTimeResult:
    """Time response at constant speed, in the rotating and the stationary frame (paper 000 section 4).

    Parameters
    ----------
    rotor : DeLavalRotor
        The rotor.
    speed : float
        Constant spin speed [rad/s], 0 <= speed <= ``rotor.speed_limit`` (100 x the axial frequency at rest).
    duration : float
        Simulated time [s], > 0.
    n_samples : int
        Number of equally spaced output samples including ``t = 0`` [-], 2 <= n <= 200 000.
    start : {"rest", "steady"}
        Initial state: at rest at the undeflected position, or on the periodic steady response.
    method : {"exact", "RK45", "DOP853"}
        ``"exact"`` propagates the augmented linear system with its matrix exponential (exact to round-off, the
        default); the Runge-Kutta methods integrate paper eq. (4.4) with scipy, as the paper did.
    rtol : float
        Relative tolerance of the Runge-Kutta methods [-].

    Returns
    -------
    DeLavalTimeResult
    """
    rotor.check_speed("speed", speed)
    if not (math.isfinite(duration) and duration > 0.0):
        raise ValueError(f"duration must be finite and > 0 [s], got {duration!r}")
    if not 2 <= n_samples <= 200_000:
        raise ValueError(f"n_samples must be in [2, 200000] [-], got {n_samples!r}")
    t = np.linspace(0.0, duration, n_samples)
    x0 = steady_state(rotor, speed) if start == "steady" else np.zeros(6)
    if method == "exact":
        states = _integrate_exact(rotor, speed, t, x0)
    elif method in ("RK45", "DOP853"):
        states = _integrate_rk(rotor, speed, t, x0, method, rtol)
    else:
        raise ValueError(f"method must be 'exact', 'RK45' or 'DOP853', got {method!r}")
    xi, eta, u = states[:, 0], states[:, 1], states[:, 2]
    phi = speed * t
    cos, sin = np.cos(phi), np.sin(phi)
    return DeLavalTimeResult(
        t=t,
        xi=xi,
        eta=eta,
        u=u,
        x=xi * cos - eta * sin,
        y=xi * sin + eta * cos,
        z=u.copy(),
        speed=float(speed),
        unstable=bool(_growth(rotor, np.array([float(speed)]))[0] > 0.0),
        method=method,
    )
