r"""Cardan twin-rotor: two de Laval shafts joined by a Hooke's joint, breathing crack, viscous fluid (paper 002).

Layout: motor (inertia ``JM``) -- drive shaft (torsion ``KT1, CT1``) -- drive disc 1 at mid-span (mass ``m1``,
polar inertia ``J1``, eccentricity ``e1``, breathing crack, fluid around the shaft) -- Hooke's joint
(misalignment ``beta``) -- driven shaft (torsion ``KT2, CT2``) -- driven disc 2 at mid-span (``m2, J2, e2``)
carrying the load torque ``TL``. Both shafts are massless, simply supported (bending stiffness
``k_i = 48 E I / L_i^3``); gyroscopic effects are neglected, as in the paper.

Degrees of freedom (7, as in the paper)
---------------------------------------
``q = (x1, y1, x2, y2, thetaM, phi1, phi2)``: disc-centre displacements [m] in the stationary frame of each
shaft (X vertical, gravity +X; the joint plane is (Y, Z), so X2 = X), the motor angle [rad], and the torsional
deflections [rad] of the drive shaft ``phi1 = theta1 - thetaM`` and of the driven shaft
``phi2 = thetaD2 - Theta(theta1)``. Here ``theta1`` is the drive-disc (joint input) angle and
``Theta(theta1)`` the joint output angle, ``tan Theta = tan theta1 / cos beta``, ``g = dTheta/dtheta1``
(:mod:`rotorlab.models._cardan_joint`). Speeds: ``omega1 = thetaM' + phi1'``,
``omega2 = g omega1 + phi2'``. Unbalance angles ``u1 = theta1 + eps1``, ``u2 = Theta + phi2 + eps2``.

Lagrangian (own derivation)
---------------------------
Kinetic energy (``J_i`` about the shaft axis, i.e. including ``m_i e_i^2``; ``M1 = m1 + m_a`` with the fluid
added mass ``m_a`` acting on translation only)::

    T = JM thetaM'^2/2 + J1 omega1^2/2 + J2 omega2^2/2 + M1 (x1'^2 + y1'^2)/2 + m2 (x2'^2 + y2'^2)/2
        + sum_i m_i e_i omega_i (-x_i' sin u_i + y_i' cos u_i)

Potential energy::

    V = q1^T K_c(Phi) q1 / 2 + k2 |q2|^2 / 2 + KT1 phi1^2 / 2 + KT2 phi2^2 / 2 - sum_i m_i g (x_i + e_i cos u_i)

with ``K_c = T(Phi)^T K_rot T(Phi)`` the breathing-crack stiffness of the drive shaft at the shaft angle
``Phi = theta1 + crack angle`` (:mod:`rotorlab.models._cardan_crack`). Rayleigh dissipation
``D = (c1 + c_f)|q1'|^2/2 + c2 |q2'|^2/2 + CT1 phi1'^2/2 + CT2 phi2'^2/2`` with ``c_i = 2 zeta_i sqrt(k_i m_i)``
and the fluid damping ``c_f``. Generalised forces: the motor torque ``TM`` on thetaM, the load ``-TL`` on
thetaD2 and the joint's secondary bending moments on the lateral coordinates (below).

Equations of motion (Lagrange; the joint is massless, so ``tau2 = KT2 phi2 + CT2 phi2'`` is passed to the
drive side multiplied by ``g``)::

    (E1) M1 x1'' - m1 e1 (omega1' sin u1 + omega1^2 cos u1) = F_X1
    (E2) M1 y1'' + m1 e1 (omega1' cos u1 - omega1^2 sin u1) = F_Y1
    (E3) m2 x2'' - m2 e2 (omega2' sin u2 + omega2^2 cos u2) = F_X2
    (E4) m2 y2'' + m2 e2 (omega2' cos u2 - omega2^2 sin u2) = F_Y2
    (E5) JM thetaM'' = TM + tau1,                       tau1 = KT1 phi1 + CT1 phi1'
    (E6) J1 omega1' + m1 e1 (-x1'' sin u1 + y1'' cos u1) = -tau1 + g tau2 - dV_c/dPhi - m1 g e1 sin u1
    (E7) J2 omega2' + m2 e2 (-x2'' sin u2 + y2'' cos u2) = -tau2 - TL - m2 g e2 sin u2

and ``phi1'' = omega1' - thetaM''``, ``phi2'' = omega2' - g omega1' - g' omega1^2`` (the ``g'`` term is the
joint's "Coriolis" term of the exact Lagrangian, physics reference section 5). Lateral forces::

    F_1 = -K_c q1 - (c1 + c_f) q1' + m1 g e_X + (3 / L1) (-M_Y1, M_X1)
    F_2 = -k2 q2 - c2 q2' + m2 g e_X + (3 / L2) (M_Y2, -M_X2)

Each disc's (x, y, omega) block is a symmetric 3x3 system solved in closed form; the two blocks are
decoupled because the joint and the shafts are massless.

Secondary moments: with ``T1 = -g tau2`` (torque delivered by the drive shaft to the cross) the cross exerts
``(M_X1, M_Y1) = -T1 tan(beta) (sin theta1 cos theta1, sin^2 theta1)`` on the drive shaft and
``(M_X2, M_Y2) = T1 (tan(beta) sin theta1 cos theta1, -sin(beta) cos^2 theta1)`` on the driven shaft (derived in
:mod:`rotorlab.models._cardan_joint`). They act at the joint end of each simply supported shaft; by virtual
work an end moment ``M`` is equivalent to a disc force ``3 M / L`` (end slope of the central-load deflection
shape is ``3 x_mid / L``). This is where torsion (through ``tau2``) couples to lateral motion at 0X + 2X.

Fluid (paper 002 section 3): the whole drive shaft (radius ``R1``, length ``L1``) runs in a viscous fluid,
optionally inside a rigid concentric casing. The added mass and damping per length of
:func:`rotorlab.elements.fluid.fluid_coefficients` are evaluated at the response frequency (the reference
speed: the 1X response dominates) and lumped at the disc with the Rayleigh factor ``17/35`` (integral of the
squared static deflection shape of a central load, ``m_a = (17/35) L1 m'_fluid``); the Reynolds number uses
the shaft surface speed ``Omega R1`` and the gap (or the diameter) and is reported with the laminar flag.
Not modelled: fluid swirl / cross-coupled forces, buoyancy, fluid torque on the spinning shaft.

Motor: ``TM = T0 + Ta sin(omega_T t) + kv (Omega_ref(t) - thetaM')`` (mean + oscillating input torque and a
proportional speed regulator, so the run settles at ``Omega_ref``; ``Omega_ref`` may ramp linearly from 0).

References
----------
Paper 002 of this project (Cardan shaft with a breathing crack in a viscous fluid): the 7 DOF, the torsional
numbers JD1 = JD2 = 0.62 kg m^2, JM = 12.091 kg m^2, KT = 5.8 kN m/rad, CT = 15.77 N m s/rad; its own
equations were lost in extraction, so the equations above are derived here. Physics reference sections 1, 4,
5. Paper 000 (de Laval rotor, crack compliance) for the cracked drive shaft.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from rotorlab.elements.fluid import FluidCoefficients, FluidProperties, fluid_coefficients
from rotorlab.models import _cardan_kernel as kernel
from rotorlab.models._cardan_crack import CardanCrack, crack_from_model, make_cardan_crack, open_crack_losses
from rotorlab.models._cardan_joint import (
    bending_moments,
    output_angle,
    rigid_joint_acceleration,
    speed_ratio,
    speed_ratio_derivative,
    torque_ratio,
)

__all__ = [
    "FLUID_MODAL_FACTOR",
    "CardanCrack",
    "CardanRotor",
    "CardanShaft",
    "MotorDrive",
    "bending_moments",
    "crack_from_model",
    "load_cardan_preset",
    "make_cardan_crack",
    "open_crack_losses",
    "output_angle",
    "pack_parameters",
    "preset_crack",
    "rigid_joint_acceleration",
    "speed_ratio",
    "speed_ratio_derivative",
    "torque_ratio",
]

FloatArray = npt.NDArray[np.float64]
#: Rayleigh factor lumping a uniform load per length on a simply supported span at its mid-span [-].
FLUID_MODAL_FACTOR = 17.0 / 35.0
STANDARD_GRAVITY = 9.80665


def _positive(name: str, value: float, unit: str) -> None:
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be finite and > 0 [{unit}], got {value!r}")


def _non_negative(name: str, value: float, unit: str) -> None:
    if not (math.isfinite(value) and value >= 0.0):
        raise ValueError(f"{name} must be finite and >= 0 [{unit}], got {value!r}")


@dataclass(frozen=True, slots=True, kw_only=True)
class CardanShaft:
    """One de Laval shaft of the twin-rotor: massless simply supported shaft with a disc at mid-span.

    Parameters
    ----------
    disc_mass : float
        Disc mass m [kg], > 0.
    disc_inertia : float
        Polar inertia J of the disc about the shaft axis [kg m^2], > 0 (paper: 0.62).
    eccentricity : float
        Mass eccentricity e [m], >= 0.
    unbalance_phase : float
        Angle of the eccentric mass ahead of the shaft reference [rad].
    length : float
        Span between the supports L [m], > 0.
    radius : float
        Shaft radius R [m], > 0.
    youngs_modulus : float
        E [Pa], > 0.
    poisson_ratio : float
        nu [-], used for the crack compliance.
    damping_ratio : float
        Lateral damping ratio zeta [-], >= 0 (c = 2 zeta sqrt(k m)).
    torsional_stiffness : float
        KT [N m/rad], > 0 (paper: 5800).
    torsional_damping : float
        CT [N m s/rad], >= 0 (paper: 15.77).
    """

    disc_mass: float
    disc_inertia: float
    eccentricity: float
    unbalance_phase: float = 0.0
    length: float
    radius: float
    youngs_modulus: float = 2.1e11
    poisson_ratio: float = 0.3
    damping_ratio: float = 0.02
    torsional_stiffness: float
    torsional_damping: float

    def __post_init__(self) -> None:
        for name, unit in (
            ("disc_mass", "kg"),
            ("disc_inertia", "kg m^2"),
            ("length", "m"),
            ("radius", "m"),
            ("youngs_modulus", "Pa"),
            ("torsional_stiffness", "N m/rad"),
        ):
            _positive(name, getattr(self, name), unit)
        for name, unit in (("eccentricity", "m"), ("damping_ratio", "-"), ("torsional_damping", "N m s/rad")):
            _non_negative(name, getattr(self, name), unit)
        if not math.isfinite(self.unbalance_phase):
            raise ValueError(f"unbalance_phase must be finite [rad], got {self.unbalance_phase!r}")
        if not -1.0 < self.poisson_ratio < 0.5:
            raise ValueError(f"poisson_ratio must be in (-1, 0.5) [-], got {self.poisson_ratio!r}")
        if self.disc_inertia <= self.disc_mass * self.eccentricity**2:
            raise ValueError("disc_inertia must exceed disc_mass * eccentricity^2 [kg m^2]")

    @property
    def bending_stiffness(self) -> float:
        """Mid-span stiffness 48 E I / L^3 of the uncracked shaft [N/m]."""
        return 48.0 * self.youngs_modulus * math.pi * self.radius**4 / 4.0 / self.length**3

    @property
    def lateral_damping(self) -> float:
        """Structural lateral damping 2 zeta sqrt(k m) [N s/m]."""
        return 2.0 * self.damping_ratio * math.sqrt(self.bending_stiffness * self.disc_mass)


@dataclass(frozen=True, slots=True, kw_only=True)
class MotorDrive:
    """Motor with mean + oscillating torque and a proportional speed regulator.

    Parameters
    ----------
    inertia : float
        Motor rotor inertia JM [kg m^2], > 0 (paper: 12.091).
    reference_speed : float
        Speed Omega_ref the regulator holds [rad/s], > 0 (paper: up to 1500 rpm = 157.08 rad/s).
    mean_torque : float
        Feed-forward mean torque T0 [N m] (normally the load torque).
    torque_amplitude : float
        Amplitude Ta of the oscillating torque [N m], >= 0.
    torque_frequency : float
        Angular frequency omega_T of the oscillating torque [rad/s], >= 0.
    speed_gain : float
        Regulator gain kv [N m s/rad], >= 0.
    ramp_time : float
        Time over which Omega_ref ramps linearly from 0 [s], >= 0 (0: constant, start at speed).
    """

    inertia: float
    reference_speed: float
    mean_torque: float = 0.0
    torque_amplitude: float = 0.0
    torque_frequency: float = 0.0
    speed_gain: float = 0.0
    ramp_time: float = 0.0

    def __post_init__(self) -> None:
        _positive("inertia", self.inertia, "kg m^2")
        _positive("reference_speed", self.reference_speed, "rad/s")
        for name, unit in (
            ("torque_amplitude", "N m"),
            ("torque_frequency", "rad/s"),
            ("speed_gain", "N m s/rad"),
            ("ramp_time", "s"),
        ):
            _non_negative(name, getattr(self, name), unit)
        if not math.isfinite(self.mean_torque):
            raise ValueError(f"mean_torque must be finite [N m], got {self.mean_torque!r}")


@dataclass(frozen=True, slots=True, kw_only=True)
class CardanRotor:
    """The cracked Cardan twin-rotor in a viscous fluid (module docstring for the equations).

    Parameters
    ----------
    drive, driven : CardanShaft
        Drive (motor side, cracked, in the fluid) and driven shafts.
    motor : MotorDrive
        Motor and its torque law.
    misalignment : float
        Joint angle beta between the shafts [rad], 0 <= beta < pi/2.
    load_torque : float
        Constant resistant torque on the driven disc [N m].
    gravity : float
        Gravitational acceleration along +X [m/s^2], >= 0.
    crack : CardanCrack or None
        Breathing crack at the drive disc; ``None`` for an uncracked drive shaft.
    fluid : FluidProperties or None
        Fluid around the drive shaft (``outer_radius`` = casing); ``None`` for air (no fluid forces).
    secondary_moments : bool
        Apply the joint's secondary bending moments to the lateral DOF.
    """

    drive: CardanShaft
    driven: CardanShaft
    motor: MotorDrive
    misalignment: float = 0.0
    load_torque: float = 0.0
    gravity: float = STANDARD_GRAVITY
    crack: CardanCrack | None = None
    fluid: FluidProperties | None = None
    secondary_moments: bool = True

    def __post_init__(self) -> None:
        if not (math.isfinite(self.misalignment) and 0.0 <= self.misalignment < 0.5 * math.pi):
            raise ValueError(f"misalignment must be in [0, pi/2) [rad], got {self.misalignment!r}")
        _non_negative("gravity", self.gravity, "m/s^2")
        if not math.isfinite(self.load_torque):
            raise ValueError(f"load_torque must be finite [N m], got {self.load_torque!r}")
        if self.crack is not None:
            k0 = self.drive.bending_stiffness
            table = self.crack.table
            dxx, dee, dxe = table[0], table[1], table[2]
            # K_rot = k0 I - dK must stay positive definite at every opening angle
            if np.any(dxx >= k0) or np.any((k0 - dxx) * (k0 - dee) <= dxe * dxe):
                raise ValueError(f"crack stiffness losses must keep K_rot positive definite below k0 = {k0:.6g} [N/m]")
        outer = None if self.fluid is None else self.fluid.outer_radius
        if outer is not None and outer <= self.drive.radius:
            raise ValueError("fluid.outer_radius must exceed drive.radius [m]")

    def fluid_coefficients(self) -> FluidCoefficients | None:
        """Fluid coefficients per length around the drive shaft at the reference speed (None without fluid)."""
        if self.fluid is None:
            return None
        return fluid_coefficients(
            radius=self.drive.radius,
            frequency=self.motor.reference_speed,
            density=self.fluid.density,
            viscosity=self.fluid.viscosity,
            outer_radius=self.fluid.outer_radius,
        )

    def fluid_lumped(self) -> tuple[float, float]:
        """Added mass [kg] and damping [N s/m] lumped at the drive disc (zero without fluid)."""
        coeffs = self.fluid_coefficients()
        if coeffs is None:
            return 0.0, 0.0
        scale = FLUID_MODAL_FACTOR * self.drive.length
        return scale * coeffs.added_mass_per_length, scale * coeffs.damping_per_length


def pack_parameters(rotor: CardanRotor) -> tuple[FloatArray, FloatArray]:
    """Flat parameter vector and crack table for the numba kernel (layout ``_cardan_kernel.P_*``).

    Parameters
    ----------
    rotor : CardanRotor
        The model.

    Returns
    -------
    tuple of ndarray
        ``(p, table)``; the table is a (3, 8) zero array when there is no crack.
    """
    k = kernel
    p = np.zeros(k.N_PARAM)
    added_mass, fluid_damping = rotor.fluid_lumped()
    d, dn, m = rotor.drive, rotor.driven, rotor.motor
    p[[k.P_M1, k.P_MA, k.P_E1, k.P_EPS1, k.P_J1, k.P_K1, k.P_C1, k.P_L1]] = (
        d.disc_mass,
        added_mass,
        d.eccentricity,
        d.unbalance_phase,
        d.disc_inertia,
        d.bending_stiffness,
        d.lateral_damping + fluid_damping,
        d.length,
    )
    p[[k.P_M2, k.P_E2, k.P_EPS2, k.P_J2, k.P_K2, k.P_C2, k.P_L2]] = (
        dn.disc_mass,
        dn.eccentricity,
        dn.unbalance_phase,
        dn.disc_inertia,
        dn.bending_stiffness,
        dn.lateral_damping,
        dn.length,
    )
    p[[k.P_JM, k.P_KT1, k.P_CT1, k.P_KT2, k.P_CT2, k.P_BETA]] = (
        m.inertia,
        d.torsional_stiffness,
        d.torsional_damping,
        dn.torsional_stiffness,
        dn.torsional_damping,
        rotor.misalignment,
    )
    p[[k.P_T0, k.P_TA, k.P_WT, k.P_KV, k.P_WREF, k.P_TRAMP]] = (
        m.mean_torque,
        m.torque_amplitude,
        m.torque_frequency,
        m.speed_gain,
        m.reference_speed,
        m.ramp_time,
    )
    p[[k.P_TL, k.P_G, k.P_SECONDARY]] = rotor.load_torque, rotor.gravity, float(rotor.secondary_moments)
    table = np.zeros((3, 8))
    if rotor.crack is not None:
        p[[k.P_CRACK_ON, k.P_CRACK_ANGLE, k.P_CRACK_RESPONSE]] = (
            1.0,
            rotor.crack.angle,
            float(rotor.crack.response_dependent),
        )
        table = np.ascontiguousarray(rotor.crack.table, dtype=np.float64)
    return p, table


def preset_crack(path: str | Path, *, model: str | None = None) -> CardanCrack | None:
    """Drive-shaft crack described by a preset's ``[crack]`` table.

    Parameters
    ----------
    path : str or Path
        TOML preset with ``[crack]`` keys ``model``, ``depth_ratio`` [-], ``angle`` [rad] and optionally
        ``n_harmonics`` (truncated Fourier series of the weight-dominated model).
    model : str or None
        Override of the breathing model name (``open``, ``mayes``, ``gasch``, ``weight_dominated``,
        ``response_dependent``); ``n_harmonics`` is used only with ``weight_dominated``.

    Returns
    -------
    CardanCrack or None
        ``None`` when the preset has no ``[crack]`` table; else
        :func:`rotorlab.models._cardan_crack.make_cardan_crack` on the ``[drive]`` shaft.
    """
    data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    if "crack" not in data:
        return None
    table = data["crack"]
    name = str(table["model"]) if model is None else model
    shaft = CardanShaft(**data["drive"])
    harmonics = table.get("n_harmonics") if name == "weight_dominated" else None
    return make_cardan_crack(
        name,
        depth_ratio=float(table["depth_ratio"]),
        radius=shaft.radius,
        span=shaft.length,
        youngs_modulus=shaft.youngs_modulus,
        poisson_ratio=shaft.poisson_ratio,
        angle=float(table.get("angle", 0.0)),
        n_harmonics=None if harmonics is None else int(harmonics),
    )


def load_cardan_preset(
    path: str | Path,
    *,
    with_fluid: bool = True,
    with_crack: bool = False,
    crack: CardanCrack | None = None,
) -> CardanRotor:
    """Build a :class:`CardanRotor` from a TOML preset (e.g. ``assets/presets/paper002_cardan.toml``).

    Parameters
    ----------
    path : str or Path
        TOML file with tables ``[motor]``, ``[drive]``, ``[driven]``, ``[joint]``, ``[load]`` and
        optionally ``[fluid]`` (SI units throughout).
    with_fluid : bool
        Use the ``[fluid]`` table (True) or run in air (False).
    with_crack : bool
        Place the crack of the ``[crack]`` table (:func:`preset_crack`) on the drive shaft.
    crack : CardanCrack or None
        Explicit crack; overrides ``with_crack``.

    Returns
    -------
    CardanRotor
    """
    data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    fluid = FluidProperties(**data["fluid"]) if with_fluid and "fluid" in data else None
    if crack is None and with_crack:
        crack = preset_crack(path)
    return CardanRotor(
        drive=CardanShaft(**data["drive"]),
        driven=CardanShaft(**data["driven"]),
        motor=MotorDrive(**data["motor"]),
        misalignment=float(data["joint"]["misalignment"]),
        secondary_moments=bool(data["joint"].get("secondary_moments", True)),
        load_torque=float(data["load"]["torque"]),
        gravity=float(data["load"].get("gravity", STANDARD_GRAVITY)),
        crack=crack,
        fluid=fluid,
    )
