"""Matrix exponentials of a stack of small matrices in compiled code (internal to analyses).

``scipy.linalg.expm`` accepts a stack but treats its matrices one at a time in Python: for the Floquet map of
the FE page (6 depths x 24 speeds x 48 steps of 8 x 8 matrices) that loop was 0.15 of its 0.18 s
(``tests/property/test_expm_props.py`` checks this module against it and against an extended-precision series).
Here each matrix goes through, in a numba kernel:

* Algorithm 2.3 of Higham (2005), "The scaling and squaring method for the matrix exponential revisited",
  SIAM J. Matrix Anal. Appl. 26(4) 1179-1193: the [m/m] Padé approximant of the lowest order m = 3, 5, 7, 9
  whose bound ``theta_m`` the 1-norm of ``A`` is within, else the [13/13] one of ``A 2^-s`` with the smallest
  ``s >= 0`` that brings the norm to ``theta_13 = 5.37``, squared ``s`` times (backward error below the unit
  round-off in every case); the order and ``s`` are chosen per matrix;
* the approximant's linear system ``(V - U) X = V + U`` by Gaussian elimination with partial pivoting.

:func:`monodromy_stack` also builds the step matrices of a periodic second-order system and multiplies their
exponentials in time order, so the Floquet map's 7000 exponentials never leave the kernel (numpy's batched
products and solves of 8 x 8 matrices cost ~8 us per exponential; here ~2 us).
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import numpy.typing as npt
import scipy.linalg
from numba import njit

FloatArray = npt.NDArray[np.float64]

#: Largest 1-norm for which the [m/m] Padé approximant has a backward error below 2^-53, m = 3, 5, 7, 9, 13
#: (Higham 2005, Table 2.3): a matrix of small norm takes the lowest order that reaches it, fewer products.
THETAS = (1.495585217958292e-2, 2.539398330063230e-1, 9.504178996162932e-1, 2.097847961257068e0, 5.371920351148152)
THETA_13 = THETAS[-1]
#: Coefficients b_0 .. b_13 of the [13/13] Padé approximant's numerator (Higham 2005, eq. 2.10 and below it).
PADE_13 = (
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
)


def _pade_coefficients(m: int) -> list[float]:
    """``b_0 .. b_m`` of the [m/m] Padé approximant of exp, ``b_j ∝ (2m - j)! m! / ((2m)! j! (m - j)!)``,
    scaled so that ``b_m = 1`` (exact integers for m <= 9; Higham 2005, eq. 2.10 and below it)."""
    c = [Fraction(math.factorial(2 * m - j) * math.factorial(m), math.factorial(2 * m) * math.factorial(j)
                  * math.factorial(m - j)) for j in range(m + 1)]  # fmt: skip
    return [float(x / c[m]) for x in c]


#: Row q: the coefficients of order LOW_ORDERS[q] (zero-padded), and last the [13/13] ones.
LOW_ORDERS = (3, 5, 7, 9)
_PADE = np.zeros((len(LOW_ORDERS) + 1, 14))
for _q, _m in enumerate(LOW_ORDERS):
    _PADE[_q, : _m + 1] = _pade_coefficients(_m)
_PADE[-1] = PADE_13
_THETAS = np.array(THETAS)


@njit(cache=True, nogil=True, error_model="numpy")
def _matmul(a: FloatArray, b: FloatArray, out: FloatArray) -> None:  # pragma: no cover - compiled
    n = a.shape[0]
    for i in range(n):
        for j in range(n):
            out[i, j] = 0.0
        for k in range(n):
            aik = a[i, k]
            for j in range(n):
                out[i, j] += aik * b[k, j]


@njit(cache=True, nogil=True, error_model="numpy")
def _eliminate(lhs: FloatArray, rhs: FloatArray) -> None:  # pragma: no cover - compiled
    """Gaussian elimination with partial pivoting: ``lhs`` to upper triangular, the same row operations on ``rhs``."""
    n = lhs.shape[0]
    for k in range(n):
        piv = k
        for i in range(k + 1, n):
            if abs(lhs[i, k]) > abs(lhs[piv, k]):
                piv = i
        if piv != k:
            for j in range(n):
                lhs[k, j], lhs[piv, j] = lhs[piv, j], lhs[k, j]
                rhs[k, j], rhs[piv, j] = rhs[piv, j], rhs[k, j]
        for i in range(k + 1, n):
            f = lhs[i, k] / lhs[k, k]
            if f != 0.0:
                for j in range(k + 1, n):
                    lhs[i, j] -= f * lhs[k, j]
                for j in range(n):
                    rhs[i, j] -= f * rhs[k, j]


@njit(cache=True, nogil=True, error_model="numpy")
def _pade_quotient(  # pragma: no cover - compiled
    u: FloatArray, v: FloatArray, lhs: FloatArray, rhs: FloatArray, out: FloatArray
) -> None:
    """``out = (V - U)^-1 (V + U)`` (``lhs``, ``rhs``: work)."""
    n = u.shape[0]
    for i in range(n):
        for j in range(n):
            lhs[i, j] = v[i, j] - u[i, j]
            rhs[i, j] = v[i, j] + u[i, j]
    _eliminate(lhs, rhs)
    for i in range(n - 1, -1, -1):  # back substitution
        for j in range(n):
            t = rhs[i, j]
            for k in range(i + 1, n):
                t -= lhs[i, k] * out[k, j]
            out[i, j] = t / lhs[i, i]


@njit(cache=True, nogil=True, error_model="numpy")
def _low_order_into(  # pragma: no cover - compiled
    a: FloatArray, out: FloatArray, w: FloatArray, b: FloatArray, order: int
) -> None:
    """``out = r_m(a)``, the [m/m] Padé approximant of order ``m = order`` <= 9 (no scaling: ``|a|_1 <= theta_m``).

    ``U = a sum_j b_{2j+1} a^{2j}`` and ``V = sum_j b_{2j} a^{2j}`` from the even powers ``a^2 .. a^{m-1}``
    (held in ``w[0..3]``).
    """
    m = a.shape[0]
    u, v, t = w[4], w[5], out
    for i in range(m):  # t = b_1 I, v = b_0 I: the terms of power 0
        for j in range(m):
            t[i, j] = 0.0
            v[i, j] = 0.0
        t[i, i] = b[1]
        v[i, i] = b[0]
    power = a
    for p in range(1, (order - 1) // 2 + 1):  # even powers a^2p into w[p - 1]
        nxt = w[p - 1]
        if p == 1:
            _matmul(a, a, nxt)
        else:
            _matmul(power, w[0], nxt)
        power = nxt
        for i in range(m):
            for j in range(m):
                t[i, j] += b[2 * p + 1] * power[i, j]
                v[i, j] += b[2 * p] * power[i, j]
    _matmul(a, t, u)
    _pade_quotient(u, v, w[0], w[1], out)


@njit(cache=True, nogil=True, error_model="numpy")
def _even_terms(  # pragma: no cover - compiled
    out: FloatArray, w: FloatArray, b: FloatArray, top: int, base: FloatArray, with_base: bool
) -> None:
    """``out = b[top] x6 + b[top - 2] x4 + b[top - 4] x2 (+ base)`` with ``x2, x4, x6 = w[0], w[1], w[2]``."""
    m = out.shape[0]
    for i in range(m):
        for j in range(m):
            value = b[top] * w[2, i, j] + b[top - 2] * w[1, i, j] + b[top - 4] * w[0, i, j]
            out[i, j] = value + base[i, j] if with_base else value


@njit(cache=True, nogil=True, error_model="numpy")
def _pade13_into(a: FloatArray, out: FloatArray, w: FloatArray, b: FloatArray) -> None:  # pragma: no cover - compiled
    """``out = r_13(a)`` by Higham's evaluation (2005, eq. 2.10 and below it): six products and one solve,
    ``U = a [x6 (b13 x6 + b11 x4 + b9 x2) + b7 x6 + b5 x4 + b3 x2 + b1 I]``,
    ``V = x6 (b12 x6 + b10 x4 + b8 x2) + b6 x6 + b4 x4 + b2 x2 + b0 I``."""
    m = a.shape[0]
    x2, x4, x6, u, v, t = w[0], w[1], w[2], w[3], w[4], w[5]
    _matmul(a, a, x2)
    _matmul(x2, x2, x4)
    _matmul(x4, x2, x6)
    _even_terms(t, w, b, 13, t, False)
    _matmul(x6, t, u)
    _even_terms(t, w, b, 7, u, True)
    for i in range(m):
        t[i, i] += b[1]
    _matmul(a, t, u)
    _even_terms(t, w, b, 12, t, False)
    _matmul(x6, t, v)
    _even_terms(v, w, b, 6, v, True)
    for i in range(m):
        v[i, i] += b[0]
    _pade_quotient(u, v, x2, x4, out)


@njit(cache=True, nogil=True, error_model="numpy")
def _expm_into(  # pragma: no cover - compiled
    a: FloatArray, out: FloatArray, w: FloatArray, b: FloatArray, thetas: FloatArray
) -> None:
    """``out = exp(a)`` (a is overwritten) with work ``w`` (6, m, m), the Padé coefficients ``b`` (_PADE) and the
    orders' norm bounds ``thetas`` (THETAS)."""
    m = a.shape[0]
    norm = 0.0
    for j in range(m):
        col = 0.0
        for i in range(m):
            col += abs(a[i, j])
        norm = max(norm, col)
    for q in range(len(LOW_ORDERS)):
        if norm <= thetas[q]:
            _low_order_into(a, out, w, b[q], LOW_ORDERS[q])
            return
    squarings = max(0, math.ceil(math.log2(norm / THETA_13))) if norm > THETA_13 else 0
    scale = 2.0**-squarings
    for i in range(m):
        for j in range(m):
            a[i, j] *= scale
    _pade13_into(a, out, w, b[-1])
    t = w[5]
    for _ in range(squarings):
        _matmul(out, out, t)
        out[:, :] = t


