"""rotorlab transient and harmonic solvers vs ROSS on the issue-5 case, in one process.

Run in the bench environment (rotorlab editable + ross-rotordynamics 2.3, see benchmarks/ross_env.md)::

    .venv-bench/bin/python benchmarks/bench_transient.py            # the full case (ROSS takes minutes)
    .venv-bench/bin/python benchmarks/bench_transient.py --duration 0.2   # a tenth of the run-up, both sides

Case (issue 5): paper 001 rotor (aluminium shaft L = 1.2 m, D = 50 mm, 12 Euler-Bernoulli elements, supports
k = 1e5 N/m, c = 20 N s/m at both ends), unbalance 3 g at 25 mm at mid-span (node 6), crack a/D = 0.3 at
mid-span (end of element 5, at node 6), run-up 0 -> 3000 rpm in 2 s, dt = 1e-4 s, gravity on.

* Intact run-up (same case without crack) vs ROSS ``run_time_response``: checks that both model the same rotor.
* Mayes breathing: rotorlab ``run_transient`` with ``MayesCrack`` (12 modes + static corrections, and the
  full 65-DOF model) vs ROSS ``run_crack(crack_model="Mayes")``. ROSS runs pseudo-modal with 12 modes (its
  full-model Newmark does not converge at its default tolerance on this rotor: it raises "Newton-Raphson
  algorithm is taking a long time to converge"). Same-answer check: the 1X amplitude at node 6 over the last
  0.2 s of the run (least-squares fit of cos/sin of the shaft angle).
* Response-dependent breathing (rotorlab ``ResponseDependentCrack``) vs the same ROSS Mayes run.
* Unbalance response over 500 speeds: ``run_unbalance_response`` vs ROSS ``run_unbalance_response``; time and
  traced peak memory.
* Peak traced memory (tracemalloc) of the rotorlab Mayes run-up with all nodes saved, steps per second and
  simulated seconds per wall second.

BLAS is pinned to one thread for both libraries (set before numpy is imported). Timings are best of
``--repeat`` (rotorlab) after a warm-up that compiles/loads the numba cache; ROSS runs once after an untimed
short warm-up (its Newmark step is a numba function compiled on first use, ~20 s, not cached).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import math  # noqa: E402
import time  # noqa: E402
import tracemalloc  # noqa: E402
import warnings  # noqa: E402
from collections.abc import Callable  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

from rotorlab.analyses.drives import SpeedRamp  # noqa: E402
from rotorlab.analyses.harmonic import run_unbalance_response  # noqa: E402
from rotorlab.analyses.transient import ElementCrack, TransientOptions, TransientOutputs, run_transient  # noqa: E402
from rotorlab.cracks.models import make_crack_model  # noqa: E402
from rotorlab.elements.bearing import Bearing  # noqa: E402
from rotorlab.elements.cracked_shaft import CrackedShaft  # noqa: E402
from rotorlab.materials import Material  # noqa: E402
from rotorlab.models.fe_rotor import FERotor, ShaftSegment, Unbalance  # noqa: E402

E, RHO, NU = 70e9, 2700.0, 0.33
L_EL, D, N_EL, MID = 0.1, 0.05, 12, 6
K_SUP, C_SUP = 1e5, 20.0
UNB = 3e-3 * 0.025  # [kg m]
DEPTH = 0.3
TOP = 3000.0 * math.pi / 30.0  # [rad/s]
DT = 1e-4


def rotorlab_rotor() -> FERotor:
    al = Material(density=RHO, youngs_modulus=E, shear_modulus=E / (2 * (1 + NU)))
    seg = tuple(ShaftSegment(length=L_EL, outer_diameter=D, material=al) for _ in range(N_EL))
    b = Bearing(kxx=K_SUP, kyy=K_SUP, cxx=C_SUP, cyy=C_SUP)
    return FERotor(
        shaft=seg, bearings=((0, b), (N_EL, b)), timoshenko=False,
        unbalances=(Unbalance(node=MID, mass=3e-3, radius=0.025),),
    )  # fmt: skip


def rotorlab_crack(name: str) -> ElementCrack:
    al = rotorlab_rotor().shaft[0].material
    shaft = CrackedShaft(length=L_EL, radius=D / 2, material=al, depth_ratio=DEPTH, crack_position=L_EL,
                         timoshenko=False)  # fmt: skip
    return ElementCrack(element=MID - 1, model=make_crack_model(name, shaft))


def ross_rotor() -> Any:
    import ross as rs

    mat = rs.Material(name="Al_bench_transient", rho=RHO, E=E, Poisson=NU)
    shaft = [
        rs.ShaftElement(L=L_EL, idl=0.0, odl=D, material=mat, shear_effects=False, rotary_inertia=True,
                        gyroscopic=True)
        for _ in range(N_EL)
    ]  # fmt: skip
    bearings = [rs.BearingElement(n=n, kxx=K_SUP, kyy=K_SUP, cxx=C_SUP, cyy=C_SUP) for n in (0, N_EL)]
    return rs.Rotor(shaft, [], bearings)


def one_x(t: np.ndarray, angle: np.ndarray, x: np.ndarray, window: float) -> float:
    """1X amplitude [m] of ``x`` over the last ``window`` seconds (fit of 1, cos, sin of the angle)."""
    sel = t >= t[-1] - window
    basis = np.stack([np.ones(sel.sum()), np.cos(angle[sel]), np.sin(angle[sel])], axis=1)
    coef, *_ = np.linalg.lstsq(basis, x[sel], rcond=None)
    return float(math.hypot(coef[1], coef[2]))


def timed(fn: Callable[[], Any], repeat: int) -> tuple[float, Any]:
    best, out = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def traced_peak(fn: Callable[[], Any]) -> float:
    tracemalloc.start()
    fn()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak / 2**20


def run_rotorlab(
    duration: float, crack: str | None, n_modes: int | None, nodes: tuple[int, ...] | None = (MID,)
) -> Any:
    drive = SpeedRamp(start_speed=0.0, end_speed=TOP, acceleration=TOP / 2.0)
    return run_transient(
        rotorlab_rotor(), drive, duration, outputs=TransientOutputs(nodes=nodes),
        options=TransientOptions(time_step=DT, n_modes=n_modes),
        crack=None if crack is None else rotorlab_crack(crack),
    )  # fmt: skip


def intact_row(duration: float, repeat: int) -> tuple[str, float, float, str]:
    """Uncracked run-up, both libraries (ROSS run_time_response with the force run_crack builds)."""
    rotor = ross_rotor()
    t = np.arange(0.0, duration + 0.5 * DT, DT)
    speed = TOP / 2.0 * t
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        force = rotor.unbalance_force_over_time([MID], [UNB], [0.0], speed, t)
        force = force + rotor.gravitational_force()[:, np.newaxis]
        for n in (50, t.size):  # the first call jit-compiles ROSS's Newmark step: untimed warm-up
            t0 = time.perf_counter()
            res = rotor.run_time_response(speed=speed[:n], F=force.T[:n], t=t[:n], method="newmark",
                                          model_reduction={"num_modes": 12})  # fmt: skip
            t_ross = time.perf_counter() - t0
    t_rl, mine = timed(lambda: run_rotorlab(duration, None, 12), repeat)
    window = min(0.2, 0.5 * duration)
    a_ross = one_x(t, 0.5 * (TOP / 2.0) * t**2, np.asarray(res.yout[:, 6 * MID]), window)
    a = one_x(mine.t, mine.angle, mine.x[:, 0], window)
    note = f"1X {a * 1e6:.3f} um vs ROSS {a_ross * 1e6:.3f} um ({100 * (a / a_ross - 1):+.2f} %); ROSS {t_ross:.2f} s"
    return ("intact run-up, 12 modes", t_rl, t_ross / t_rl, note)


def run_ross(duration: float) -> tuple[float, Any, np.ndarray]:
    rotor = ross_rotor()

    def call(t_end: float) -> tuple[float, Any, np.ndarray]:
        t = np.arange(0.0, t_end + 0.5 * DT, DT)
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = rotor.run_crack(n=MID - 1, depth_ratio=DEPTH, node=[MID], unbalance_magnitude=[UNB],
                                  unbalance_phase=[0.0], speed=TOP / 2.0 * t, t=t, crack_model="Mayes",
                                  model_reduction={"num_modes": 12})  # fmt: skip
        return time.perf_counter() - t0, res, t

    call(0.005)  # warm-up: ROSS jit-compiles its Newmark step (numba, not cached) on the first call
    return call(duration)


def transient_rows(duration: float, repeat: int) -> list[tuple[str, float, float, str]]:
    n_steps = round(duration / DT)
    for crack in ("mayes", "response_dependent"):
        run_rotorlab(0.01, crack, 12)  # warm-up: numba cache, crack tables
    t_red, r_red = timed(lambda: run_rotorlab(duration, "mayes", 12), repeat)
    t_full, r_full = timed(lambda: run_rotorlab(duration, "mayes", None), repeat)
    t_rd, r_rd = timed(lambda: run_rotorlab(duration, "response_dependent", 12), 1)
    t_ross, r_ross, t_axis = run_ross(duration)
    phi = 0.5 * (TOP / 2.0) * t_axis**2
    window = min(0.2, 0.5 * duration)
    a_ross = one_x(t_axis, phi, np.asarray(r_ross.yout[:, 6 * MID]), window)
    rows = []
    for label, el, res in (("Mayes, 12 modes", t_red, r_red), ("Mayes, full 65 DOF", t_full, r_full),
                           ("response-dependent, 12 modes", t_rd, r_rd)):  # fmt: skip
        a = one_x(res.t, res.angle, res.x[:, 0], window)
        note = f"1X {a * 1e6:.3f} um vs ROSS {a_ross * 1e6:.3f} um ({100 * (a / a_ross - 1):+.2f} %), {res.message}"
        rows.append((label, el, t_ross / el, note))
        print(f"  {label:30s} {n_steps / el:10.0f} steps/s  {duration / el:8.3f} sim s / wall s  "
              f"iterations/step {res.n_iterations / res.n_steps:.2f}")  # fmt: skip
    rows.append(("ROSS run_crack Mayes (12 modes)", t_ross, 1.0, f"1X {a_ross * 1e6:.3f} um"))
    return rows


def harmonic_rows(repeat: int) -> list[tuple[str, float, float, str]]:
    speeds = np.linspace(1.0, TOP, 500)
    rotor, rr = rotorlab_rotor(), ross_rotor()

    def ross_call() -> Any:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return rr.run_unbalance_response(node=[MID], unbalance_magnitude=[UNB], unbalance_phase=[0.0],
                                             frequency=speeds)  # fmt: skip

    run_unbalance_response(rotor, speeds[:3])
    t_rl, res = timed(lambda: run_unbalance_response(rotor, speeds), repeat)
    t_ro, ross = timed(ross_call, 1)
    m_rl = traced_peak(lambda: run_unbalance_response(rotor, speeds))
    m_ro = traced_peak(ross_call)
    amp_ro = np.abs(np.asarray(ross.forced_resp)[6 * MID])
    diff = float(np.max(np.abs(np.abs(res.x[:, MID]) - amp_ro)) / np.max(amp_ro))
    return [
        ("unbalance response 500 speeds", t_rl, t_ro / t_rl, f"traced peak {m_rl:.1f} MB; max |x6| diff {diff:.1e}"),
        ("ROSS run_unbalance_response", t_ro, 1.0, f"traced peak {m_ro:.1f} MB ({m_ro / m_rl:.0f}x rotorlab)"),
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=2.0, help="simulated run-up time [s] (full: 2)")
    parser.add_argument("--repeat", type=int, default=3, help="best-of repeats for rotorlab timings")
    args = parser.parse_args()
    print(f"Case: paper 001 rotor, {N_EL} elements, 3 g at 25 mm, Mayes/response-dependent crack a/D = {DEPTH},"
          f" run-up to 3000 rpm at {TOP / 2:.1f} rad/s^2 for {args.duration} s, dt = {DT} s, gravity on")  # fmt: skip
    rows = [intact_row(args.duration, args.repeat), *transient_rows(args.duration, args.repeat)]
    rows += harmonic_rows(args.repeat)
    mem = traced_peak(lambda: run_rotorlab(args.duration, "mayes", None, nodes=None))
    print(f"\n{'case':34s} {'time [s]':>10s} {'ROSS / rotorlab':>16s}  notes")
    for label, el, ratio, note in rows:
        print(f"{label:34s} {el:10.3f} {ratio:16.1f}  {note}")
    print(f"\nPeak traced memory of the rotorlab Mayes run-up (full model, all 13 nodes saved): {mem:.1f} MB")


if __name__ == "__main__":
    main()
