"""The Cardan page's form: display-unit controls (rpm, mm, degrees) turned into frozen SI settings.

:class:`CardanSettings` holds plain SI floats only, so it is hashable by value and keys ``pn.cache``;
:func:`build_rotor` turns it into the :class:`~rotorlab.models.cardan.CardanRotor` of paper 002, starting
from the project's preset ``assets/presets/paper002_cardan.toml`` and replacing what the controls change.
"""

from __future__ import annotations

import functools
import math
import re
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import param

from app.units import MM_PER_M, rad_s_to_rpm, rpm_to_rad_s
from rotorlab.cracks.compliance import MAX_DEPTH_RATIO
from rotorlab.cracks.models import CrackModelName
from rotorlab.elements.fluid import FluidProperties
from rotorlab.models.cardan import CardanCrack, CardanRotor, load_cardan_preset, make_cardan_crack

PRESET = Path(__file__).resolve().parents[2] / "assets" / "presets" / "paper002_cardan.toml"
#: The preset's twin-rotor without fluid or crack; every control replaces one of its fields.
BASE_ROTOR = load_cardan_preset(PRESET, with_fluid=True, with_crack=False)
assert BASE_ROTOR.fluid is not None  # the preset has a [fluid] table
#: Viscosities offered by the log slider [Pa s]: water (0.001) to heavy gear oil (10), 1-2-5 steps.
VISCOSITIES: tuple[float, ...] = tuple(m * 10.0**e for e in range(-3, 1) for m in (1.0, 2.0, 5.0)) + (10.0,)
#: Signals the analysis views can take: key -> label with unit.
SIGNALS: dict[str, str] = {
    "x1": "drive disc X, vertical [mm]",
    "y1": "drive disc Y, horizontal [mm]",
    "torsion_drive": "torsion of the drive shaft φ₁ [rad]",
    "torsion_driven": "torsion of the driven shaft φ₂ [rad]",
}
#: Crack-angle harmonics of the weight-dominated model (as in the preset; paper 002 truncates the series).
WEIGHT_DOMINATED_HARMONICS = 4
#: Cracks kept by the crack cache [-]: every depth step of two breathing models (each table a few kB).
CRACK_CACHE_ITEMS = 128
#: Shaft radius of the drive shaft [mm] (the confinement radius must exceed it).
SHAFT_RADIUS_MM = BASE_ROTOR.drive.radius * MM_PER_M


@dataclass(frozen=True, slots=True, kw_only=True)
class CardanSettings:
    """What the Cardan page simulates, in SI units (plain values: hashable by value).

    Parameters
    ----------
    fluid : bool
        Drive shaft immersed in the fluid (False: air, no fluid forces).
    viscosity : float
        Dynamic viscosity mu [Pa s], > 0.
    density : float
        Fluid density rho [kg/m^3], > 0.
    outer_radius : float
        Radius of the rigid casing around the drive shaft [m], > the shaft radius.
    crack : bool
        Breathing crack at the drive disc.
    depth_ratio : float
        Crack depth a/D [-], in (0, MAX_DEPTH_RATIO].
    crack_model : str
        Breathing model (a :class:`rotorlab.cracks.models.CrackModelName` value).
    misalignment : float
        Hooke's-joint angle beta [rad], in [0, pi/2).
    speed : float
        Motor reference speed Omega_ref [rad/s], > 0.
    torque_amplitude : float
        Amplitude of the oscillating motor torque [N m], >= 0.
    torque_frequency : float
        Angular frequency of that oscillation [rad/s], >= 0.
    duration : float
        Simulated time [s], > 0.
    signal : str
        Signal analysed by the spectrum, spectrogram and synchrosqueezing views (a key of SIGNALS).
    """

    fluid: bool = True
    viscosity: float
    density: float
    outer_radius: float
    crack: bool = False
    depth_ratio: float
    crack_model: str
    misalignment: float
    speed: float
    torque_amplitude: float
    torque_frequency: float = BASE_ROTOR.motor.torque_frequency
    duration: float
    signal: str = "x1"

    def __post_init__(self) -> None:
        for name, unit in (("viscosity", "Pa s"), ("density", "kg/m^3"), ("speed", "rad/s"), ("duration", "s")):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be finite and > 0 [{unit}], got {value!r}")
        if not self.outer_radius > BASE_ROTOR.drive.radius:
            raise ValueError(f"outer_radius must exceed the shaft radius {BASE_ROTOR.drive.radius} [m]")
        if not 0.0 < self.depth_ratio <= MAX_DEPTH_RATIO:
            raise ValueError(f"depth_ratio must be in (0, {MAX_DEPTH_RATIO}] [-], got {self.depth_ratio!r}")
        if self.crack_model not in {m.value for m in CrackModelName}:
            raise ValueError(
                f"crack_model must be one of {[m.value for m in CrackModelName]}, got {self.crack_model!r}"
            )
        if not 0.0 <= self.misalignment < 0.5 * math.pi:
            raise ValueError(f"misalignment must be in [0, pi/2) [rad], got {self.misalignment!r}")
        if not self.torque_amplitude >= 0.0:
            raise ValueError(f"torque_amplitude must be >= 0 [N m], got {self.torque_amplitude!r}")
        if not (math.isfinite(self.torque_frequency) and self.torque_frequency >= 0.0):
            raise ValueError(f"torque_frequency must be finite and >= 0 [rad/s], got {self.torque_frequency!r}")
        if self.signal not in SIGNALS:
            raise ValueError(f"signal must be one of {list(SIGNALS)}, got {self.signal!r}")

    def simulation_key(self) -> tuple[Any, ...]:
        """The fields that change the simulation (all but ``signal``), as a plain tuple."""
        return tuple(getattr(self, name) for name in _SIMULATION_FIELDS)

    def healthy(self) -> CardanSettings:
        """The same settings with the crack removed (the "compare with the healthy rotor" reference)."""
        return replace(self, crack=False)

    def other_fluid(self) -> CardanSettings:
        """The same settings with the fluid switched (the "with / without fluid" reference)."""
        return replace(self, fluid=not self.fluid)


