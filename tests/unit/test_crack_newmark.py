"""The response-dependent crack inside the Newmark solver: implicit (iterated) step, static limit.

A cantilever made of one cracked element (node 1 clamped, crack at the clamp) carries a point mass at node 2
under gravity, with the shaft angle held fixed (speed 0) and heavy damping. The transient must settle on the
static fixed point ``(K + dK(Phi, q)) q = F`` of the response-dependent crack, computed here independently by
direct iteration, and the solver must have iterated its steps (the stiffness depends on the response).
"""

from __future__ import annotations

import numpy as np

from rotorlab.analyses.drives import ConstantSpeed
from rotorlab.cracks.models import ResponseDependentCrack
from rotorlab.elements.cracked_shaft import CrackedShaft
from rotorlab.integrate.newmark import NewmarkOptions, integrate_newmark
from rotorlab.integrate.system import SecondOrderSystem
from rotorlab.materials import Material

STEEL = Material.from_poisson(density=7850.0, youngs_modulus=2.06e11, poisson_ratio=0.3)
#: After 0.3 s at damping ratio ~0.5 on a 300 rad/s mode the transient has decayed by exp(-45): what is left
#: is the solver's fixed-point tolerance (1e-10 relative).
STATIC_RTOL = 1e-6


def test_newmark_settles_on_the_response_dependent_static_solution() -> None:
    shaft = CrackedShaft(length=0.3, radius=0.01, material=STEEL, depth_ratio=0.3, crack_position=0.0)
    crack = ResponseDependentCrack(shaft=shaft)
    k = np.array(shaft.intact.stiffness[6:, 6:])
    mass = np.diag([2.0, 2.0, 2.0, 1e-3, 1e-3, 1e-3])
    damping = 0.5 * 2.0 * np.sqrt(k[0, 0] * 2.0) / k[0, 0] * k + 300.0 * mass  # ~0.5 of critical
    local_map = np.vstack([np.zeros((6, 6)), np.eye(6)])
    system = SecondOrderSystem(
        mass=mass,
        stiffness=k,
        damping=damping,
        local_map=local_map,
        local_stiffness=crack.stiffness_change,
        response_dependent=True,
    )
    force = np.array([2.0 * 9.81, 0.0, 0.0, 0.0, 0.0, 0.0])
    angle = 2.0  # the crack is partly open under the sag (closure onset at pi - asin(0.4) = 2.73 rad)

    def load(t: np.ndarray, *_: np.ndarray) -> np.ndarray:
        return np.tile(force, (t.size, 1))

    result = integrate_newmark(
        system,
        load,
        ConstantSpeed(speed=0.0, initial_angle=angle),
        0.3,
        time_step=2e-4,
        options=NewmarkOptions(rtol=1e-10, atol=1e-16),
    )
    assert result.success
    assert result.n_iterations > result.n_steps  # the response-dependent step was iterated

    q = np.linalg.solve(k, force)
    for _ in range(100):
        dk = local_map.T @ crack.stiffness_change(angle, local_map @ q) @ local_map
        new = np.linalg.solve(k + dk, force)
        if np.max(np.abs(new - q)) <= 1e-14 * np.max(np.abs(new)):
            break
        q = new
    np.testing.assert_allclose(result.displacement[-1], new, rtol=0, atol=STATIC_RTOL * np.max(np.abs(new)))
    fraction = crack.open_fraction(angle, local_map @ new)
    assert 0.0 < fraction < 1.0
    # and the partly open crack sags more than the intact shaft, less than with the crack fully open
    k_open = shaft.flexibility_stiffness(shaft.crack_compliance(), angle)[6:, 6:]
    sag_intact, sag_open = np.linalg.solve(k, force)[0], np.linalg.solve(k_open, force)[0]
    assert sag_intact < new[0] < sag_open


#: Compiled table loop vs the Python loop on the same tabulated crack: identical equations and iteration rule,
#: so the histories differ by rounding amplified over 1500 steps (~1e-12 observed); a wrong rotation, moment
#: map or iteration (e.g. a one-step lag) gives differences of order 1e-3 and fails.
LOOPS_RTOL = 1e-9


def test_compiled_table_loop_matches_python_loop() -> None:
    """A spinning, accelerating cantilever with a response-dependent crack: numba table loop == Python loop."""
    from rotorlab.analyses.drives import SpeedRamp
    from rotorlab.integrate.system import DirectionTable

    shaft = CrackedShaft(length=0.3, radius=0.01, material=STEEL, depth_ratio=0.3, crack_position=0.0)
    crack = ResponseDependentCrack(shaft=shaft)
    k = np.array(shaft.intact.stiffness[6:, 6:])
    mass = np.diag([2.0, 2.0, 2.0, 1e-3, 1e-3, 1e-3])
    gyro = np.zeros((6, 6))
    gyro[3, 4], gyro[4, 3] = 2e-3, -2e-3
    local_map = np.vstack([np.zeros((6, 6)), np.eye(6)])
    keep = np.arange(6, 12)
    table = DirectionTable(table=crack.direction_table, moment_map=crack.moment_map[:, keep], keep=keep)

    def local(angle: float, q: np.ndarray) -> np.ndarray:
        return crack.stiffness_change(angle, local_map @ q)[6:, 6:]

    system = SecondOrderSystem(mass=mass, stiffness=k, damping=1e-4 * k, gyroscopic=gyro, local_map=np.eye(6),
                               local_stiffness=local, response_dependent=True,
                               local_stiffness_table=table)  # fmt: skip

    def load(t: np.ndarray, a: np.ndarray, w: np.ndarray, acc: np.ndarray) -> np.ndarray:
        f = np.zeros((t.size, 6))
        f[:, 0] = 2.0 * 9.81 + 2e-3 * w**2 * np.cos(a)
        f[:, 1] = 2e-3 * w**2 * np.sin(a)
        return f

    ramp = SpeedRamp(start_speed=50.0, end_speed=400.0, acceleration=1000.0)
    runs = [
        integrate_newmark(system, load, ramp, 0.3, time_step=2e-4, options=NewmarkOptions(compiled=c))
        for c in (False, True)
    ]
    assert runs[0].success and runs[1].success and runs[1].n_steps == runs[0].n_steps == 1500
    scale = np.abs(runs[0].displacement).max()
    np.testing.assert_allclose(runs[1].displacement, runs[0].displacement, rtol=0, atol=LOOPS_RTOL * scale)
    assert runs[1].n_iterations == runs[0].n_iterations > runs[0].n_steps  # same iteration, really iterated
    # the crack breathes in this run: its open fraction spans both sides of one half over the run
    pairs = zip(runs[1].angle[::50], runs[1].displacement[::50], strict=True)
    fractions = [crack.open_fraction(float(a), local_map @ d) for a, d in pairs]
    assert min(fractions) < 0.5 < max(fractions)
