"""Time response of the Cardan twin-rotor (paper 002): fixed-step RK4 (the paper's 1 ms) or scipy solve_ivp.

The equations are those of :mod:`rotorlab.models.cardan`, evaluated by the numba kernel
:mod:`rotorlab.models._cardan_kernel` for both integrators, so the two methods integrate the same model.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt
from scipy.integrate import solve_ivp

from rotorlab.models import _cardan_kernel as kernel
from rotorlab.models._cardan_joint import output_angle
from rotorlab.models.cardan import CardanRotor, pack_parameters
from rotorlab.signal.synchrosqueeze import IFOscillation, if_mean_range

__all__ = [
    "CardanIFIndex",
    "CardanMethod",
    "CardanResult",
    "cardan_energy",
    "cardan_if_index",
    "cardan_initial_state",
    "run_cardan",
]

FloatArray = npt.NDArray[np.float64]
CardanMethod = Literal["RK4", "RK45", "DOP853"]
#: Simulated time integrated between two checks of the wall-time and step budgets [s]: 50 ms of RK4 at the
#: paper's 1 ms step is 50 steps (microseconds of work), so a check costs nothing and overshoots by no more.
BUDGET_CHUNK = 0.05
#: Band of the IF-oscillation index in multiples of the mean shaft frequency [-]: 1X to 3X with half an order on
#: each side (the breathing crack's harmonics, paper 002 section 4.3: "low-pass or band-pass filter").
IF_BAND_ORDERS = (0.5, 3.5)
#: Share of the record dropped at each end of the IF before the index [-]: the ideal band-pass's end effects
#: (the record is periodic only to within a sample and the torque ripple) last about a period of the lowest
#: band edge (0.5X: 2 revolutions), under 10 % of a record of 20 revolutions or more.
IF_EDGE_FRACTION = 0.1
#: Right-hand-side evaluations per accepted step of the adaptive methods [-] (first-same-as-last reuse).
_STAGES = {"RK45": 6, "DOP853": 12}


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
    n_steps : int
        Integrator steps taken [-] (RK4 steps; accepted steps of the adaptive methods).
    wall_time : float
        Wall-clock time of the integration [s].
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
    n_steps: int = 0
    wall_time: float = 0.0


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


class _Budget:
    """Wall-time and step budgets of one integration; ``exceeded`` returns the reason or ''."""

    def __init__(self, max_wall_time: float | None, max_steps: int | None) -> None:
        self.start = time.perf_counter()
        self.max_wall_time = max_wall_time
        self.max_steps = max_steps

    def elapsed(self) -> float:
        return time.perf_counter() - self.start

    def exceeded(self, steps: int, t: float) -> str:
        if self.max_steps is not None and steps >= self.max_steps:
            return f"stopped at t = {t:.6g} s: step budget of {self.max_steps} steps reached"
        if self.max_wall_time is not None and self.elapsed() > self.max_wall_time:
            return f"stopped at t = {t:.6g} s: wall-time budget of {self.max_wall_time:.3g} s exceeded"
        return ""


def _integrate_rk4(
    rotor: CardanRotor, y0: FloatArray, duration: float, time_step: float, every: int, budget: _Budget
) -> tuple[FloatArray, bool, str, int]:
    """RK4 in chunks of whole output intervals (one chunk without a budget); returns states, status, n_rhs."""
    p, table = pack_parameters(rotor)
    n_total = round(duration / time_step)
    if budget.max_wall_time is None and budget.max_steps is None:
        chunk = n_total
    else:
        chunk = every * max(1, round(BUDGET_CHUNK / (every * time_step)))
    blocks, y, done, message = [y0[None, :]], y0, 0, ""
    while done < n_total and not message:
        n = min(chunk, n_total - done)
        if budget.max_steps is not None:
            n = min(n, budget.max_steps - done)
        out = kernel.rk4(y, p, table, time_step, n, every, done)
        blocks.append(out[1:])
        done += n
        y = out[-1]
        if not np.all(np.isfinite(y)):
            break
        if done < n_total:
            message = budget.exceeded(done, done * time_step)
    states = np.ascontiguousarray(np.concatenate(blocks))
    if message:
        return states, False, message, 4 * done
    return states, True, "fixed-step RK4 completed", 4 * done


def _integrate_adaptive(
    rotor: CardanRotor, y0: FloatArray, t_eval: FloatArray, options: tuple[str, float, float], budget: _Budget
) -> tuple[FloatArray, bool, str, int, int]:
    method, rtol, atol = options
    p, table = pack_parameters(rotor)
    speed = rotor.motor.reference_speed
    scale = np.array([1.0] * 4 + [1e2] * 3)  # displacements [m] get atol, angles [rad] 100 atol
    atol_vec = atol * np.concatenate([scale, scale * speed])

    def fun(t: float, y: FloatArray) -> FloatArray:
        out: FloatArray = kernel.rhs(t, y, p, table)
        return out

    if budget.max_wall_time is None and budget.max_steps is None:
        sol = solve_ivp(fun, (0.0, float(t_eval[-1])), y0, method=method, t_eval=t_eval, rtol=rtol, atol=atol_vec)
        states = np.ascontiguousarray(sol.y.T, dtype=np.float64)
        return states, bool(sol.success), str(sol.message), int(sol.nfev), int(sol.nfev) // _STAGES[method]
    per_chunk = max(1, round(BUDGET_CHUNK / float(t_eval[1] - t_eval[0]))) if t_eval.size > 1 else 1
    blocks, y, n_rhs, n_steps = [y0[None, :]], y0, 0, 0
    success, message = True, "The solver successfully reached the end of the integration interval."
    for start in range(0, t_eval.size - 1, per_chunk):
        span = t_eval[start : min(start + per_chunk, t_eval.size - 1) + 1]
        sol = solve_ivp(fun, (span[0], span[-1]), y, method=method, t_eval=span, rtol=rtol, atol=atol_vec)
        n_rhs += int(sol.nfev)
        n_steps += int(sol.nfev) // _STAGES[method]
        blocks.append(np.ascontiguousarray(sol.y.T[1:]))
        if not sol.success:
            success, message = False, str(sol.message)
            break
        y = sol.y[:, -1]
        reason = budget.exceeded(n_steps, float(span[-1])) if span[-1] < t_eval[-1] else ""
        if reason:
            success, message = False, reason
            break
    return np.ascontiguousarray(np.concatenate(blocks), dtype=np.float64), success, message, n_rhs, n_steps


def run_cardan(  # noqa: PLR0913 (keyword-only solver options, as scipy solve_ivp)
    rotor: CardanRotor,
    *,
    duration: float,
    method: CardanMethod = "RK4",
    time_step: float = 1e-3,
    sample_time: float | None = None,
    rtol: float = 1e-8,
    atol: float = 1e-11,
    initial_state: npt.ArrayLike | None = None,
    max_wall_time: float | None = None,
    max_steps: int | None = None,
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
    max_wall_time : float or None
        Wall-clock budget [s], > 0; checked every ``BUDGET_CHUNK`` of simulated time. Over budget the run stops
        cleanly: the result holds the samples computed so far, ``success`` is False and ``message`` says where
        and why. None: no limit.
    max_steps : int or None
        Most integrator steps [-], >= 1 (RK4 steps, or accepted steps of the adaptive methods, estimated from
        the right-hand-side count); reaching it stops the run the same way. None: no limit.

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
    if max_wall_time is not None and not (math.isfinite(max_wall_time) and max_wall_time > 0.0):
        raise ValueError(f"max_wall_time must be finite and > 0 [s], got {max_wall_time!r}")
    if max_steps is not None and not (int(max_steps) == max_steps and max_steps >= 1):
        raise ValueError(f"max_steps must be an integer >= 1 [-], got {max_steps!r}")
    y0 = cardan_initial_state(rotor) if initial_state is None else np.asarray(initial_state, dtype=np.float64)
    if y0.shape != (kernel.N_STATE,):
        raise ValueError(f"initial_state must have shape ({kernel.N_STATE},), got {y0.shape}")
    budget = _Budget(max_wall_time, None if max_steps is None else int(max_steps))
    if method == "RK4":
        every = max(1, round(dt_out / time_step))
        states, success, message, n_rhs = _integrate_rk4(rotor, y0, duration, time_step, every, budget)
        n_steps = n_rhs // 4
        t = np.arange(states.shape[0], dtype=np.float64) * (every * time_step)
    elif method in ("RK45", "DOP853"):
        t = np.arange(round(duration / dt_out) + 1, dtype=np.float64) * dt_out
        states, success, message, n_rhs, n_steps = _integrate_adaptive(rotor, y0, t, (method, rtol, atol), budget)
    else:
        raise ValueError(f"method must be 'RK4', 'RK45' or 'DOP853', got {method!r}")
    if not np.all(np.isfinite(states)):
        success, message = False, message + "; non-finite states (unstable step or parameters)"
    wall = budget.elapsed()
    return _result(rotor, t[: states.shape[0]], states, (method, success, message), (n_rhs, n_steps, wall))


def _result(
    rotor: CardanRotor, t: FloatArray, states: FloatArray, status: tuple[str, bool, str], counts: tuple[int, int, float]
) -> CardanResult:
    method, success, message = status
    n_rhs, n_steps, wall_time = counts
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
        n_steps=n_steps,
        wall_time=wall_time,
    )


@dataclass(frozen=True, slots=True, kw_only=True)
class CardanIFIndex:
    """Instantaneous frequency of a response and its oscillation index (paper 002, section 4.1).

    Attributes
    ----------
    time : ndarray, shape (n,)
        Sample times of the IF (record ends dropped) [s].
    frequency : ndarray, shape (n,)
        Instantaneous frequency of the band-passed signal [Hz].
    oscillation : IFOscillation
        Mean range of the IF over the revolutions [Hz] and the range of each.
    band : tuple of float
        Pass band [Hz].
    shaft_frequency : float
        Mean shaft frequency the band and the cycles follow [Hz].
    """

    time: FloatArray
    frequency: FloatArray
    oscillation: IFOscillation
    band: tuple[float, float]
    shaft_frequency: float

    @property
    def mean_range(self) -> float:
        """The index R [Hz]."""
        return self.oscillation.mean_range


def cardan_if_index(
    time_s: npt.ArrayLike,
    signal: npt.ArrayLike,
    shaft_frequency: float,
    *,
    band_orders: tuple[float, float] = IF_BAND_ORDERS,
) -> CardanIFIndex:
    r"""IF-oscillation crack index of a steady response: mean per-revolution range of its instantaneous frequency.

    The record is cut to a whole number of revolutions and detrended (linear), and its analytic signal ``z`` is
    formed in the band ``band_orders`` times the shaft frequency (FFT bins outside it zeroed, those inside
    doubled: an ideal zero-phase band-pass and Hilbert transform in one), the paper's "low-pass or band-pass
    filter with specified cut-off frequencies" (section 4.3). The IF is ``f(t) = (1 / 2 pi) d arg z / dt`` and
    the index is :func:`rotorlab.signal.synchrosqueeze.if_mean_range` over one-revolution cycles,
    ``R = (1/n) sum_j (IF_max,j - IF_min,j)``, after IF_EDGE_FRACTION of the record is dropped at each end.

    Why this band. A steady response is locked to the shaft, ``x = sum_k A_k cos(k theta + phi_k)``. Its IF
    oscillates within each revolution because the crack's harmonics beat against 1X: for ``A_1 e^{i theta} +
    A_2 e^{2 i theta}`` the range is ``f 2 r / (1 - r^2)`` with ``r = A_2 / A_1``, so the index grows with the
    crack's 2X (and 3X) relative to 1X, which grows with depth. A transform whose analysis band isolates 1X (the
    synchrosqueezed CWT with 32 voices: a wavelet lasting several revolutions) sees a constant IF, and its
    ridge moves on a 2.2 % frequency grid (0.5 Hz at 25 Hz), far coarser than the oscillation; that is why the
    ridge-based index of the first version of the page did not respond to the crack.

    Parameters
    ----------
    time_s : array_like, shape (n,)
        Uniform sample times [s].
    signal : array_like, shape (n,)
        Response [any unit].
    shaft_frequency : float
        Mean shaft frequency [Hz], > 0; the cycles are revolutions of this frequency.
    band_orders : tuple of float
        Pass band in orders [-], 0 < low < high (high below the Nyquist frequency).

    Returns
    -------
    CardanIFIndex

    References
    ----------
    Paper 002, section 4.1 (mean range of the oscillating IF, its eqs. for ``IF_max,j - IF_min,j``).
    """
    t = np.asarray(time_s, dtype=np.float64)
    x = np.asarray(signal, dtype=np.float64)
    if t.ndim != 1 or t.shape != x.shape or t.size < 16:
        raise ValueError("time_s [s] and signal must be 1-D of equal length >= 16")
    if not (math.isfinite(shaft_frequency) and shaft_frequency > 0.0):
        raise ValueError(f"shaft_frequency must be finite and > 0 [Hz], got {shaft_frequency!r}")
    fs = (t.size - 1) / (t[-1] - t[0])
    low, high = band_orders[0] * shaft_frequency, band_orders[1] * shaft_frequency
    if not 0.0 < low < high < 0.5 * fs:
        raise ValueError(f"band {low:.4g}-{high:.4g} Hz must lie in (0, fs/2 = {0.5 * fs:.4g}) [Hz]")
    n_rev = math.floor((t[-1] - t[0]) * shaft_frequency)
    n = min(t.size, round(n_rev * fs / shaft_frequency)) if n_rev >= 1 else t.size
    t, x = t[:n], x[:n]
    spectrum = np.fft.fft(x - np.polyval(np.polyfit(t - t[0], x, 1), t - t[0]))
    freq = np.fft.fftfreq(n, 1.0 / fs)
    spectrum[(freq < low) | (freq > high)] = 0.0
    analytic = np.fft.ifft(2.0 * spectrum)
    inst = np.gradient(np.unwrap(np.angle(analytic)), t) / (2.0 * math.pi)
    edge = int(IF_EDGE_FRACTION * n)
    keep = slice(edge, n - edge)
    oscillation = if_mean_range(t[keep], inst[keep], period=1.0 / shaft_frequency)
    tk, fk = np.array(t[keep]), np.array(inst[keep])
    tk.setflags(write=False)
    fk.setflags(write=False)
    return CardanIFIndex(
        time=tk, frequency=fk, oscillation=oscillation, band=(low, high), shaft_frequency=float(shaft_frequency)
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
