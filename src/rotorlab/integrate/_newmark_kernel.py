"""numba kernel of the HHT-alpha stepping loop for a prescribed spin and an angle-only local stiffness.

It replaces, for a chunk of steps whose loads ``F``, speeds and local blocks ``dK`` are precomputed (vectorised)
by the caller, the readable Python loop ``_Stepper.step_prescribed`` of :mod:`rotorlab.integrate.newmark`
(same equations); ``tests/unit/test_newmark.py::test_compiled_and_python_loops_agree`` checks that both give
the same history to rounding.

Linear algebra without a factorisation per step. The effective matrix is
``K*(W, dK) = B + W G_s + ap L^T dK L``. The kernel keeps the inverse of ``B_ref = B + W_ref G_s + ap L^T
dK_ref L`` (refreshed rarely) and solves exactly:

* the local change ``ap L^T (dK - dK_ref) L`` (rank ``p``) by the Sherman-Morrison-Woodbury identity
  (a ``p x p`` solve);
* the speed change ``(W - W_ref) G_s`` by defect correction ``x <- W^-1 (r - (W - W_ref) G_s x)``, iterated to
  rounding (``_DEFECT_RTOL``). Its contraction is ``|W - W_ref| gamma h ||M^-1 G||``; the inverse is refreshed
  when the iteration needs more than ``_MAX_DEFECT`` sweeps.

Matrix-vector products are explicit loops: the matrices are small (n < ~200) and a threaded BLAS call per
product costs more than the product on a shared 2-core machine.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from numba import njit

FloatArray = npt.NDArray[np.float64]

#: Defect-correction convergence: relative max-norm change [-] (a few ulps of the solution).
_DEFECT_RTOL = 1e-14
#: Sweeps of defect correction before the step gives up and solves with a refreshed inverse.
_MAX_DEFECT = 8


def refresh_sweeps(n: int) -> int:
    """Sweep count of a step that triggers a refresh of the reference inverse for the next steps.

    Cost balance: a refresh (an n x n inverse) costs about n/8 sweeps' worth of matrix-vector products for
    small n, and much more once LAPACK goes multi-threaded on a loaded machine; measured on the paper 001 rotor
    (benchmarks/bench_transient.py), 3 is best for reduced models (n ~ 20) and 5 for the full one (n = 65).
    """
    return 3 if n <= 48 else 5


@njit(cache=True, fastmath={"reassoc", "contract"})
def _mv(a, x):  # type: ignore[no-untyped-def]
    """``a @ x``; reassociation lets the row sums vectorise (SIMD), changing only rounding."""
    n, m = a.shape
    out = np.empty(n)
    for i in range(n):
        s = 0.0
        for j in range(m):
            s += a[i, j] * x[j]
        out[i] = s
    return out


@njit(cache=True)
def _refresh(base, gyro_s, lmap, dk, ap, speed):  # type: ignore[no-untyped-def]
    """Inverse of the effective matrix at (speed, dk), Z = inv L^T and S = L Z."""
    mat = base + speed * gyro_s + ap * (lmap.T @ (dk @ lmap))
    inv = np.linalg.inv(mat)
    z = np.ascontiguousarray(inv @ lmap.T)
    return np.ascontiguousarray(inv), z, np.ascontiguousarray(lmap @ z)


@njit(cache=True)
def _pivot(a, b, col):  # type: ignore[no-untyped-def]
    """Swap into row ``col`` the row of largest ``|a[r, col]|``, ``r >= col`` (in ``a`` and ``b``)."""
    piv = col
    for r in range(col + 1, a.shape[0]):
        if abs(a[r, col]) > abs(a[piv, col]):
            piv = r
    if piv != col:
        for j in range(a.shape[0]):
            a[col, j], a[piv, j] = a[piv, j], a[col, j]
            b[col, j], b[piv, j] = b[piv, j], b[col, j]


@njit(cache=True)
def _solve_small(a, b):  # type: ignore[no-untyped-def]
    """``a^-1 b`` for small square ``a`` by Gaussian elimination with partial pivoting (``a``, ``b`` overwritten).

    Written out: for p ~ 12 a LAPACK call through numba costs more (checks, copies) than the ~p^3 flops.
    """
    p = a.shape[0]
    for col in range(p):
        _pivot(a, b, col)
        for r in range(col + 1, p):
            f = a[r, col] / a[col, col]
            if f != 0.0:
                for j in range(col, p):
                    a[r, j] -= f * a[col, j]
                for j in range(p):
                    b[r, j] -= f * b[col, j]
    for col in range(p - 1, -1, -1):
        for j in range(p):
            acc = b[col, j]
            for k in range(col + 1, p):
                acc -= a[col, k] * b[k, j]
            b[col, j] = acc / a[col, col]
    return b


@njit(cache=True)
def _capacitance(ddk, s, ap):  # type: ignore[no-untyped-def]
    """``(I + ap ddk S)^-1 ap ddk`` (p x p), the Woodbury correction of one step."""
    p = ddk.shape[0]
    cap = np.eye(p)
    rhs = np.empty((p, p))
    for i in range(p):
        for j in range(p):
            acc = 0.0
            for k in range(p):
                acc += ddk[i, k] * s[k, j]
            cap[i, j] += ap * acc
            rhs[i, j] = ap * ddk[i, j]
    return _solve_small(cap, rhs)


@njit(cache=True)
def _woodbury(inv, z, lmap, corr, rhs, use_local):  # type: ignore[no-untyped-def]
    """Solve (B_ref + ap L^T ddk L) x = rhs with B_ref^-1 = inv and corr = _capacitance(ddk)."""
    y = _mv(inv, rhs)
    if not use_local:
        return y
    return y - _mv(z, _mv(corr, _mv(lmap, y)))


@njit(cache=True)
def step_chunk(  # type: ignore[no-untyped-def]  # noqa: PLR0913, PLR0915
    mats,  # (6, n, n): M, C, G, K, base = c0 M + ap (c1 C + K), gyro_s = ap c1 G
    lmap,  # (p, n)
    dks,  # (m, p, p)
    forces,  # (m, n)
    speeds,  # (m,)
    state,  # (5, n): d, v, a, f_ext, f_int  (updated in place)
    coef,  # (c0, c1, ap, alpha, h, beta, gamma, max_displacement, refresh_sweeps)
    flags,  # (use_gyro, use_local)
    out_d,  # (m, n) histories (written)
    out_v,
    out_a,
    ref,  # (inv, z, s, dk_ref, w_ref): the reference inverse, carried from chunk to chunk
):
    """Advance ``m`` steps; returns (steps done, status 0/1/3, refreshes, defect sweeps, updated ref)."""
    m_mat, c_mat, g_mat, k_mat, base, gyro_s = mats[0], mats[1], mats[2], mats[3], mats[4], mats[5]
    c0, c1, ap, alpha, h, beta, gamma = coef[0], coef[1], coef[2], coef[3], coef[4], coef[5], coef[6]
    max_disp, refresh_at = coef[7], int(coef[8])
    use_gyro, use_local = flags[0], flags[1]
    lmap_t = np.ascontiguousarray(lmap.T)
    d, v, a, f_ext, f_int = state[0].copy(), state[1].copy(), state[2].copy(), state[3].copy(), state[4].copy()
    inv, z, s, dk_ref, w_ref = ref
    n_refresh, n_sweeps = 0, 0
    for j in range(forces.shape[0]):
        w, dk = speeds[j], dks[j]
        d_p = d + h * v + h * h * (0.5 - beta) * a
        v_p = v + h * (1.0 - gamma) * a
        x = v_p - c1 * d_p
        cx = _mv(c_mat, x)
        if use_gyro:
            cx += w * _mv(g_mat, x)
        rhs = ap * forces[j] - alpha * f_ext + alpha * f_int + c0 * _mv(m_mat, d_p) - ap * cx
        corr = _capacitance(dk - dk_ref, s, ap) if use_local else dk
        d1 = _woodbury(inv, z, lmap, corr, rhs, use_local)
        if use_gyro and w != w_ref:
            converged = False
            sweeps = 0
            for _ in range(_MAX_DEFECT):
                sweeps += 1
                d_new = _woodbury(inv, z, lmap, corr, rhs - (w - w_ref) * _mv(gyro_s, d1), use_local)
                change = np.max(np.abs(d_new - d1))
                d1 = d_new
                if change <= _DEFECT_RTOL * np.max(np.abs(d1)):
                    converged = True
                    break
            n_sweeps += sweeps
            if not converged or sweeps >= refresh_at:  # refresh at this step's matrix
                w_ref, dk_ref = w, dk.copy()
                inv, z, s = _refresh(base, gyro_s, lmap, dk_ref, ap, w_ref)
                n_refresh += 1
                if not converged:
                    d1 = _mv(inv, rhs)
        a = c0 * (d1 - d_p)
        v = v_p + gamma * h * a
        d = d1
        f_ext = forces[j].copy()
        out_d[j], out_v[j], out_a[j] = d, v, a
        peak = np.max(np.abs(d))
        status = 3 if not np.isfinite(peak) else (1 if peak > max_disp else 0)
        if alpha != 0.0 or status != 0 or j == forces.shape[0] - 1:  # f_int only enters the HHT (alpha) term
            f_int = _mv(c_mat, v) + _mv(k_mat, d)
            if use_gyro:
                f_int += w * _mv(g_mat, v)
            if use_local:
                f_int += _mv(lmap_t, _mv(dk, _mv(lmap, d)))
        if status != 0:
            state[0], state[1], state[2], state[3], state[4] = d, v, a, f_ext, f_int
            return j + 1, status, n_refresh, n_sweeps, (inv, z, s, dk_ref, w_ref)
    state[0], state[1], state[2], state[3], state[4] = d, v, a, f_ext, f_int
    return forces.shape[0], 0, n_refresh, n_sweeps, (inv, z, s, dk_ref, w_ref)


def initial_reference(
    mats: FloatArray, lmap: FloatArray, dk: FloatArray, ap: float, speed: float
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, float]:
    """Reference inverse at the first step (``ref`` argument of :func:`step_chunk`)."""
    inv, z, s = _refresh(mats[4], mats[5], lmap, dk, ap, speed)
    return inv, z, s, np.ascontiguousarray(dk), float(speed)


# ------------------------------------------------------------------ response-dependent block from a table
@njit(cache=True)
def table_block(table, wmap, keep, pairs, phi, q_local):  # type: ignore[no-untyped-def]
    """Local block ``Q(phi)^T D(psi) Q(phi)`` restricted to ``keep`` (see ``system.DirectionTable``).

    ``(M_X, M_Y) = wmap q_local``, ``P4 = c M_X + s M_Y``, ``P5 = s M_X - c M_Y``, ``psi = atan2(P4, P5)``;
    ``D`` linear in ``psi`` on the uniform grid ``-pi + 2 pi k / N`` of ``table`` (N + 1, 12, 12); zero
    moments give a zero block. ``pairs[a] = (partner, sign)``: column ``a`` of ``Q`` is ``c`` at row ``a`` and
    ``sign * s`` at row ``partner`` (``sign = 0`` for an axial/torsional coordinate).
    """
    p = keep.size
    out = np.zeros((p, p))
    mx, my = 0.0, 0.0
    for i in range(q_local.size):
        mx += wmap[0, i] * q_local[i]
        my += wmap[1, i] * q_local[i]
    c, s = np.cos(phi), np.sin(phi)
    p4, p5 = c * mx + s * my, s * mx - c * my
    if p4 == 0.0 and p5 == 0.0:
        return out
    n = table.shape[0] - 1
    u = (np.arctan2(p4, p5) + np.pi) * (n / (2.0 * np.pi))
    k = min(int(u), n - 1)
    w = u - k
    t0, t1 = table[k], table[k + 1]
    for ia in range(p):
        a = keep[ia]
        ra, pa = int(pairs[a, 0]), pairs[a, 1]
        ca, sa = (c, pa * s) if pa != 0.0 else (1.0, 0.0)
        for ib in range(p):
            b = keep[ib]
            rb, pb = int(pairs[b, 0]), pairs[b, 1]
            cb, sb = (c, pb * s) if pb != 0.0 else (1.0, 0.0)
            d_aa = (1.0 - w) * t0[a, b] + w * t1[a, b]
            d_ab = (1.0 - w) * t0[a, rb] + w * t1[a, rb]
            d_ba = (1.0 - w) * t0[ra, b] + w * t1[ra, b]
            d_bb = (1.0 - w) * t0[ra, rb] + w * t1[ra, rb]
            out[ia, ib] = ca * (cb * d_aa + sb * d_ab) + sa * (cb * d_ba + sb * d_bb)
    return out


@njit(cache=True)
def _solve_local(inv, z, s, lmap, gyro_s, dk, dk_ref, w, w_ref, rhs, ap, use_gyro, guess):  # type: ignore[no-untyped-def]  # noqa: PLR0913
    """Solve ``(B_ref + (w - w_ref) G_s + ap L^T (dk - dk_ref) L) x = rhs``; returns (x, converged, sweeps)."""
    corr = _capacitance(dk - dk_ref, s, ap)
    if not use_gyro or w == w_ref:
        return _woodbury(inv, z, lmap, corr, rhs, True), True, 0
    d1 = guess.copy()
    for sweeps in range(1, _MAX_DEFECT + 1):
        d_new = _woodbury(inv, z, lmap, corr, rhs - (w - w_ref) * _mv(gyro_s, d1), True)
        change = np.max(np.abs(d_new - d1))
        d1 = d_new
        if change <= _DEFECT_RTOL * np.max(np.abs(d1)):
            return d1, True, sweeps
    return d1, False, _MAX_DEFECT


@njit(cache=True)
def step_chunk_table(  # type: ignore[no-untyped-def]  # noqa: PLR0913, PLR0915
    mats, lmap, tab, angles, forces, speeds, state, coef, tol, use_gyro, out_d, out_v, out_a, ref
):
    """As :func:`step_chunk` with a response-dependent block ``dK(phi, L d)`` from a direction table.

    ``tab = (table, wmap, keep, pairs)`` (arguments of :func:`table_block`); ``tol = (rtol, atol,
    max_iterations)``. Each step is a fixed-point iteration from the Newmark predictor, as the Python loop
    ``_Stepper.solve_lateral``: ``d <- K*(phi, dK(phi, L d))^-1 r`` until the max-norm update is
    ``<= atol + rtol max|d|``. Returns (steps done, status 0/1/2/3, refreshes, iterations, largest
    iteration count of a step, updated ref).
    """
    table, wmap, keep, pairs = tab
    m_mat, c_mat, g_mat, k_mat, base, gyro_s = mats[0], mats[1], mats[2], mats[3], mats[4], mats[5]
    c0, c1, ap, alpha, h, beta, gamma = coef[0], coef[1], coef[2], coef[3], coef[4], coef[5], coef[6]
    max_disp, refresh_at = coef[7], int(coef[8])
    rtol, atol, max_its = tol[0], tol[1], int(tol[2])
    lmap_t = np.ascontiguousarray(lmap.T)
    d, v, a, f_ext, f_int = state[0].copy(), state[1].copy(), state[2].copy(), state[3].copy(), state[4].copy()
    inv, z, s, dk_ref, w_ref = ref
    n_refresh, n_its, max_step = 0, 0, 0
    for j in range(forces.shape[0]):
        w, phi = speeds[j], angles[j]
        d_p = d + h * v + h * h * (0.5 - beta) * a
        v_p = v + h * (1.0 - gamma) * a
        x = v_p - c1 * d_p
        cx = _mv(c_mat, x)
        if use_gyro:
            cx += w * _mv(g_mat, x)
        rhs = ap * forces[j] - alpha * f_ext + alpha * f_int + c0 * _mv(m_mat, d_p) - ap * cx
        d1 = d_p.copy()
        dk = dk_ref
        its, ok = 0, False
        while its < max_its:
            its += 1
            dk = table_block(table, wmap, keep, pairs, phi, _mv(lmap, d1))
            d_new, conv, sweeps = _solve_local(inv, z, s, lmap, gyro_s, dk, dk_ref, w, w_ref, rhs, ap, use_gyro, d1)
            if not conv or sweeps >= refresh_at:
                w_ref, dk_ref = w, dk.copy()
                inv, z, s = _refresh(base, gyro_s, lmap, dk_ref, ap, w_ref)
                n_refresh += 1
                d_new = _mv(inv, rhs)
            change = np.max(np.abs(d_new - d1))
            d1 = d_new
            if change <= atol + rtol * np.max(np.abs(d1)):
                ok = True
                break
        n_its += its if ok else its + 1
        max_step = max(max_step, its if ok else its + 1)
        a = c0 * (d1 - d_p)
        v = v_p + gamma * h * a
        d = d1
        f_ext = forces[j].copy()
        out_d[j], out_v[j], out_a[j] = d, v, a
        peak = np.max(np.abs(d))
        status = 3 if not np.isfinite(peak) else (1 if peak > max_disp else (0 if ok else 2))
        if alpha != 0.0 or status != 0 or j == forces.shape[0] - 1:  # f_int only enters the HHT (alpha) term
            f_int = _mv(c_mat, v) + _mv(k_mat, d) + _mv(lmap_t, _mv(dk, _mv(lmap, d)))
            if use_gyro:
                f_int += w * _mv(g_mat, v)
        if status != 0:
            state[0], state[1], state[2], state[3], state[4] = d, v, a, f_ext, f_int
            return j + 1, status, n_refresh, n_its, max_step, (inv, z, s, dk_ref, w_ref)
    state[0], state[1], state[2], state[3], state[4] = d, v, a, f_ext, f_int
    return forces.shape[0], 0, n_refresh, n_its, max_step, (inv, z, s, dk_ref, w_ref)