@njit(cache=True, nogil=True, error_model="numpy")
def _expm_kernel(  # pragma: no cover - compiled
    stack: FloatArray, out: FloatArray, b: FloatArray, thetas: FloatArray
) -> None:
    m = stack.shape[1]
    a = np.empty((m, m))
    w = np.empty((6, m, m))
    for k in range(stack.shape[0]):
        a[:, :] = stack[k]
        _expm_into(a, out[k], w, b, thetas)


@njit(cache=True, nogil=True, error_model="numpy")
def _monodromy_kernel(  # pragma: no cover - compiled
    stiffness: FloatArray, damping: FloatArray, gyroscopic: FloatArray, speeds: FloatArray, out: FloatArray,
    b: FloatArray, thetas: FloatArray,
) -> None:  # fmt: skip
    steps, n = stiffness.shape[0], stiffness.shape[1]
    m = 2 * n
    a = np.empty((m, m))
    e = np.empty((m, m))
    t = np.empty((m, m))
    w = np.empty((6, m, m))
    # In the state (c p, p') with c ~ sqrt|S| (a power of two: exact), A = [[0, c I], [-S / c, -D]] has a norm
    # ~ the highest frequency, not its square: the exponentials need fewer squarings (the similarity is undone
    # on the product at the end).
    big = 0.0
    for k in range(steps):
        for j in range(n):
            col = 0.0
            for i in range(n):
                col += abs(stiffness[k, i, j])
            big = max(big, col)
    c = 2.0 ** round(0.5 * math.log2(big)) if big > 0.0 else 1.0
    for s in range(speeds.size):
        h = 2.0 * math.pi / (speeds[s] * steps)
        phi = out[s]
        phi[:, :] = 0.0
        for i in range(m):
            phi[i, i] = 1.0
        for k in range(steps):
            a[:, :] = 0.0
            for i in range(n):
                a[i, n + i] = h * c
                for j in range(n):
                    a[n + i, j] = -h * stiffness[k, i, j] / c
                    a[n + i, n + j] = -h * (damping[i, j] + speeds[s] * gyroscopic[i, j])
            _expm_into(a, e, w, b, thetas)
            _matmul(e, phi, t)
            phi[:, :] = t
        for i in range(n):  # back to the state (p, p'): Phi = T^-1 Phi' T, T = diag(c I, I)
            for j in range(n):
                phi[i, n + j] /= c
                phi[n + i, j] *= c


