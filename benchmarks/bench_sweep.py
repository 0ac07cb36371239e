"""Benchmark of rotorlab.sweep: paper 001's support study (run-up) serial, on local processes and on Dask.

    python benchmarks/bench_sweep.py [--n 20] [--time-step 5e-4] [--workers 2]

A ``n x n`` support-stiffness x support-damping grid (both supports, X and Y) of the paper 001 run-up
(0 -> 471 rad/s at 157.08 rad/s^2, 3 s, 8 retained modes) with the peak mid-span amplitude and its speed.
The run-up is the full one of tests/validation/test_transient_paper001.py (time step 2e-4 s, 67 steps per
period at the top speed); ``--time-step 5e-4`` is 2.5x cheaper (the peak amplitude differs by 2e-3 relative).

Rows: the same study serial (baseline, this process); with ``executor=workers`` (a fresh spawned pool per
study, so the wall time includes starting the processes and importing rotorlab in them); on a warm pool of
``--workers`` spawned processes (the pool that ``sweep`` opens: one BLAS thread each); on a Dask LocalCluster
of as many single-threaded worker processes (loopback). The start-up column is the time to start and warm the
pool or cluster (not in its wall time). Then the per-case overhead of each path on a cheap study (static sag,
400 cases, warm pools): ``wall * workers / cases - mean compute time``. Every row checks that it reproduces
the serial arrays exactly. The machine is shared: the load average is printed, and timings vary with it.

The serial baseline runs in this process with the BLAS threads of its environment, the workers with one
thread each; for a like-for-like scaling figure run ``OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
python benchmarks/bench_sweep.py`` (multi-threaded BLAS slows these small dense solves down on 2 CPUs).
"""

from __future__ import annotations

import argparse
import os
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

import numpy as np

from rotorlab._sweep_run import process_pool
from rotorlab.analyses.drives import SpeedRamp
from rotorlab.metrics import MaxDeflection, PeakAmplitude, PeakSpeed
from rotorlab.study import StaticAnalysis, TransientAnalysis, sweep

PRESET = "paper001_fe_rotor"
K = "bearing.*.kxx,bearing.*.kyy"
C = "bearing.*.cxx,bearing.*.cyy"


def _timed(grid: dict, spec: object, metrics: list, executor: object) -> tuple[float, object]:
    start = time.perf_counter()
    ds = sweep(PRESET, grid, spec, metrics, executor=executor)
    return time.perf_counter() - start, ds


def _same(a: object, b: object, names: list[str]) -> bool:
    return all(np.array_equal(a[n].values, b[n].values, equal_nan=True) for n in [*names, "status"])


def _warm(executor: object, spec: TransientAnalysis) -> float:
    """Start-up: a 4-case short run-up (same spec, to 50 rad/s) loads rotorlab and compiles in the workers [s]."""
    start = time.perf_counter()
    short = replace(spec, drive=replace(spec.drive, end_speed=50.0))
    sweep(PRESET, {K: [1e5, 2e5, 3e5, 4e5]}, short, [PeakAmplitude(node=6)], executor=executor)
    return time.perf_counter() - start


def _open_pools(workers: int, spec: TransientAnalysis) -> tuple[list[tuple[str, object, float]], list[object]]:
    """Warm executors (label, executor, start-up time [s]) and the objects to close."""
    start = time.perf_counter()
    pool = process_pool(workers)  # what sweep(executor=workers) opens: spawned, one BLAS thread each
    pool_t = time.perf_counter() - start + _warm(pool, spec)
    pools: list[tuple[str, object, float]] = [(f"{workers} processes, warm pool", pool, pool_t)]
    try:
        from distributed import Client, LocalCluster
    except ImportError:  # .venv-bench installs '.[bench]', which may lack the [dask] extra
        print("(Dask rows skipped: dask.distributed is not installed; pip install 'rotorlab[dask]')")
        return pools, [pool]
    start = time.perf_counter()
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=None)  # fmt: skip
    client = Client(cluster)
    dask_t = time.perf_counter() - start + _warm(client, spec)
    pools.append((f"Dask LocalCluster {workers}x1", client, dask_t))
    return pools, [pool, client, cluster]


def _close(objects: list[object]) -> None:
    for obj in objects:
        if isinstance(obj, ProcessPoolExecutor):
            obj.shutdown()
        else:
            obj.close()  # type: ignore[attr-defined]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=20, help="grid points per parameter")
    parser.add_argument("--time-step", type=float, default=2e-4, help="run-up time step [s]")
    parser.add_argument("--workers", type=int, default=2, help="local worker processes")
    ns = parser.parse_args()
    grid = {K: np.geomspace(2e4, 1e6, ns.n), C: np.geomspace(5.0, 500.0, ns.n)}
    spec = TransientAnalysis(drive=SpeedRamp(start_speed=0.0, end_speed=471.0, acceleration=157.08),
                             time_step=ns.time_step, n_modes=8, nodes=(6,))  # fmt: skip
    metrics = [PeakAmplitude(node=6), PeakSpeed(node=6)]
    names = [m.name for m in metrics]
    cases = ns.n * ns.n
    print(f"paper 001 run-up, {ns.n} x {ns.n} = {cases} cases, time step {ns.time_step:g} s, {ns.workers} workers")
    print(f"load average before: {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
    head = f"{'executor':<30}{'start-up [s]':>13}{'wall [s]':>10}{'wall/case [s]':>14}{'compute/case [s]':>17}"
    print(f"{head}{'speed-up':>10}{'same':>6}", flush=True)
    _warm("serial", spec)
    serial_t, serial = _timed(grid, spec, metrics, "serial")

    def row(label: str, wall: float, ds: object, startup: float) -> None:
        same = "yes" if _same(serial, ds, names) else "NO"
        compute = float(ds["compute_time"].mean())  # type: ignore[index]
        timing = f"{startup:>13.1f}{wall:>10.1f}{wall / cases:>14.4f}{compute:>17.4f}"
        print(f"{label:<30}{timing}{serial_t / wall:>10.2f}{same:>6}", flush=True)

    row("serial (baseline)", serial_t, serial, 0.0)
    row(f"executor={ns.workers} (incl. spawn)", *_timed(grid, spec, metrics, ns.workers), 0.0)
    pools, objects = _open_pools(ns.workers, spec)
    try:
        for label, executor, startup in pools:
            row(label, *_timed(grid, spec, metrics, executor), startup)
        print(f"not ok: {int((serial['status'] != 0).sum())}; load average after: {os.getloadavg()[0]:.1f}")
        print("\nper-case overhead, cheap study (static sag, 400 cases), warm pools: wall * workers / cases - compute")
        for label, value in _overheads([("serial", "serial", 1)] + [(lb, ex, ns.workers) for lb, ex, _ in pools]):
            print(f"{label:<30}{value * 1e3:>10.2f} ms", flush=True)
    finally:
        _close(objects)


def _overheads(executors: list[tuple[str, object, int]]) -> list[tuple[str, float]]:
    grid = {K: np.geomspace(2e4, 1e6, 20), C: np.geomspace(5.0, 500.0, 20)}
    out = []
    for label, executor, n in executors:
        wall, ds = _timed(grid, StaticAnalysis(), [MaxDeflection()], executor)
        out.append((label, wall * n / ds["status"].size - float(ds["compute_time"].mean())))
    return out


if __name__ == "__main__":
    main()
