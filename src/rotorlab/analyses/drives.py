"""Drives: how the shaft is spun during a transient run.

Two families:

* **Prescribed speed** (the spin angle is a known function of time): :class:`ConstantSpeed`,
  :class:`SpeedRamp` (run-up or run-down at a constant angular acceleration between two speeds) and
  :class:`SpeedSchedule` (piecewise-linear speed through given knots). All three expose vectorised
  ``angle(t)``, ``speed(t)`` and ``acceleration(t)``; the angle is the exact integral of the piecewise-linear
  speed, so an unbalance force built from them is consistent to machine precision.
* **Torque drive** (:class:`TorqueDrive`): the spin angle is a degree of freedom of the rotor with its polar
  inertia, driven by a motor characteristic (:class:`ConstantTorque` or the linear DC-motor line
  :class:`LinearMotor`) and resisted by viscous drag and by the reaction of the rotor (unbalance, gravity).
  With too little torque the rotor is captured at its critical speed (the Sommerfeld effect; Kononenko 1969,
  paper 001 figures 5-6).

All quantities are SI: angle [rad], speed [rad/s], acceleration [rad/s^2], torque [N m].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
ArrayLike = float | npt.ArrayLike


def _finite(name: str, value: float, unit: str) -> None:
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite {unit}, got {value!r}")


def _non_negative(name: str, value: float, unit: str) -> None:
    if not (math.isfinite(value) and value >= 0.0):
        raise ValueError(f"{name} must be a finite number >= 0 {unit}, got {value!r}")


def _positive(name: str, value: float, unit: str) -> None:
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be a finite number > 0 {unit}, got {value!r}")


def _piecewise_kinematics(
    knot_times: FloatArray, knot_speeds: FloatArray, initial_angle: float, t: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Angle [rad], speed [rad/s] and acceleration [rad/s^2] of a piecewise-linear speed profile.

    The speed is held constant before the first knot and after the last one; the angle is the exact integral
    of the speed with ``angle(knot_times[0]) = initial_angle``.
    """
    tt = np.asarray(t, dtype=np.float64)
    slopes = np.diff(knot_speeds) / np.diff(knot_times)
    # Angle at each knot: exact trapezoid of a linear segment.
    seg_angle = 0.5 * (knot_speeds[1:] + knot_speeds[:-1]) * np.diff(knot_times)
    knot_angles = initial_angle + np.concatenate(([0.0], np.cumsum(seg_angle)))
    idx = np.clip(np.searchsorted(knot_times, tt, side="right") - 1, 0, knot_times.size - 1)
    before = tt < knot_times[0]
    after = idx >= knot_times.size - 1
    seg = np.minimum(idx, slopes.size - 1)
    slope = np.where(before | after, 0.0, slopes[seg])
    tau = tt - knot_times[idx]
    w0 = knot_speeds[idx]
    speed = w0 + slope * tau
    angle = knot_angles[idx] + w0 * tau + 0.5 * slope * tau**2
    return angle, speed, slope


