"""How a breathing crack enters the Cardan twin-rotor: one tabulated function of the opening angle.

The crack sits at the drive disc (mid-span of the drive shaft). In the shaft-fixed frame (xi normal to the
crack edge, eta along it; CONTRIBUTING.md) its stiffness is

    K_rot(alpha) = k0 I - [[dk_xx(alpha), dk_xe(alpha)], [dk_xe(alpha), dk_ee(alpha)]]

with ``k0`` the uncracked bending stiffness 48 E I / L^3 and the losses tabulated on a uniform grid of the
*opening angle* ``alpha`` over [0, 2 pi) (linear periodic interpolation in the kernel). Two cases:

* weight-dominated / angle-only models: ``alpha = Phi`` (the shaft angle of xi from X; gravity sag along +X
  opens the crack at Phi = 0);
* response-dependent models: ``alpha = Phi - atan2(Y, X)``, the angle between xi and the instantaneous
  deflection direction of the disc, so the crack opens when it is on the tension side of the actual bend.

The fixed-frame force is ``-T^T K_rot T q`` and the shaft receives the torque ``-dV/dPhi`` of
``V = q^T T^T K_rot T q / 2`` (so an undamped, unforced rotor with an angle-only crack conserves energy).

Open-crack losses follow the load-to-crack mapping of paper 000 (rotorlab.models.delaval): a disc force F
gives the crack moment F L/4, so ``1/k_xi = L^3/48EI + (L/4)^2 c55`` and ``1/k_eta = L^3/48EI + (L/4)^2 c44``
with the strip compliances of :func:`rotorlab.cracks.compliance.open_crack_compliance`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from rotorlab.cracks.compliance import open_crack_compliance
from rotorlab.cracks.models import CrackModel, CrackModelName, WeightDominatedCrack, make_crack_model
from rotorlab.elements.cracked_shaft import CrackedShaft, ElementKind, equivalent_length
from rotorlab.materials import Material

__all__ = [
    "DEFAULT_TABLE_SIZE",
    "MODEL_TABLE_SIZE",
    "CardanCrack",
    "crack_from_model",
    "make_cardan_crack",
    "open_crack_losses",
]

FloatArray = npt.NDArray[np.float64]
DEFAULT_TABLE_SIZE = 2048
MODEL_TABLE_SIZE = 720  # 0.5 deg grid for crack models evaluated element by element
STEEL_DENSITY = 7850.0  # [kg/m^3] only enters the cracked element's mass, which the Cardan model ignores
ROUNDOFF = 1e-12  # relative round-off of a frame rotation, zeroed in from_fixed_frame
BREATHING_SLACK = 0.1  # Gibbs overshoot of a truncated square-wave series is 9 % of the jump
_P4, _P5 = 3, 4


def open_crack_losses(
    *, depth_ratio: float, radius: float, length: float, youngs_modulus: float, poisson_ratio: float
) -> tuple[float, float]:
    """Bending-stiffness losses (dk_xi, dk_eta) [N/m] of a fully open crack at the mid-span disc.

    Parameters
    ----------
    depth_ratio : float
        Crack depth a/D [-], 0 <= a/D <= 0.5.
    radius : float
        Shaft radius R [m].
    length : float
        Span between the simple supports L [m].
    youngs_modulus : float
        E [Pa].
    poisson_ratio : float
        nu [-].

    Returns
    -------
    tuple of float
        ``k0 - k_xi`` and ``k0 - k_eta`` [N/m], with k0 = 48 E I / L^3.

    References
    ----------
    Paper 000, section 2 (K = (C_shaft + C_crack)^-1); physics reference section 2.
    """
    if not (length > 0.0 and math.isfinite(length)):
        raise ValueError(f"length must be finite and > 0 [m], got {length!r}")
    c = open_crack_compliance(depth_ratio, radius, youngs_modulus, poisson_ratio)
    inertia = math.pi * radius**4 / 4.0
    c0 = length**3 / (48.0 * youngs_modulus * inertia)
    k0 = 1.0 / c0
    arm2 = (length / 4.0) ** 2
    return k0 - 1.0 / (c0 + arm2 * c[_P5, _P5]), k0 - 1.0 / (c0 + arm2 * c[_P4, _P4])


def _readonly(array: npt.ArrayLike) -> FloatArray:
    out = np.array(array, dtype=np.float64)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, slots=True, kw_only=True)
class CardanCrack:
    """Breathing crack of the drive shaft as a table of rotating-frame stiffness losses.

    Parameters
    ----------
    table : ndarray, shape (3, n)
        Rows dk_xx, dk_ee, dk_xe [N/m] at the opening angles ``2 pi i / n`` [rad], n >= 8. Losses are
        normally >= 0; a truncated Fourier series (paper 002) can overshoot slightly below 0 (stiffer than
        intact) and is kept as the model gives it. :class:`CardanRotor` requires ``k0 - loss > 0``.
    response_dependent : bool
        False: opening angle = shaft angle Phi; True: Phi minus the deflection direction (module docstring).
    angle : float
        Phi minus the drive angle theta1 (crack orientation relative to the joint's reference) [rad].
    """

    table: FloatArray = field(repr=False)
    response_dependent: bool = False
    angle: float = 0.0

    def __post_init__(self) -> None:
        table = _readonly(self.table)
        if table.ndim != 2 or table.shape[0] != 3 or table.shape[1] < 8:
            raise ValueError(f"table must have shape (3, n >= 8) [N/m], got {table.shape}")
        if not np.all(np.isfinite(table)):
            raise ValueError("table must be finite [N/m]")
        if not math.isfinite(self.angle):
            raise ValueError(f"angle must be finite [rad], got {self.angle!r}")
        object.__setattr__(self, "table", table)

    @classmethod
    def from_breathing(
        cls,
        breathing: Callable[[FloatArray], npt.ArrayLike],
        *,
        loss_xi: float,
        loss_eta: float,
        size: int = DEFAULT_TABLE_SIZE,
        response_dependent: bool = False,
        angle: float = 0.0,
    ) -> CardanCrack:
        """Crack with one breathing function f(alpha) in [0, 1] scaling both open-crack losses.

        Parameters
        ----------
        breathing : callable
            f(alpha) [-] for an array of opening angles [rad]; 1 = fully open, 0 = closed.
        loss_xi, loss_eta : float
            Open-crack losses dk_xi, dk_eta [N/m] (e.g. from :func:`open_crack_losses`).
        size : int
            Table size n [-].
        response_dependent : bool
            See the class parameters.
        angle : float
            See the class parameters [rad].

        Returns
        -------
        CardanCrack
        """
        alpha = 2.0 * math.pi * np.arange(size) / size
        f = np.asarray(breathing(alpha), dtype=np.float64) * np.ones(size)
        if np.any(f < -BREATHING_SLACK) or np.any(f > 1.0 + BREATHING_SLACK):
            raise ValueError("breathing function must lie in [0, 1] [-] (a truncated series may overshoot 10 %)")
        table = np.vstack([loss_xi * f, loss_eta * f, np.zeros(size)])
        return cls(table=table, response_dependent=response_dependent, angle=angle)

    @classmethod
    def from_fixed_frame(
        cls,
        stiffness: Callable[[FloatArray], tuple[npt.ArrayLike, npt.ArrayLike, npt.ArrayLike]],
        *,
        uncracked: float,
        size: int = DEFAULT_TABLE_SIZE,
        angle: float = 0.0,
        response_dependent: bool = False,
    ) -> CardanCrack:
        """Crack from a fixed-frame stiffness K_XX, K_YY, K_XY(Phi) [N/m] (physics ref. 1).

        Parameters
        ----------
        stiffness : callable
            Returns (K_XX, K_YY, K_XY) [N/m] for an array of shaft angles Phi [rad].
        uncracked : float
            k0 [N/m].
        size : int
            Table size n [-].
        angle : float
            See the class parameters [rad].
        response_dependent : bool
            Interpret the angle argument as the opening angle of a response-dependent model.

        Returns
        -------
        CardanCrack
        """
        phi = 2.0 * math.pi * np.arange(size) / size
        kxx, kyy, kxy = (np.asarray(v, dtype=np.float64) * np.ones(size) for v in stiffness(phi))
        return cls._from_fixed_arrays(phi, kxx, kyy, kxy, uncracked, angle, response_dependent)

    @classmethod
    def _from_fixed_arrays(
        cls,
        phi: FloatArray,
        kxx: FloatArray,
        kyy: FloatArray,
        kxy: FloatArray,
        uncracked: float,
        angle: float,
        response_dependent: bool,
    ) -> CardanCrack:
        c, s = np.cos(phi), np.sin(phi)
        k_xi = c * c * kxx + 2 * s * c * kxy + s * s * kyy  # K_rot = T K T^T
        k_eta = s * s * kxx - 2 * s * c * kxy + c * c * kyy
        k_xe = s * c * (kyy - kxx) + (c * c - s * s) * kxy
        table = np.vstack([uncracked - k_xi, uncracked - k_eta, -k_xe])
        # The rotation T K T^T of a closed (K = k0 I) section leaves round-off of order 1e-15 k0 only.
        roundoff = (table[:2] < 0.0) & (table[:2] > -ROUNDOFF * uncracked)
        table[:2][roundoff] = 0.0
        return cls(table=table, angle=angle, response_dependent=response_dependent)


def _rotation_compliance(stiffness: FloatArray) -> FloatArray:
    """(rx, ry) block of the node-2 cantilever compliance of a 12x12 element [rad/(N m)]."""
    return np.asarray(np.linalg.inv(stiffness[6:, 6:])[3:5, 3:5], dtype=np.float64)


def crack_from_model(
    model: CrackModel,
    *,
    uncracked: float,
    span: float,
    size: int = MODEL_TABLE_SIZE,
    angle: float = 0.0,
) -> CardanCrack:
    """Tabulate a :class:`rotorlab.cracks.models.CrackModel` as the drive-disc stiffness of the Cardan model.

    The model's cracked element sits at mid-span of the simply supported drive shaft. Its extra rotation
    compliance under end moments, ``dC = C_rot(Phi) - C_rot,intact`` (cantilever node-2 block of
    ``K[6:, 6:]^-1``), is carried by the mid-span moment ``F L/4`` of a disc force, so the disc compliance is
    ``1/k0 I + (L/4)^2 J dC J^T`` with ``J`` mapping (rx, ry) to (x, y) (``dx/dz = ry``, ``dy/dz = -rx``).
    Shear compliance of the crack is neglected (pure-bending section). Response-dependent models are evaluated
    under the static sag (deflection along +X), so their table is indexed by the opening angle
    (module docstring).

    Parameters
    ----------
    model : CrackModel
        Breathing model bound to its cracked element.
    uncracked : float
        Uncracked disc stiffness k0 = 48 E I / L^3 of the drive shaft [N/m].
    span : float
        Drive-shaft span L [m].
    size : int
        Table size [-].
    angle : float
        Crack angle relative to theta1 [rad].

    Returns
    -------
    CardanCrack
    """
    phi = 2.0 * math.pi * np.arange(size) / size
    if model.response_dependent:
        elements = np.array([model.stiffness(a, None) for a in phi])
    else:
        elements = np.asarray(model.stiffness(phi))
    intact = _rotation_compliance(np.asarray(model.intact_stiffness))
    arm2 = (span / 4.0) ** 2
    kxx, kyy, kxy = np.empty(size), np.empty(size), np.empty(size)
    for i, element in enumerate(elements):
        dc = _rotation_compliance(element) - intact
        disc = np.eye(2) / uncracked + arm2 * np.array([[dc[1, 1], -dc[1, 0]], [-dc[0, 1], dc[0, 0]]])
        k = np.linalg.inv(disc)
        kxx[i], kyy[i], kxy[i] = k[0, 0], k[1, 1], 0.5 * (k[0, 1] + k[1, 0])
    return CardanCrack._from_fixed_arrays(phi, kxx, kyy, kxy, uncracked, angle, model.response_dependent)


def make_cardan_crack(
    name: CrackModelName | str,
    *,
    depth_ratio: float,
    radius: float,
    span: float,
    youngs_modulus: float,
    poisson_ratio: float,
    angle: float = 0.0,
    n_harmonics: int | None = None,
) -> CardanCrack:
    """Build the drive-shaft crack with one of the registered breathing models.

    ``weight_dominated`` needs the area-moment element; its length is the
    :func:`rotorlab.elements.cracked_shaft.equivalent_length` at which the reduced section adds the same
    flexibility as the strip-method crack, so all models share the same open-crack stiffness. The others use a
    flexibility element (its length does not enter the crack compliance).

    Parameters
    ----------
    name : CrackModelName or str
        ``open``, ``mayes``, ``gasch``, ``weight_dominated`` or ``response_dependent``.
    depth_ratio : float
        a/D [-].
    radius : float
        Shaft radius [m].
    span : float
        Drive-shaft span [m].
    youngs_modulus : float
        E [Pa].
    poisson_ratio : float
        nu [-].
    angle : float
        Crack angle relative to theta1 [rad].
    n_harmonics : int or None
        Truncated Fourier series of the weight-dominated section (paper 002); None: exact section.

    Returns
    -------
    CardanCrack
    """
    key = CrackModelName(name)
    material = Material(
        density=STEEL_DENSITY,
        youngs_modulus=youngs_modulus,
        shear_modulus=youngs_modulus / (2.0 * (1.0 + poisson_ratio)),
    )
    if key is CrackModelName.WEIGHT_DOMINATED:
        length = equivalent_length(depth_ratio, radius, poisson_ratio)
        shaft = CrackedShaft(
            length=length, radius=radius, material=material, depth_ratio=depth_ratio, kind=ElementKind.AREA_MOMENT
        )
        model: CrackModel = WeightDominatedCrack(shaft=shaft, n_harmonics=n_harmonics)
    else:
        shaft = CrackedShaft(length=2.0 * radius, radius=radius, material=material, depth_ratio=depth_ratio)
        model = make_crack_model(key, shaft)
    k0 = 48.0 * youngs_modulus * math.pi * radius**4 / 4.0 / span**3
    return crack_from_model(model, uncracked=k0, span=span, angle=angle)
