"""numba kernel of the fast ridge (private): a Viterbi pass with a quadratic jump penalty.

Readable Python it replaces (O(n_freq^2) per column)::

    acc = cost[:, 0]
    for t in range(1, n_time):
        total = acc[None, :] + lam * (pos[:, None] - pos[None, :]) ** 2   # [to, from]
        back[:, t] = total.argmin(axis=1)
        acc = total.min(axis=1) + cost[:, t]

The inner minimisation is the 1-D generalised distance transform of Felzenszwalb & Huttenlocher (Theory of
Computing 8 (2012) 415-428): the lower envelope of the parabolas ``acc[q] + lam (p - pos[q])^2``, found in
O(n_freq) for any ascending positions ``pos``. The result is the same optimum, in O(n_freq n_time).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from numba import njit


@njit(cache=True, nogil=True)
def _envelope_step(  # pragma: no cover - compiled
    acc: npt.NDArray[np.float64],
    pos: npt.NDArray[np.float64],
    lam: float,
    v: npt.NDArray[np.int64],
    z: npt.NDArray[np.float64],
    out: npt.NDArray[np.float64],
    arg: npt.NDArray[np.int32],
) -> None:
    n = acc.size
    k = 0
    v[0] = 0
    z[0] = -np.inf
    z[1] = np.inf
    for q in range(1, n):
        while True:
            r = v[k]
            # where parabola q meets parabola r: (pos_q + pos_r) / 2 + (acc_q - acc_r) / (2 lam (pos_q - pos_r)),
            # with the difference divided by lam first: a penalty so small that 2 lam (pos_q - pos_r) underflows
            # to 0 (5e-324, found by hypothesis) gives +-inf (one parabola below the other everywhere), not 0/0
            s = 0.5 * (pos[q] + pos[r]) + ((acc[q] - acc[r]) / lam) / (2.0 * (pos[q] - pos[r]))
            if k > 0 and s <= z[k]:  # z[0] = -inf, so the search stops at k = 0
                k -= 1
            else:
                break
        k += 1
        v[k] = q
        z[k] = s
        z[k + 1] = np.inf
    k = 0
    for p in range(n):
        while z[k + 1] < pos[p]:
            k += 1
        q = v[k]
        d = pos[p] - pos[q]
        out[p] = acc[q] + lam * d * d
        arg[p] = q


@njit(cache=True, nogil=True)
def viterbi_quadratic(  # pragma: no cover - compiled
    cost: npt.NDArray[np.float64], pos: npt.NDArray[np.float64], lam: float
) -> npt.NDArray[np.int64]:
    """Row index per column of the path minimising ``sum cost + lam sum (pos[i_t] - pos[i_{t-1}])^2``."""
    n_freq, n_time = cost.shape
    back = np.empty((n_time, n_freq), dtype=np.int32)
    acc = cost[:, 0].copy()
    out = np.empty(n_freq)
    v = np.empty(n_freq, dtype=np.int64)
    z = np.empty(n_freq + 1)
    for t in range(1, n_time):
        _envelope_step(acc, pos, lam, v, z, out, back[t])
        for p in range(n_freq):
            acc[p] = out[p] + cost[p, t]
    path = np.empty(n_time, dtype=np.int64)
    path[n_time - 1] = np.argmin(acc)
    for t in range(n_time - 1, 0, -1):
        path[t - 1] = back[t, path[t]]
    return path
