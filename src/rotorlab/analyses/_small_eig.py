"""Eigenvalues of a stack of small real matrices in one compiled pass (internal to analyses).

``numpy.linalg.eigvals`` hands each matrix of a stack to LAPACK's ``dgeev``, ~7 us for a 6 x 6 (balancing,
Hessenberg reduction, QR, and the call's own set-up): the de Laval stability map solves ~5000 of them, and its
band-edge searches a few hundred more one at a time at ~50 us each (Python and numpy overhead around the call).
Here each matrix goes through the textbook algorithm in compiled code:

* balancing by powers of two (Parlett & Reinsch 1969, "Balancing a matrix for calculation of eigenvalues and
  eigenvectors", Numer. Math. 13 293-304; exact similarity, no rounding), which brings the 1/s and 1/s^2 blocks
  of a state matrix to comparable norms;
* reduction to upper Hessenberg form by Householder reflections (Golub & Van Loan, Matrix Computations, 4th ed.,
  Algorithm 7.4.2);
* the implicit double-shift (Francis) QR iteration on the Hessenberg matrix with deflation at negligible
  subdiagonals and the exceptional shifts after 10 and 20 iterations (Golub & Van Loan, Algorithm 7.5.2 and
  section 7.5.6; Wilkinson & Reinsch, Handbook for Automatic Computation II, contribution II/14 "hqr").

Each matrix is first scaled by the power of two that brings its largest entry near 1, and each 2 x 2 block's
eigenvalues are computed in units of its largest entry, so that no product of entries under- or overflows.
The result is backward stable like LAPACK's: each eigenvalue is exact for a matrix within a few unit
round-offs (relative) of the given one (``tests/property/test_small_eig_props.py`` measures it, and the
agreement with numpy). A matrix on which the iteration has not converged in ``MAX_SWEEPS`` sweeps per
eigenvalue, or whose eigenvalues are not finite, is handed to ``numpy.linalg.eigvals`` instead.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import numpy.typing as npt
from numba import njit

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]

#: Double-shift sweeps allowed per eigenvalue (or pair) before the matrix is handed to LAPACK [-]. Two or three
#: sweeps converge an eigenvalue of a 6 x 6 state matrix; EISPACK's hqr allows 30.
MAX_SWEEPS = 30
#: Balancing stops when a sweep changes no row norm by more than this factor [-] (Parlett & Reinsch's 0.95).
BALANCE_GAIN = 0.95


@njit(cache=True, nogil=True, error_model="numpy")
def _balance(a: FloatArray) -> None:  # pragma: no cover - compiled
    """Scale rows and columns of ``a`` in place by powers of two until their off-diagonal norms are alike."""
    n = a.shape[0]
    done = False
    while not done:
        done = True
        for i in range(n):
            c = 0.0
            r = 0.0
            for j in range(n):
                if j != i:
                    c += abs(a[j, i])
                    r += abs(a[i, j])
            if c == 0.0 or r == 0.0:
                continue
            g = r / 2.0
            f = 1.0
            s = c + r
            while c < g:
                f *= 2.0
                c *= 4.0
            g = r * 2.0
            while c >= g:
                f /= 2.0
                c /= 4.0
            if (c + r) / f < BALANCE_GAIN * s:
                done = False
                for j in range(n):
                    a[i, j] /= f
                for j in range(n):
                    a[j, i] *= f


@njit(cache=True, nogil=True, error_model="numpy")
def _reflect(a: FloatArray, v: FloatArray, k: int, beta: float) -> None:  # pragma: no cover - compiled
    """``a <- H a H`` with ``H = I - beta v v^T``, ``v`` nonzero in entries k+1.. only."""
    n = a.shape[0]
    for j in range(k, n):  # from the left: rows k+1.., columns k.. (the columns before k are zero there)
        p = 0.0
        for i in range(k + 1, n):
            p += v[i] * a[i, j]
        p *= beta
        for i in range(k + 1, n):
            a[i, j] -= p * v[i]
    for i in range(n):  # from the right: columns k+1..
        p = 0.0
        for j in range(k + 1, n):
            p += a[i, j] * v[j]
        p *= beta
        for j in range(k + 1, n):
            a[i, j] -= p * v[j]


@njit(cache=True, nogil=True, error_model="numpy")
def _hessenberg(a: FloatArray, v: FloatArray) -> None:  # pragma: no cover - compiled
    """Reduce ``a`` in place to upper Hessenberg form by Householder similarity transforms (``v``: work, n)."""
    n = a.shape[0]
    for k in range(n - 2):
        norm = 0.0
        for i in range(k + 1, n):
            norm += a[i, k] * a[i, k]
        norm = math.sqrt(norm)
        if norm == 0.0:
            continue
        alpha = -norm if a[k + 1, k] >= 0.0 else norm
        for i in range(k + 1, n):
            v[i] = a[i, k]
        v[k + 1] -= alpha
        vv = 0.0
        for i in range(k + 1, n):
            vv += v[i] * v[i]
        if vv == 0.0:
            continue
        _reflect(a, v, k, 2.0 / vv)
        a[k + 1, k] = alpha
        for i in range(k + 2, n):
            a[i, k] = 0.0


@njit(cache=True, nogil=True, error_model="numpy")
def _francis(a: FloatArray, wr: FloatArray, wi: FloatArray) -> bool:  # noqa: C901, PLR0912, PLR0915  # pragma: no cover - compiled
    """Eigenvalues ``wr + i wi`` of the upper Hessenberg ``a`` (overwritten) by the double-shift QR iteration.

    Returns False if an eigenvalue did not converge in MAX_SWEEPS sweeps.
    """
    n = a.shape[0]
    norm = 0.0
    for i in range(n):
        for j in range(max(i - 1, 0), n):
            norm += abs(a[i, j])
    last = n - 1
    shift = 0.0  # accumulated exceptional shifts
    x = y = w = 0.0
    while last >= 0:
        sweeps = 0
        while True:
            # the active block is rows/columns first..last: look for a negligible subdiagonal entry
            first = 0
            for ll in range(last, 0, -1):
                s = abs(a[ll - 1, ll - 1]) + abs(a[ll, ll])
                if s == 0.0:
                    s = norm
                if abs(a[ll, ll - 1]) + s == s:
                    a[ll, ll - 1] = 0.0
                    first = ll
                    break
            x = a[last, last]
            if first == last:  # a 1 x 1 block: a real eigenvalue
                wr[last] = x + shift
                wi[last] = 0.0
                last -= 1
                break
            y = a[last - 1, last - 1]
            w = a[last, last - 1] * a[last - 1, last]
            if first == last - 1:  # a 2 x 2 block: a real pair or a complex-conjugate pair
                # in units of the block's largest entry, so that its products neither under- nor overflow
                unit = max(abs(x), abs(y), abs(a[last, last - 1]), abs(a[last - 1, last]))
                p = 0.5 * (y - x) / unit
                w = (a[last, last - 1] / unit) * (a[last - 1, last] / unit)
                q = p * p + w
                z = math.sqrt(abs(q))
                x += shift
                if q >= 0.0:
                    z = p + (z if p >= 0.0 else -z)
                    wr[last - 1] = wr[last] = x + z * unit
                    if z != 0.0:
                        wr[last] = x - (w / z) * unit
                    wi[last - 1] = wi[last] = 0.0
                else:
                    wr[last - 1] = wr[last] = x + p * unit
                    wi[last - 1] = -z * unit
                    wi[last] = z * unit
                last -= 2
                break
            if sweeps == MAX_SWEEPS:
                return False
            if sweeps == 10 or sweeps == 20:  # exceptional shift (a cycle of the standard one)
                shift += x
                for i in range(last + 1):
                    a[i, i] -= x
                s = abs(a[last, last - 1]) + abs(a[last - 1, last - 2])
                x = y = 0.75 * s
                w = -0.4375 * s * s
            sweeps += 1
            # the shifts are the eigenvalues of the trailing 2 x 2 (x, y, w); find where the bulge can start:
            # two consecutive small subdiagonal entries, so the first column of the double shift is negligible
            m = last - 2
            p = q = r = 0.0
            while True:
                z = a[m, m]
                r = x - z
                s = y - z
                p = (r * s - w) / a[m + 1, m] + a[m, m + 1]
                q = a[m + 1, m + 1] - z - r - s
                r = a[m + 2, m + 1]
                s = abs(p) + abs(q) + abs(r)
                p /= s
                q /= s
                r /= s
                if m == first:
                    break
                u = abs(a[m, m - 1]) * (abs(q) + abs(r))
                v = abs(p) * (abs(a[m - 1, m - 1]) + abs(z) + abs(a[m + 1, m + 1]))
                if u + v == v:
                    break
                m -= 1
            for i in range(m + 2, last + 1):
                a[i, i - 2] = 0.0
                if i != m + 2:
                    a[i, i - 3] = 0.0
            # chase the bulge: a 3 x 3 Householder reflection per column k, rows first..last
            for k in range(m, last):
                if k != m:
                    p = a[k, k - 1]
                    q = a[k + 1, k - 1]
                    r = a[k + 2, k - 1] if k != last - 1 else 0.0
                    x = abs(p) + abs(q) + abs(r)
                    if x != 0.0:
                        p /= x
                        q /= x
                        r /= x
                s = math.sqrt(p * p + q * q + r * r)
                if p < 0.0:
                    s = -s
                if s == 0.0:
                    continue
                if k == m:
                    if first != m:
                        a[k, k - 1] = -a[k, k - 1]
                else:
                    a[k, k - 1] = -s * x
                p += s
                x = p / s
                y = q / s
                z = r / s
                q /= p
                r /= p
                for j in range(k, last + 1):  # rows k, k+1, k+2
                    p = a[k, j] + q * a[k + 1, j]
                    if k != last - 1:
                        p += r * a[k + 2, j]
                        a[k + 2, j] -= p * z
                    a[k + 1, j] -= p * y
                    a[k, j] -= p * x
                top = min(last, k + 3)
                for i in range(first, top + 1):  # columns k, k+1, k+2
                    p = x * a[i, k] + y * a[i, k + 1]
                    if k != last - 1:
                        p += z * a[i, k + 2]
                        a[i, k + 2] -= p * r
                    a[i, k + 1] -= p * q
                    a[i, k] -= p
    return True


@njit(cache=True, nogil=True, error_model="numpy")
def _solve_one(a: FloatArray, v: FloatArray, wr: FloatArray, wi: FloatArray) -> bool:  # pragma: no cover - compiled
    """Eigenvalues ``wr + i wi`` of ``a`` (overwritten); False if they did not converge or are not finite.

    ``a`` is first scaled by the power of two that brings its largest entry near 1 (exact), so that the
    iteration's products of entries neither under- nor overflow, and the eigenvalues are scaled back.
    """
    n = a.shape[0]
    big = 0.0
    for i in range(n):
        for j in range(n):
            big = max(big, abs(a[i, j]))
    if big == 0.0:
        wr[:] = 0.0
        wi[:] = 0.0
        return True
    exponent = min(max(math.floor(math.log2(big)), -1000), 1000)
    factor = 2.0**-exponent
    for i in range(n):
        for j in range(n):
            a[i, j] *= factor
    _balance(a)
    _hessenberg(a, v)
    converged = _francis(a, wr, wi)
    back = 2.0**exponent
    for i in range(n):
        wr[i] *= back
        wi[i] *= back
        if not (math.isfinite(wr[i]) and math.isfinite(wi[i])):
            converged = False
    return converged


@njit(cache=True, nogil=True, error_model="numpy")
def _eigvals_kernel(stack: FloatArray, out: ComplexArray, ok: npt.NDArray[np.bool_]) -> None:  # pragma: no cover
    n_mat, n = stack.shape[0], stack.shape[1]
    a = np.empty((n, n))
    v = np.empty(n)
    wr = np.empty(n)
    wi = np.empty(n)
    for k in range(n_mat):
        for i in range(n):
            for j in range(n):
                a[i, j] = stack[k, i, j]
        ok[k] = _solve_one(a, v, wr, wi)
        for i in range(n):
            out[k, i] = complex(wr[i], wi[i])


@njit(cache=True, nogil=True, error_model="numpy")
def _polynomial_kernel(  # pragma: no cover - compiled
    coeffs: FloatArray, x: FloatArray, real_max: FloatArray, modulus_max: FloatArray, ok: npt.NDArray[np.bool_]
) -> None:
    order, n = coeffs.shape[0], coeffs.shape[1]
    a = np.empty((n, n))
    v = np.empty(n)
    wr = np.empty(n)
    wi = np.empty(n)
    for k in range(x.size):
        for i in range(n):
            for j in range(n):
                value = coeffs[order - 1, i, j]
                for q in range(order - 2, -1, -1):
                    value = value * x[k] + coeffs[q, i, j]
                a[i, j] = value
        ok[k] = _solve_one(a, v, wr, wi)
        top = -np.inf
        big = 0.0
        for i in range(n):
            top = max(top, wr[i])
            big = max(big, math.hypot(wr[i], wi[i]))
        real_max[k] = top
        modulus_max[k] = big


def polynomial_extremes(coeffs: npt.ArrayLike, x: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Largest real part and largest modulus of the eigenvalues of ``A(x) = sum_q x^q A_q`` at each ``x``.

    Parameters
    ----------
    coeffs : array_like, shape (p, m, m)
        Real coefficient matrices ``A_0 .. A_{p-1}``.
    x : array_like, shape (k,)
        Values of the variable (finite).

    Returns
    -------
    real_max, modulus_max : ndarray, shape (k,)
        ``max Re(lambda)`` and ``max |lambda|`` over the eigenvalues of ``A(x)``. ``A(x)`` is evaluated by
        Horner's rule, ``(A_{p-1} x + A_{p-2}) x + ...``, the same operations as ``A_0 + x (A_1 + x A_2)``.
    """
    c = np.ascontiguousarray(coeffs, dtype=np.float64)
    xs = np.ascontiguousarray(x, dtype=np.float64).reshape(-1)
    if c.ndim != 3 or c.shape[1] != c.shape[2] or c.shape[0] == 0:  # noqa: PLR2004
        raise ValueError(f"expected coefficients of shape (p, m, m), got {c.shape}")
    real_max, modulus_max = np.empty(xs.size), np.empty(xs.size)
    ok = np.zeros(xs.size, dtype=np.bool_)
    if not (np.isfinite(c).all() and np.isfinite(xs).all()):
        ok[:] = False
    elif xs.size:
        _polynomial_kernel(c, xs, real_max, modulus_max, ok)
    if not ok.all():
        w = xs[~ok, None, None]
        lam = np.linalg.eigvals(sum(c[q] * w**q for q in range(c.shape[0])))  # raises on a non-finite matrix
        real_max[~ok], modulus_max[~ok] = lam.real.max(axis=-1), np.abs(lam).max(axis=-1)
    return real_max, modulus_max


