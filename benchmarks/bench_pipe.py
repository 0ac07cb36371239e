"""Benchmark: a worker pool's result reaching the server, with Linux's 64 KiB pipe and with app.limits' wider one.

Run: ``.venv/bin/python benchmarks/bench_pipe.py [--repeat 5]``.

A worker process (spawned, as ``app.limits`` spawns them) returns a float64 array of 1, 3.6 and 8.4 MB (8.4 MB
is a pickled FE run-up with its healthy twin). Timed from ``submit`` to the result in hand, in two states of
the server process: *idle*, and *busy*, with another thread running pure Python, as the event loop's does
while it serializes a patch. The server reads a result one pipe-full per ``os.read`` and needs the
interpreter lock back after each, so with a busy thread every pipe-full waits for the lock. Printed: median
times, and the ratio of the 64 KiB pipe to the widened one (``app.limits.widen_result_pipe``) in the same
process. Linux only (``F_SETPIPE_SZ``).
"""

from __future__ import annotations

import argparse
import multiprocessing
import statistics
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

#: Result sizes [bytes]: 1 MB, 3.6 MB, and 8.4 MB (a pickled FE run-up with its healthy twin).
SIZES = (1_000_000, 3_600_000, 8_400_000)
#: Linux's default pipe capacity [bytes].
DEFAULT_PIPE = 1 << 16


def _array(n_bytes: int) -> object:
    import numpy as np

    return np.ones(n_bytes // 8)


def _spin(stop: threading.Event) -> None:
    while not stop.is_set():
        sum(range(1000))  # pure Python: holds the interpreter lock but for the switch interval


def _median_ms(pool: ProcessPoolExecutor, n_bytes: int, repeat: int) -> float:
    runs = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        pool.submit(_array, n_bytes).result()
        runs.append(time.perf_counter() - t0)
    return statistics.median(runs) * 1e3


def main() -> None:
    import fcntl

    from app.limits import widen_result_pipe

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=5, help="transfers per size, state and pipe")
    args = parser.parse_args()
    pool = ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn"))
    pool.submit(_array, 8).result()  # the worker started and numpy imported
    fd = pool._result_queue._reader.fileno()  # type: ignore[attr-defined]  (CPython's pipe, as widen_result_pipe)
    results: dict[tuple[str, int, int], float] = {}
    for pipe in (DEFAULT_PIPE, None):
        capacity = widen_result_pipe(pool) if pipe is None else int(fcntl.fcntl(fd, fcntl.F_SETPIPE_SZ, pipe))
        for state in ("idle", "busy"):
            stop = threading.Event()
            spinner = threading.Thread(target=_spin, args=(stop,), daemon=True)
            if state == "busy":
                spinner.start()
            try:
                for size in SIZES:
                    results[(state, size, capacity)] = _median_ms(pool, size, args.repeat)
            finally:
                stop.set()
                if state == "busy":
                    spinner.join()
    pool.shutdown()
    narrow, wide = DEFAULT_PIPE, max(c for _, _, c in results)
    print(f"{'state':6s} {'result':>8s} {'64 KiB pipe':>12s} {f'{wide >> 10} KiB pipe':>12s} {'ratio':>7s}")
    for state in ("idle", "busy"):
        for size in SIZES:
            a, b = results[(state, size, narrow)], results[(state, size, wide)]
            print(f"{state:6s} {size / 1e6:6.1f}MB {a:10.1f}ms {b:10.1f}ms {a / b:6.1f}x")


if __name__ == "__main__":
    main()
