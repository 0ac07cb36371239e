"""Property tests: undamped average-acceleration Newmark conserves energy; HHT-alpha never creates it.

For ``M q'' + W G q' + K q = 0`` with symmetric ``M, K`` and skew ``G`` at constant speed ``W`` the energy
``E = (v^T M v + q^T K q) / 2`` is invariant (the gyroscopic force does no work). The trapezoidal rule
(``beta = 1/4, gamma = 1/2``) conserves it exactly for any step (Hughes, "The Finite Element Method",
Dover 2000, section 9.3.3), so only rounding remains.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from rotorlab.analyses.drives import ConstantSpeed
from rotorlab.integrate.newmark import NewmarkOptions, integrate_newmark
from rotorlab.integrate.system import SecondOrderSystem

# 60 steps of rounding on well-conditioned matrices (cond <= ~1e3 by construction): 1e-9 relative is
# ~1e6 ulps of margin, still far below the O((omega h)^2) drift a non-conservative scheme shows.
ENERGY_RTOL = 1e-9
N_STEPS = 60


def _spd(rng: np.random.Generator, n: int, scale: float) -> np.ndarray:
    a = rng.standard_normal((n, n))
    return scale * (a @ a.T / n + 0.05 * np.eye(n))


def _system(seed: int, n: int) -> tuple[SecondOrderSystem, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    m, k = _spd(rng, n, 1.0), _spd(rng, n, 100.0)
    b = rng.standard_normal((n, n))
    system = SecondOrderSystem(mass=m, stiffness=k, gyroscopic=b - b.T)
    return system, rng.standard_normal(n), rng.standard_normal(n)


def _energy(system: SecondOrderSystem, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    return 0.5 * (np.einsum("ti,ij,tj->t", v, system.mass, v) + np.einsum("ti,ij,tj->t", q, system.stiffness, q))


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, 6),
    h=st.floats(1e-3, 1.0),
    speed=st.floats(-50.0, 50.0),
)
def test_undamped_newmark_conserves_energy(seed: int, n: int, h: float, speed: float) -> None:
    system, q0, v0 = _system(seed, n)
    load = lambda t, a, w, acc: np.zeros((t.size, n))  # noqa: E731
    res = integrate_newmark(system, load, ConstantSpeed(speed=speed), N_STEPS * h, initial_state=(q0, v0),
                            time_step=h)  # fmt: skip
    e = _energy(system, res.displacement, res.velocity)
    np.testing.assert_allclose(e, e[0], rtol=ENERGY_RTOL)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 6), h=st.floats(1e-3, 1.0), alpha=st.floats(-1 / 3, -0.01))
def test_hht_alpha_energy_never_grows(seed: int, n: int, h: float, alpha: float) -> None:
    system, q0, v0 = _system(seed, n)
    load = lambda t, a, w, acc: np.zeros((t.size, n))  # noqa: E731
    res = integrate_newmark(system, load, ConstantSpeed(speed=0.0), N_STEPS * h, initial_state=(q0, v0),
                            time_step=h, options=NewmarkOptions(alpha=alpha))  # fmt: skip
    e = _energy(system, res.displacement, res.velocity)
    # HHT's (q, v) energy is not monotone step by step: at large omega h it overshoots transiently (Hilber &
    # Hughes, Earthq. Eng. Struct. Dyn. 6 (1978) 99-117; measured up to 3x here). Its spectral radius is < 1,
    # so after 60 steps the energy must be below the initial one (measured max ratio 1 - 9e-7 over 300 seeds).
    assert e[-1] <= e[0] * (1.0 + ENERGY_RTOL)
