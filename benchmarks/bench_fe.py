"""rotorlab FE rotor vs ROSS on the paper 001 rotor: agreement, Campbell timing and memory, in one process.

Run in the bench environment (see benchmarks/ross_env.md)::

    .venv-bench/bin/python benchmarks/bench_fe.py            # 12 and 24 elements, 50 speeds
    .venv-bench/bin/python benchmarks/bench_fe.py --repeat 5

Both libraries get the same rotor and mesh: paper 001 Table 1 (aluminium shaft L = 1.2 m, D = 50 mm,
rho = 2700 kg/m^3, E = 70 GPa, nu = 0.33 assumed), Euler-Bernoulli elements with rotary inertia and gyroscopic
terms, isotropic supports k = 1e5 N/m, c = 20 N s/m at both ends. BLAS is pinned to one thread for both
(set before numpy is imported) so that the ratio does not depend on how busy the other core is.

Printed: lateral damped natural frequencies and damping ratios at 0, 500 and 1000 rad/s (max relative
difference), synchronous critical speeds (rotorlab ``run_campbell`` crossings vs ROSS ``run_critical_speed``),
Campbell frequencies over 50 speeds, timings (best of ``--repeat`` after a warm-up) and their ratio, and peak
traced memory (tracemalloc) of one Campbell run each, plus peak RSS of a child process that imports only one
library and runs one Campbell diagram.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import tracemalloc  # noqa: E402
import warnings  # noqa: E402
from collections.abc import Callable  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

from rotorlab.analyses.campbell import run_campbell  # noqa: E402
from rotorlab.analyses.modal import run_modal  # noqa: E402
from rotorlab.analyses.stability import run_stability_map  # noqa: E402
from rotorlab.io import load_rotor  # noqa: E402
from rotorlab.models.fe_rotor import FERotor  # noqa: E402

LENGTH, DIAMETER, RHO, E, NU = 1.2, 0.05, 2700.0, 70e9, 0.33
K_SUPPORT, C_SUPPORT = 1e5, 20.0
SPEEDS = np.linspace(0.0, 1000.0, 50)
N_MODES = 12  # frequencies tracked by both Campbell runs
N_COMPARE = 6  # lateral modes compared (3 forward/backward pairs below 1100 rad/s)


def rotorlab_rotor(n_elements: int) -> FERotor:
    """Paper 001 rotor with ``n_elements`` equal Euler-Bernoulli elements, via the dict form of load_rotor."""
    bearing = {"kxx": K_SUPPORT, "kyy": K_SUPPORT, "cxx": C_SUPPORT, "cyy": C_SUPPORT}
    return load_rotor(
        {
            "model": {"timoshenko": False},
            "materials": {"al": {"density": RHO, "youngs_modulus": E, "poisson_ratio": NU}},
            "shaft": [{"length": LENGTH, "outer_diameter": DIAMETER, "material": "al", "elements": n_elements}],
            "bearing": [{"position": 0.0, **bearing}, {"position": LENGTH, **bearing}],
        }
    )


def ross_rotor(n_elements: int) -> Any:
    """The same rotor in ROSS (shear effects off, rotary inertia and gyroscopic on)."""
    import ross as rs

    mat = rs.Material(name=f"Al_paper001_{n_elements}", rho=RHO, E=E, Poisson=NU)
    shaft = [
        rs.ShaftElement(
            L=LENGTH / n_elements,
            idl=0.0,
            odl=DIAMETER,
            material=mat,
            shear_effects=False,
            rotary_inertia=True,
            gyroscopic=True,
        )
        for _ in range(n_elements)
    ]
    bearings = [
        rs.BearingElement(n=0, kxx=K_SUPPORT, cxx=C_SUPPORT),
        rs.BearingElement(n=n_elements, kxx=K_SUPPORT, cxx=C_SUPPORT),
    ]
    return rs.Rotor(shaft, [], bearings)


def lateral(modal: Any) -> tuple[np.ndarray, np.ndarray]:
    """(w_d, zeta) of the first N_COMPARE lateral rotorlab modes."""
    keep = [i for i, k in enumerate(modal.kinds) if k == "lateral"][:N_COMPARE]
    return modal.natural_frequencies[keep], modal.damping_ratios[keep]


def best_time(setup: Callable[[], Any], fn: Callable[[Any], Any], repeat: int) -> float:
    """Best wall time of ``fn(setup())`` over ``repeat`` runs after one warm-up; setup is not timed.

    A fresh model per run matters for ROSS: ``Rotor.run_modal`` is memoised per instance
    (methodtools.lru_cache), so re-running a Campbell diagram on the same instance only measures cache hits.
    """
    fn(setup())  # warm-up (imports, lazy initialisation in either library)
    times = []
    for _ in range(repeat):
        model = setup()
        t0 = time.perf_counter()
        fn(model)
        times.append(time.perf_counter() - t0)
    return min(times)


def traced_peak(setup: Callable[[], Any], fn: Callable[[Any], Any]) -> float:
    """Peak traced allocation of one call on a fresh model [MiB] (numpy buffers are traced)."""
    model = setup()
    tracemalloc.start()
    fn(model)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak / 2**20


def rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(np.asarray(a) / np.asarray(b) - 1.0)))


def compare(n_elements: int, repeat: int, have_ross: bool) -> dict[str, float]:
    rl = rotorlab_rotor(n_elements)
    out: dict[str, float] = {}
    rs_rotor = ross_rotor(n_elements) if have_ross else None
    if have_ross:
        f_err, z_err = 0.0, 0.0
        for speed in (0.0, 500.0, 1000.0):
            wd, zeta = lateral(run_modal(rl, speed, n_modes=N_MODES))
            m = rs_rotor.run_modal(speed, num_modes=2 * N_MODES)
            f_err = max(f_err, rel(np.sort(wd), np.sort(m.wd[:N_COMPARE])))
            z_err = max(z_err, rel(np.sort(zeta), np.sort(m.damping_ratio[:N_COMPARE])))
        out["freq_rel_diff"], out["zeta_rel_diff"] = f_err, z_err
        crit_rl = sorted(c.speed for c in run_campbell(rl, SPEEDS, (1,), n_modes=N_MODES).critical_speeds)
        crit_rs = np.sort(rs_rotor.run_critical_speed(num_modes=2 * N_MODES).wd())
        k = min(len(crit_rl), N_COMPARE)
        out["crit_rel_diff"] = rel(np.array(crit_rl[:k]), crit_rs[:k])
        camp_rs = rs_rotor.run_campbell(SPEEDS, frequencies=N_MODES)
        camp_rl = run_campbell(rl, SPEEDS, n_modes=N_MODES)
        lat = [j for j, k in enumerate(camp_rl.kinds) if k == "lateral"][:N_COMPARE]
        out["campbell_rel_diff"] = rel(
            np.sort(camp_rl.frequencies[:, lat], axis=1), np.sort(camp_rs.wd[:, :N_COMPARE], axis=1)
        )

        def ross_setup() -> Any:
            return ross_rotor(n_elements)

        def ross_campbell(rotor: Any) -> Any:
            return rotor.run_campbell(SPEEDS, frequencies=N_MODES)

        out["t_ross"] = best_time(ross_setup, ross_campbell, repeat)
        out["mem_ross"] = traced_peak(ross_setup, ross_campbell)

    def rl_setup() -> FERotor:
        return rotorlab_rotor(n_elements)

    out["t_rotorlab"] = best_time(rl_setup, lambda r: run_campbell(r, SPEEDS, n_modes=N_MODES), repeat)
    out["t_rotorlab_exact"] = best_time(
        rl_setup, lambda r: run_campbell(r, SPEEDS, n_modes=N_MODES, basis_modes=None), repeat
    )
    out["mem_rotorlab"] = traced_peak(rl_setup, lambda r: run_campbell(r, SPEEDS, n_modes=N_MODES))
    return out


def stability_map_time(n_elements: int, repeat: int) -> tuple[float, int]:
    """Best time [s] of a 50 speeds x 20 depths Floquet map (Mayes crack at mid-span) and unstable cells."""
    import dataclasses

    from rotorlab.models.fe_rotor import CrackSpec

    rotor = rotorlab_rotor(n_elements)
    mid = n_elements // 2
    cracked = dataclasses.replace(
        rotor, crack=CrackSpec(element=mid, crack_position=0.0, depth_ratio=0.3, model="mayes")
    )
    speeds = np.linspace(20.0, 1000.0, 50)
    depths = np.linspace(0.025, 0.5, 20)
    result = run_stability_map(cracked, speeds, depths)
    t = best_time(lambda: cracked, lambda r: run_stability_map(r, speeds, depths), repeat)
    return t, int(result.unstable.sum())


def monodromy_times(n_elements: int, repeat: int) -> tuple[float, float]:
    """Best times [s] of one map row's monodromy matrices (50 speeds x 48 steps, a/D = 0.3): the compiled pass
    (``rotorlab.analyses._expm.monodromy_stack``) and the straightforward way, ``scipy.linalg.expm`` of the same
    2400 step matrices multiplied in time order in Python (the baseline)."""
    import dataclasses

    import scipy.linalg

    from rotorlab.analyses import stability as st
    from rotorlab.analyses._expm import monodromy_stack
    from rotorlab.models.fe_rotor import CrackSpec

    rotor = rotorlab_rotor(n_elements)
    cracked = dataclasses.replace(
        rotor, crack=CrackSpec(element=n_elements // 2, crack_position=0.0, depth_ratio=0.3, model="mayes")
    )
    steps, n_modes = 48, 4
    block = st._lateral_block(cracked, n_modes)
    angles = 2.0 * np.pi * (np.arange(steps) + 0.5) / steps
    change = st._reduced_crack_change(cracked, block, st._axial_torsional_flexibility(cracked), angles)
    stiffness = st._slow_stiffness(block, change, n_modes)
    damping, gyroscopic = block.minv_c[:n_modes, :n_modes], block.minv_g[:n_modes, :n_modes]
    speeds = np.linspace(20.0, 1000.0, 50)

    def with_scipy() -> list[np.ndarray]:
        out = []
        for speed in speeds:
            a = np.zeros((steps, 2 * n_modes, 2 * n_modes))
            a[:, :n_modes, n_modes:] = np.eye(n_modes)
            a[:, n_modes:, :n_modes] = -stiffness
            a[:, n_modes:, n_modes:] = -(damping + speed * gyroscopic)
            phi = np.eye(2 * n_modes)
            for e in scipy.linalg.expm(a * (2.0 * np.pi / (speed * steps))):
                phi = e @ phi
            out.append(phi)
        return out

    compiled = best_time(lambda: None, lambda _: monodromy_stack(stiffness, damping, gyroscopic, speeds), repeat)
    return compiled, best_time(lambda: None, lambda _: with_scipy(), repeat)


def child_rss(library: str, n_elements: int) -> float:
    """Peak RSS [MiB] of a fresh interpreter importing one library and running one Campbell diagram."""
    cmd = [sys.executable, __file__, "--rss-child", library, "--elements", str(n_elements)]
    res = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return float(json.loads(res.stdout.strip().splitlines()[-1])["rss_mib"])


def _vm_hwm() -> float:
    """Peak resident set of this process [MiB] from /proc (VmHWM is reset by exec, unlike ru_maxrss)."""
    with open("/proc/self/status", encoding="ascii") as fh:
        for line in fh:
            if line.startswith("VmHWM:"):
                return float(line.split()[1]) / 1024.0
    return float("nan")


def rss_child(library: str, n_elements: int) -> None:
    if library == "ross":
        ross_rotor(n_elements).run_campbell(SPEEDS, frequencies=N_MODES)
    else:
        run_campbell(rotorlab_rotor(n_elements), SPEEDS, n_modes=N_MODES)
    print(json.dumps({"rss_mib": _vm_hwm()}))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--elements", type=int, nargs="*", default=[12, 24])
    parser.add_argument("--rss-child", choices=["ross", "rotorlab"])
    args = parser.parse_args()
    warnings.filterwarnings("ignore")
    if args.rss_child:
        rss_child(args.rss_child, args.elements[0])
        return
    try:
        import ross  # noqa: F401

        have_ross = True
    except ImportError:
        have_ross = False
        print("ROSS is not importable in this environment: rotorlab timings only (see benchmarks/ross_env.md)")
    print(f"Campbell: {SPEEDS.size} speeds 0..{SPEEDS[-1]:.0f} rad/s, {N_MODES} modes; best of {args.repeat}")
    header = (
        f"{'elements':>8} {'freq diff':>10} {'zeta diff':>10} {'crit diff':>10} {'campb diff':>10} "
        f"{'ROSS [s]':>9} {'rl [s]':>8} {'ratio':>7} {'rl exact':>9} {'ratio':>7} "
        f"{'mem ROSS':>9} {'mem rl':>7} {'RSS ROSS':>9} {'RSS rl':>7}"
    )
    print(header)
    for n in args.elements:
        r = compare(n, args.repeat, have_ross)
        nan = float("nan")
        t_ross = r.get("t_ross", nan)
        rss_ross = child_rss("ross", n) if have_ross else nan
        rss_rl = child_rss("rotorlab", n)
        print(
            f"{n:>8d} {r.get('freq_rel_diff', nan):>10.2e} {r.get('zeta_rel_diff', nan):>10.2e} "
            f"{r.get('crit_rel_diff', nan):>10.2e} {r.get('campbell_rel_diff', nan):>10.2e} "
            f"{t_ross:>9.3f} {r['t_rotorlab']:>8.4f} {t_ross / r['t_rotorlab']:>6.1f}x "
            f"{r['t_rotorlab_exact']:>9.4f} {t_ross / r['t_rotorlab_exact']:>6.1f}x "
            f"{r.get('mem_ross', nan):>8.1f}M {r['mem_rotorlab']:>6.1f}M {rss_ross:>8.0f}M {rss_rl:>6.0f}M"
        )
    print("diff = max relative difference rotorlab vs ROSS (lateral modes); mem = tracemalloc peak [MiB];")
    print("RSS = peak resident set of a child process running one Campbell diagram [MiB]; rl exact = no Ritz basis")
    print()
    print("Floquet stability map, 50 speeds (20..1000 rad/s) x 20 depths (a/D 0.025..0.5), Mayes crack at mid-span")
    print(f"{'elements':>8} {'time [s]':>9} {'budget':>7} {'unstable cells':>15}")
    for n in args.elements:
        t, n_unstable = stability_map_time(n, args.repeat)
        print(f"{n:>8d} {t:>9.3f} {'2.0 s':>7} {n_unstable:>15d}")
    print()
    print("One map row's monodromy matrices (50 speeds x 48 steps): compiled pass vs scipy.linalg.expm per step")
    print(f"{'elements':>8} {'compiled [ms]':>14} {'scipy [ms]':>11} {'ratio':>7}")
    for n in args.elements:
        compiled, baseline = monodromy_times(n, args.repeat)
        print(f"{n:>8d} {compiled * 1e3:>14.2f} {baseline * 1e3:>11.2f} {compiled / baseline:>7.3f}")


if __name__ == "__main__":
    main()
