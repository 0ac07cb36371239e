"""Cached calls into the FE numerics, keyed by the plain tuple of :class:`~app.fe.forms.FESettings`.

``pn.cache`` is process-global and hashes its arguments by value only for plain values, so every public
function flattens the settings into a tuple (``astuple``) and the cached function rebuilds them. Each result
is computed from a rotor loaded with :func:`rotorlab.io.load_rotor` from :func:`app.fe.forms.rotor_data`.
"""

from __future__ import annotations

import math
from dataclasses import astuple, dataclass, fields, replace

import numpy as np
import numpy.typing as npt
import panel as pn

from app.fe.forms import FESettings, rotor_data
from rotorlab.analyses.campbell import CampbellResult, run_campbell
from rotorlab.analyses.drives import Drive, LinearMotor, SpeedRamp, TorqueDrive
from rotorlab.analyses.harmonic import UnbalanceResponseResult, run_unbalance_response
from rotorlab.analyses.modal import ModalResult, run_modal
from rotorlab.analyses.stability import StabilityMapResult, run_stability_map
from rotorlab.analyses.static import STANDARD_GRAVITY
from rotorlab.analyses.transient import TransientOptions, TransientResult, run_transient
from rotorlab.io import load_rotor
from rotorlab.models.fe_rotor import FERotor

FloatArray = npt.NDArray[np.float64]
SettingsKey = tuple[object, ...]
#: Results kept per cached function [-]: a few slider sweeps' worth (a run-up is ~3 MB, a Campbell ~50 kB).
CACHE_ITEMS = 32
#: Harmonic orders of the Campbell diagram's excitation lines [-].
HARMONICS = (1, 2, 3)
#: Speeds of the Campbell sweep [-]: the crossings are refined by secant iterations, so the grid need not
#: resolve them; on the paper 001 rotor with a/D = 0.3 over 0-2500 rpm, 30, 40 and 60 speeds give the same 1X
#: critical speeds (1582.0 / 1585.8 rpm); 40 keeps the live view at ~0.1-0.25 s on this (shared) machine.
N_CAMPBELL_SPEEDS = 40
#: Frequency ceiling of the Campbell sweep's tracked modes, as a multiple of the highest excitation line at the
#: top speed (3X) [-]: the view shows up to 1.1 x 3X (``app.fe.plots.HEADROOM``); the modes below twice that
#: at rest are tracked, so a backward mode that falls to half its frequency at rest is still drawn. On the
#: paper 001 rotor (0-2500 rpm) 6 modes (26-167 Hz) instead of 12 (to 1.4 kHz, off the view): 19-20 ms per
#: sweep instead of 25-27, critical speeds within 3e-11 of the exact sweep's.
CAMPBELL_CEILING = 2.2
#: Most modes the Campbell sweep tracks [-]: a bound only, the ceiling decides (the two-disk preset at 6000 rpm
#: has 12 modes in the view, 13 below the ceiling).
CAMPBELL_MAX_MODES = 24
#: Speeds of the unbalance-response sweep [-]: ~30 points across the half-power band of the 20 N s/m peak.
N_BODE_SPEEDS = 400
#: Modes kept by the run-up's modal reduction [-] (the brief's speed budget; static corrections are added).
RUNUP_MODES = 12
#: Time steps per period of the fastest excitation, 3X at the end speed [-]. Paper 001 rotor, 0-2000 rpm at
#: 100 rad/s^2: dt = 5e-4 s (20 steps per 3X period) and 2e-4 s give mid-span peaks 0.6137 and 0.6144 mm (0.1 %).
STEPS_PER_PERIOD = 20
#: Longest time step [s]: keeps >= 20 steps per period of the 1X critical speeds below 1000 rpm too.
MAX_TIME_STEP = 5.0e-4
#: Revolutions held at the end speed after the ramp [-]: the orbit of the last part is drawn from them.
HOLD_REVOLUTIONS = 10
#: Lowest speed of the Campbell sweep [rad/s] (practically at rest: its first row is the non-rotating modes).
MIN_SWEEP_SPEED = 1.0e-3
#: No-load speed of the drive motor as a multiple of the end speed [-]: the free motor line then crosses the end
#: speed at 1/6 of its stall torque, so a rotor that gets through the critical speed settles near the end speed.
NO_LOAD_FACTOR = 1.2
#: Lowest speed of the unbalance sweep as a share of the end speed [-]: the response ~ speed^2 vanishes at rest,
#: which would stretch the log amplitude axis over many empty decades.
BODE_START = 0.02


