"""Wall-clock timing shared by the benchmark scripts (run as ``python benchmarks/bench_*.py``: this folder is on
``sys.path``)."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable


def best_and_median(fn: Callable[[], object], repeat: int) -> tuple[float, float]:
    """Best and median wall time of ``repeat`` calls of ``fn`` [s]; on a shared machine the best is the fairer
    number for a budget, the median says how much the runs spread."""
    runs = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        runs.append(time.perf_counter() - t0)
    return min(runs), statistics.median(runs)