_SIMULATION_FIELDS = tuple(n for n in CardanSettings.__dataclass_fields__ if n != "signal")


@functools.lru_cache(maxsize=CRACK_CACHE_ITEMS)
def _crack(model: str, depth_ratio: float) -> CardanCrack:
    """The drive-shaft crack (cached: the weight-dominated area-moment table takes about 0.3 s to build)."""
    drive = BASE_ROTOR.drive
    return make_cardan_crack(
        model,
        depth_ratio=depth_ratio,
        radius=drive.radius,
        span=drive.length,
        youngs_modulus=drive.youngs_modulus,
        poisson_ratio=drive.poisson_ratio,
        n_harmonics=WEIGHT_DOMINATED_HARMONICS if model == CrackModelName.WEIGHT_DOMINATED else None,
    )


def build_rotor(settings: CardanSettings) -> CardanRotor:
    """The :class:`CardanRotor` (SI) of the preset with the fields of ``settings`` replaced.

    The mean motor torque stays equal to the load torque (preset), so the speed regulator idles.
    """
    crack = _crack(settings.crack_model, settings.depth_ratio) if settings.crack else None
    fluid = None
    if settings.fluid:
        fluid = FluidProperties(
            density=settings.density, viscosity=settings.viscosity, outer_radius=settings.outer_radius
        )
    motor = replace(
        BASE_ROTOR.motor,
        reference_speed=settings.speed,
        torque_amplitude=settings.torque_amplitude,
        torque_frequency=settings.torque_frequency,
    )
    return replace(BASE_ROTOR, motor=motor, misalignment=settings.misalignment, crack=crack, fluid=fluid)


_PRESET_FLUID = BASE_ROTOR.fluid
_PRESET_OUTER_MM = (_PRESET_FLUID.outer_radius or 2.0 * BASE_ROTOR.drive.radius) * MM_PER_M


FORM_FIELDS = (
    "fluid",
    "viscosity",
    "density",
    "outer_radius",
    "crack",
    "depth_ratio",
    "crack_model",
    "misalignment",
    "speed",
    "torque_amplitude",
    "torque_frequency",
    "duration",
    "signal",
)


