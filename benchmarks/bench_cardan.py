"""Benchmark: 2 s of the cracked Cardan twin-rotor in oil at 1500 rpm (issue 6 target: <= 0.5 s).

Run: ``python benchmarks/bench_cardan.py``. Prints first-call times (numba compile or cache load included)
and warm medians, with ratios against scipy ``solve_ivp`` (RK45, rtol 1e-8) on the same model and the same
numba right-hand side, run in this process; the cost of the wall-time/step budget checks (chunked RK4 against
one call); the IF-oscillation index; and, with ``--page`` (run from the repository root with ``PYTHONPATH=.``),
the dashboard page's off-loop jobs: a new and a cached live update and the synchrosqueezing.
The first-call column of the first row includes loading the numba
cache (``cache=True``); with an empty cache (``NUMBA_CACHE_DIR=$(mktemp -d) python benchmarks/bench_cardan.py``)
it includes the compilation (about 4 s on the team machine).
"""

from __future__ import annotations

import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from rotorlab.analyses.cardan import CardanResult, cardan_if_index, run_cardan
from rotorlab.models.cardan import load_cardan_preset

PRESET = Path(__file__).resolve().parents[1] / "assets" / "presets" / "paper002_cardan.toml"
DURATION = 2.0  # [s]
TARGET = 0.5  # [s]
REPEATS = 5


def timed(fn: Callable[[], CardanResult]) -> tuple[float, CardanResult]:
    start = time.perf_counter()
    out = fn()
    return time.perf_counter() - start, out


def main() -> None:
    start = time.perf_counter()
    rotor = load_cardan_preset(PRESET, with_crack=True)  # weight-dominated, 4-harmonic series
    setup = time.perf_counter() - start
    cases = {
        "RK4 1 ms (numba)": lambda: run_cardan(rotor, duration=DURATION, method="RK4", time_step=1e-3),
        "RK4 1 ms, budgets on": lambda: run_cardan(rotor, duration=DURATION, max_wall_time=60.0, max_steps=10**6),
        "RK4 0.25 ms (numba)": lambda: run_cardan(rotor, duration=DURATION, method="RK4", time_step=2.5e-4),
        "solve_ivp RK45": lambda: run_cardan(rotor, duration=DURATION, method="RK45", rtol=1e-8),
        "solve_ivp DOP853": lambda: run_cardan(rotor, duration=DURATION, method="DOP853", rtol=1e-8),
    }
    rows = []
    for name, fn in cases.items():
        first, result = timed(fn)
        warm = statistics.median(timed(fn)[0] for _ in range(REPEATS))
        rows.append((name, first, warm, result.n_rhs, result.success))
    baseline = next(r[2] for r in rows if r[0] == "solve_ivp RK45")
    print(f"Cardan twin-rotor, {DURATION:g} s at 1500 rpm, crack + fluid (Re = {result.reynolds:.0f})")
    print(f"{'method':22s} {'first [s]':>10s} {'warm [s]':>10s} {'n_rhs':>8s} {'RK45/this':>10s} {'<=0.5 s':>8s}")
    for name, first, warm, n_rhs, ok in rows:
        flag = "yes" if warm <= TARGET and ok else "NO"
        print(f"{name:22s} {first:10.4f} {warm:10.4f} {n_rhs:8d} {baseline / warm:10.1f} {flag:>8s}")
    print(f"setup (preset + crack table of {rotor.crack.table.shape[1] if rotor.crack else 0} angles): {setup:.3f} s")
    steady = result.t >= 1.0
    shaft = float(np.mean(result.drive_speed[steady])) / (2.0 * np.pi)
    index = statistics.median(
        timed(lambda: cardan_if_index(result.t[steady], result.x1[steady], shaft))[0]  # type: ignore[arg-type,return-value]
        for _ in range(REPEATS)
    )
    print(f"IF-oscillation index of the 1 s steady half: {1e3 * index:.2f} ms")
    if "--page" in sys.argv:
        page_jobs()


def page_jobs() -> None:
    """The Cardan page's worker-thread jobs (app.cardan.page): live update (new, cached), synchrosqueezing."""
    from app.cardan import compute, page
    from app.cardan.forms import CardanForm

    def job(fn: Callable[[], object]) -> float:
        start = time.perf_counter()
        fn()
        return time.perf_counter() - start

    page._live_job(CardanForm().settings)
    page._squeeze_job(CardanForm().settings)  # imports and compiles
    new = [job(lambda v=v: page._live_job(CardanForm(viscosity=v).settings)) for v in (0.01, 0.02, 0.05, 0.1, 0.2)]
    cached = [job(lambda v=v: page._live_job(CardanForm(viscosity=v).settings)) for v in (0.01, 0.02, 0.05, 0.1, 0.2)]
    squeeze = []
    for v in (0.01, 0.02, 0.05, 0.1, 0.2):
        compute._squeeze.clear()  # type: ignore[attr-defined]
        squeeze.append(job(lambda v=v: page._squeeze_job(CardanForm(viscosity=v).settings)))
    print(
        f"page live job (3 simulations + analyses + plot data): new {1e3 * statistics.median(new):.1f} ms, "
        f"cached {1e3 * statistics.median(cached):.1f} ms; "
        f"synchrosqueezing job {1e3 * statistics.median(squeeze):.1f} ms"
    )


if __name__ == "__main__":
    main()
