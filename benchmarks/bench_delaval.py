"""Timings of the de Laval analyses behind the live views, with a same-process baseline.

Run:  .venv/bin/python benchmarks/bench_delaval.py [--repeat 30]

What the de Laval page computes on every slider step (issue 8: the live views) and per damping step for its
stability map, at the page's default resolution (250 speeds over 0-400 rad/s; the map: 120 speeds x 21 depths):

- ``run_delaval_eigen``: eigenvalues with eigenvectors, unstable bands, forward and backward critical speeds;
- ``run_delaval_forced``: unbalance and weight response, gravity resonances;
- ``run_delaval_stability``: one row of the stability map (growth rates and bands), and the page's whole map
  (21 depths, as ``app.compute`` computes it per damping step); for scale, LAPACK's eigenvalues alone
  (``numpy.linalg.eigvals``) of the map's 2520 state matrices.

Baseline: one batched ``numpy.linalg.eig`` of the 250 state matrices, the least any eigen-analysis over the
displayed speeds costs; the ratios say how much the band and crossing searches add on top of it. Times are the
best and median of --repeat runs (the machine may be shared, so the best is the fairer number).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from rotorlab.analyses.delaval import (
    _state_matrices,
    run_delaval_eigen,
    run_delaval_forced,
    run_delaval_stability,
)
from rotorlab.models.delaval import DeLavalRotor
from timing import best_and_median

#: The page's default sweep [rad/s] and points [-], and the stability map's speeds [-] (app.compute.MAP_SPEEDS).
SPEED_MAX, N_SPEEDS, MAP_SPEEDS = 400.0, 250, 120
#: The stability map's depths a/D [-] (app.compute.MAP_DEPTHS).
MAP_DEPTHS = np.linspace(0.0, 0.5, 21)


def _time(fn: Callable[[], object], repeat: int) -> tuple[float, float]:
    fn()  # the first call pays for the imports' lazy set-up (LAPACK workspace, scipy's brentq)
    return best_and_median(fn, repeat)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=30)
    ns = parser.parse_args()
    rotor = DeLavalRotor(crack_depth=0.3, damping_ratio=0.02)
    speeds = np.linspace(0.0, SPEED_MAX, N_SPEEDS)
    map_speeds = np.linspace(0.0, SPEED_MAX, MAP_SPEEDS)
    base_best, base_median = _time(lambda: np.linalg.eig(_state_matrices(rotor, speeds)), ns.repeat)
    print(f"baseline: numpy.linalg.eig of {N_SPEEDS} state matrices  best {base_best * 1e3:6.2f} ms  "
          f"median {base_median * 1e3:6.2f} ms")  # fmt: skip
    rows = [replace(rotor, crack_depth=float(d)) for d in MAP_DEPTHS]
    map_matrices = np.concatenate([_state_matrices(r, map_speeds) for r in rows])
    cases = {
        f"run_delaval_eigen ({N_SPEEDS} speeds)": lambda: run_delaval_eigen(rotor, speeds),
        f"run_delaval_forced ({N_SPEEDS} speeds)": lambda: run_delaval_forced(rotor, speeds),
        f"run_delaval_stability ({MAP_SPEEDS} speeds, one map row)": lambda: run_delaval_stability(rotor, map_speeds),
        f"the page's map ({MAP_DEPTHS.size} rows)": lambda: [run_delaval_stability(r, map_speeds) for r in rows],
        f"numpy eigvals of the map's {map_matrices.shape[0]} matrices": lambda: np.linalg.eigvals(map_matrices),
    }
    for name, fn in cases.items():
        best, median = _time(fn, ns.repeat)
        print(f"{name:52s} best {best * 1e3:6.2f} ms  median {median * 1e3:6.2f} ms  "
              f"ratio to baseline {best / base_best:5.1f}")  # fmt: skip


if __name__ == "__main__":
    main()