@dataclass(frozen=True, slots=True, kw_only=True)
class RunUp:
    """A run-up and the node whose response the page shows.

    Attributes
    ----------
    result : TransientResult
        Displacements of every node [m] over time [s].
    node : int
        Index (into ``result.nodes``) of the node the views read (the output position).
    """

    result: TransientResult
    node: int


_FIELDS = tuple(f.name for f in fields(FESettings))
_DEFAULT = FESettings()


def settings_of(key: SettingsKey) -> FESettings:
    """The settings whose ``astuple`` is ``key`` (the cached functions' argument)."""
    return FESettings(**dict(zip(_FIELDS, key, strict=True)))  # type: ignore[arg-type]


def _run_key(settings: FESettings) -> SettingsKey:
    """The settings a run-up depends on (the output position is a view choice: every node is kept)."""
    return astuple(replace(settings, output_position=_DEFAULT.output_position))


def _rotor_key(settings: FESettings) -> FESettings:
    """The settings a sweep up to the top speed depends on: the rotor, not how it is driven or read."""
    return replace(
        settings, start_speed=0.0, end_speed=settings.top_speed, acceleration=_DEFAULT.acceleration,
        drive=_DEFAULT.drive, motor_torque=_DEFAULT.motor_torque, motor_duration=_DEFAULT.motor_duration,
        gravity=_DEFAULT.gravity, output_position=_DEFAULT.output_position,
    )  # fmt: skip


def build_rotor(settings: FESettings, *, healthy: bool = False) -> FERotor:
    """The FE rotor for ``settings`` (without its crack if ``healthy``)."""
    return load_rotor(rotor_data(settings, healthy=healthy))


def sweep_speeds(settings: FESettings, n: int) -> FloatArray:
    """``n`` evenly spaced speeds from rest to the top speed [rad/s]."""
    return np.linspace(MIN_SWEEP_SPEED, settings.top_speed, n)


def output_node(rotor: FERotor, settings: FESettings) -> int:
    """The node nearest the output position ``settings.output_position`` z/L."""
    positions = rotor.node_positions
    return int(np.argmin(np.abs(positions - settings.output_position * positions[-1])))


def mid_span_node(rotor: FERotor) -> int:
    """The node nearest mid-span (node 6 of the 12-element paper 001 rotor)."""
    positions = rotor.node_positions
    return int(np.argmin(np.abs(positions - 0.5 * positions[-1])))


def _drive_top_speed(settings: FESettings) -> float:
    return NO_LOAD_FACTOR * settings.end_speed if settings.drive == "torque" else settings.top_speed


def time_step(settings: FESettings) -> float:
    """Run-up step [s]: STEPS_PER_PERIOD per period of 3X at the top speed, at most MAX_TIME_STEP."""
    top_frequency = 3.0 * _drive_top_speed(settings) / (2.0 * math.pi)
    return min(MAX_TIME_STEP, 1.0 / (STEPS_PER_PERIOD * top_frequency))


def runup_duration(settings: FESettings) -> float:
    """Simulated time [s]: the ramp plus HOLD_REVOLUTIONS at the end speed, or the motor run time."""
    if settings.drive == "torque":
        return settings.motor_duration
    ramp = abs(settings.end_speed - settings.start_speed) / settings.acceleration
    return ramp + HOLD_REVOLUTIONS * 2.0 * math.pi / settings.end_speed


def drive(settings: FESettings) -> Drive:
    """The prescribed ramp (start -> end speed at the acceleration) or the motor drive of ``settings``."""
    if settings.drive == "torque":
        motor = LinearMotor(stall_torque=settings.motor_torque, no_load_speed=NO_LOAD_FACTOR * settings.end_speed)
        return TorqueDrive(motor=motor, initial_speed=settings.start_speed)
    return SpeedRamp(start_speed=settings.start_speed, end_speed=settings.end_speed, acceleration=settings.acceleration)


@pn.cache(max_items=CACHE_ITEMS)
def _campbell(key: SettingsKey, healthy: bool) -> CampbellResult:
    settings = settings_of(key)
    ceiling = CAMPBELL_CEILING * max(HARMONICS) * settings.top_speed
    return run_campbell(
        build_rotor(settings, healthy=healthy), sweep_speeds(settings, N_CAMPBELL_SPEEDS), HARMONICS,
        n_modes=CAMPBELL_MAX_MODES, max_frequency=ceiling,
    )  # fmt: skip


@pn.cache(max_items=CACHE_ITEMS)
def _unbalance(key: SettingsKey) -> UnbalanceResponseResult:
    settings = settings_of(key)
    speeds = np.linspace(BODE_START * settings.top_speed, settings.top_speed, N_BODE_SPEEDS)
    return run_unbalance_response(build_rotor(settings, healthy=True), speeds)


