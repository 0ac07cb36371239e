"""numba kernels of the Cardan twin-rotor: right-hand side and the fixed-step RK4 of paper 002.

The readable form of every equation is the module docstring of :mod:`rotorlab.models.cardan`; this module
evaluates exactly those equations on a flat parameter vector (layout ``P_*`` below, filled by
``rotorlab.models.cardan.pack_parameters``) and a crack table (rotating-frame stiffness losses on a uniform
grid of the opening angle, see :mod:`rotorlab.models._cardan_crack`).

State ``y`` (14): ``x1, y1, x2, y2, thetaM, phi1, phi2`` and their time derivatives.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

N_STATE = 14
# Parameter vector layout.
(
    P_M1,  # drive disc mass m1 [kg]
    P_MA,  # fluid added mass on the drive disc m_a [kg]
    P_E1,  # drive eccentricity e1 [m]
    P_EPS1,  # drive unbalance phase [rad]
    P_J1,  # drive disc polar inertia [kg m^2]
    P_K1,  # drive bending stiffness k1 (uncracked) [N/m]
    P_C1,  # drive lateral damping incl. fluid [N s/m]
    P_L1,  # drive span [m]
    P_M2,
    P_E2,
    P_EPS2,
    P_J2,
    P_K2,
    P_C2,
    P_L2,
    P_JM,  # motor inertia [kg m^2]
    P_KT1,
    P_CT1,
    P_KT2,
    P_CT2,
    P_BETA,  # misalignment [rad]
    P_T0,  # mean motor torque [N m]
    P_TA,  # oscillating motor torque amplitude [N m]
    P_WT,  # its angular frequency [rad/s]
    P_KV,  # speed-regulator gain [N m s/rad]
    P_WREF,  # reference speed [rad/s]
    P_TRAMP,  # reference-speed ramp time [s]
    P_TL,  # load torque on the driven disc [N m]
    P_G,  # gravity [m/s^2]
    P_CRACK_ON,  # 1.0 when a crack is present
    P_CRACK_ANGLE,  # crack orientation relative to theta1 [rad]
    P_CRACK_RESPONSE,  # 1.0: opening angle relative to the deflection direction
    P_SECONDARY,  # 1.0: apply the joint's secondary moments
    N_PARAM,
) = range(34)


@numba.njit(cache=True, nogil=True)
def crack_lookup(table: FloatArray, alpha: float) -> tuple[float, float, float, float, float, float]:
    """Piecewise-linear periodic interpolation of the crack table (3, n) and its slope at alpha [rad]."""
    n = table.shape[1]
    h = 2.0 * math.pi / n
    a = alpha % (2.0 * math.pi)
    i = int(a / h)
    if i >= n:
        i = n - 1
    j = (i + 1) % n
    w = a / h - i
    out = np.empty(6)
    for r in range(3):
        out[r] = table[r, i] + w * (table[r, j] - table[r, i])
        out[3 + r] = (table[r, j] - table[r, i]) / h
    return out[0], out[1], out[2], out[3], out[4], out[5]


@numba.njit(cache=True, nogil=True)
def crack_forces(p: FloatArray, table: FloatArray, x: float, y: float, theta1: float) -> tuple[float, float, float]:
    """Elastic force (FX, FY) [N] of the drive shaft and the torque -dV/dPhi [N m] it puts on the shaft."""
    k0 = p[P_K1]
    if p[P_CRACK_ON] == 0.0:
        return -k0 * x, -k0 * y, 0.0
    phi = theta1 + p[P_CRACK_ANGLE]
    c, s = math.cos(phi), math.sin(phi)
    xi, eta = c * x + s * y, -s * x + c * y
    alpha = phi - math.atan2(y, x) if p[P_CRACK_RESPONSE] != 0.0 else phi
    dxx, dee, dxe, sxx, see, sxe = crack_lookup(table, alpha)
    kxx, kee, kxe = k0 - dxx, k0 - dee, -dxe
    fxi = -(kxx * xi + kxe * eta)
    feta = -(kxe * xi + kee * eta)
    dv_dphi = -0.5 * (sxx * xi * xi + 2.0 * sxe * xi * eta + see * eta * eta)
    dv_dphi += kxx * xi * eta + kxe * (eta * eta - xi * xi) - kee * xi * eta
    return c * fxi - s * feta, s * fxi + c * feta, -dv_dphi


@numba.njit(cache=True, nogil=True)
def joint(theta1: float, beta: float) -> tuple[float, float, float]:
    """Output angle Theta, speed ratio g and dg/dtheta1 of the Hooke's joint."""
    s, c = math.sin(theta1), math.cos(theta1)
    cb, sb2 = math.cos(beta), math.sin(beta) ** 2
    theta2 = theta1 + math.atan(s * c * (1.0 - cb) / (cb * c * c + s * s))
    den = 1.0 - sb2 * c * c
    return theta2, cb / den, -cb * sb2 * 2.0 * s * c / (den * den)


@numba.njit(cache=True, nogil=True)
def motor_torque(p: FloatArray, t: float, speed: float) -> float:
    """Motor torque: mean + oscillation + speed regulation toward a (ramped) reference [N m]."""
    ramp = p[P_TRAMP]
    wref = p[P_WREF] * (min(t / ramp, 1.0) if ramp > 0.0 else 1.0)
    return float(p[P_T0] + p[P_TA] * math.sin(p[P_WT] * t) + p[P_KV] * (wref - speed))


