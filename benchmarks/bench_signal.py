"""Timings of rotorlab.signal against the issue-7 budgets, with same-process baselines.

Run:  .venv/bin/python benchmarks/bench_signal.py [--repeat 7] [--no-cold]

Cases (the budgets are the issue's):
- spectrogram of 20 000 samples (ShortTimeFFT, 256 / hop 64) <= 20 ms; baseline: scipy's legacy spectrogram.
- order tracking of a 2 s run-up at 10 kHz (10 -> 60 Hz, orders 1-3, least squares) <= 20 ms; baseline: the
  windowed-DFT variant of the same function.
- synchrosqueezing (ssq_cwt, and ssq_stft) + fast ridge of 4096 samples <= 300 ms warm (ssq_cwt also with
  ssqueezepy's serial kernels, SSQ_PARALLEL=0, in a subprocess: faster on a loaded 2-core machine); first-call cost
  reported separately: in this process (import + numba cache load or compile) and, unless --no-cold, in a
  fresh interpreter with an empty numba cache (the true compile cost of ssqueezepy's and rotorlab's kernels).
- ssqueezepy's extract_ridges (threaded and serial kernels) vs rotorlab's fast ridge on the same
  synchrosqueezed CWT: the ratio (same objective, same ridge; see tests/validation/test_signal_chirp_if.py).

Times are wall-clock best and median of --repeat runs; the machine may be shared, so the best is the fairer
number for a budget.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.signal import spectrogram as legacy_spectrogram

from timing import best_and_median

FS_SSQ = 1000.0  # [Hz]
N_SSQ = 4096


def _chirp(n: int, fs: float) -> np.ndarray:
    t = np.arange(n) / fs
    return np.cos(2 * np.pi * (10 * t + 9 * t**2)) + 0.1 * np.random.default_rng(0).standard_normal(n)


def _runup() -> tuple[np.ndarray, float, np.ndarray]:
    fs = 10_000.0
    t = np.arange(20_000) / fs
    w0, w1 = 2 * np.pi * 10.0, 2 * np.pi * 60.0
    phi = w0 * t + 0.5 * (w1 - w0) / 2.0 * t**2
    x = (
        1e-4 * np.cos(phi + 0.3)
        + 3e-5 * np.cos(2 * phi - 1.0)
        + 1e-6 * np.random.default_rng(1).standard_normal(t.size)
    )
    return x, fs, phi


def _first_call_in_process() -> dict[str, float]:
    """Import + first call of each piece (numba kernels loaded from cache, or compiled if the cache is cold)."""
    x = _chirp(N_SSQ, FS_SSQ)
    out = {}
    t0 = time.perf_counter()
    from rotorlab.signal.synchrosqueeze import ssq_ridge, synchrosqueeze

    out["import rotorlab.signal.synchrosqueeze"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    import ssqueezepy  # noqa: F401

    out["import ssqueezepy"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    ssq = synchrosqueeze(x, FS_SSQ)
    out["first synchrosqueeze (cwt)"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    ssq_ridge(ssq)
    out["first fast ridge"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    synchrosqueeze(x, FS_SSQ, transform="stft")
    out["first synchrosqueeze (stft)"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    ssq_ridge(ssq, method="ssqueezepy")
    out["first extract_ridges"] = time.perf_counter() - t0
    return out


_COLD_SCRIPT = """
import time, numpy as np
t0 = time.perf_counter()
from rotorlab.signal.synchrosqueeze import synchrosqueeze, ssq_ridge
x = np.cos(2 * np.pi * (10 * np.arange(4096) / 1000.0))
s = synchrosqueeze(x, 1000.0)
t1 = time.perf_counter()
ssq_ridge(s)
t2 = time.perf_counter()
print(f"{t1 - t0:.3f} {t2 - t1:.3f}")
"""


_SERIAL_SCRIPT = """
import time, numpy as np
from rotorlab.signal.synchrosqueeze import synchrosqueeze, ssq_ridge
x = np.cos(2 * np.pi * (10 * np.arange(4096) / 1000.0 + 9 * (np.arange(4096) / 1000.0) ** 2))
runs = []
for _ in range(REPEAT + 1):
    t0 = time.perf_counter()
    ssq_ridge(synchrosqueeze(x, 1000.0))
    runs.append(time.perf_counter() - t0)
print(min(runs[1:]), float(np.median(runs[1:])))
"""


def _serial_ssq(repeat: int) -> tuple[float, float] | None:
    """ssq_cwt + fast ridge with ssqueezepy's serial kernels (SSQ_PARALLEL=0) in a fresh interpreter [s]."""
    env = dict(os.environ, SSQ_PARALLEL="0")
    script = _SERIAL_SCRIPT.replace("REPEAT", str(repeat))
    res = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, check=False)
    if res.returncode != 0:
        print(res.stderr, file=sys.stderr)
        return None
    a, b = res.stdout.split()[-2:]
    return float(a), float(b)


