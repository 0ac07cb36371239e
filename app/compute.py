"""Cached calls into the numerics, keyed by hashable SI parameters.

``pn.cache`` is process-global (shared by every session of one server process) and hashes its arguments;
a frozen dataclass would be hashed by identity, so each public function here flattens its parameters into a
tuple of plain values, and the cached function rebuilds them. Identical requests from any session are then
computed once.
"""

from __future__ import annotations

import math
from dataclasses import fields
from typing import Any

import panel as pn

from app.forms import RunSettings
from rotorlab.analyses.delaval import (
    DeLavalEigenResult,
    DeLavalForcedResult,
    DeLavalTimeResult,
    run_delaval_eigen,
    run_delaval_forced,
    run_delaval_time,
)
from rotorlab.models.delaval import DeLavalRotor

RotorKey = tuple[tuple[str, Any], ...]
#: Results kept per cached function [-]: a few slider sweeps' worth, each result well under 1 MB.
CACHE_ITEMS = 128
#: Output samples per revolution of the time response [-]: a smooth orbit with its 2X loop.
SAMPLES_PER_REVOLUTION = 200
#: Fewest and most output samples of a time response [-] (the most: about 1 MB of results).
MIN_SAMPLES, MAX_SAMPLES = 2001, 20_001


def rotor_key(rotor: DeLavalRotor) -> RotorKey:
    """The rotor's constructor arguments as a tuple of ``(field name, value)`` pairs (hashable by value)."""
    return tuple((f.name, getattr(rotor, f.name)) for f in fields(rotor) if f.init)


def _rotor(key: RotorKey) -> DeLavalRotor:
    return DeLavalRotor(**dict(key))


def _sweep(key: tuple[float, float, int]) -> RunSettings:
    return RunSettings(speed_min=key[0], speed_max=key[1], n_speeds=key[2], operating_speed=1.0, duration=1.0)


@pn.cache(max_items=CACHE_ITEMS)
def _eigen(key: RotorKey, sweep: tuple[float, float, int]) -> DeLavalEigenResult:
    return run_delaval_eigen(_rotor(key), _sweep(sweep).speeds())


@pn.cache(max_items=CACHE_ITEMS)
def _forced(key: RotorKey, sweep: tuple[float, float, int]) -> DeLavalForcedResult:
    return run_delaval_forced(_rotor(key), _sweep(sweep).speeds())


@pn.cache(max_items=CACHE_ITEMS)
def _time(key: RotorKey, speed: float, duration: float) -> DeLavalTimeResult:
    return run_delaval_time(_rotor(key), speed, duration, n_samples=time_samples(speed, duration))


def time_samples(speed: float, duration: float) -> int:
    """Output samples for ``duration`` [s] at ``speed`` [rad/s]: SAMPLES_PER_REVOLUTION, within bounds [-]."""
    revolutions = speed * duration / (2.0 * math.pi)
    return int(min(MAX_SAMPLES, max(MIN_SAMPLES, math.ceil(revolutions * SAMPLES_PER_REVOLUTION) + 1)))


def eigen(rotor: DeLavalRotor, run: RunSettings) -> DeLavalEigenResult:
    """Eigenvalues over the sweep of ``run`` (cached); see ``rotorlab.analyses.delaval.run_delaval_eigen``."""
    return _eigen(rotor_key(rotor), (run.speed_min, run.speed_max, run.n_speeds))


def forced(rotor: DeLavalRotor, run: RunSettings) -> DeLavalForcedResult:
    """Unbalance and weight response over the sweep of ``run`` (cached); see ``run_delaval_forced``."""
    return _forced(rotor_key(rotor), (run.speed_min, run.speed_max, run.n_speeds))


def time_response(rotor: DeLavalRotor, run: RunSettings) -> DeLavalTimeResult:
    """Time response at the operating speed of ``run`` (cached); see ``run_delaval_time``."""
    return _time(rotor_key(rotor), run.operating_speed, run.duration)
