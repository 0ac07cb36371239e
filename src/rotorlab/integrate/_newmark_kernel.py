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


@njit(cache=True)
def _mv(a, x):  # type: ignore[no-untyped-def]
    n, m = a.shape
    out = np.zeros(n)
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
def _capacitance(ddk, s, ap):  # type: ignore[no-untyped-def]
    """``(I + ap ddk S)^-1 ap ddk`` (p x p), the Woodbury correction of one step."""
    p = ddk.shape[0]
    cap = np.eye(p)
    for i in range(p):
        for j in range(p):
            acc = 0.0
            for k in range(p):
                acc += ddk[i, k] * s[k, j]
            cap[i, j] += ap * acc
    return np.linalg.solve(cap, ap * ddk)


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
        f_int = _mv(c_mat, v) + _mv(k_mat, d)
        if use_gyro:
            f_int += w * _mv(g_mat, v)
        if use_local:
            f_int += _mv(lmap_t, _mv(dk, _mv(lmap, d)))
        f_ext = forces[j].copy()
        out_d[j], out_v[j], out_a[j] = d, v, a
        peak = np.max(np.abs(d))
        status = 3 if not np.isfinite(peak) else (1 if peak > max_disp else 0)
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
