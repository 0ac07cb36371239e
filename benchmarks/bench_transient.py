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
* Response-dependent breathing (rotorlab ``ResponseDependentCrack``, tabulated over the moment direction) vs
  the same ROSS Mayes run.
* ROSS-convention cases (same-answer check, benchmark-side overrides; the library's physics is unchanged):
  ROSS's Mayes crack is closed at angle 0 and open at pi (ours: open at 0), i.e. its crack sits half a turn
  from ours relative to the unbalance; "angle" applies that convention to our symmetric crack, "angle +
  compliance" also ROSS's compliance (half c44, one-sided c45, nothing else), "+ ROSS element law" also its
  element (only the translational tip stiffness reduced, cross terms dropped), which is indefinite when open
  at a/D = 0.3 and diverges in our implicit integrator with static corrections.
* Unbalance response over 500 speeds: ``run_unbalance_response`` vs ROSS ``run_unbalance_response``; time and
  traced peak memory.
* Per case: steps per second, simulated seconds per wall second, fixed-point iterations per step (mean and
  largest) and peak traced memory (tracemalloc) with node 6 saved; at the end the peak with all nodes saved.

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
from dataclasses import dataclass, field  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any, ClassVar  # noqa: E402

import numpy as np  # noqa: E402

from rotorlab.analyses.drives import SpeedRamp  # noqa: E402
from rotorlab.analyses.harmonic import run_unbalance_response  # noqa: E402
from rotorlab.analyses.transient import ElementCrack, TransientOptions, TransientOutputs, run_transient  # noqa: E402
from rotorlab.cracks.models import CrackModelName, MayesCrack, make_crack_model  # noqa: E402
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


@dataclass(frozen=True, slots=True, kw_only=True)
class _OverriddenCompliance(CrackedShaft):
    """Benchmark-only: the element with an explicit crack-frame compliance instead of the library's."""

    compliance: np.ndarray = field(compare=False, repr=False)

    def crack_compliance(self) -> np.ndarray:
        return self.compliance


def ross_convention_compliance() -> np.ndarray:
    """ROSS's Mayes crack description in our crack frame (P1..P6) [SI].

    ROSS (faults/crack.py) takes c44, c45, c55 from its PAPADOPOULOS.csv at a/R = 2 a/D, scaled by
    (1 - nu^2)/(E R^3), and ignores every other term. Its c55 is our full-width c55; its c44 is the
    one-sided integral (half ours) and its c45 the one-sided integral of an odd integrand (zero for our
    symmetric crack); physics reference section 2. Frames: ROSS x = our Y, ROSS y = -X (gravity -y vs +X), so
    ROSS's moments about x and y at zero angle are -P5 and -P4 and its c45 Mx My term is +c45 P4 P5.
    """
    import csv

    import ross

    path = Path(ross.__file__).parent / "faults" / "data" / "PAPADOPOULOS.csv"
    with path.open() as fh:
        rows = [{k: [float(x) for x in v.strip("[]").split(",")] for k, v in row.items()} for row in csv.DictReader(fh)]
    row = next(r for r in rows if r["c44"][1] >= 2 * DEPTH)
    scale = (1 - NU**2) / (E * (D / 2) ** 3)
    c = np.zeros((6, 6))
    c[3, 3], c[4, 4] = row["c44"][0] * scale, row["c55"][0] * scale
    c[3, 4] = c[4, 3] = row["c45"][0] * scale
    return c


@dataclass(frozen=True, slots=True, kw_only=True)
class _HalfTurn:
    """Benchmark-only: a crack model seen with ROSS's angle convention, ``K_ross(Phi) = K_ours(Phi + pi)``."""

    inner: Any
    name: ClassVar[CrackModelName] = CrackModelName.MAYES
    response_dependent: ClassVar[bool] = False

    @property
    def shaft(self) -> CrackedShaft:
        return self.inner.shaft  # type: ignore[no-any-return]

    @property
    def max_depth_ratio(self) -> float:
        return float(self.inner.max_depth_ratio)

    @property
    def intact_stiffness(self) -> np.ndarray:
        return np.asarray(self.inner.intact_stiffness)

    def stiffness(self, angle: Any, local_displacement: Any = None) -> np.ndarray:
        return np.asarray(self.inner.stiffness(np.asarray(angle, dtype=np.float64) + math.pi))

    def stiffness_change(self, angle: float, local_displacement: np.ndarray) -> np.ndarray:
        return np.asarray(self.inner.stiffness_change(angle + math.pi, local_displacement))


def ross_convention_crack(case: str) -> ElementCrack:
    """The ROSS-convention cases of the Mayes crack, cumulatively.

    ``ross_angle``: our symmetric crack with ROSS's angle convention (open at ``Phi = pi``);
    ``ross_compliance``: and ROSS's compliance (half c44, one-sided c45); ``ross_element``: and ROSS's element
    law (:class:`RossStyleMayes`), i.e. ROSS's Mayes crack in our integrator.
    """
    al = rotorlab_rotor().shaft[0].material
    if case == "ross_angle":
        return ElementCrack(element=MID - 1, model=_HalfTurn(inner=rotorlab_crack("mayes").model))
    if case == "ross_element":
        shaft = CrackedShaft(length=L_EL, radius=D / 2, material=al, depth_ratio=DEPTH, crack_position=L_EL,
                             timoshenko=False)  # fmt: skip
        return ElementCrack(element=MID - 1, model=RossStyleMayes(shaft=shaft, compliance=ross_convention_compliance()))  # type: ignore[arg-type]
    shaft = _OverriddenCompliance(length=L_EL, radius=D / 2, material=al, depth_ratio=DEPTH, crack_position=L_EL,
                                  timoshenko=False, compliance=ross_convention_compliance())  # fmt: skip
    return ElementCrack(element=MID - 1, model=_HalfTurn(inner=MayesCrack(shaft=shaft)))


@dataclass(frozen=True, slots=True, kw_only=True)
class RossStyleMayes:
    """Benchmark-only angle-only crack model following ROSS's Mayes element law, in our frame and DOF order.

    ROSS (faults/crack.py) inverts a 4x4 Euler-Bernoulli cantilever flexibility (tip forces and moments of both
    bending planes, over E I) plus the crack terms c55 (opening moment), c44 and c45, and keeps only the two
    translational diagonal entries ``kc_edge, kc_normal`` of the inverse; the moment-rotation and coupling
    entries stay intact. Mayes with ROSS's angle convention (closed at ``Phi = 0``, open at ``pi``):
    ``k = (k_o + k_c)/2 + (k_o - k_c)/2 cos(Phi)`` along the crack normal (``kc_normal``) and edge
    (``kc_edge``), rotated to the stationary frame, of which again only the diagonal ``k_XX, k_YY`` replaces
    the intact node-2 entries. Element: ``G^T k22 G``. At a/D = 0.3 the open tip block
    ``[[kc_normal, -6EI/L^2], [-6EI/L^2, 4EI/L]]`` has a negative determinant (the law is not a stiffness).
    """

    shaft: CrackedShaft
    compliance: np.ndarray = field(compare=False, repr=False)
    name: ClassVar[CrackModelName] = CrackModelName.MAYES
    response_dependent: ClassVar[bool] = False

    @property
    def max_depth_ratio(self) -> float:
        return self.shaft.max_depth_ratio

    @property
    def intact_stiffness(self) -> np.ndarray:
        return np.asarray(self.shaft.intact.stiffness)

    def _tip_stiffness(self) -> tuple[float, float, float]:
        el = self.shaft
        ei = el.material.youngs_modulus * math.pi * el.radius**4 / 4
        length = el.length
        f, m, r = length**3 / 3, length**2 / 2, length
        co = np.array([[f, 0, 0, m], [0, f, -m, 0], [0, -m, r, 0], [m, 0, 0, r]]) / ei
        cc = co.copy()
        c = self.compliance
        cc[2, 2] += c[4, 4]
        cc[3, 3] += c[3, 3]
        cc[2, 3] += c[3, 4]
        cc[3, 2] += c[3, 4]
        ko, kc = np.linalg.inv(co), np.linalg.inv(cc)
        return float(ko[0, 0]), float(kc[0, 0]), float(kc[1, 1])

    def stiffness(self, angle: Any, local_displacement: Any = None) -> np.ndarray:
        phi = np.asarray(angle, dtype=np.float64)
        ko, kc_edge, kc_normal = self._tip_stiffness()
        k_n = 0.5 * (ko + kc_normal) + 0.5 * (ko - kc_normal) * np.cos(phi)  # ROSS: closed at 0, open at pi
        k_e = 0.5 * (ko + kc_edge) + 0.5 * (ko - kc_edge) * np.cos(phi)
        c2, s2 = np.cos(phi) ** 2, np.sin(phi) ** 2
        k22 = np.broadcast_to(self.intact_stiffness[6:, 6:], (*phi.shape, 6, 6)).copy()
        k22[..., 0, 0] = k_n * c2 + k_e * s2
        k22[..., 1, 1] = k_n * s2 + k_e * c2
        g = self.shaft.rigid_transfer
        out: np.ndarray = g.T @ k22 @ g
        return out

    def stiffness_change(self, angle: float, local_displacement: np.ndarray) -> np.ndarray:
        out: np.ndarray = self.stiffness(angle) - self.intact_stiffness
        return out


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


#: Process CPU time of the last timed() best run [s]: on a loaded machine it is less noisy than wall time.
_CPU: dict[str, float] = {}


def timed(fn: Callable[[], Any], repeat: int) -> tuple[float, Any]:
    best, out = math.inf, None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        el = time.perf_counter() - t0
        if el < best:
            best, _CPU["last"] = el, time.process_time() - c0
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
    """``crack``: None (intact), a model name, or a ROSS-convention case (:func:`ross_convention_crack`)."""
    drive = SpeedRamp(start_speed=0.0, end_speed=TOP, acceleration=TOP / 2.0)
    if crack is None:
        element = None
    elif crack.startswith("ross_"):  # the ROSS-convention cases
        element = ross_convention_crack(crack)
    else:
        element = rotorlab_crack(crack)
    return run_transient(
        rotorlab_rotor(), drive, duration, outputs=TransientOutputs(nodes=nodes),
        options=TransientOptions(time_step=DT, n_modes=n_modes), crack=element,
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
        t0, c0 = time.perf_counter(), time.process_time()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = rotor.run_crack(n=MID - 1, depth_ratio=DEPTH, node=[MID], unbalance_magnitude=[UNB],
                                  unbalance_phase=[0.0], speed=TOP / 2.0 * t, t=t, crack_model="Mayes",
                                  model_reduction={"num_modes": 12})  # fmt: skip
        _CPU["ross"] = time.process_time() - c0
        return time.perf_counter() - t0, res, t

    call(0.005)  # warm-up: ROSS jit-compiles its Newmark step (numba, not cached) on the first call
    return call(duration)


#: (label, crack, modes) of the rotorlab run-ups compared with ROSS's Mayes run.
_TRANSIENT_CASES = (
    ("Mayes, 12 modes", "mayes", 12),
    ("Mayes, full 65 DOF", "mayes", None),
    ("response-dependent, 12 modes", "response_dependent", 12),
    ("ROSS-conv.: angle (open at pi)", "ross_angle", 12),
    ("ROSS-conv.: angle + compliance", "ross_compliance", 12),
    ("ROSS-conv.: + ROSS element law", "ross_element", 12),
)


def transient_rows(duration: float, repeat: int) -> list[tuple[str, float, float, str]]:
    n_steps = round(duration / DT)
    for _, crack, _ in _TRANSIENT_CASES:
        run_rotorlab(0.01, crack, 12)  # warm-up: numba cache, crack tables
    t_ross, r_ross, t_axis = run_ross(duration)
    phi = 0.5 * (TOP / 2.0) * t_axis**2
    window = min(0.2, 0.5 * duration)
    a_ross = one_x(t_axis, phi, np.asarray(r_ross.yout[:, 6 * MID]), window)
    rows = []
    print(f"  {'case':34s} {'steps/s':>10s} {'sim s/wall s':>13s} {'iter/step':>9s} {'max iter':>8s} {'peak MB':>8s}")
    for label, crack, modes in _TRANSIENT_CASES:
        el, res = timed(lambda c=crack, m=modes: run_rotorlab(duration, c, m), repeat)  # type: ignore[misc]
        mem = traced_peak(lambda c=crack, m=modes: run_rotorlab(duration, c, m))  # type: ignore[misc]
        a = one_x(res.t, res.angle, res.x[:, 0], window) if res.success else math.nan
        note = f"1X {a * 1e6:.3f} um vs ROSS {a_ross * 1e6:.3f} um ({100 * (a / a_ross - 1):+.2f} %)"
        note += f"; CPU {_CPU['last'] * 1e3:.1f} ms, CPU ratio {_CPU['ross'] / _CPU['last']:.1f}"
        rows.append((label, el, t_ross / el, note if res.success else f"{note}: {res.message}"))
        print(f"  {label:34s} {n_steps / el:10.0f} {duration / el:13.3f} {res.n_iterations / max(res.n_steps, 1):9.2f}"
              f" {res.max_step_iterations:8d} {mem:8.1f}")  # fmt: skip
    rows.append(("ROSS run_crack Mayes (12 modes)", t_ross, 1.0, f"1X {a_ross * 1e6:.3f} um; CPU {_CPU['ross']:.2f} s"))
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
        ("unbalance response 500 speeds", t_rl, t_ro / t_rl, f"traced peak {m_rl:.2f} MB; max |x6| diff {diff:.1e}"),
        ("ROSS run_unbalance_response", t_ro, 1.0, f"traced peak {m_ro:.2f} MB ({m_ro / m_rl:.1f}x rotorlab)"),
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=2.0, help="simulated run-up time [s] (full: 2)")
    parser.add_argument("--repeat", type=int, default=3, help="best-of repeats for rotorlab timings")
    args = parser.parse_args()
    print(f"Case: paper 001 rotor, {N_EL} elements, 3 g at 25 mm, Mayes/response-dependent crack a/D = {DEPTH},"
          f" run-up to 3000 rpm at {TOP / 2:.1f} rad/s^2 for {args.duration} s, dt = {DT} s, gravity on")  # fmt: skip
    print("load average (1, 5, 15 min) at start: {:.2f} {:.2f} {:.2f}".format(*os.getloadavg()))
    rows = [intact_row(args.duration, args.repeat), *transient_rows(args.duration, args.repeat)]
    rows += harmonic_rows(args.repeat)
    mem = traced_peak(lambda: run_rotorlab(args.duration, "mayes", None, nodes=None))
    mem_rd = traced_peak(lambda: run_rotorlab(args.duration, "response_dependent", 12, nodes=None))
    print(f"\n{'case':34s} {'time [s]':>10s} {'ROSS / rotorlab':>16s}  notes")
    for label, el, ratio, note in rows:
        print(f"{label:34s} {el:10.3f} {ratio:16.1f}  {note}")
    print(
        "\nWhat is compared: ROSS run_crack(crack_model='Mayes') runs pseudo-modal on 12 modes (its full-model"
        " Newmark\ndoes not converge here); rotorlab '12 modes' is 12 undamped modes plus 8 static-correction"
        " vectors (loads,\ncrack block), 20 DOF, and 'full 65 DOF' the unreduced model. Both include building the"
        " crack model and the\nreduction in the timed call; rotorlab's numba kernel is compiled and cached before"
        " timing, ROSS's jit is warmed\nup on a 5 ms run. The 1X difference to ROSS is the crack convention"
        " (ROSS-conv. rows)."
    )
    print("\nload average (1, 5, 15 min) at the end: {:.2f} {:.2f} {:.2f}".format(*os.getloadavg()))
    print(f"\nPeak traced memory, all 13 nodes saved: Mayes full model {mem:.1f} MB, response-dependent 12 modes"
          f" {mem_rd:.1f} MB")  # fmt: skip


if __name__ == "__main__":
    main()