@numba.njit(cache=True, nogil=True)
def _disc_accelerations(
    lateral_mass: float,
    a: float,
    inertia: float,
    u: float,
    omega: float,
    fx: float,
    fy: float,
    torque: float,
) -> tuple[float, float, float]:
    """Solve the symmetric 3x3 block of one disc (Schur complement on the rotation); a = m e [kg m]."""
    s, c = math.sin(u), math.cos(u)
    rx = fx + a * omega * omega * c
    ry = fy + a * omega * omega * s
    wdot = (torque + a * (s * rx - c * ry) / lateral_mass) / (inertia - a * a / lateral_mass)
    return (rx + a * s * wdot) / lateral_mass, (ry - a * c * wdot) / lateral_mass, wdot


@numba.njit(cache=True, nogil=True)
def rhs(t: float, y: FloatArray, p: FloatArray, table: FloatArray) -> FloatArray:
    """Time derivative of the 14-state vector (equations (E1)-(E7) of rotorlab.models.cardan)."""
    x1, y1, x2, y2, tm, f1, f2 = y[0], y[1], y[2], y[3], y[4], y[5], y[6]
    vx1, vy1, vx2, vy2, wm, df1, df2 = y[7], y[8], y[9], y[10], y[11], y[12], y[13]
    beta, grav = p[P_BETA], p[P_G]
    th1 = tm + f1
    w1 = wm + df1
    th2j, g, dg = joint(th1, beta)
    w2 = g * w1 + df2
    tau1 = p[P_KT1] * f1 + p[P_CT1] * df1  # drive-shaft torque (motor -> disc 1)
    tau2 = p[P_KT2] * f2 + p[P_CT2] * df2  # driven-shaft spring torque on disc 2 is -tau2
    torque_in = -g * tau2  # torque the drive shaft delivers to the cross
    u1 = th1 + p[P_EPS1]
    u2 = th2j + f2 + p[P_EPS2]
    fx1, fy1, crack_torque = crack_forces(p, table, x1, y1, th1)
    fx1 += -p[P_C1] * vx1 + p[P_M1] * grav
    fy1 += -p[P_C1] * vy1
    fx2 = -p[P_K2] * x2 - p[P_C2] * vx2 + p[P_M2] * grav
    fy2 = -p[P_K2] * y2 - p[P_C2] * vy2
    if p[P_SECONDARY] != 0.0 and beta != 0.0:
        s1, c1 = math.sin(th1), math.cos(th1)
        tb = math.tan(beta)
        mx = torque_in * tb * s1 * c1
        fx1 += 3.0 * torque_in * tb * s1 * s1 / p[P_L1]  # -3 M_Y / L1 with M_Y = -T1 tan(b) s1^2
        fy1 += -3.0 * mx / p[P_L1]  # 3 M_X / L1 with M_X = -T1 tan(b) s1 c1
        fx2 += -3.0 * torque_in * math.sin(beta) * c1 * c1 / p[P_L2]  # 3 M_Y2 / L2
        fy2 += -3.0 * mx / p[P_L2]  # -3 M_X2 / L2
    t1 = -tau1 + g * tau2 + crack_torque - p[P_M1] * grav * p[P_E1] * math.sin(u1)
    t2 = -tau2 - p[P_TL] - p[P_M2] * grav * p[P_E2] * math.sin(u2)
    ax1, ay1, dw1 = _disc_accelerations(p[P_M1] + p[P_MA], p[P_M1] * p[P_E1], p[P_J1], u1, w1, fx1, fy1, t1)
    ax2, ay2, dw2 = _disc_accelerations(p[P_M2], p[P_M2] * p[P_E2], p[P_J2], u2, w2, fx2, fy2, t2)
    dwm = (motor_torque(p, t, wm) + tau1) / p[P_JM]
    out = np.empty(N_STATE)
    out[0], out[1], out[2], out[3] = vx1, vy1, vx2, vy2
    out[4], out[5], out[6] = wm, df1, df2
    out[7], out[8], out[9], out[10] = ax1, ay1, ax2, ay2
    out[11] = dwm
    out[12] = dw1 - dwm
    out[13] = dw2 - g * dw1 - dg * w1 * w1
    return out


@numba.njit(cache=True, nogil=True)
def rk4(
    y0: FloatArray,
    p: FloatArray,
    table: FloatArray,
    dt: float,
    n_steps: int,
    save_every: int,
    first_step: int = 0,
) -> FloatArray:
    """Classical fixed-step RK4 from step ``first_step`` (time ``first_step dt``), ``n_steps`` steps.

    Returns the states after steps 0, save_every, 2 save_every, ... of this call (rows; row 0 is ``y0``).
    Calls chained with ``first_step`` advanced by ``n_steps`` (a multiple of ``save_every``) give the same
    states as one call: the time of every stage is ``(first_step + step) dt``.
    """
    n_out = n_steps // save_every + 1
    out = np.empty((n_out, N_STATE))
    y = y0.copy()
    out[0] = y
    t = first_step * dt
    k = 1
    for step in range(1, n_steps + 1):
        k1 = rhs(t, y, p, table)
        k2 = rhs(t + 0.5 * dt, y + 0.5 * dt * k1, p, table)
        k3 = rhs(t + 0.5 * dt, y + 0.5 * dt * k2, p, table)
        k4 = rhs(t + dt, y + dt * k3, p, table)
        y = y + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        t = (first_step + step) * dt
        if step % save_every == 0:
            out[k] = y
            k += 1
    return out