class CardanForm(param.Parameterized):
    """Controls of the Cardan page in display units; ``settings`` holds the frozen SI values."""

    fluid = param.Boolean(
        True,
        label="drive shaft in fluid",
        doc="Immerse the drive shaft in the fluid (added mass and viscous damping, paper 002 section 3); off: in air.",
    )
    viscosity: param.Selector[Any] = param.Selector(
        objects=list(VISCOSITIES),
        default=_PRESET_FLUID.viscosity,
        label="viscosity μ [Pa s]",
        doc="Dynamic viscosity of the fluid, on a logarithmic scale: 0.001 (water) to 10 Pa s (heavy oil). "
        "More viscous fluid damps the lateral vibration and lowers the Reynolds number.",
    )
    density = param.Number(
        _PRESET_FLUID.density,
        bounds=(500.0, 2000.0),
        step=10.0,
        label="density ρ [kg/m³]",
        doc="Fluid density: sets the added mass (the fluid moved with the shaft).",
    )
    outer_radius = param.Number(
        _PRESET_OUTER_MM,
        bounds=(SHAFT_RADIUS_MM + 2.0, 150.0),
        step=1.0,
        label="confinement radius [mm]",
        doc=f"Radius of the rigid casing around the drive shaft (shaft radius {SHAFT_RADIUS_MM:.1f} mm). "
        "A narrow gap raises added mass and damping.",
    )
    crack = param.Boolean(
        False,
        label="breathing crack at the drive disc",
        doc="A transverse crack at mid-span of the drive shaft that opens and closes as it turns.",
    )
    depth_ratio = param.Number(
        0.3,
        bounds=(0.05, MAX_DEPTH_RATIO),
        step=0.01,
        label="crack depth a/D [-]",
        doc="Crack depth as a fraction of the shaft diameter (strip-method compliance, "
        f"valid up to {MAX_DEPTH_RATIO}).",
    )
    crack_model: param.Selector[Any] = param.Selector(
        objects=[m.value for m in CrackModelName],
        default=CrackModelName.WEIGHT_DOMINATED.value,
        label="breathing model",
        doc="How the crack opens with the shaft angle: open (always), Mayes (cosine), Gasch (switching), "
        "weight-dominated (area moments, paper 002) or response-dependent (follows the deflection).",
    )
    misalignment = param.Number(
        10.0,
        bounds=(0.0, 30.0),
        step=0.5,
        label="misalignment angle β [deg]",
        doc="Angle of the Hooke's joint between the shafts: its secondary moments and "
        "non-uniform speed excite 2X in torsion and bending.",
    )
    speed = param.Number(
        round(rad_s_to_rpm(BASE_ROTOR.motor.reference_speed), 6),
        bounds=(300.0, 1500.0),
        step=10.0,
        label="motor speed Ω [rpm]",
        doc="Speed the motor regulator holds (paper 002: up to "
        "1500 rpm; the first lateral critical speed is near 1280 rpm).",
    )
    torque_amplitude = param.Number(
        BASE_ROTOR.motor.torque_amplitude,
        bounds=(0.0, 50.0),
        step=1.0,
        label="torque oscillation amplitude [N m]",
        doc="Amplitude of the oscillation of the motor torque (mean 100 N m = the load).",
    )
    torque_frequency = param.Number(
        round(BASE_ROTOR.motor.torque_frequency / (2.0 * math.pi), 9),
        bounds=(0.0, 50.0),
        step=0.5,
        label="torque oscillation frequency [Hz]",
        doc="Frequency of the motor-torque oscillation (preset 5 Hz, away from 1X-3X). Near the torsional "
        "natural frequency of the drive line it winds the shafts up strongly.",
    )
    duration = param.Number(
        2.0,
        bounds=(1.0, 5.0),
        step=0.1,
        label="simulated time [s]",
        doc="Length of the simulation (RK4, 1 ms step); the analyses use its second half.",
    )
    signal: param.Selector[Any] = param.Selector(
        objects={label: key for key, label in SIGNALS.items()},
        default="x1",
        label="signal analysed",
        doc="Which response the spectrum, spectrogram and synchrosqueezed views analyse.",
    )
    settings = param.ClassSelector(
        class_=CardanSettings, default=None, precedence=-1, doc="The frozen SI settings for the current field values."
    )

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)  # type: ignore[no-untyped-call]
        self._refresh()

    def to_params(self) -> CardanSettings:
        """The frozen :class:`CardanSettings` (SI units) for the current values."""
        return CardanSettings(
            fluid=bool(self.fluid),
            viscosity=float(self.viscosity),
            density=float(self.density),
            outer_radius=float(self.outer_radius) / MM_PER_M,
            crack=bool(self.crack),
            depth_ratio=float(self.depth_ratio),
            crack_model=str(self.crack_model),
            misalignment=math.radians(float(self.misalignment)),
            speed=rpm_to_rad_s(float(self.speed)),
            torque_amplitude=float(self.torque_amplitude),
            torque_frequency=2.0 * math.pi * float(self.torque_frequency),
            duration=float(self.duration),
            signal=str(self.signal),
        )

    @param.depends(*FORM_FIELDS, watch=True)
    def _refresh(self) -> None:
        self.settings = self.to_params()


@dataclass(frozen=True, slots=True, kw_only=True)
class FigurePreset:
    """A one-click reproduction of a paper-002 figure: form values (display units) and a caption."""

    key: str
    title: str
    caption: str
    values: dict[str, Any]


def load_figure_presets(directory: Path = PRESET.parent) -> dict[str, FigurePreset]:
    """The ``paper002_*.toml`` files of ``directory`` that hold a ``[form]`` table, by file stem, in name order.

    Every value is checked by the form's own parameter (a bad preset raises ValueError naming file and field).
    """
    out: dict[str, FigurePreset] = {}

    def natural(path: Path) -> list[Any]:  # fig3 before fig10
        return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", path.stem)]

    for path in sorted(directory.glob("paper002_*.toml"), key=natural):
        data = tomllib.loads(path.read_text(encoding="utf-8"))
        if "form" not in data:
            continue  # the model file paper002_cardan.toml
        values = dict(data["form"])
        unknown = set(values) - set(FORM_FIELDS)
        if unknown:
            raise ValueError(f"{path.name}: unknown form fields {sorted(unknown)}")
        try:
            CardanForm(**values)
        except Exception as exc:
            raise ValueError(f"{path.name}: {exc}") from exc
        out[path.stem] = FigurePreset(key=path.stem, title=str(data["title"]), caption=str(data["caption"]),
                                      values=values)  # fmt: skip
    return out


def form_values(form: CardanForm) -> dict[str, Any]:
    """The form's field values (display units), as a preset's ``[form]`` table holds them."""
    return {name: getattr(form, name) for name in FORM_FIELDS}
