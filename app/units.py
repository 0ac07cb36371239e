"""The single place where display units (rpm, mm) are converted to and from SI (rad/s, m)."""

from __future__ import annotations

import math
from typing import TypeVar

import numpy as np
import numpy.typing as npt

#: Angular speed of one revolution per minute [rad/s].
RAD_S_PER_RPM = 2.0 * math.pi / 60.0
#: Millimetres per metre [mm/m].
MM_PER_M = 1.0e3

FloatOrArray = TypeVar("FloatOrArray", float, npt.NDArray[np.float64])


def rpm_to_rad_s(speed_rpm: FloatOrArray) -> FloatOrArray:
    """Convert a spin speed or frequency from [rpm] (cycles per minute) to [rad/s]."""
    return speed_rpm * RAD_S_PER_RPM


def rad_s_to_rpm(speed: FloatOrArray) -> FloatOrArray:
    """Convert a spin speed or frequency from [rad/s] to [rpm] (cycles per minute)."""
    return speed / RAD_S_PER_RPM


def m_to_mm(length: FloatOrArray) -> FloatOrArray:
    """Convert a length from [m] to [mm]."""
    return length * MM_PER_M
