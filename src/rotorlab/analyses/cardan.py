"""Time response of the Cardan twin-rotor (paper 002): fixed-step RK4 (the paper's 1 ms) or scipy solve_ivp.

The equations are those of :mod:`rotorlab.models.cardan`, evaluated by the numba kernel
:mod:`rotorlab.models._cardan_kernel` for both integrators, so the two methods integrate the same model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt
from scipy.integrate import solve_ivp

from rotorlab.models import _cardan_kernel as kernel
from rotorlab.models._cardan_joint import output_angle
from rotorlab.models.cardan import CardanRotor, pack_parameters

__all__ = ["CardanMethod", "CardanResult", "cardan_energy", "cardan_initial_state", "run_cardan"]

FloatArray = npt.NDArray[np.float64]
CardanMethod = Literal["RK4", "RK45", "DOP853"]


@dataclass(frozen=True, slots=True, kw_only=True)
class CardanResult:
    """Time response of the Cardan twin-rotor.

    Attributes
    ----------
    t : ndarray
        Sample times [s].
    motor_angle, drive_angle, driven_angle : ndarray
        thetaM, theta1 (drive disc) and thetaD2 (driven disc) [rad].
    motor_speed, drive_speed, driven_speed : ndarray
        Their time derivatives [rad/s].
    x1, y1, x2, y2 : ndarray
        Disc-centre displacements of the drive (1) and driven (2) discs [m].
    torsion_drive, torsion_driven : ndarray
        Torsional deflections phi1 = theta1 - thetaM and phi2 = thetaD2 - Theta(theta1) [rad].
    states : ndarray, shape (n, 14)
        Raw states (q, q') in the order of :mod:`rotorlab.models._cardan_kernel`.
    reynolds : float
        Reynolds number of the fluid around the drive shaft [-] (nan without fluid).
    laminar : bool
        Reynolds number below 2000 (True without fluid).
    added_mass, fluid_damping : float
        Fluid added mass [kg] and damping [N s/m] lumped at the drive disc.
    method : str
        "RK4", "RK45" or "DOP853".
    success : bool
        Integration completed with finite states.
    message : str
        Solver status message.
    n_rhs : int
        Number of right-hand-side evaluations [-].
    """

    t: FloatArray
    motor_angle: FloatArray
    drive_angle: FloatArray
    driven_angle: FloatArray
    motor_speed: FloatArray
    drive_speed: FloatArray
    driven_speed: FloatArray
    x1: FloatArray
    y1: FloatArray
    x2: FloatArray
    y2: FloatArray
    torsion_drive: FloatArray
    torsion_driven: FloatArray
    states: FloatArray
    reynolds: float
    laminar: bool
    added_mass: float
    fluid_damping: float
    method: str
    success: bool
    message: str
    n_rhs: int


def cardan_initial_state(rotor: CardanRotor) -> FloatArray:
    """Near-equilibrium start: static sag, static torsional wind-up under the load, reference speed.

    Parameters
    ----------
    rotor : CardanRotor
        The model.

    Returns
    -------
    ndarray, shape (14,)
        x_i = m_i g / k_i, phi1 = -TL/KT1, phi2 = -TL/KT2, thetaM' = Omega_ref (0 when ramped) [SI].
    """
    y0 = np.zeros(kernel.N_STATE)
    y0[0] = rotor.drive.disc_mass * rotor.gravity / rotor.drive.bending_stiffness
    y0[2] = rotor.driven.disc_mass * rotor.gravity / rotor.driven.bending_stiffness
    y0[5] = -rotor.load_torque / rotor.drive.torsional_stiffness
    y0[6] = -rotor.load_torque / rotor.driven.torsional_stiffness
    y0[11] = 0.0 if rotor.motor.ramp_time > 0.0 else rotor.motor.reference_speed
    return y0


def _integrate_adaptive(
    rotor: CardanRotor, y0: FloatArray, t_eval: FloatArray, method: str, rtol: float, atol: float
) -> tuple[FloatArray, bool, str, int]:
    p, table = pack_parameters(rotor)
    speed = rotor.motor.reference_speed
    scale = np.array([1.0] * 4 + [1e2] * 3)  # displacements [m] get atol, angles [rad] 100 atol
    atol_vec = atol * np.concatenate([scale, scale * speed])

    def fun(t: float, y: FloatArray) -> FloatArray:
        out: FloatArray = kernel.rhs(t, y, p, table)
        return out

    sol = solve_ivp(fun, (0.0, float(t_eval[-1])), y0, method=method, t_eval=t_eval, rtol=rtol, atol=atol_vec)
    states = np.ascontiguousarray(sol.y.T, dtype=np.float64)
    return states, bool(sol.success), str(sol.message), int(sol.nfev)


def run_cardan(
    rotor: CardanRotor,
    *,
    duration: float,
    method: CardanMethod = "RK4",
    time_step: float = 1e-3,
    sample_time: float | None = None,
    rtol: float = 1e-8,
    atol: float = 1e-11,
    initial_state: npt.ArrayLike | None = None,
) -> CardanResult:
    """Integrate the Cardan twin-rotor over ``[0, duration]``.

    Parameters
    ----------
    rotor : CardanRotor
        The model.
    duration : float
        End time [s], > 0.
    method : {"RK4", "RK45", "DOP853"}
        Fixed-step classical RK4 in numba (paper 002: 1 ms) or scipy's adaptive solvers.
    time_step : float
        RK4 step [s], > 0 (ignored by the adaptive methods).
    sample_time : float or None
        Output interval [s]; default ``time_step``. For RK4 it is rounded to a multiple of the step.
    rtol : float
        Relative tolerance of the adaptive methods [-].
    atol : float
        Absolute tolerance on displacements [m]; angles use ``100 atol`` [rad] and velocities these times
        the reference speed [1/s].
    initial_state : array_like or None
        State (14,) at t = 0 [SI]; default :func:`cardan_initial_state`.

    Returns
    -------
    CardanResult

    References
    ----------
    Paper 002, section 4.3 (Runge-Kutta-Fehlberg and the fixed 0.001 s RK4 step).
    """
    if not (math.isfinite(duration) and duration > 0.0):
        raise ValueError(f"duration must be finite and > 0 [s], got {duration!r}")
    if not (math.isfinite(time_step) and 0.0 < time_step <= duration):
        raise ValueError(f"time_step must be in (0, duration] [s], got {time_step!r}")
    dt_out = time_step if sample_time is None else sample_time
    if not (math.isfinite(dt_out) and dt_out > 0.0):
        raise ValueError(f"sample_time must be finite and > 0 [s], got {sample_time!r}")
    y0 = cardan_initial_state(rotor) if initial_state is None else np.asarray(initial_state, dtype=np.float64)
    if y0.shape != (kernel.N_STATE,):
        raise ValueError(f"initial_state must have shape ({kernel.N_STATE},), got {y0.shape}")
    if method == "RK4":
        n_steps = round(duration / time_step)
        every = max(1, round(dt_out / time_step))
        p, table = pack_parameters(rotor)
        states = kernel.rk4(y0, p, table, time_step, n_steps, every)
        t = np.arange(states.shape[0], dtype=np.float64) * (every * time_step)
        success, message, n_rhs = True, "fixed-step RK4 completed", 4 * n_steps
    elif method in ("RK45", "DOP853"):
        t = np.arange(round(duration / dt_out) + 1, dtype=np.float64) * dt_out
        states, success, message, n_rhs = _integrate_adaptive(rotor, y0, t, method, rtol, atol)
    else:
        raise ValueError(f"method must be 'RK4', 'RK45' or 'DOP853', got {method!r}")
    if not np.all(np.isfinite(states)):
        success, message = False, message + "; non-finite states (unstable step or parameters)"
    return _result(rotor, t[: states.shape[0]], states, method, success, message, n_rhs)


def _result(
    rotor: CardanRotor, t: FloatArray, states: FloatArray, method: str, success: bool, message: str, n_rhs: int
) -> CardanResult:
    theta1 = states[:, 4] + states[:, 5]
    omega1 = states[:, 11] + states[:, 12]
    g = rotor.misalignment
    speed_ratio = math.cos(g) / (1.0 - math.sin(g) ** 2 * np.cos(theta1) ** 2)
    coeffs = rotor.fluid_coefficients()
    added_mass, fluid_damping = rotor.fluid_lumped()
    states.setflags(write=False)
    arrays = {
        "motor_angle": states[:, 4],
        "drive_angle": theta1,
        "driven_angle": output_angle(theta1, g) + states[:, 6],
        "motor_speed": states[:, 11],
        "drive_speed": omega1,
        "driven_speed": speed_ratio * omega1 + states[:, 13],
        "x1": states[:, 0],
        "y1": states[:, 1],
        "x2": states[:, 2],
        "y2": states[:, 3],
        "torsion_drive": states[:, 5],
        "torsion_driven": states[:, 6],
    }
    for value in arrays.values():
        value.setflags(write=False)
    t.setflags(write=False)
    return CardanResult(
        t=t,
        states=states,
        **arrays,
        reynolds=math.nan if coeffs is None else coeffs.reynolds,
        laminar=True if coeffs is None else coeffs.laminar,
        added_mass=added_mass,
        fluid_damping=fluid_damping,
        method=method,
        success=success,
        message=message,
        n_rhs=n_rhs,
    )


def cardan_energy(rotor: CardanRotor, result: CardanResult) -> FloatArray:
    """Mechanical energy T + V of the model along a response (module docstring of rotorlab.models.cardan).

    Parameters
    ----------
    rotor : CardanRotor
        The model that produced ``result``.
    result : CardanResult
        A time response.

    Returns
    -------
    ndarray
        Energy [J] at each sample; constant for an undamped, unforced rotor without secondary moments and
        with an angle-only (or no) crack.
    """
    p, table = pack_parameters(rotor)
    d, dn = rotor.drive, rotor.driven
    y = result.states
    u1 = result.drive_angle + d.unbalance_phase
    u2 = result.driven_angle + dn.unbalance_phase
    w1, w2 = result.drive_speed, result.driven_speed
    m1_lat = d.disc_mass + p[kernel.P_MA]
    kinetic = 0.5 * (rotor.motor.inertia * y[:, 11] ** 2 + d.disc_inertia * w1**2 + dn.disc_inertia * w2**2)
    kinetic += 0.5 * (m1_lat * (y[:, 7] ** 2 + y[:, 8] ** 2) + dn.disc_mass * (y[:, 9] ** 2 + y[:, 10] ** 2))
    kinetic += d.disc_mass * d.eccentricity * w1 * (-y[:, 7] * np.sin(u1) + y[:, 8] * np.cos(u1))
    kinetic += dn.disc_mass * dn.eccentricity * w2 * (-y[:, 9] * np.sin(u2) + y[:, 10] * np.cos(u2))
    crack = np.array(
        [
            kernel.crack_forces(p, table, a, b, th)[:2]
            for a, b, th in zip(y[:, 0], y[:, 1], result.drive_angle, strict=True)
        ]
    )
    potential = -0.5 * (crack[:, 0] * y[:, 0] + crack[:, 1] * y[:, 1])
    potential += 0.5 * (dn.bending_stiffness * (y[:, 2] ** 2 + y[:, 3] ** 2))
    potential += 0.5 * (d.torsional_stiffness * y[:, 5] ** 2 + dn.torsional_stiffness * y[:, 6] ** 2)
    potential -= rotor.gravity * d.disc_mass * (y[:, 0] + d.eccentricity * np.cos(u1))
    potential -= rotor.gravity * dn.disc_mass * (y[:, 2] + dn.eccentricity * np.cos(u2))
    out: FloatArray = kinetic + potential
    return out
