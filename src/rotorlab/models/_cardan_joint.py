"""Exact kinematics and statics of a single Hooke's (Cardan, universal) joint.

Convention (physics reference section 5): the input shaft lies along Z, the output shaft is inclined by the
misalignment angle ``beta`` in the (Y, Z) plane, ``e2 = (0, sin beta, cos beta)``. The input angle ``theta1`` is
measured from the position where the input-yoke pin lies in the plane of the two shafts, so the input pin is
``p1 = (-sin theta1, cos theta1, 0)``. Then

    tan theta2 = tan theta1 / cos beta
    g(theta1) = d theta2 / d theta1 = cos beta / (1 - sin^2 beta cos^2 theta1)
    g'(theta1) = -cos beta sin^2 beta sin 2 theta1 / (1 - sin^2 beta cos^2 theta1)^2
    T2 / T1 = 1 / g                        (massless, frictionless cross: T1 omega1 = T2 omega2)

Secondary moments (derived here): the cross can take from each yoke no moment about that yoke's pin, so in
equilibrium the moment passed through it is parallel to ``n = p1 x p2 ~ (sb s1 c1, sb s1^2, cb)``. With the
input torque ``T1`` (its component along Z) the moment of the input shaft on the cross is

    M = T1 (tan beta sin theta1 cos theta1, tan beta sin^2 theta1, 1)        in (X, Y, Z),

i.e. a bending moment ``T1 tan beta |sin theta1|`` on the input shaft (half static, half at 2X). The cross
passes ``M`` to the output yoke; in the output frame (X2 = X, Y2 = (0, cos beta, -sin beta), Z2 = e2) its
components are ``(T1 tan beta s1 c1, -T1 sin beta c1^2, T2)``: a bending moment
``T1 sin beta |cos theta1| sqrt(1 - sin^2 beta cos^2 theta1) / cos beta`` on the output shaft.

References
----------
Physics reference of this project, section 5 (speed ratio, its Fourier series with q = tan^2(beta/2), torque
ratio, magnitudes of the secondary moments, rigid two-inertia Lagrangian form).
H. Porter, "A theoretical analysis of the torsional oscillation of a system incorporating a Hooke's joint",
J. Mech. Eng. Sci. 3 (1961) 324-329.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

__all__ = [
    "bending_moments",
    "output_angle",
    "rigid_joint_acceleration",
    "speed_ratio",
    "speed_ratio_derivative",
    "torque_ratio",
]

FloatArray = npt.NDArray[np.float64]
ArrayLike = float | FloatArray


def _check_beta(beta: float) -> None:
    if not (math.isfinite(beta) and 0.0 <= beta < 0.5 * math.pi):
        raise ValueError(f"misalignment beta must be in [0, pi/2) [rad], got {beta!r}")


def output_angle(theta1: ArrayLike, beta: float) -> FloatArray:
    """Output-shaft angle theta2, continuous in theta1, with tan theta2 = tan theta1 / cos beta.

    Parameters
    ----------
    theta1 : float or ndarray
        Input-shaft angle [rad] (any real value; the result follows it without 2 pi jumps).
    beta : float
        Misalignment angle [rad], 0 <= beta < pi/2.

    Returns
    -------
    ndarray
        theta2 = theta1 + atan(sin theta1 cos theta1 (1 - cos beta) / (cos beta cos^2 theta1 + sin^2 theta1))
        [rad]; the denominator is positive, so the correction stays in (-pi/2, pi/2).
    """
    _check_beta(beta)
    t = np.asarray(theta1, dtype=np.float64)
    s, c, cb = np.sin(t), np.cos(t), math.cos(beta)
    return np.asarray(t + np.arctan(s * c * (1.0 - cb) / (cb * c * c + s * s)), dtype=np.float64)


def speed_ratio(theta1: ArrayLike, beta: float) -> FloatArray:
    """Speed ratio g = omega2 / omega1 = cos beta / (1 - sin^2 beta cos^2 theta1) [-].

    Parameters
    ----------
    theta1 : float or ndarray
        Input-shaft angle [rad].
    beta : float
        Misalignment angle [rad].

    Returns
    -------
    ndarray
        g [-]; maximum 1 / cos beta at theta1 = 0, pi, minimum cos beta at pi/2, 3 pi/2.
    """
    _check_beta(beta)
    c = np.cos(np.asarray(theta1, dtype=np.float64))
    return np.asarray(math.cos(beta) / (1.0 - math.sin(beta) ** 2 * c * c), dtype=np.float64)


def speed_ratio_derivative(theta1: ArrayLike, beta: float) -> FloatArray:
    """Derivative g'(theta1) = -cos beta sin^2 beta sin 2 theta1 / (1 - sin^2 beta cos^2 theta1)^2 [1/rad].

    Parameters
    ----------
    theta1 : float or ndarray
        Input-shaft angle [rad].
    beta : float
        Misalignment angle [rad].

    Returns
    -------
    ndarray
        dg/dtheta1 [1/rad].
    """
    _check_beta(beta)
    t = np.asarray(theta1, dtype=np.float64)
    sb2 = math.sin(beta) ** 2
    den = 1.0 - sb2 * np.cos(t) ** 2
    return np.asarray(-math.cos(beta) * sb2 * np.sin(2.0 * t) / (den * den), dtype=np.float64)


def torque_ratio(theta1: ArrayLike, beta: float) -> FloatArray:
    """Torque ratio T2 / T1 = (1 - sin^2 beta cos^2 theta1) / cos beta = 1 / g [-].

    Parameters
    ----------
    theta1 : float or ndarray
        Input-shaft angle [rad].
    beta : float
        Misalignment angle [rad].

    Returns
    -------
    ndarray
        T2 / T1 [-] of an ideal (massless, frictionless) joint.
    """
    return np.asarray(1.0 / speed_ratio(theta1, beta), dtype=np.float64)


def bending_moments(
    theta1: ArrayLike, beta: float, torque_in: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Secondary bending moments that the joint's cross exerts on the two shafts.

    Parameters
    ----------
    theta1 : float or ndarray
        Input-shaft angle [rad].
    beta : float
        Misalignment angle [rad].
    torque_in : float or ndarray
        Torque T1 delivered by the input shaft to the cross [N m].

    Returns
    -------
    tuple of ndarray
        ``(m1x, m1y, m2x, m2y)`` [N m]: moment on the input shaft about X, Y (the reaction, ``-M``), and on
        the output shaft about X2, Y2 (``+M``), see the module docstring.
    """
    _check_beta(beta)
    t = np.asarray(theta1, dtype=np.float64)
    torque = np.asarray(torque_in, dtype=np.float64)
    s, c = np.sin(t), np.cos(t)
    tb = math.tan(beta)
    mx = torque * tb * s * c
    return (
        np.asarray(-mx, dtype=np.float64),
        np.asarray(-torque * tb * s * s, dtype=np.float64),
        np.asarray(mx, dtype=np.float64),
        np.asarray(-torque * math.sin(beta) * c * c, dtype=np.float64),
    )


