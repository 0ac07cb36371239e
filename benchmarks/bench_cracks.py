"""Per-evaluation cost of the crack mechanics, against in-process baselines.

Run::

    .venv/bin/python benchmarks/bench_cracks.py            # best of 5 repeats
    .venv/bin/python benchmarks/bench_cracks.py --repeat 9

For every item the best-of-``repeat`` mean time of one evaluation is printed with the budget of issue 3
(open_crack_compliance <= 50 us, angle-only models <= 20 us, response-dependent <= 200 us) and its ratio to a
baseline computed in the same process: the exact computation the fast path replaces (Gauss integrator for the
compliance table, the explicit rotation Q^T K Q for the interpolation models, exact section + element assembly
for the weight-dominated table) or, for the response-dependent model, one assembly of the intact element.
BLAS is pinned to one thread so the numbers do not depend on the other core's load.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402

import numpy as np  # noqa: E402

from rotorlab.cracks import models as cm  # noqa: E402
from rotorlab.cracks.compliance import compliance_integrals, open_crack_compliance  # noqa: E402
from rotorlab.elements.cracked_shaft import CrackedShaft, rotation_matrix  # noqa: E402
from rotorlab.elements.shaft import section_element  # noqa: E402
from rotorlab.materials import Material  # noqa: E402

STEEL = Material.from_poisson(density=7850.0, youngs_modulus=2.06e11, poisson_ratio=0.3)
DEPTH = 0.3


def per_call(fn: Callable[[], object], repeat: int, min_time: float = 0.2) -> float:
    """Best-of-``repeat`` mean time of one call [s], each repeat lasting about ``min_time``."""
    fn()
    n = 1
    while True:
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        if time.perf_counter() - t0 > 0.05:
            break
        n *= 4
    n = max(1, int(n * min_time / 0.05))
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - t0) / n)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()

    flex = CrackedShaft(length=0.04, radius=0.01, material=STEEL, depth_ratio=DEPTH)
    area = CrackedShaft(length=0.04, radius=0.01, material=STEEL, depth_ratio=DEPTH, kind="area_moment")
    models = {name: cm.make_crack_model(name, area if name == "weight_dominated" else flex) for name in cm.CRACK_MODELS}
    sag = np.zeros(12)
    sag[4], sag[10] = 1e-3, -1e-3
    angles = np.linspace(0.0, 2 * np.pi, 1000)
    k_open = flex.open_stiffness()

    def rotate() -> object:
        q = rotation_matrix(1.234)
        return flex.intact.stiffness - 0.5 * (q.T @ (flex.intact.stiffness - k_open) @ q)

    def exact_wd() -> object:
        m = cm.weight_dominated_section(1.234, 2 * DEPTH, area.radius)
        return area.area_moment_element(area=m.area, i_xx=m.i_xx, i_yy=m.i_yy, i_xy=m.i_xy)

    def intact() -> object:
        return section_element(length=flex.length, section=flex.intact_section, material=STEEL)

    rows: list[tuple[str, Callable[[], object], float, str, Callable[[], object]]] = [
        ("open_crack_compliance", lambda: open_crack_compliance(DEPTH, 0.01, 2.06e11, 0.3), 50e-6,
         "Gauss integrator", lambda: compliance_integrals(DEPTH, 0.3)),
    ]  # fmt: skip
    for name in ("open", "mayes", "gasch"):
        m = models[name]
        rows.append((f"{name} K(Phi)", lambda m=m: m.stiffness(1.234), 20e-6, "Q^T K Q rotation", rotate))
    wd = models["weight_dominated"]
    rows.append(("weight_dominated K(Phi)", lambda: wd.stiffness(1.234), 20e-6, "exact section+element", exact_wd))
    gasch, rd = models["gasch"], models["response_dependent"]
    rows.append(("gasch K(Phi, q)", lambda: gasch.stiffness(1.234, sag), 200e-6, "intact element", intact))
    rd_exact = cm.ResponseDependentCrack(shaft=flex, tabulated=False)
    rd.stiffness(0.0, sag)  # builds the direction table once (not timed)
    rows.append(("response_dependent K(Phi, q), table", lambda: rd.stiffness(1.234, sag), 200e-6,
                 "exact open front", lambda: rd_exact.stiffness(1.234, sag)))  # fmt: skip
    rows.append(("response_dependent dK(Phi, q), table", lambda: rd.stiffness_change(1.234, sag), 200e-6,
                 "exact open front", lambda: rd_exact.stiffness_change(1.234, sag)))  # fmt: skip
    rows.append(("response_dependent table build (once)", lambda: rd._build_direction_table(), 1.0,
                 "intact element", intact))  # fmt: skip
    for name in ("mayes", "weight_dominated"):
        m = models[name]
        rows.append((f"{name} K, 1000 angles (per angle)", lambda m=m: m.stiffness(angles), 20e-6 * 1000,
                     "Q^T K Q rotation x1000", lambda: [rotate() for _ in range(1000)]))  # fmt: skip

    print(f"crack mechanics, a/D = {DEPTH}, best of {args.repeat} (times per evaluation)")
    header = (
        f"{'item':38s} {'time [us]':>10s} {'budget':>8s} {'ok':>3s}  {'baseline':24s} {'base [us]':>10s} {'ratio':>7s}"
    )
    print(header)
    print("-" * len(header))
    for label, fn, budget, base_label, base in rows:
        t, tb = per_call(fn, args.repeat), per_call(base, args.repeat)
        scale = 1000 if "1000 angles" in label else 1
        print(
            f"{label:38s} {t / scale * 1e6:10.2f} {budget / scale * 1e6:8.0f} {'yes' if t <= budget else 'NO':>3s}  "
            f"{base_label:24s} {tb / scale * 1e6:10.2f} {tb / t:7.2f}"
        )


if __name__ == "__main__":
    main()
