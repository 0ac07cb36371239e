"""numba kernel of the HHT-alpha stepping loop: prescribed spin, or the spin a degree of freedom (torque drive).

It replaces, for a chunk of steps whose loads ``F``, speeds and (angle-only) local blocks ``dK`` are
precomputed (vectorised) by the caller, or evaluated per step from a separable load's shapes and a
trigonometric block's coefficients (``system.SeparableLoad``, ``system.TrigonometricBlock``: 7 n and 7 p^2
products, no (chunk, n) arrays), the readable Python loop of :mod:`rotorlab.integrate._stepper` (same
equations); ``tests/unit/test_newmark.py::test_compiled_and_python_loops_agree`` and
``tests/unit/test_crack_newmark.py::test_compiled_table_loop_matches_python_loop`` check that both give the
same history to rounding.

Linear algebra without a factorisation per step. The effective matrix is
``K*(W, dK) = B + W G_s + ap L^T dK L``. The kernel keeps the inverse ``inv`` of
``B_ref = B + W_ref G_s + ap L^T dK_ref L`` (refreshed rarely) with ``Z = inv L^T``, ``S = L Z``,
``P = inv G_s`` and ``LP = L P``, and solves exactly:

* the local change ``ap L^T (dK - dK_ref) L`` (rank ``p``) by the Sherman-Morrison-Woodbury identity:
  ``W = (B_ref + ap L^T dD L)^-1 = inv - Z C L inv`` with the ``p x p`` capacitance
  ``C = (I + ap dD S)^-1 ap dD``;
* the speed change ``d = W_ref - W`` by defect correction ``x <- W (r - d G_s x)``, where
  ``W G_s x = P x - Z C (LP x)`` costs one ``n x n`` product per sweep. The contraction is at most
  ``|d| ||P||_inf``; the reference is refreshed at the current step's matrix when that bound exceeds
  ``rho_refresh`` (so a few sweeps reach rounding), and at once when a sweep sequence does not converge.
  The sweeps start from ``d_p + beta h^2 (2 a_n - a_n-1)`` (the predictor with the extrapolated
  acceleration), so that two sweeps usually reach rounding.

A modal model's unit mass (``M = I`` exactly, see ``analyses.transient._reduce``) makes the ``c0 M d_p`` term
of the right-hand side a scaling instead of an ``n x n`` product.

With a response-dependent block the step's fixed-point iteration on ``dK(phi, L d)`` and the defect
correction of the speed are one iteration, ``d <- W(dK(phi, L d)) (r - d G_s d)``, to the step tolerance.

Torque drive: the step is a fixed point on the spin acceleration around the same lateral solve, as in the
readable loop (``Stepper.step_free``); the spin's torques are evaluated from data (``system.LinearTorque``,
``system.AngleReaction``, the block's coefficients or table): :func:`_spin_torque`. The test
``tests/unit/test_transient.py::test_compiled_and_python_torque_drives_agree`` checks both loops agree to
rounding, and ``tests/validation/test_transient_spin_torques.py`` both against an independent integration.

The step loop allocates nothing: every vector lives in a work buffer and the matrix-vector products are
explicit loops (the matrices are small, n < ~200, and a BLAS call per product costs more than the product).
The caller's divergence check on physical displacements ``T q`` (modal reduction) is a cheap bound
``sum_j max_i |T_ij| |q_j|`` first and the exact ``max |T q|`` only when the bound exceeds the limit.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from numba import njit

FloatArray = npt.NDArray[np.float64]

#: Defect-correction convergence: relative max-norm change [-] (a few ulps of the solution).
_DEFECT_RTOL = 1e-14
#: Sweeps of defect correction before the step gives up and solves with a refreshed inverse.
_MAX_DEFECT = 12
#: Refresh the reference inverse when the defect contraction bound ``|W - W_ref| ||P||_inf`` exceeds this [-].
#: Measured on the paper 001 run-up (benchmarks/bench_transient.py, 1e-7..1e-2 tried): 1e-3 is the best or
#: within 5 % of it for 20 DOF (2 refreshes in the 2 s run-up) and 65 DOF (38); 1e-5 costs 1.3x / 3.5x.
#: Re-measured with the extrapolated sweep start (20 DOF): 2.18 sweeps a step at 1e-3 (2 refreshes), 2.00 at
#: 1e-4 (15), 1.98 at 1e-5 (143); the CPU times are equal within the noise, and 65-DOF refreshes cost ~n^3.
RHO_REFRESH = 1e-3

#: Indices into the coefficient vector ``coef`` of :func:`advance`.
C0, C1, AP, ALPHA, H, BETA, GAMMA, MAX_DISP, RHO, RTOL, ATOL, MAX_ITS = range(12)
#: Indices into the integer flag vector ``flags``: gyroscopic term, local block, iterated (table) block,
#: physical check through a basis, save every, global index of the chunk's first step, last step of the run.
#: unit mass matrix (``c0 M d_p = c0 d_p``: a modal basis is mass-normalised), loads from ``load_features`` shapes
#: and an angle-only block from trigonometric coefficients (``system.SeparableLoad``, ``system.TrigonometricBlock``),
#: the spin a degree of freedom (torque drive, ``system.FreeSpin``).
USE_GYRO, USE_LOCAL, USE_TABLE, USE_BASIS, EVERY, K0, N_TOTAL, UNIT_MASS, TRIG_LOAD, TRIG_BLOCK, FREE = range(11)
#: Indices into the reference scalars ``refs``: reference speed, ``||P||_inf``.
W_REF, P_NORM = range(2)


@njit(cache=True, nogil=True, fastmath={"reassoc", "contract"})
def _mv(a, x, out):  # type: ignore[no-untyped-def]
    """``out = a @ x``; reassociation lets the row sums vectorise (SIMD), changing only rounding."""
    n, m = a.shape
    for i in range(n):
        s = 0.0
        for j in range(m):
            s += a[i, j] * x[j]
        out[i] = s


@njit(cache=True, nogil=True)
def _invert(a, out):  # type: ignore[no-untyped-def]
    """``out = a^-1`` by Gauss-Jordan elimination with partial pivoting (``a`` overwritten).

    Written out for the same reason as :func:`_solve_small`: through numba, ``np.linalg.inv`` of a 20 x 20
    (copies, finiteness checks, LAPACK getrf + getri) cost ~50 us per reference refresh, several times the
    ``n^3`` flops.
    """
    n = a.shape[0]
    out[:, :] = 0.0
    for i in range(n):
        out[i, i] = 1.0
    for col in range(n):
        _pivot(a, out, col)
        f = 1.0 / a[col, col]
        for j in range(n):
            a[col, j] *= f
            out[col, j] *= f
        for r in range(n):
            if r != col:
                g = a[r, col]
                if g != 0.0:
                    for j in range(col, n):
                        a[r, j] -= g * a[col, j]
                    for j in range(n):
                        out[r, j] -= g * out[col, j]


@njit(cache=True, nogil=True)
def _mm(a, b, out, ta, tb):  # type: ignore[no-untyped-def]  # noqa: PLR0913
    """``out = op(a) op(b)``, ``op`` the transpose when ``ta`` / ``tb`` (loops: no temporaries, no copies)."""
    n, m = out.shape
    inner = a.shape[0] if ta else a.shape[1]
    for i in range(n):
        for j in range(m):
            acc = 0.0
            for k in range(inner):
                acc += (a[k, i] if ta else a[i, k]) * (b[j, k] if tb else b[k, j])
            out[i, j] = acc


@njit(cache=True, nogil=True)
def refresh(base, gyro_s, lmap, dk, ap, speed, inv, z, s, pm, lp, dk_ref, refs):  # type: ignore[no-untyped-def]  # noqa: PLR0913
    """Reference inverse at (speed, dk) and its derived products, in place."""
    n, p = base.shape[0], lmap.shape[0]
    ld, mat = np.empty((p, n)), np.empty((n, n))
    _mm(dk, lmap, ld, False, False)
    _mm(lmap, ld, mat, True, False)  # L^T dK L
    for i in range(n):
        for j in range(n):
            mat[i, j] = base[i, j] + speed * gyro_s[i, j] + ap * mat[i, j]
    _invert(mat, inv)
    _mm(lmap, inv, z, False, True)  # z = (inv L^T)^T, stored (p, n): _correct sweeps it by rows
    _mm(lmap, z, s, False, True)
    _mm(inv, gyro_s, pm, False, False)
    _mm(lmap, pm, lp, False, False)
    dk_ref[:, :] = dk
    refs[W_REF] = speed
    refs[P_NORM] = np.max(np.sum(np.abs(pm), axis=1))


@njit(cache=True, nogil=True)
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


@njit(cache=True, nogil=True)
def _solve_small(a, b):  # type: ignore[no-untyped-def]
    """``a^-1 b`` for small square ``a`` by Gaussian elimination with partial pivoting (``a``, ``b`` overwritten).

    Written out: for p ~ 12 a LAPACK call through numba costs more (checks, copies) than the ~p^3 flops.
    """
    p = a.shape[0]
    for col in range(p):
        piv, big = col, abs(a[col, col])
        for r in range(col + 1, p):
            if abs(a[r, col]) > big:
                piv, big = r, abs(a[r, col])
        if piv != col:
            for j in range(p):
                a[col, j], a[piv, j] = a[piv, j], a[col, j]
                b[col, j], b[piv, j] = b[piv, j], b[col, j]
        inv = 1.0 / a[col, col]
        for r in range(col + 1, p):
            f = a[r, col] * inv
            for j in range(col + 1, p):
                a[r, j] -= f * a[col, j]
            for j in range(p):
                b[r, j] -= f * b[col, j]
    for col in range(p - 1, -1, -1):
        inv = 1.0 / a[col, col]
        for j in range(p):
            acc = b[col, j]
            for k in range(col + 1, p):
                acc -= a[col, k] * b[k, j]
            b[col, j] = acc * inv


@njit(cache=True, nogil=True, fastmath={"reassoc", "contract"})
def _capacitance(dk, dk_ref, s, ap, cap, corr):  # type: ignore[no-untyped-def]
    """``corr = (I + ap dD S)^-1 ap dD`` with ``dD = dk - dk_ref`` (p x p, ``cap`` is scratch)."""
    p = dk.shape[0]
    for i in range(p):
        for k in range(p):
            corr[i, k] = ap * (dk[i, k] - dk_ref[i, k])
    for i in range(p):
        for j in range(p):
            acc = 0.0
            for k in range(p):
                acc += corr[i, k] * s[k, j]
            cap[i, j] = acc
        cap[i, i] += 1.0
    _solve_small(cap, corr)


@njit(cache=True, nogil=True)
def table_block(table, wmap, keep, pairs, phi, q_local, out):  # type: ignore[no-untyped-def]  # noqa: PLR0913
    """Local block ``Q(phi)^T D(psi) Q(phi)`` restricted to ``keep`` (see ``system.DirectionTable``), in ``out``.

    ``(M_X, M_Y) = wmap q_local``, ``P4 = c M_X + s M_Y``, ``P5 = s M_X - c M_Y``, ``psi = atan2(P4, P5)``;
    ``D`` linear in ``psi`` on the uniform grid ``-pi + 2 pi k / N`` of ``table`` (N + 1, 12, 12); zero
    moments give a zero block. ``pairs[a] = (partner, sign)``: column ``a`` of ``Q`` is ``c`` at row ``a`` and
    ``sign * s`` at row ``partner`` (``sign = 0`` for an axial/torsional coordinate).
    """
    p = keep.size
    mx, my = 0.0, 0.0
    for i in range(q_local.size):
        mx += wmap[0, i] * q_local[i]
        my += wmap[1, i] * q_local[i]
    c, s = np.cos(phi), np.sin(phi)
    p4, p5 = c * mx + s * my, s * mx - c * my
    if p4 == 0.0 and p5 == 0.0:
        out[:, :] = 0.0
        return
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


@njit(cache=True, nogil=True, fastmath={"reassoc", "contract"})
def _rhs(mc, ca, ga, f1, f0, fi, dp, x, w, ap, alpha, use_gyro, unit_mass, out):  # type: ignore[no-untyped-def]  # noqa: PLR0913
    """``ap F1 - alpha F0 + alpha f_int + c0 M d_p - ap (C + w G) x`` in one pass over the matrices."""
    n = out.size
    for i in range(n):
        s = ap * f1[i] - alpha * f0[i] + alpha * fi[i]
        if unit_mass:  # mc = c0 I
            s += mc[i, i] * dp[i]
            if use_gyro:
                for j in range(n):
                    s -= (ca[i, j] + w * ga[i, j]) * x[j]
            else:
                for j in range(n):
                    s -= ca[i, j] * x[j]
        elif use_gyro:
            for j in range(n):
                s += mc[i, j] * dp[j] - (ca[i, j] + w * ga[i, j]) * x[j]
        else:
            for j in range(n):
                s += mc[i, j] * dp[j] - ca[i, j] * x[j]
        out[i] = s


@njit(cache=True, nogil=True, fastmath={"reassoc", "contract"})
def _correct(y, zt, corr, ly, lu, delta, u, out, wp, wz):  # type: ignore[no-untyped-def]  # noqa: PLR0913
    """``out = y - delta u - Z corr (ly - delta lu)`` (``zt = Z^T`` (p, n); ``wp``, ``wz`` scratch of length p).

    ``Z`` applied column by column (an axpy over the n rows per column, which vectorises) instead of a
    p-long dot product per row: 3x faster for n = 20, p = 5.
    """
    p = ly.size
    for i in range(p):
        wp[i] = ly[i] - delta * lu[i]
    _mv(corr, wp, wz)
    for i in range(y.size):
        out[i] = y[i] - delta * u[i]
    for k in range(p):
        c = wz[k]
        for i in range(y.size):
            out[i] -= zt[k, i] * c


@njit(cache=True, nogil=True)
def _change(a, b):  # type: ignore[no-untyped-def]
    """``(max |a - b|, max |a|)``."""
    ch, top = 0.0, 0.0
    for i in range(a.size):
        ch = max(ch, abs(a[i] - b[i]))
        top = max(top, abs(a[i]))
    return ch, top


@njit(cache=True, nogil=True)
def _status(d, cw, tmat, use_basis, limit, scratch):  # type: ignore[no-untyped-def]
    """0 (fine), 1 (a physical coordinate beyond ``limit``) or 3 (non-finite)."""
    bound = 0.0
    for j in range(d.size):
        bound += cw[j] * abs(d[j])
    if not np.isfinite(bound):
        return 3
    if bound <= limit:
        return 0
    if use_basis:
        _mv(tmat, d, scratch)
        peak = np.max(np.abs(scratch))
    else:
        peak = np.max(np.abs(d))
    return 1 if peak > limit else 0


@njit(cache=True, nogil=True, fastmath={"reassoc", "contract"})
def _defect(y, z, corr, ly, pm, lp, delta, rb, use_local, d1, d_new, u, lu, wp, wz):  # type: ignore[no-untyped-def]  # noqa: PLR0913
    """Defect correction of the speed change from the guess ``d1`` (overwritten by the solution); True if
    the remaining error is below rounding within ``_MAX_DEFECT`` sweeps."""
    for _ in range(_MAX_DEFECT):
        _mv(pm, d1, u)
        if use_local:
            _mv(lp, d1, lu)
        _correct(y, z, corr, ly, lu, delta, u, d_new, wp, wz)
        ch, top = _change(d_new, d1)
        d1[:] = d_new
        if ch * rb <= _DEFECT_RTOL * top:  # the next change, hence the remaining error, is below rounding
            return True
    return False


@njit(cache=True, nogil=True)
def _trig_load(shapes, c, s, speed, acc, feat, out):  # type: ignore[no-untyped-def]  # noqa: PLR0913
    """``out = load_features(angle, speed, acc) @ shapes`` (``system.load_features``; ``c, s`` the cosine and
    sine of the angle, ``feat`` scratch of 7)."""
    w2 = speed * speed
    feat[0], feat[1], feat[2], feat[3], feat[4], feat[5], feat[6] = 1.0, c, s, w2 * c, w2 * s, acc * c, acc * s
    for i in range(out.size):
        acc_i = 0.0
        for k in range(7):
            acc_i += feat[k] * shapes[k, i]
        out[i] = acc_i


@njit(cache=True, nogil=True)
def _trig_columns(c, s, cols):  # type: ignore[no-untyped-def]
    """``cols = [1, cos ka (k = 1..3), sin ka (k = 1..3)]`` from ``c, s`` the cosine and sine of the angle
    (``system.trig_columns``, same recurrence)."""
    cols[0], cols[1], cols[4] = 1.0, c, s
    for k in range(2, 4):
        ck, sk = cols[k - 1], cols[k + 2]
        cols[k], cols[k + 3] = ck * c - sk * s, sk * c + ck * s


@njit(cache=True, nogil=True)
def _trig_block(coef, c, s, cols, out):  # type: ignore[no-untyped-def]
    """``out = sum_k trig_columns(angle)[k] coef[k]`` (``c, s`` the cosine and sine of the angle, ``cols`` of 7)."""
    _trig_columns(c, s, cols)
    p = out.shape[0]
    for a in range(p):
        for b in range(p):
            acc = 0.0
            for k in range(7):
                acc += cols[k] * coef[k, a, b]
            out[a, b] = acc


#: Indices into the spin coefficients ``spin_coef`` of :func:`advance`: polar inertia, the torque line
#: ``T(w) = at_rest + slope w``, the coupling torques (1/0), the angle step of the table block's central
#: difference.
INERTIA, AT_REST, SLOPE, COUPLING, ANGLE_STEP = range(5)


@njit(cache=True, nogil=True)
def _trig_block_slope(coef, c, s, cols, out):  # type: ignore[no-untyped-def]
    """``out = d/d angle sum_k trig_columns(angle)[k] coef[k]`` (``c, s`` the cosine and sine, ``cols`` of 7).

    ``d/da (cos ka, sin ka) = k (-sin ka, cos ka)``: exact, where the readable loop takes a central difference
    of the model (they agree to ~1e-10 of the block's slope, the difference's rounding).
    """
    _trig_columns(c, s, cols)
    p = out.shape[0]
    for a in range(p):
        for b in range(p):
            acc = 0.0
            for k in range(1, 4):
                acc += k * (cols[k + 3] * -coef[k, a, b] + cols[k] * coef[k + 3, a, b])
            out[a, b] = acc


@njit(cache=True, nogil=True, fastmath={"reassoc", "contract"})
def _crack_torque(angle, cos_j, sin_j, d1, lmap, tab, blk_coef, use_table, e, work):  # type: ignore[no-untyped-def]  # noqa: PLR0913
    """``-1/2 ql^T (d dK / d angle) ql`` [N m] with ``ql = L d1``, at fixed ``ql``: exact for a trigonometric
    block, a central difference of step ``e`` [rad] for the table block (as the readable loop's)."""
    ql, cols, slope, block = work
    _mv(lmap, d1, ql)
    if use_table:
        table, wmap, keep, pairs = tab
        table_block(table, wmap, keep, pairs, angle + e, ql, slope)
        table_block(table, wmap, keep, pairs, angle - e, ql, block)
        for a in range(ql.size):
            for b in range(ql.size):
                slope[a, b] = (slope[a, b] - block[a, b]) / (2.0 * e)
    else:
        _trig_block_slope(blk_coef, cos_j, sin_j, cols, slope)
    acc = 0.0
    for a in range(ql.size):
        for b in range(ql.size):
            acc += ql[a] * slope[a, b] * ql[b]
    return -0.5 * acc


@njit(cache=True, nogil=True, fastmath={"reassoc", "contract"})
def _spin_torque(angle, cos_j, sin_j, w, d1, a1, mats, lmap, tab, blk_coef, flags, spin_coef, r_shapes, r_constants,  # type: ignore[no-untyped-def]  # noqa: PLR0913
                 work):  # fmt: skip
    """Net torque on the spin [N m] at the end of the step (``rotorlab.integrate._stepper``, module docstring).

    The drive line at speed ``w``, the unbalance reaction ``cos (s_c . a1 + k_c) + sin (s_s . a1 + k_s)``
    (``system.AngleReaction``; zero shapes and constants without one), the crack's stiffness variation
    (:func:`_crack_torque`) and the gyroscopic ``-1/2 a1^T G d1``. ``work``: (ql (p,), cols (7,), slope (p, p),
    block (p, p)).
    """
    sc, ss = r_constants[0], r_constants[1]
    for i in range(a1.size):
        sc += r_shapes[0, i] * a1[i]
        ss += r_shapes[1, i] * a1[i]
    torque = spin_coef[AT_REST] + spin_coef[SLOPE] * w + (cos_j * sc + sin_j * ss)
    if spin_coef[COUPLING] == 0.0:
        return torque
    if flags[USE_LOCAL] != 0:
        use_table = flags[USE_TABLE] != 0
        torque += _crack_torque(angle, cos_j, sin_j, d1, lmap, tab, blk_coef, use_table, spin_coef[ANGLE_STEP], work)
    if flags[USE_GYRO] != 0:
        g = mats[2]
        acc = 0.0
        for i in range(a1.size):
            for j in range(d1.size):
                acc += a1[i] * g[i, j] * d1[j]
        torque -= 0.5 * acc
    return torque


@njit(cache=True, nogil=True, inline="always")
def _internal(mats, lmap, w, use_gyro, use_local, dk, st, tmp, ld, wp):  # type: ignore[no-untyped-def]  # noqa: PLR0913
    """``f_int = C v + K d + w G v + L^T dK L d`` of the state ``st = (d, v, f_int)``, in place."""
    c_mat, g_mat, k_mat = mats[1], mats[2], mats[3]
    d, v, f_int = st
    _mv(c_mat, v, f_int)
    _mv(k_mat, d, tmp)
    f_int += tmp
    if use_gyro:
        _mv(g_mat, v, tmp)
        f_int += w * tmp
    if use_local:
        _mv(lmap, d, ld)
        _mv(dk, ld, wp)
        for i in range(f_int.size):
            acc = 0.0
            for q in range(lmap.shape[0]):
                acc += lmap[q, i] * wp[q]
            f_int[i] += acc


@njit(cache=True, nogil=True, inline="always")
def _save(st, k, every, n_total, stopped, out, count):  # type: ignore[no-untyped-def]  # noqa: PLR0913
    """Write ``st = (d, v, a)``'s saved coordinates to the next row if step ``k`` is saved (or ``stopped`` the
    run)."""
    if k % every == 0 or k == n_total or stopped:
        out_d, out_v, out_a, save_dofs = out
        r = count[0]
        for c in range(save_dofs.size):
            q = save_dofs[c]
            out_d[r, c], out_v[r, c], out_a[r, c] = st[0][q], st[1][q], st[2][q]
        count[0] = r + 1


@njit(cache=True, nogil=True, fastmath={"reassoc", "contract"})
def advance(  # type: ignore[no-untyped-def]  # noqa: PLR0913, PLR0915, C901
    mats,  # (7, n, n): M (unused here), C, G, K, c0 M, ap C, ap G
    base,  # (n, n): c0 M + ap (c1 C + K)
    gyro_s,  # (n, n): ap c1 G
    lmap,  # (p, n)
    dks,  # (m, p, p) angle-only blocks (unused with a table or trigonometric coefficients)
    tab,  # (table, wmap, keep, pairs) of the response-dependent block (unused without)
    angles,  # (m,) prescribed: the angles; torque drive: the angle after each step (written)
    forces,  # (m, n) loads (unused with load shapes)
    speeds,  # (m,) prescribed: the speeds; torque drive: the speed after each step (written)
    accs,  # (m,) angular accelerations (used with load shapes only; unused by a torque drive)
    trig,  # (load shapes (7, n), block coefficients (7, p, p)): see TRIG_LOAD, TRIG_BLOCK
    state,  # (5, n): d, v, a, f_ext, f_int at the start (updated in place)
    coef,  # see C0 .. MAX_ITS
    flags,  # see USE_GYRO .. FREE
    check,  # (cw (n,), tmat (n_phys, n)): divergence check weights and basis
    ref,  # (inv, Z^T (p, n), s, pm, lp, dk_ref): the reference inverse and products (updated in place)
    refs,  # (2,): W_REF, P_NORM (updated in place)
    out,  # (out_d, out_v, out_a (rows, k), save_dofs (k,)) and the row counter ``count`` (1,)
    count,
    spin,  # torque drive: (spin_state (3,): angle, speed, spin acceleration (updated in place),
    #        spin_coef (see INERTIA .. ANGLE_STEP), reaction shapes (2, n), reaction constants (2,): zeros
    #        without a reaction)
):
    """Advance ``m`` steps; returns (steps done, status 0/1/2/3, refreshes, iterations, largest iteration count).

    ``count[0]`` is the next free row of the saved histories. Status 2 (not converged) when a step's
    iterations exceed ``MAX_ITS``: only with a table or a torque drive.

    Torque drive (``flags[FREE]``): each step is the readable loop's ``Stepper.step_free``, a fixed point on
    the spin acceleration and the response (the lateral step at the iterate's angle and speed, then the spin
    acceleration from the torque balance, :func:`_spin_torque`), to the same tolerances and with the same
    iteration count. The loads then come from their shapes and the block, if any, from its coefficients or
    its table. A prescribed step is one pass of the same loop at the given angle and speed.
    """
    mc, ca, ga = mats[4], mats[5], mats[6]
    c0, c1, ap, alpha, h = coef[C0], coef[C1], coef[AP], coef[ALPHA], coef[H]
    beta, gamma, max_disp, rho = coef[BETA], coef[GAMMA], coef[MAX_DISP], coef[RHO]
    rtol, atol, max_its = coef[RTOL], coef[ATOL], int(coef[MAX_ITS])
    use_gyro, use_local = flags[USE_GYRO] != 0, flags[USE_LOCAL] != 0
    use_table, use_basis = flags[USE_TABLE] != 0, flags[USE_BASIS] != 0
    every, k0, n_total, unit_mass = flags[EVERY], flags[K0], flags[N_TOTAL], flags[UNIT_MASS] != 0
    trig_load, trig_blk, free = flags[TRIG_LOAD] != 0, flags[TRIG_BLOCK] != 0, flags[FREE] != 0
    load_shapes, blk_coef = trig
    table, wmap, keep, pairs = tab
    cw, tmat = check
    inv, z, s, pm, lp, dk_ref = ref
    spin_state, spin_coef, r_shapes, r_constants = spin
    n, p = base.shape[0], lmap.shape[0]
    d, v, a, f_ext, f_int = state[0].copy(), state[1].copy(), state[2].copy(), state[3].copy(), state[4].copy()
    # Work buffers zeroed, not np.empty: without a local block ``ly`` is never computed but enters
    # ``_correct`` as ``corr (ly - delta lu)`` with ``corr = 0``, and 0 * (a stale NaN/inf of the heap) is NaN:
    # the run then stopped as "non-finite" depending on what the process had freed before (the flaky
    # test_hht_alpha_damps_unresolved_modes_only; tests/unit/test_newmark.py::test_kernel_ignores_stale_heap).
    dp, vp, x, rhs, y = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
    d1, d_new, u, tmp, scratch = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(tmat.shape[0])
    ly, lu, ld, wp, wz = np.zeros(p), np.zeros(p), np.zeros(p), np.zeros(p), np.zeros(p)
    cap, corr, dk = np.zeros((p, p)), np.zeros((p, p)), np.zeros((p, p))
    f1, feat, d_prev, a1 = np.zeros(n), np.zeros(7), np.zeros(n), np.zeros(n)
    work = (np.zeros(p), np.zeros(7), np.zeros((p, p)), np.zeros((p, p)))
    n_refresh, n_its, max_step = 0, 0, 0
    h2b, h1g, bh2 = h * h * (0.5 - beta), h * (1.0 - gamma), beta * h * h
    a_prev = a.copy()  # the previous step's acceleration (the chunk's first step: a_n itself)
    angle, w, acc = spin_state[0], spin_state[1], spin_state[2]  # the torque drive's spin at the step's start
    phi_p, w_p = 0.0, 0.0
    for j in range(speeds.size):
        if free:  # the spin's Newmark predictors
            phi_p, w_p = angle + h * w + h2b * acc, w + h1g * acc
        else:
            angle, w, acc = angles[j], speeds[j], accs[j]
        for i in range(n):
            dp[i] = d[i] + h * v[i] + h2b * a[i]
            vp[i] = v[i] + h1g * a[i]
            x[i] = vp[i] - c1 * dp[i]
        if free:
            d_prev[:] = d
        total, converged = 0, not free
        for fixed in range(max_its if free else 1):
            if free:
                angle, w = phi_p + bh2 * acc, w_p + gamma * h * acc
            if trig_load or trig_blk:  # one cosine and sine of the angle for both
                cos_j, sin_j = np.cos(angle), np.sin(angle)
            else:
                cos_j, sin_j = 1.0, 0.0
            if trig_load:
                _trig_load(load_shapes, cos_j, sin_j, w, acc, feat, f1)
            else:
                f1[:] = forces[j]
            _rhs(mc, ca, ga, f1, f_ext, f_int, dp, x, w, ap, alpha, use_gyro, unit_mass, rhs)
            _mv(inv, rhs, y)
            delta = w - refs[W_REF] if use_gyro else 0.0
            its, ok = 1, True
            rb = min(abs(delta) * refs[P_NORM], 1.0)  # defect contraction bound
            if use_local:
                _mv(lmap, y, ly)
            if not use_table:
                if use_local:
                    if trig_blk:
                        _trig_block(blk_coef, cos_j, sin_j, feat, dk)
                    else:
                        dk[:, :] = dks[j]
                    _capacitance(dk, dk_ref, s, ap, cap, corr)
                if delta == 0.0:
                    _correct(y, z, corr, ly, lu, 0.0, u, d1, wp, wz)
                else:
                    if fixed == 0:  # from d_p + beta h^2 (2 a_n - a_n-1): its defect is ~ beta h^2 |a'' h^2|
                        for i in range(n):
                            d1[i] = dp[i] + bh2 * (2.0 * a[i] - a_prev[i])
                    # (a torque drive's later iterations start from the previous iterate)
                    ok = _defect(y, z, corr, ly, pm, lp, delta, rb, use_local, d1, d_new, u, lu, wp, wz)
            else:
                for _attempt in range(2):  # a second attempt at the step's own speed if the defect fails
                    d1[:] = dp  # the Newmark predictor: the best explicit guess of the end-of-step displacement
                    ok, lost, its = False, False, 0
                    while its < max_its:
                        its += 1
                        _mv(lmap, d1, ld)
                        table_block(table, wmap, keep, pairs, angle, ld, dk)
                        _capacitance(dk, dk_ref, s, ap, cap, corr)
                        tmp[:] = d1
                        if delta == 0.0:
                            _correct(y, z, corr, ly, lu, 0.0, u, d1, wp, wz)
                        elif not _defect(y, z, corr, ly, pm, lp, delta, rb, True, d1, d_new, u, lu, wp, wz):
                            lost = True
                            break
                        ch, top = _change(d1, tmp)
                        if ch <= atol + rtol * top:
                            ok = True
                            break
                    if not lost:
                        break
                    refresh(base, gyro_s, lmap, dk, ap, w, inv, z, s, pm, lp, dk_ref, refs)
                    n_refresh += 1
                    _mv(inv, rhs, y)
                    _mv(lmap, y, ly)
                    delta, rb = 0.0, 0.0
            if use_gyro and (not ok or abs(delta) * refs[P_NORM] > rho):  # refresh at this step's matrix
                refresh(base, gyro_s, lmap, dk if use_local else dk_ref, ap, w, inv, z, s, pm, lp, dk_ref, refs)
                n_refresh += 1
                if not ok and not use_table:  # exact with the fresh inverse (dk_ref = dk)
                    _mv(inv, rhs, d1)
                    ok = True
            total += its if ok else its + 1
            if not free:
                break
            for i in range(n):
                a1[i] = c0 * (d1[i] - dp[i])
            torque = _spin_torque(angle, cos_j, sin_j, w, d1, a1, mats, lmap, tab, blk_coef, flags, spin_coef,
                                  r_shapes, r_constants, work)  # fmt: skip
            acc_new = torque / spin_coef[INERTIA]
            spin_ok = bh2 * abs(acc_new - acc) <= rtol * max(1.0, abs(h * w))
            acc = acc_new
            ch, top = _change(d1, d_prev)
            if spin_ok and ch <= atol + rtol * top:
                converged = True
                break
            d_prev[:] = d1
        if not converged:
            total = max(total, max_its + 1)
        if free:  # the spin at the end of the step, from the last spin acceleration
            angle, w = phi_p + bh2 * acc, w_p + gamma * h * acc
            angles[j], speeds[j] = angle, w
        n_its += total
        max_step = max(max_step, total)
        for i in range(n):
            a_prev[i] = a[i]
            a[i] = c0 * (d1[i] - dp[i])
            v[i] = vp[i] + gamma * h * a[i]
            d[i] = d1[i]
            f_ext[i] = f1[i]
        if total > max_its:  # the readable loop's order of checks
            status = 2
        else:
            status = _status(d, cw, tmat, use_basis, max_disp, scratch)
            if status != 3 and not np.isfinite(angle):
                status = 3
        _save((d, v, a), k0 + j, every, n_total, status != 0, out, count)  # the step that stops the run is kept
        if alpha != 0.0 or status != 0 or j == speeds.size - 1:  # f_int only enters the HHT (alpha) term
            _internal(mats, lmap, w, use_gyro, use_local, dk, (d, v, f_int), tmp, ld, wp)
        if status != 0:
            state[0], state[1], state[2], state[3], state[4] = d, v, a, f_ext, f_int
            spin_state[0], spin_state[1], spin_state[2] = angle, w, acc
            return j + 1, status, n_refresh, n_its, max_step
    state[0], state[1], state[2], state[3], state[4] = d, v, a, f_ext, f_int
    spin_state[0], spin_state[1], spin_state[2] = angle, w, acc
    return speeds.size, 0, n_refresh, n_its, max_step
