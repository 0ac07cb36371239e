"""Matrix exponentials of a stack of small matrices in one vectorised pass (internal to analyses).

``scipy.linalg.expm`` accepts a stack but treats its matrices one at a time in Python: for the Floquet map of
the FE page (6 depths x 24 speeds x 48 steps of 8 x 8 matrices) that loop was 0.15 of its 0.18 s
(``tests/unit/test_expm.py`` checks this module against it). Here every matrix of the stack goes through
the same operations at once:

* scaling and squaring with the [13/13] Padé approximant of Higham (2005), "The scaling and squaring method
  for the matrix exponential revisited", SIAM J. Matrix Anal. Appl. 26(4) 1179-1193, Algorithm 2.3 without
  its lower orders: ``A`` is scaled by ``2^-s`` with the smallest ``s >= 0`` that brings its 1-norm to at most
  ``theta_13 = 5.37`` (backward error below the unit round-off), and the approximant is squared ``s`` times;
* ``s`` is chosen per matrix, so each has the accuracy it would have alone; the lower orders of Higham's
  algorithm save a few products on matrices of small norm, not worth a branch per matrix here.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import scipy.linalg

FloatArray = npt.NDArray[np.float64]

#: Largest 1-norm for which the [13/13] Padé approximant has a backward error below 2^-53 (Higham 2005, Table 2.3).
THETA_13 = 5.371920351148152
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
    flat = stack.reshape(-1, m, m)
    norm = np.abs(flat).sum(axis=-2).max(axis=-1, initial=0.0)  # 1-norm: the largest column sum
    over = np.where(norm > THETA_13, norm / THETA_13, 1.0)
    squarings = np.ceil(np.log2(over)).astype(np.int64)
    x = flat * np.ldexp(1.0, -squarings)[:, None, None]
    eye = np.eye(m)
    b = PADE_13
    x2 = x @ x
    x4 = x2 @ x2
    x6 = x4 @ x2
    u = x @ (x6 @ (b[13] * x6 + b[11] * x4 + b[9] * x2) + b[7] * x6 + b[5] * x4 + b[3] * x2 + b[1] * eye)
    v = x6 @ (b[12] * x6 + b[10] * x4 + b[8] * x2) + b[6] * x6 + b[4] * x4 + b[2] * x2 + b[0] * eye
    out = np.linalg.solve(v - u, v + u)
    for k in range(int(squarings.max(initial=0))):
        more = squarings > k
        out[more] = out[more] @ out[more]
    return np.asarray(out.reshape(stack.shape), dtype=np.float64)