def expm_stack(a: npt.ArrayLike) -> FloatArray:
    """``exp(A)`` of every matrix of a real stack ``(..., m, m)``, same shape.

    A stack with a non-finite entry is handed to ``scipy.linalg.expm`` whole, which treats it as before.
    """
    stack = np.asarray(a, dtype=np.float64)
    if stack.ndim < 2 or stack.shape[-1] != stack.shape[-2]:
        raise ValueError(f"expected a stack of square matrices (..., m, m), got shape {stack.shape}")
    if not np.isfinite(stack).all():
        return np.asarray(scipy.linalg.expm(stack), dtype=np.float64)
    m = stack.shape[-1]
    flat = np.ascontiguousarray(stack.reshape(-1, m, m))
    out = np.empty_like(flat)
    _expm_kernel(flat, out, _PADE, _THETAS)
    return out.reshape(stack.shape)


def monodromy_stack(
    stiffness: npt.ArrayLike, damping: npt.ArrayLike, gyroscopic: npt.ArrayLike, speeds: npt.ArrayLike
) -> FloatArray:
    """Monodromy matrices of ``p'' + (D + speed H) p' + S_k p = 0`` over one revolution, per speed.

    The revolution is split into ``steps`` equal intervals with ``S`` constant on each (exponential midpoint
    rule): ``Phi = E_{steps-1} ... E_1 E_0``, ``E_k = exp(A_k h)``, ``A_k = [[0, I], [-S_k, -(D + speed H)]]``,
    ``h = 2 pi / (speed steps)``.

    Parameters
    ----------
    stiffness : array_like, shape (steps, n, n)
        ``S_k`` [1/s^2].
    damping, gyroscopic : array_like, shape (n, n)
        ``D`` [1/s] and ``H`` [-].
    speeds : array_like, shape (n_speeds,)
        Spin speeds [rad/s], > 0.

    Returns
    -------
    ndarray, shape (n_speeds, 2n, 2n)
        The monodromy matrices (state ``(p, p')``); NaN if an input is not finite (the step exponentials'
        NaN would fill every product).
    """
    k = np.ascontiguousarray(stiffness, dtype=np.float64)
    d = np.ascontiguousarray(damping, dtype=np.float64)
    g = np.ascontiguousarray(gyroscopic, dtype=np.float64)
    w = np.ascontiguousarray(speeds, dtype=np.float64).reshape(-1)
    n = k.shape[1]
    out = np.full((w.size, 2 * n, 2 * n), np.nan)
    if all(np.isfinite(x).all() for x in (k, d, g, w)):
        _monodromy_kernel(k, d, g, w, out, _PADE, _THETAS)
    return out
