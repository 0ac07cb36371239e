"""The de Laval rotor with an open transverse crack (Papadopoulos & Dimarogonas 1987, paper 000).

A rigid disc of mass ``m`` at mid-span of a massless, simply supported shaft of length ``L`` and radius ``R``,
with a straight-fronted transverse surface crack of depth ``a`` at mid-span. Three degrees of freedom in the
rotating (shaft-fixed) frame: ``xi`` normal to the crack edge (pointing into the crack), ``eta`` along it, and
the axial displacement ``u``.

Stiffness (the load-to-crack mapping)
-------------------------------------
The paper forms ``K = (C_shaft + C_crack)^-1`` but its printed cracked matrix is partly illegible and not fully
self-consistent, so the mapping used here is stated explicitly. A disc load ``f = (F_xi, F_eta, F_u)`` produces,
at the crack section (mid-span, under the disc), the generalised loads of paper 000 section 2

    P1 = F_u              (the full axial force passes through the cracked section: the paper's axial model
                           is the single bar stiffness EA/L, i.e. the axial restraint is at one support)
    P5 = F_xi * L / 4     (mid-span bending moment of a simply supported beam; P5 bends in the xi-z plane and
                           opens the crack for F_xi > 0, since +xi is the side that deflects, i.e. in tension)
    P4 = F_eta * L / 4    (bending in the eta-z plane)

and ``P2 = P3 = P6 = 0`` (shear and torsion are not modelled, as in the paper). Writing ``P = T f`` with the
6x3 matrix ``T``, virtual work gives the disc displacements due to the crack as ``T^T C_c T f``, so

    C = diag(L^3 / 48EI, L^3 / 48EI, L / EA) + T^T C_c T,      K = C^-1.

With a symmetric (straight-fronted) crack ``c14 = c45 = 0`` exactly (odd integrands; physics reference section 2),
so the only coupling term is ``c15``: bending normal to the crack edge couples with extension, while ``eta`` stays
uncoupled.

Agreement with the paper (R = 0.01 m, L = 1 m, E = 2.06e11 Pa, nu = 0.3, a/D = 0.5), see
``tests/validation/test_papadopoulos_1987.py``: the uncracked 48EI/L^3 = 77 660 N/m and EA/L = 6.47e7 N/m are
reproduced exactly; the cracked axial stiffness (paper 6.24e7 N/m) to 0.4 % and the xi-u coupling term
(paper -1.64e5 N/m) to about 3 %. The paper's bending terms (61 313 and 73 408 N/m) and its xi-eta and eta-u
coupling terms (-9 171, -38 802 N/m) are not reproduced: those coupling terms are one-sided integrals of odd
integrands, which vanish for a symmetric crack, and with them the paper's split of the two bending stiffnesses
is wider than the strip integrals give (here k_xi = 66.5 kN/m, k_eta = 69.8 kN/m).

References
----------
C. A. Papadopoulos, A. D. Dimarogonas, "Coupled longitudinal and bending vibrations of a rotating shaft with an
open crack", J. Sound Vib. 117(1) (1987) 81-93, section 2 and equations (3.2), (4.1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from rotorlab.cracks.compliance import MAX_DEPTH_RATIO, open_crack_compliance

FloatArray = npt.NDArray[np.float64]

#: Standard gravity [m/s^2].
STANDARD_GRAVITY = 9.80665

# Load-to-crack mapping, rows P1..P6, columns (F_xi, F_eta, F_u); the L/4 factors are filled in per rotor.
_P1, _P4, _P5 = 0, 3, 4

#: Highest spin speed accepted, as a multiple of the highest natural frequency of the model at rest (the axial
#: one, ``sqrt(max eig(K) / m)``) [-]. Everything the paper discusses (both critical speeds, the instability band,
#: the longitudinal resonance) lies below 1.2 x that frequency, and the app's sweep ends at 1.15 x; 100 x leaves
#: two decades of margin while keeping ``m omega^2 / k`` below ~1e4, where the exact time integration and the
#: eigen-solutions stay finite and accurate (tests/unit/test_bounds_delaval.py). Past it ``omega^2`` terms swamp
#: the stiffness and, around 1e10 rad/s, the matrix exponential overflows into NaN.
MAX_SPEED_FACTOR = 100.0


def _positive(name: str, value: float, unit: str) -> None:
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be a finite number > 0 {unit}, got {value!r}")


@dataclass(frozen=True, slots=True, kw_only=True)
class DeLavalRotor:
    """Parameters of the cracked de Laval rotor of paper 000 (defaults: the paper's rotor, uncracked).

    Parameters
    ----------
    mass : float
        Disc mass ``m`` [kg].
    length : float
        Shaft length between the simple supports ``L`` [m]; disc and crack at ``L/2``.
    radius : float
        Shaft radius ``R`` [m].
    youngs_modulus : float
        Young's modulus ``E`` [Pa]. The default 2.06e11 Pa reproduces the stiffnesses the paper prints
        (77 660 N/m and 6.47e7 N/m); its text quotes 2.1e11 Pa.
    poisson_ratio : float
        Poisson's ratio ``nu`` [-], 0 <= nu < 0.5.
    crack_depth : float
        Crack depth ratio ``a/D`` [-], 0 <= a/D <= 0.5. The paper quotes 0.8 as the limit, but beyond 0.5 the
        strip integrals of the compliance diverge (see ``rotorlab.cracks.compliance``).
    damping_ratio : float
        Fraction of critical damping ``zeta`` [-] of each direction (paper eq. 4.1), 0 <= zeta < 1.
    eccentricities : tuple of float
        Unbalance eccentricities ``(eps1, eps2)`` of the disc's mass centre along ``xi`` and ``eta`` [m].
    gravity : bool
        Whether the disc weight acts (along the stationary +X axis).
    gravity_acceleration : float
        Acceleration of gravity ``g`` [m/s^2].
    """

    mass: float = 3.0
    length: float = 1.0
    radius: float = 0.01
    youngs_modulus: float = 2.06e11
    poisson_ratio: float = 0.3
    crack_depth: float = 0.0
    damping_ratio: float = 0.0
    eccentricities: tuple[float, float] = (0.0, 0.0)
    gravity: bool = False
    gravity_acceleration: float = STANDARD_GRAVITY
    _stiffness: FloatArray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        _positive("mass", self.mass, "[kg]")
        _positive("length", self.length, "[m]")
        _positive("radius", self.radius, "[m]")
        _positive("youngs_modulus", self.youngs_modulus, "[Pa]")
        _positive("gravity_acceleration", self.gravity_acceleration, "[m/s^2]")
        if not (math.isfinite(self.poisson_ratio) and 0.0 <= self.poisson_ratio < 0.5):
            raise ValueError(f"poisson_ratio must be in [0, 0.5) [-], got {self.poisson_ratio!r}")
        if not (math.isfinite(self.crack_depth) and 0.0 <= self.crack_depth <= MAX_DEPTH_RATIO):
            raise ValueError(f"crack_depth (a/D) must be in [0, {MAX_DEPTH_RATIO}] [-], got {self.crack_depth!r}")
        if not (math.isfinite(self.damping_ratio) and 0.0 <= self.damping_ratio < 1.0):
            raise ValueError(f"damping_ratio must be in [0, 1) [-], got {self.damping_ratio!r}")
        if len(self.eccentricities) != 2 or not all(math.isfinite(e) for e in self.eccentricities):
            raise ValueError(f"eccentricities must be two finite numbers [m], got {self.eccentricities!r}")
        # The mass centre lies on the disc, and a disc wider than the span is outside the slender-shaft model
        # (the paper's eccentricities are 1e-3 m on a 1 m span): |eps| <= L is generous and keeps the unbalance
        # force m eps omega^2 far from overflow at every accepted speed.
        if not all(abs(e) <= self.length for e in self.eccentricities):
            raise ValueError(
                f"eccentricities must each be within +-length = {self.length!r} [m], got {self.eccentricities!r}"
            )
        object.__setattr__(self, "eccentricities", tuple(float(e) for e in self.eccentricities))
        # Each size is finite, but their combination may still over- or underflow (L^3 / 48EI, K / m)
        problem = "mass, length, radius and youngs_modulus give a {} that is not finite and positive: {}"
        try:
            with np.errstate(over="raise", divide="raise", invalid="raise"):
                compliance = self.compliance_matrix()
        except (ArithmeticError, FloatingPointError) as err:
            raise ValueError(problem.format("compliance [m/N]", err)) from err
        if not (np.all(np.isfinite(compliance)) and np.all(np.diag(compliance) > 0.0)):
            raise ValueError(problem.format("compliance [m/N]", compliance))
        stiffness = np.linalg.inv(compliance)
        stiffness = 0.5 * (stiffness + stiffness.T)
        stiffness.setflags(write=False)
        if not np.all(np.isfinite(stiffness)) or not math.isfinite(float(np.max(np.diag(stiffness))) / self.mass):
            raise ValueError(problem.format("stiffness K = C^-1 [N/m] or K / m", stiffness))
        object.__setattr__(self, "_stiffness", stiffness)

    # ----------------------------------------------------------------------------------------------- geometry
    @property
    def area(self) -> float:
        """Cross-section area ``A = pi R^2`` [m^2]."""
        return math.pi * self.radius**2

    @property
    def area_moment(self) -> float:
        """Second moment of area of the intact section ``I = pi R^4 / 4`` [m^4]."""
        return math.pi * self.radius**4 / 4.0

    def load_to_crack(self) -> FloatArray:
        """Matrix ``T`` (6x3) mapping disc forces ``(F_xi, F_eta, F_u)`` [N] to crack loads ``P1..P6`` [N, N m]."""
        t = np.zeros((6, 3))
        t[_P1, 2] = 1.0
        t[_P5, 0] = self.length / 4.0
        t[_P4, 1] = self.length / 4.0
        return t

    def compliance_matrix(self) -> FloatArray:
        """Disc compliance ``C = C_shaft + T^T C_c T`` (3x3, order xi, eta, u) [m/N]."""
        ei = self.youngs_modulus * self.area_moment
        bending = self.length**3 / (48.0 * ei)
        axial = self.length / (self.youngs_modulus * self.area)
        shaft = np.diag([bending, bending, axial])
        if self.crack_depth == 0.0:
            return shaft
        crack = open_crack_compliance(self.crack_depth, self.radius, self.youngs_modulus, self.poisson_ratio)
        t = self.load_to_crack()
        crack_at_disc: FloatArray = t.T @ crack @ t
        return shaft + crack_at_disc

    def stiffness_matrix(self) -> FloatArray:
        """Stiffness ``K = C^-1`` at the disc (3x3, order xi, eta, u) [N/m]; read-only."""
        return self._stiffness

    @property
    def speed_limit(self) -> float:
        """Highest spin speed the analyses accept, ``MAX_SPEED_FACTOR`` x the axial frequency at rest [rad/s]."""
        return MAX_SPEED_FACTOR * math.sqrt(float(np.linalg.eigvalsh(self._stiffness)[-1]) / self.mass)

    def check_speed(self, name: str, speed: float) -> None:
        """Raise ``ValueError`` unless ``0 <= speed <= speed_limit`` (and finite) [rad/s]."""
        if not (math.isfinite(speed) and 0.0 <= speed <= self.speed_limit):
            raise ValueError(
                f"{name} must be finite and in [0, {self.speed_limit:.6g}] [rad/s] ({MAX_SPEED_FACTOR:g} x the "
                f"axial natural frequency of this rotor), got {speed!r}"
            )

    # ----------------------------------------------------------------------------------------------- dynamics
    def squared_frequencies(self) -> FloatArray:
        """Diagonal ``omega_ii^2 = k_ii / m`` of paper eq. (3.2), order (55, 44, 11) = (xi, eta, u) [rad^2/s^2]."""
        return np.diag(self._stiffness) / self.mass

    def damping_coefficients(self) -> FloatArray:
        """Viscous coefficients ``c_i = 2 zeta m omega_ii`` of paper eq. (4.1), order (xi, eta, u) [N s/m]."""
        return 2.0 * self.damping_ratio * self.mass * np.sqrt(self.squared_frequencies())

    def rotating_frame_matrices(self, speed: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Mass, velocity and displacement matrices of paper eq. (4.1) in the rotating frame.

        ``M q'' + D q' + S q = f`` with ``q = (xi, eta, u)``: ``D`` holds the Coriolis terms ``2 m omega`` and the
        damping; ``S`` holds the stiffness, the centrifugal softening ``-m omega^2`` of the two bending directions
        and the circulatory part of the (stationary) damping ``c_i omega``.

        Parameters
        ----------
        speed : float
            Spin speed ``omega`` [rad/s].

        Returns
        -------
        mass, velocity, displacement : ndarray, shape (3, 3)
            [kg], [N s/m], [N/m].
        """
        m = self.mass
        c = self.damping_coefficients()
        mass = m * np.eye(3)
        velocity = np.diag(c)
        velocity[0, 1] -= 2.0 * m * speed
        velocity[1, 0] += 2.0 * m * speed
        displacement = self._stiffness.copy()
        displacement[0, 0] -= m * speed**2
        displacement[1, 1] -= m * speed**2
        displacement[0, 1] -= c[0] * speed
        displacement[1, 0] += c[1] * speed
        return mass, velocity, displacement

    def unbalance_force(self, speed: float) -> FloatArray:
        """Constant unbalance force in the rotating frame ``m eps omega^2`` (xi, eta, u) [N]."""
        eps1, eps2 = self.eccentricities
        return self.mass * speed**2 * np.array([eps1, eps2, 0.0])

    def gravity_phasor(self) -> npt.NDArray[np.complex128]:
        """Complex amplitude ``F`` of the disc weight in the rotating frame, force ``Re(F e^{-i omega t})`` [N].

        The weight ``m g`` along the stationary +X axis reads ``m g (cos omega t, -sin omega t, 0)`` in the
        rotating frame (paper eq. 3.2), i.e. ``F = m g (1, -i, 0)``; zero when ``gravity`` is off.
        """
        if not self.gravity:
            return np.zeros(3, dtype=np.complex128)
        return np.asarray(self.mass * self.gravity_acceleration * np.array([1.0, -1.0j, 0.0]), dtype=np.complex128)
