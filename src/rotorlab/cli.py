"""Command-line interface: ``rotorlab delaval ...`` analyses to CSV, and ``rotorlab serve`` for the dashboard.

The CLI speaks SI units like the library, with rpm accepted where a speed range is asked for (``--rpm``).
``rotorlab serve`` starts ``python -m app.server`` (the one way to serve, configured by the ``ROTORLAB_*``
environment variables) from a source checkout in a subprocess, so that this package never imports the web stack.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TextIO

import numpy as np

from rotorlab import __version__
from rotorlab.analyses.delaval import run_delaval_eigen, run_delaval_forced, run_delaval_time
from rotorlab.models.delaval import DeLavalRotor

RPM = 2.0 * math.pi / 60.0  # rad/s per rpm


def _rotor_arguments(parser: argparse.ArgumentParser) -> None:
    d = DeLavalRotor()
    parser.add_argument("--crack-depth", type=float, default=0.5, help="crack depth a/D [-] (default 0.5)")
    parser.add_argument("--mass", type=float, default=d.mass, help="disc mass [kg]")
    parser.add_argument("--length", type=float, default=d.length, help="shaft length [m]")
    parser.add_argument("--radius", type=float, default=d.radius, help="shaft radius [m]")
    parser.add_argument("--youngs-modulus", type=float, default=d.youngs_modulus, help="Young's modulus [Pa]")
    parser.add_argument("--poisson-ratio", type=float, default=d.poisson_ratio, help="Poisson's ratio [-]")
    parser.add_argument("--damping-ratio", type=float, default=0.0, help="fraction of critical damping [-]")
    parser.add_argument("--eccentricity", type=float, nargs=2, default=(0.001, 0.004), metavar=("EPS1", "EPS2"))
    parser.add_argument("--gravity", action="store_true", help="include the disc weight")


def _rotor(ns: argparse.Namespace) -> DeLavalRotor:
    return DeLavalRotor(
        mass=ns.mass,
        length=ns.length,
        radius=ns.radius,
        youngs_modulus=ns.youngs_modulus,
        poisson_ratio=ns.poisson_ratio,
        crack_depth=ns.crack_depth,
        damping_ratio=ns.damping_ratio,
        eccentricities=tuple(ns.eccentricity),
        gravity=ns.gravity,
    )


def _speeds(ns: argparse.Namespace) -> np.ndarray:
    scale = RPM if ns.rpm else 1.0
    return np.linspace(ns.speed_min * scale, ns.speed_max * scale, ns.points)


def _write(out: TextIO, header: Sequence[str], columns: Sequence[np.ndarray]) -> None:
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(np.column_stack(columns).tolist())


def _cmd_eigen(ns: argparse.Namespace, out: TextIO) -> None:
    res = run_delaval_eigen(_rotor(ns), _speeds(ns))
    header = ["speed_rad_s"] + [f"lambda{k}_rad_s" for k in range(6)] + [f"growth{k}_1_s" for k in range(6)]
    columns = [res.speeds, *res.stationary_frequencies.T, *res.growth_rates.T]
    _write(out, header, columns)
    print(f"# unstable bands [rad/s]: {[(round(a, 3), round(b, 3)) for a, b in res.bands]}", file=sys.stderr)
    print(f"# forward critical speeds [rad/s]: {[round(w, 3) for w in res.critical_speeds]}", file=sys.stderr)


def _cmd_forced(ns: argparse.Namespace, out: TextIO) -> None:
    res = run_delaval_forced(_rotor(ns), _speeds(ns))
    header = ["speed_rad_s", "unb_xi_m", "unb_eta_m", "unb_u_m", "grav_xi_m", "grav_eta_m", "grav_u_m"]
    _write(out, header, [res.speeds, *res.unbalance.T, *res.gravity.T])
    print(f"# sub-critical gravity resonance (eq. 3.13): {res.subcritical_speed:.3f} rad/s", file=sys.stderr)


def _cmd_time(ns: argparse.Namespace, out: TextIO) -> None:
    speed = ns.speed * (RPM if ns.rpm else 1.0)
    res = run_delaval_time(_rotor(ns), speed, ns.duration, n_samples=ns.samples, start=ns.start)
    _write(out, ["t_s", "x_m", "y_m", "z_m"], [res.t, res.x, res.y, res.z])


def serve_command(ns: argparse.Namespace) -> tuple[list[str], dict[str, str], Path]:
    """Command, environment and working folder of ``rotorlab serve``: ``python -m app.server`` of the checkout,
    with ``--address``/``--port`` given as ROTORLAB_ADDRESS/ROTORLAB_PORT (the other ROTORLAB_* pass through)."""
    root = Path(__file__).resolve().parents[2]
    if not (root / "app" / "server.py").is_file():
        raise SystemExit("rotorlab serve needs a source checkout (app/server.py next to src/); see README.md")
    env = dict(os.environ)
    if ns.address is not None:
        env["ROTORLAB_ADDRESS"] = ns.address
    if ns.port is not None:
        env["ROTORLAB_PORT"] = str(ns.port)
    return [sys.executable, "-m", "app.server"], env, root


def _cmd_serve(ns: argparse.Namespace, out: TextIO) -> None:
    cmd, env, root = serve_command(ns)
    raise SystemExit(subprocess.call(cmd, env=env, cwd=root))


def _cmd_sweep(ns: argparse.Namespace, out: TextIO) -> None:
    from rotorlab._sweep_cli import run

    run(ns)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``rotorlab`` command."""
    parser = argparse.ArgumentParser(prog="rotorlab", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"rotorlab {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    delaval = sub.add_parser("delaval", help="the open-crack de Laval rotor of paper 000 (CSV to stdout)")
    dsub = delaval.add_subparsers(dest="analysis", required=True)
    for name, helptext, func in (
        ("eigen", "eigenvalues vs speed (Figure 4)", _cmd_eigen),
        ("forced", "unbalance and disc-weight response vs speed (Figures 5, 6)", _cmd_forced),
    ):
        p = dsub.add_parser(name, help=helptext)
        _rotor_arguments(p)
        p.add_argument("--speed-min", type=float, default=0.0, help="lowest speed [rad/s, or rpm with --rpm]")
        p.add_argument("--speed-max", type=float, default=300.0, help="highest speed [rad/s, or rpm with --rpm]")
        p.add_argument("--points", type=int, default=301, help="number of speeds")
        p.add_argument("--rpm", action="store_true", help="speeds given in rpm")
        p.set_defaults(func=func)
    p = dsub.add_parser("time", help="time response of the disc centre (Figure 7)")
    _rotor_arguments(p)
    p.add_argument("--speed", type=float, default=60.0, help="spin speed [rad/s, or rpm with --rpm]")
    p.add_argument("--rpm", action="store_true", help="speed given in rpm")
    p.add_argument("--duration", type=float, default=2.0, help="simulated time [s]")
    p.add_argument("--samples", type=int, default=2001, help="number of output samples")
    p.add_argument("--start", choices=("rest", "steady"), default="rest", help="initial state")
    p.set_defaults(func=_cmd_time)
    serve = sub.add_parser("serve", help="serve the dashboard (source checkout)")
    serve.add_argument("--address", default=None, help="interface (default: ROTORLAB_ADDRESS or localhost)")
    serve.add_argument("--port", type=int, default=None, help="TCP port (default: ROTORLAB_PORT or 5006)")
    serve.set_defaults(func=_cmd_serve)
    from rotorlab._sweep_cli import add_arguments as _sweep_arguments

    study = sub.add_parser("sweep", help="parameter study over rotor-file paths (NetCDF or CSV, issue 10)")
    _sweep_arguments(study)
    study.set_defaults(func=_cmd_sweep)
    return parser


def main(argv: Sequence[str] | None = None, out: TextIO | None = None) -> int:
    """Entry point of the ``rotorlab`` console script; returns the exit status."""
    ns = build_parser().parse_args(argv)
    try:
        ns.func(ns, out or sys.stdout)
    except ValueError as exc:  # invalid physical input: a message, not a traceback
        print(f"rotorlab: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