@pn.cache(max_items=CACHE_ITEMS)
def _runup(key: SettingsKey, healthy: bool) -> TransientResult:
    settings = settings_of(key)
    rotor = build_rotor(settings, healthy=healthy)
    gravity = STANDARD_GRAVITY if settings.gravity else 0.0
    options = TransientOptions(n_modes=RUNUP_MODES, time_step=time_step(settings), gravity=gravity)
    return run_transient(rotor, drive(settings), runup_duration(settings), options=options)


def without_crack(settings: FESettings) -> FESettings:
    """The same settings without the crack, so that every crack depth shares the healthy cache entry."""
    return replace(settings, crack_depth=0.0, crack_model="open", crack_position=0.5)


def campbell(settings: FESettings, *, healthy: bool = False) -> CampbellResult:
    """Campbell diagram from rest to the top speed (cached); the crack frozen at angle 0 (``run_campbell``)."""
    chosen = _rotor_key(without_crack(settings) if healthy else settings)
    return _campbell(astuple(replace(chosen, unbalance=True)), healthy or not settings.cracked)


def unbalance_response(settings: FESettings) -> UnbalanceResponseResult:
    """Steady unbalance response of the uncracked rotor over 2 % of the top speed to the top speed (cached).

    ``run_unbalance_response`` is linear time-invariant: it has no breathing crack, so it is computed on the
    healthy rotor whatever the crack; the run-up shows the crack's effect.
    """
    return _unbalance(astuple(_rotor_key(without_crack(settings))))


def runup(settings: FESettings, *, healthy: bool = False) -> RunUp:
    """Run-up (or run-down, or motor-driven run) with the crack breathing (cached), read at the output node."""
    result = _runup(_run_key(without_crack(settings) if healthy else settings), healthy or not settings.cracked)
    node = output_node(build_rotor(settings, healthy=True), settings)
    return RunUp(result=result, node=int(np.flatnonzero(result.nodes == node)[0]))


#: Modes offered by the mode-shape view [-] (the lowest lateral pairs of the paper 001 rotor up to ~300 Hz).
N_MODES_SHOWN = 8
#: Floquet stability map grid [-]: 24 speeds x 6 depths. Cost measured on the paper 001 rotor (one thread, this
#: 2-core machine, 2026-12-18): 28-30 ms alone (82 ms before the compiled monodromy of rotorlab.analyses._expm,
#: 0.15-0.26 s in situ before the stacked exponentials); computed off the event loop, only when its inputs change
#: (not the crack depth or the drive), and cached.
STABILITY_SPEEDS = 24
STABILITY_DEPTHS = (0.05, 0.13, 0.21, 0.29, 0.37, 0.45)
#: Ritz modes and steps per revolution of the monodromy product [-] (run_stability_map's defaults).
STABILITY_MODES = 4
STABILITY_STEPS = 48


@pn.cache(max_items=CACHE_ITEMS)
def _modal(key: SettingsKey, speed: float, healthy: bool) -> ModalResult:
    settings = settings_of(key)
    return run_modal(build_rotor(settings, healthy=healthy), speed, n_modes=N_MODES_SHOWN, basis_modes=-1)


def modal(settings: FESettings, speed: float) -> ModalResult:
    """The lowest ``N_MODES_SHOWN`` modes at ``speed`` [rad/s] (crack frozen open at angle 0; cached)."""
    return _modal(astuple(_rotor_key(settings)), float(speed), not settings.cracked)


def _stability_key(settings: FESettings) -> FESettings:
    """The stability map depends on the rotor, the crack's position and model and the top speed, not its depth."""
    return replace(_rotor_key(settings), crack_depth=STABILITY_DEPTHS[0], unbalance=True)


@pn.cache(max_items=CACHE_ITEMS)
def _stability(key: SettingsKey) -> StabilityMapResult:
    settings = settings_of(key)
    speeds = np.linspace(settings.top_speed / STABILITY_SPEEDS, settings.top_speed, STABILITY_SPEEDS)
    return run_stability_map(
        build_rotor(settings), speeds, np.asarray(STABILITY_DEPTHS), n_modes=STABILITY_MODES, steps=STABILITY_STEPS
    )


def stability_map(settings: FESettings) -> StabilityMapResult:
    """Floquet stability over STABILITY_SPEEDS speeds up to the top speed x STABILITY_DEPTHS (cached)."""
    return _stability(astuple(_stability_key(settings)))