def polynomial_extremes_at(coeffs: npt.ArrayLike) -> Callable[[float], tuple[float, float]]:
    """:func:`polynomial_extremes` at one value of ``x``, for searches that evaluate it at many single values.

    The returned function checks and converts ``coeffs`` once and keeps its work arrays (so one such function
    is not to be shared between threads).
    """
    c = np.ascontiguousarray(coeffs, dtype=np.float64)
    if not np.isfinite(c).all():
        return lambda x: tuple(float(v[0]) for v in polynomial_extremes(c, (x,)))  # type: ignore[return-value]
    xs, real_max, modulus_max = np.empty(1), np.empty(1), np.empty(1)
    ok = np.zeros(1, dtype=np.bool_)

    def at(x: float) -> tuple[float, float]:
        xs[0] = x
        if not math.isfinite(x):
            return tuple(float(v[0]) for v in polynomial_extremes(c, xs))  # type: ignore[return-value]
        _polynomial_kernel(c, xs, real_max, modulus_max, ok)
        if not ok[0]:
            return tuple(float(v[0]) for v in polynomial_extremes(c, xs))  # type: ignore[return-value]
        return float(real_max[0]), float(modulus_max[0])

    return at


def eigvals_stack(a: npt.ArrayLike) -> ComplexArray:
    """Eigenvalues of every matrix of a real stack ``(..., m, m)``, shape ``(..., m)`` (in no particular order).

    Parameters
    ----------
    a : array_like, shape (..., m, m)
        Real square matrices.

    Returns
    -------
    ndarray of complex, shape (..., m)
        Their eigenvalues (complex-conjugate pairs with the negative imaginary part first), as
        ``numpy.linalg.eigvals`` gives them up to round-off and order.
    """
    stack = np.asarray(a, dtype=np.float64)
    if stack.ndim < 2 or stack.shape[-1] != stack.shape[-2]:
        raise ValueError(f"expected a stack of square matrices (..., m, m), got shape {stack.shape}")
    m = stack.shape[-1]
    flat = np.ascontiguousarray(stack.reshape(-1, m, m))
    out = np.empty(flat.shape[:2], dtype=np.complex128)
    if flat.shape[0] == 0:
        return out.reshape(stack.shape[:-1])
    if not np.isfinite(flat).all():
        return np.asarray(np.linalg.eigvals(stack), dtype=np.complex128)  # which raises as it does
    ok = np.zeros(flat.shape[0], dtype=np.bool_)
    _eigvals_kernel(flat, out, ok)
    if not ok.all():
        out[~ok] = np.linalg.eigvals(flat[~ok])
    return out.reshape(stack.shape[:-1])