@dataclass(frozen=True, slots=True, kw_only=True)
class ConstantSpeed:
    """Shaft spinning at a constant speed.

    Parameters
    ----------
    speed : float
        Spin speed [rad/s] (any finite value; negative spins the other way).
    initial_angle : float
        Shaft angle at ``t = 0`` [rad].
    """

    speed: float
    initial_angle: float = 0.0

    def __post_init__(self) -> None:
        _finite("speed", self.speed, "[rad/s]")
        _finite("initial_angle", self.initial_angle, "[rad]")

    def angle(self, t: ArrayLike) -> FloatArray:
        """Shaft angle [rad] at time(s) ``t`` [s]."""
        return self.initial_angle + self.speed * np.asarray(t, dtype=np.float64)

    def speed_at(self, t: ArrayLike) -> FloatArray:
        """Spin speed [rad/s] at time(s) ``t`` [s]."""
        return np.full_like(np.asarray(t, dtype=np.float64), self.speed)

    def acceleration_at(self, t: ArrayLike) -> FloatArray:
        """Angular acceleration [rad/s^2] at time(s) ``t`` [s] (zero)."""
        return np.zeros_like(np.asarray(t, dtype=np.float64))

    def kinematics(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Angle [rad], speed [rad/s] and angular acceleration [rad/s^2] at time(s) ``t`` [s]."""
        return self.angle(t), self.speed_at(t), self.acceleration_at(t)

    def max_speed(self, duration: float) -> float:
        """Largest absolute speed reached on ``[0, duration]`` [rad/s]."""
        return abs(self.speed)


@dataclass(frozen=True, slots=True, kw_only=True)
class SpeedSchedule:
    """Piecewise-linear speed through knots ``(times[i], speeds[i])``, held constant outside them.

    Parameters
    ----------
    times : tuple of float
        Knot times [s], strictly increasing, at least two, the first ``>= 0``.
    speeds : tuple of float
        Speeds at the knots [rad/s].
    initial_angle : float
        Shaft angle at the first knot time [rad] (the angle is extrapolated at constant speed before it).
    """

    times: tuple[float, ...]
    speeds: tuple[float, ...]
    initial_angle: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "times", tuple(float(v) for v in self.times))
        object.__setattr__(self, "speeds", tuple(float(v) for v in self.speeds))
        if len(self.times) < 2 or len(self.times) != len(self.speeds):
            raise ValueError(
                "times [s] and speeds [rad/s] must have the same length >= 2, "
                f"got {len(self.times)} and {len(self.speeds)}"
            )
        for i, (ti, wi) in enumerate(zip(self.times, self.speeds, strict=True)):
            _finite(f"times[{i}]", ti, "[s]")
            _finite(f"speeds[{i}]", wi, "[rad/s]")
        if self.times[0] < 0.0:
            raise ValueError(f"times[0] must be >= 0 [s], got {self.times[0]!r}")
        if any(b <= a for a, b in zip(self.times[:-1], self.times[1:], strict=True)):
            raise ValueError("times [s] must be strictly increasing")
        _finite("initial_angle", self.initial_angle, "[rad]")

    def _kin(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        times = np.asarray(self.times)
        speeds = np.asarray(self.speeds)
        # Before the first knot the speed is constant: shift the reference so the angle is continuous.
        if self.times[0] > 0.0:
            times = np.concatenate(([0.0], times))
            speeds = np.concatenate(([speeds[0]], speeds))
            phi0 = self.initial_angle - self.speeds[0] * self.times[0]
        else:
            phi0 = self.initial_angle
        return _piecewise_kinematics(times, speeds, phi0, t)

    def angle(self, t: ArrayLike) -> FloatArray:
        """Shaft angle [rad] at time(s) ``t`` [s]."""
        return self._kin(t)[0]

    def speed_at(self, t: ArrayLike) -> FloatArray:
        """Spin speed [rad/s] at time(s) ``t`` [s]."""
        return self._kin(t)[1]

    def acceleration_at(self, t: ArrayLike) -> FloatArray:
        """Angular acceleration [rad/s^2] at time(s) ``t`` [s] (piecewise constant)."""
        return self._kin(t)[2]

    def kinematics(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Angle [rad], speed [rad/s] and angular acceleration [rad/s^2] at time(s) ``t`` [s]."""
        return self._kin(t)

    def max_speed(self, duration: float) -> float:
        """Largest absolute speed reached on ``[0, duration]`` [rad/s]."""
        knots = [t for t in self.times if t <= duration] + [duration]
        return float(np.max(np.abs(self.speed_at(np.asarray(knots)))))


@dataclass(frozen=True, slots=True, kw_only=True)
class SpeedRamp:
    """Run-up or run-down at constant angular acceleration between two speeds.

    The speed is ``start_speed`` until ``start_time``, then changes linearly at ``acceleration`` towards
    ``end_speed`` (up if ``end_speed > start_speed``, down otherwise) and is held there.

    Parameters
    ----------
    start_speed : float
        Speed before the ramp [rad/s].
    end_speed : float
        Speed after the ramp [rad/s].
    acceleration : float
        Magnitude of the angular acceleration during the ramp [rad/s^2], ``> 0``.
    start_time : float
        Time at which the ramp begins [s], ``>= 0``.
    initial_angle : float
        Shaft angle at ``t = 0`` [rad].
    """

    start_speed: float
    end_speed: float
    acceleration: float
    start_time: float = 0.0
    initial_angle: float = 0.0

    def __post_init__(self) -> None:
        _finite("start_speed", self.start_speed, "[rad/s]")
        _finite("end_speed", self.end_speed, "[rad/s]")
        _positive("acceleration", self.acceleration, "[rad/s^2]")
        _non_negative("start_time", self.start_time, "[s]")
        _finite("initial_angle", self.initial_angle, "[rad]")

    @property
    def ramp_duration(self) -> float:
        """Duration of the ramp [s]."""
        return abs(self.end_speed - self.start_speed) / self.acceleration

    def as_schedule(self) -> SpeedSchedule:
        """The same profile as a :class:`SpeedSchedule` (knots at ramp start and end; t = 0 first)."""
        t0 = self.start_time
        t1 = t0 + self.ramp_duration if self.end_speed != self.start_speed else t0 + 1.0
        times = (t0, t1) if t0 == 0.0 else (0.0, t0, t1)
        speeds: tuple[float, ...] = (self.start_speed, self.end_speed)
        if t0 != 0.0:
            speeds = (self.start_speed, *speeds)
        return SpeedSchedule(times=times, speeds=speeds, initial_angle=self.initial_angle)

    def angle(self, t: ArrayLike) -> FloatArray:
        """Shaft angle [rad] at time(s) ``t`` [s]."""
        return self.as_schedule().angle(t)

    def speed_at(self, t: ArrayLike) -> FloatArray:
        """Spin speed [rad/s] at time(s) ``t`` [s]."""
        return self.as_schedule().speed_at(t)

    def acceleration_at(self, t: ArrayLike) -> FloatArray:
        """Angular acceleration [rad/s^2] at time(s) ``t`` [s] (signed: negative during a run-down)."""
        return self.as_schedule().acceleration_at(t)

    def kinematics(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Angle [rad], speed [rad/s] and angular acceleration [rad/s^2] at time(s) ``t`` [s].

        Closed form of the three phases (hold, ramp, hold), the same profile as :meth:`as_schedule`.
        """
        tt = np.asarray(t, dtype=np.float64)
        w0, t0, dur = self.start_speed, self.start_time, self.ramp_duration
        slope = math.copysign(self.acceleration, self.end_speed - self.start_speed) if dur > 0.0 else 0.0
        tau = np.clip(tt - t0, 0.0, dur)  # time spent on the ramp
        after = tt - t0 - tau  # time held at the end speed (negative before the ramp)
        speed = w0 + slope * tau
        angle = (
            self.initial_angle
            + w0 * np.minimum(tt, t0)
            + w0 * tau
            + 0.5 * slope * tau**2
            + speed * np.maximum(after, 0.0)
        )
        acc = np.where((tt >= t0) & (tt < t0 + dur), slope, 0.0)
        return angle, speed, acc

    def max_speed(self, duration: float) -> float:
        """Largest absolute speed reached on ``[0, duration]`` [rad/s]."""
        return self.as_schedule().max_speed(duration)


@dataclass(frozen=True, slots=True, kw_only=True)
class ConstantTorque:
    """Motor delivering a constant torque.

    Parameters
    ----------
    torque : float
        Motor torque [N m].
    """

    torque: float

    def __post_init__(self) -> None:
        _finite("torque", self.torque, "[N m]")

    def torque_at(self, speed: float) -> float:
        """Motor torque [N m] at spin speed ``speed`` [rad/s]."""
        return self.torque

    def slope(self) -> float:
        """d(torque)/d(speed) [N m s/rad] (zero)."""
        return 0.0


@dataclass(frozen=True, slots=True, kw_only=True)
class LinearMotor:
    """Linear DC-motor characteristic ``T = stall_torque * (1 - speed / no_load_speed)``.

    Parameters
    ----------
    stall_torque : float
        Torque at zero speed [N m], ``> 0``.
    no_load_speed : float
        Speed at which the torque vanishes [rad/s], ``> 0``.
    """

    stall_torque: float
    no_load_speed: float

    def __post_init__(self) -> None:
        _positive("stall_torque", self.stall_torque, "[N m]")
        _positive("no_load_speed", self.no_load_speed, "[rad/s]")

    def torque_at(self, speed: float) -> float:
        """Motor torque [N m] at spin speed ``speed`` [rad/s]."""
        return self.stall_torque * (1.0 - speed / self.no_load_speed)

    def slope(self) -> float:
        """d(torque)/d(speed) [N m s/rad]."""
        return -self.stall_torque / self.no_load_speed


Motor = ConstantTorque | LinearMotor


@dataclass(frozen=True, slots=True, kw_only=True)
class TorqueDrive:
    """Torque-driven spin: the shaft angle is a degree of freedom.

    Spin equation (Lagrange's equation for the spin angle, paper 001 eq. 1):
    ``(J + J_extra) phi'' = T_motor(phi') - drag * phi' + Q_phi - q^T (dK/dphi) q / 2 - q''^T G q / 2``
    where ``J`` is the rotor's polar moment of inertia, ``Q_phi`` the generalised torque of the rotor loads
    (the unbalance reaction ``-m e (Y'' cos(phi + theta) - X'' sin(phi + theta))`` and its weight), and the
    last two terms the torque of the breathing crack's stiffness variation and the gyroscopic reaction
    (kinetic energy ``phi' q'^T G q / 2``); see :mod:`rotorlab.integrate._stepper`.

    Parameters
    ----------
    motor : ConstantTorque or LinearMotor
        Motor torque-speed characteristic.
    initial_speed : float
        Spin speed at ``t = 0`` [rad/s].
    initial_angle : float
        Shaft angle at ``t = 0`` [rad].
    drag : float
        Viscous drag coefficient of bearings and windage [N m s/rad], ``>= 0``.
    extra_inertia : float
        Polar inertia added to the rotor's (motor armature, coupling) [kg m^2], ``>= 0``.
    """

    motor: Motor
    initial_speed: float = 0.0
    initial_angle: float = 0.0
    drag: float = 0.0
    extra_inertia: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.motor, ConstantTorque | LinearMotor):
            raise ValueError(f"motor must be a ConstantTorque or LinearMotor, got {type(self.motor).__name__}")
        _finite("initial_speed", self.initial_speed, "[rad/s]")
        _finite("initial_angle", self.initial_angle, "[rad]")
        _non_negative("drag", self.drag, "[N m s/rad]")
        _non_negative("extra_inertia", self.extra_inertia, "[kg m^2]")

    def torque_at(self, speed: float) -> float:
        """Net driving torque (motor minus drag) [N m] at spin speed ``speed`` [rad/s]."""
        return self.motor.torque_at(speed) - self.drag * speed


PrescribedDrive = ConstantSpeed | SpeedRamp | SpeedSchedule
Drive = PrescribedDrive | TorqueDrive
