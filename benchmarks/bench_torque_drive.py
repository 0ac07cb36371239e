"""Torque-driven run-ups (the spin a degree of freedom): the compiled loop against the readable one, one process.

Run::

    .venv/bin/python benchmarks/bench_torque_drive.py              # best of 3 (compiled), 1 (readable)
    .venv/bin/python benchmarks/bench_torque_drive.py --repeat 5

Case: the paper 001 rotor (12 Euler-Bernoulli elements, supports 1e5 N/m and 20 N s/m) with a 30 g unbalance
at 25 mm at mid-span, gravity on, driven from 20 rad/s by a linear DC motor (0.05 N m stall, 330 rad/s no-load)
for 2 s at dt = 5e-4 s, 8 modes plus static corrections, and the full model (65 DOF). Cracks: none, Mayes
(a/D = 0.3, a trigonometric block) and response-dependent (a table). Baseline: the same run with
``NewmarkOptions(compiled=False)``, the readable Python step (``rotorlab.integrate._stepper``), which ROSS has
no counterpart of (its time response prescribes the speed). Printed: both times, their ratio, and the largest
speed difference between the two (the same fixed point, so rounding). BLAS pinned to one thread.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
from dataclasses import replace  # noqa: E402

import numpy as np  # noqa: E402

from rotorlab.analyses.drives import LinearMotor, TorqueDrive  # noqa: E402
from rotorlab.analyses.transient import (  # noqa: E402
    ElementCrack,
    TransientOptions,
    TransientOutputs,
    TransientResult,
    run_transient,
)
from rotorlab.cracks.models import make_crack_model  # noqa: E402
from rotorlab.elements.bearing import Bearing  # noqa: E402
from rotorlab.elements.cracked_shaft import CrackedShaft  # noqa: E402
from rotorlab.integrate.newmark import NewmarkOptions  # noqa: E402
from rotorlab.materials import Material  # noqa: E402
from rotorlab.models.fe_rotor import FERotor, ShaftSegment, Unbalance  # noqa: E402
from timing import best_and_median  # noqa: E402

MID = 6
AL = Material(density=2700.0, youngs_modulus=70e9, shear_modulus=70e9 / 2.66)
DRIVE = TorqueDrive(motor=LinearMotor(stall_torque=0.05, no_load_speed=330.0), initial_speed=20.0, drag=1e-4)
DURATION, STEP = 2.0, 5e-4


def rotor() -> FERotor:
    seg = tuple(ShaftSegment(length=0.1, outer_diameter=0.05, material=AL) for _ in range(12))
    b = Bearing(kxx=1e5, kyy=1e5, cxx=20.0, cyy=20.0)
    base = FERotor(shaft=seg, bearings=((0, b), (12, b)), timoshenko=False)
    return replace(base, unbalances=(Unbalance(node=MID, mass=30e-3, radius=0.025),))


def crack(name: str | None) -> ElementCrack | None:
    if name is None:
        return None
    shaft = CrackedShaft(length=0.1, radius=0.025, material=AL, depth_ratio=0.3, crack_position=0.1,
                         timoshenko=False)  # fmt: skip
    return ElementCrack(element=MID - 1, model=make_crack_model(name, shaft))


def run(name: str | None, n_modes: int | None, compiled: bool) -> TransientResult:
    opts = TransientOptions(time_step=STEP, n_modes=n_modes, newmark=NewmarkOptions(compiled=compiled))
    return run_transient(rotor(), DRIVE, DURATION, outputs=TransientOutputs(nodes=(MID,)), options=opts,
                         crack=crack(name))  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=3, help="best-of repeats of the compiled runs")
    args = parser.parse_args()
    print(f"Torque drive, {DURATION} s at dt = {STEP} s ({round(DURATION / STEP)} steps); load average "
          "{:.2f} {:.2f} {:.2f}".format(*os.getloadavg()))  # fmt: skip
    print(f"{'case':32s} {'compiled [s]':>13s} {'readable [s]':>13s} {'readable / compiled':>20s}  speed diff")
    for name in (None, "mayes", "response_dependent"):
        for n_modes in (8, None):
            run(name, n_modes, True)  # compiles (or loads) the numba kernel
            fast, _ = best_and_median(lambda n=name, m=n_modes: run(n, m, True), args.repeat)
            slow, _ = best_and_median(lambda n=name, m=n_modes: run(n, m, False), 1)
            a, b = run(name, n_modes, True), run(name, n_modes, False)
            diff = float(np.max(np.abs(a.speed - b.speed)) / np.max(np.abs(b.speed)))
            label = f"{name or 'intact'}, {'full 65 DOF' if n_modes is None else f'{n_modes} modes'}"
            print(f"{label:32s} {fast:13.3f} {slow:13.3f} {slow / fast:20.1f}  {diff:.1e}"
                  f" (end speed {b.speed[-1]:.1f} rad/s)")  # fmt: skip


if __name__ == "__main__":
    main()