def _cold_compile() -> tuple[float, float] | None:
    """Import + first ssq_cwt, and first fast ridge, in a fresh interpreter with an empty numba cache [s]."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        res = subprocess.run([sys.executable, "-c", _COLD_SCRIPT], env=env, capture_output=True, text=True, check=False)
    if res.returncode != 0:
        print(res.stderr, file=sys.stderr)
        return None
    a, b = res.stdout.split()[-2:]
    return float(a), float(b)


def _rows(repeat: int) -> list[tuple[str, float, float, float | None, str, float | None]]:
    from rotorlab.signal.order_tracking import order_track
    from rotorlab.signal.stft import spectrogram
    from rotorlab.signal.synchrosqueeze import ssq_ridge, synchrosqueeze

    rows: list[tuple[str, float, float, float | None, str, float | None]] = []
    x20k = _chirp(20_000, 10_000.0)
    best, med = best_and_median(lambda: spectrogram(x20k, 10_000.0, nperseg=256, hop=64), repeat)
    base, _ = best_and_median(lambda: legacy_spectrogram(x20k, 10_000.0, nperseg=256, noverlap=192), repeat)
    rows.append(("spectrogram, 20 000 samples", best, med, 0.020, "legacy scipy spectrogram", base))

    x, fs, phi = _runup()
    best, med = best_and_median(lambda: order_track(x, fs, phi, orders=(1, 2, 3)), repeat)
    base, _ = best_and_median(lambda: order_track(x, fs, phi, orders=(1, 2, 3), window="hann"), repeat)
    rows.append(("order tracking, 2 s run-up (lsq)", best, med, 0.020, "same, windowed DFT", base))

    xs = _chirp(N_SSQ, FS_SSQ)
    for transform in ("cwt", "stft"):
        best, med = best_and_median(lambda t=transform: ssq_ridge(synchrosqueeze(xs, FS_SSQ, transform=t)), repeat)
        rows.append((f"ssq_{transform} + fast ridge, 4096", best, med, 0.300, "", None))

    serial = _serial_ssq(repeat)
    if serial:
        rows.append(("ssq_cwt + fast ridge, 4096, SSQ_PARALLEL=0", serial[0], serial[1], 0.300, "", None))

    ssq = synchrosqueeze(xs, FS_SSQ)
    best, med = best_and_median(lambda: ssq_ridge(ssq, method="fast"), repeat)
    shape = f"{ssq.tx.shape[0]}x{ssq.tx.shape[1]}"
    for parallel in (True, False):
        base, _ = best_and_median(
            lambda p=parallel: ssq_ridge(ssq, method="ssqueezepy", parallel=p), max(3, repeat // 2)
        )
        label = f"extract_ridges parallel={parallel}"
        rows.append((f"fast ridge, CWT {shape}", best, med, None, label, base))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--no-cold", action="store_true", help="skip the fresh-interpreter compile timing")
    args = parser.parse_args()

    first = _first_call_in_process()
    rows = _rows(args.repeat)
    print(f"\nrotorlab.signal benchmarks (best / median of {args.repeat}; ratio = baseline best / ours best)\n")
    head = (
        f"{'case':44s} {'best ms':>9s} {'median ms':>10s} {'budget ms':>10s} {'ok':>4s}  "
        f"{'baseline':30s} {'base ms':>9s} {'ratio':>7s}"
    )
    print(head)
    print("-" * len(head))
    for name, best, med, budget, base_name, base in rows:
        bud = f"{budget * 1e3:.0f}" if budget else "-"
        ok = ("yes" if best <= budget else "NO") if budget else "-"
        b = f"{base * 1e3:.1f}" if base else "-"
        ratio = f"{base / best:.1f}x" if base else "-"
        print(
            f"{name:44s} {best * 1e3:9.1f} {med * 1e3:10.1f} {bud:>10s} {ok:>4s}  {base_name:30s} {b:>9s} {ratio:>7s}"
        )
    print("\nfirst-call costs in this process (numba caches as found on disk):")
    for name, sec in first.items():
        print(f"  {name:44s} {sec * 1e3:9.1f} ms")
    if not args.no_cold:
        cold = _cold_compile()
        if cold:
            print("fresh interpreter, empty numba cache (true compile cost):")
            print(f"  {'import + first ssq_cwt (4096)':40s} {cold[0] * 1e3:9.1f} ms")
            print(f"  {'first fast ridge (compile)':40s} {cold[1] * 1e3:9.1f} ms")


if __name__ == "__main__":
    main()