def rigid_joint_acceleration(
    theta1: float,
    omega1: float,
    *,
    beta: float,
    inertia_in: float,
    inertia_out: float,
    torque_in: float = 0.0,
    torque_out: float = 0.0,
) -> float:
    """Input acceleration of two rigid inertias joined by an ideal Hooke's joint.

    Lagrange with T = (I1 + I2 g^2) omega1^2 / 2 gives
    (I1 + I2 g^2) theta1'' + I2 g g' omega1^2 = T_in + g T_out.

    Parameters
    ----------
    theta1 : float
        Input angle [rad].
    omega1 : float
        Input speed [rad/s].
    beta : float
        Misalignment angle [rad].
    inertia_in, inertia_out : float
        Polar inertias I1, I2 [kg m^2], > 0.
    torque_in : float
        Torque applied to the input inertia [N m].
    torque_out : float
        Torque applied to the output inertia [N m] (negative for a load).

    Returns
    -------
    float
        theta1'' [rad/s^2].

    References
    ----------
    Physics reference section 5, "Torsional dynamics through the joint".
    """
    if inertia_in <= 0.0 or inertia_out <= 0.0:
        raise ValueError("inertia_in and inertia_out must be > 0 [kg m^2]")
    g = float(speed_ratio(theta1, beta))
    dg = float(speed_ratio_derivative(theta1, beta))
    return (torque_in + g * torque_out - inertia_out * g * dg * omega1**2) / (inertia_in + inertia_out * g * g)
