"""``rotorlab sweep``: a parameter study from the command line (arguments and handler).

    rotorlab sweep PRESET.toml --grid PATH=START:STOP:N[:log] ... --metric NAME[:key=value,...] ...
                   [--analysis unbalance|campbell|modal|static|runup|floquet] [--workers N | --dask ADDRESS]
                   [--cache DIR] --out study.nc|study.csv

Everything is SI (rad/s, N/m, ...). A text progress bar goes to stderr. This module imports the sweep machinery
(xarray) only when the command runs, so that ``rotorlab --help`` stays fast.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any, TextIO

import numpy as np

__all__ = ["add_arguments", "run", "parse_grid", "parse_range"]

BAR_WIDTH = 30


def parse_range(text: str, what: str) -> np.ndarray[Any, np.dtype[np.float64]]:
    """``START:STOP:N`` (linear) or ``START:STOP:N:log`` (geometric), or a single value ``V``."""
    parts = text.split(":")
    try:
        if len(parts) == 1:
            return np.array([float(parts[0])])
        if len(parts) in (3, 4) and (len(parts) == 3 or parts[3] in ("lin", "log")):
            start, stop, n = float(parts[0]), float(parts[1]), int(parts[2])
            if n < 1:
                raise ValueError
            if len(parts) == 4 and parts[3] == "log":
                if start <= 0.0 or stop <= 0.0:
                    raise ValueError
                return np.geomspace(start, stop, n)
            return np.linspace(start, stop, n)
    except ValueError:
        pass
    raise ValueError(f"{what} must be V, START:STOP:N or START:STOP:N:log with N >= 1, got {text!r}")


def parse_grid(items: list[str]) -> dict[str, np.ndarray[Any, np.dtype[np.float64]]]:
    """``["PATH=START:STOP:N", ...]`` -> ``{PATH: values}`` (PATH may join paths with commas)."""
    grid = {}
    for item in items:
        path, sep, spec = item.partition("=")
        if not sep or not path.strip():
            raise ValueError(f"--grid must be PATH=START:STOP:N, got {item!r}")
        grid[path.strip()] = parse_range(spec, f"--grid {path.strip()}")
    return grid


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``rotorlab sweep``."""
    parser.add_argument("base", help="rotor file (TOML) or preset name, e.g. assets/presets/paper001_fe_rotor.toml")
    parser.add_argument(
        "--grid",
        action="append",
        required=True,
        metavar="PATH=START:STOP:N[:log]",
        help="swept parameter (rotor-file path, drive.FIELD or analysis.FIELD), SI units",
    )
    parser.add_argument(
        "--metric",
        action="append",
        required=True,
        metavar="NAME[:key=value,...]",
        help="metric of rotorlab.metrics.METRICS, e.g. peak_amplitude:node=6",
    )
    parser.add_argument(
        "--analysis",
        choices=("unbalance", "campbell", "modal", "static", "runup", "floquet"),
        default="unbalance",
        help="analysis run on each case (default unbalance)",
    )
    parser.add_argument(
        "--speeds", default="0:500:501", metavar="START:STOP:N", help="speed grid of unbalance / campbell [rad/s]"
    )
    parser.add_argument("--speed", type=float, default=0.0, help="spin speed of modal / floquet [rad/s]")
    parser.add_argument("--n-modes", type=int, default=None, help="modes (modal, campbell) or reduction (runup)")
    parser.add_argument("--end-speed", type=float, default=471.0, help="runup: final speed [rad/s]")
    parser.add_argument("--acceleration", type=float, default=157.08, help="runup: acceleration [rad/s^2]")
    parser.add_argument("--time-step", type=float, default=None, help="runup: time step [s]")
    parser.add_argument("--nodes", type=int, nargs="+", default=None, help="runup: output nodes")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None, help="number of local worker processes")
    where.add_argument("--dask", default=None, metavar="ADDRESS", help="Dask scheduler address (tcp://host:port)")
    parser.add_argument("--cache", default=None, metavar="DIR", help="cache directory of case results")
    parser.add_argument("--out", required=True, help="output file: .nc (NetCDF) or .csv")  # fmt: skip


def _analysis(ns: argparse.Namespace) -> Any:
    from rotorlab.analyses.drives import SpeedRamp
    from rotorlab.study import (
        CampbellAnalysis,
        FloquetAnalysis,
        ModalAnalysis,
        StaticAnalysis,
        TransientAnalysis,
        UnbalanceAnalysis,
    )

    if ns.analysis == "unbalance":
        return UnbalanceAnalysis(speeds=tuple(parse_range(ns.speeds, "--speeds")))
    if ns.analysis == "campbell":
        return CampbellAnalysis(speeds=tuple(parse_range(ns.speeds, "--speeds")), n_modes=ns.n_modes or 12)
    if ns.analysis == "modal":
        return ModalAnalysis(speed=ns.speed, n_modes=ns.n_modes or 12)
    if ns.analysis == "static":
        return StaticAnalysis()
    if ns.analysis == "floquet":
        return FloquetAnalysis(speed=ns.speed, n_modes=ns.n_modes or 4)
    ramp = SpeedRamp(start_speed=0.0, end_speed=ns.end_speed, acceleration=ns.acceleration)
    nodes = None if ns.nodes is None else tuple(ns.nodes)
    return TransientAnalysis(drive=ramp, time_step=ns.time_step, n_modes=ns.n_modes or 8, nodes=nodes)


def _bar(stream: TextIO) -> Any:
    def progress(done: int, total: int) -> None:
        filled = BAR_WIDTH * done // max(total, 1)
        stream.write(f"\r[{'#' * filled}{'.' * (BAR_WIDTH - filled)}] {done}/{total} cases")
        if done == total:
            stream.write("\n")
        stream.flush()

    return progress


def run(ns: argparse.Namespace, err: TextIO | None = None) -> None:
    """Handler of ``rotorlab sweep``: run the study and write ``--out``; a summary goes to stderr."""
    from rotorlab.metrics import metric_from_string
    from rotorlab.study import STATUS_NAMES, sweep, write_study

    stream = err or sys.stderr
    if not ns.out.endswith((".nc", ".csv")):
        raise ValueError(f"--out must end in .nc or .csv, got {ns.out!r}")
    executor: Any = "serial"
    if ns.dask:
        executor = ns.dask
    elif ns.workers is not None:
        if ns.workers < 1:
            raise ValueError(f"--workers must be >= 1, got {ns.workers}")
        executor = ns.workers
    metrics = [metric_from_string(m) for m in ns.metric]
    ds = sweep(ns.base, parse_grid(ns.grid), _analysis(ns), metrics, executor=executor, cache_dir=ns.cache,
               progress=_bar(stream))  # fmt: skip
    path = write_study(ds, ns.out)
    counts = np.bincount(ds["status"].values.ravel(), minlength=len(STATUS_NAMES))
    summary = ", ".join(f"{int(n)} {name}" for n, name in zip(counts, STATUS_NAMES, strict=True))
    cached = int(ds["from_cache"].sum())
    print(f"# {ds['status'].size} cases: {summary} ({cached} from cache); wrote {path}", file=stream)
