"""The FE rotor page's form: widgets' values (display units) -> frozen SI settings -> a rotor file dict.

:class:`FERotorForm` holds what the sidebar can change, with bounds, units in the labels and a ``doc`` that the
widgets show as a tooltip. ``to_params()`` returns :class:`FESettings` (SI, hashable by value, so it keys the
caches of :mod:`app.fe.compute`), and :func:`rotor_data` turns settings into the rotor-file dictionary that
:func:`rotorlab.io.load_rotor` reads: the preset file with its supports, crack and unbalance replaced.
"""

from __future__ import annotations

import copy
import math
import tomllib
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import param

from app.units import rpm_to_rad_s
from rotorlab.cracks.compliance import MAX_DEPTH_RATIO
from rotorlab.io import CRACK_MODELS

PRESET_DIR = Path(__file__).resolve().parents[2] / "assets" / "presets"
#: The FE rotor presets offered (file stem -> label); paper002_cardan is no FE rotor file.
PRESETS: dict[str, str] = {
    "paper001_fe_rotor": "paper 001: aluminium shaft on flexible supports",
    "two_disk_rotor": "two-disk steel rotor",
    "paper000_delaval_fe": "paper 000 as FE: de Laval disc, rigid supports",
}
DEFAULT_PRESET = "paper001_fe_rotor"
#: Unbalance added when a preset has none and the unbalance switch is on [kg m]: paper 001's 3 g at 25 mm.
DEFAULT_UNBALANCE = 0.003 * 0.025
#: Support stiffness range offered, as log10 of k in N/m [-]: soft pedestals (1e4) to rigid (1e10).
LOG_K_BOUNDS = (4.0, 10.0)
#: Orbit views offered (label -> order kept; 0 = the raw orbit).
ORBIT_FILTERS: dict[str, float] = {"raw": 0.0, "1X": 1.0, "2X": 2.0}


@dataclass(frozen=True, slots=True, kw_only=True)
class FESettings:
    """Everything the FE page computes from, in SI units.

    Parameters
    ----------
    preset : str
        Stem of the rotor file in ``assets/presets`` (a key of ``PRESETS``).
    support_stiffness : float
        Lateral stiffness kxx = kyy of every support [N/m], > 0.
    support_damping : float
        Lateral damping cxx = cyy of every support [N s/m], >= 0.
    crack_depth : float
        Crack depth ratio a/D [-], 0 (healthy) to ``MAX_DEPTH_RATIO``.
    crack_model : str
        Breathing model, one of ``rotorlab.io.CRACK_MODELS``.
    crack_position : float
        Crack position as a fraction of the shaft length z/L [-], in [0, 1].
    end_speed : float
        Speed at the end of the run-up, also the top of the Campbell and unbalance sweeps [rad/s], > 0.
    acceleration : float
        Angular acceleration of the run-up [rad/s^2], > 0.
    unbalance : bool
        Keep the preset's unbalance (or add ``DEFAULT_UNBALANCE`` if it has none); False removes it.
    """

    preset: str = DEFAULT_PRESET
    support_stiffness: float = 1.0e5
    support_damping: float = 20.0
    crack_depth: float = 0.0
    crack_model: str = "open"
    crack_position: float = 0.5
    end_speed: float = rpm_to_rad_s(2500.0)
    acceleration: float = 100.0
    unbalance: bool = True

    def __post_init__(self) -> None:
        if self.preset not in PRESETS:
            raise ValueError(f"preset must be one of {tuple(PRESETS)}, got {self.preset!r}")
        if not (math.isfinite(self.support_stiffness) and self.support_stiffness > 0.0):
            raise ValueError(f"support_stiffness [N/m] must be > 0, got {self.support_stiffness!r}")
        if not (math.isfinite(self.support_damping) and self.support_damping >= 0.0):
            raise ValueError(f"support_damping [N s/m] must be >= 0, got {self.support_damping!r}")
        if not 0.0 <= self.crack_depth <= MAX_DEPTH_RATIO:
            raise ValueError(f"crack_depth a/D [-] must be in [0, {MAX_DEPTH_RATIO}], got {self.crack_depth!r}")
        if self.crack_model not in CRACK_MODELS:
            raise ValueError(f"crack_model must be one of {CRACK_MODELS}, got {self.crack_model!r}")
        if not 0.0 <= self.crack_position <= 1.0:
            raise ValueError(f"crack_position z/L [-] must be in [0, 1], got {self.crack_position!r}")
        if not (math.isfinite(self.end_speed) and self.end_speed > 0.0):
            raise ValueError(f"end_speed [rad/s] must be > 0, got {self.end_speed!r}")
        if not (math.isfinite(self.acceleration) and self.acceleration > 0.0):
            raise ValueError(f"acceleration [rad/s^2] must be > 0, got {self.acceleration!r}")

    @property
    def cracked(self) -> bool:
        """True when the shaft has a crack (a/D > 0)."""
        return self.crack_depth > 0.0


@lru_cache(maxsize=len(PRESETS))
def _preset_file(preset: str) -> dict[str, Any]:
    with (PRESET_DIR / f"{preset}.toml").open("rb") as fh:
        return tomllib.load(fh)


def preset_data(preset: str) -> dict[str, Any]:
    """A fresh (deep) copy of a preset's rotor-file dictionary, SI units."""
    return copy.deepcopy(_preset_file(preset))


def preset_supports(preset: str) -> tuple[float, float]:
    """The preset's first support: (kxx [N/m], cxx [N s/m])."""
    bearing = preset_data(preset)["bearing"][0]
    return float(bearing.get("kxx", 0.0)), float(bearing.get("cxx", 0.0))


def shaft_length(data: dict[str, Any]) -> float:
    """Total shaft length of a rotor-file dictionary [m]."""
    return float(sum(float(s["length"]) for s in data["shaft"]))


def rotor_data(settings: FESettings, *, healthy: bool = False) -> dict[str, Any]:
    """The rotor-file dictionary for ``settings`` (``healthy``: the same rotor without its crack).

    Every support gets kxx = kyy = ``support_stiffness`` and cxx = cyy = ``support_damping`` (other
    coefficients as in the preset); the crack is a ``[crack]`` table at ``crack_position * L``.
    """
    data = preset_data(settings.preset)
    for bearing in data["bearing"]:
        bearing.update(kxx=settings.support_stiffness, kyy=settings.support_stiffness)
        bearing.update(cxx=settings.support_damping, cyy=settings.support_damping)
    length = shaft_length(data)
    if not settings.unbalance:
        data.pop("unbalance", None)
    elif not data.get("unbalance"):
        data["unbalance"] = [{"position": _output_position(data), "mass": DEFAULT_UNBALANCE, "radius": 1.0}]
    data.pop("crack", None)
    if settings.cracked and not healthy:
        data["crack"] = {
            "position": settings.crack_position * length,
            "depth_ratio": settings.crack_depth,
            "model": settings.crack_model,
        }
    return data


def _output_position(data: dict[str, Any]) -> float:
    """Where the response is read [m]: the first unbalance, else the heaviest-looking (first) disc, else mid-span."""
    if data.get("unbalance"):
        return float(data["unbalance"][0]["position"])
    if data.get("disk"):
        return float(data["disk"][0]["position"])
    return 0.5 * shaft_length(data)


class FERotorForm(param.Parameterized):
    """What the FE page's sidebar can change, in display units; ``settings`` is the SI value of it."""

    preset: param.Selector[str] = param.Selector(
        default=DEFAULT_PRESET,
        objects=list(PRESETS),
        label="rotor preset",
        doc="Rotor file from assets/presets: " + "; ".join(f"{k} = {v}" for k, v in PRESETS.items()) + ". "
        "Choosing one resets the support sliders to the file's values.",
    )
    log_support_stiffness = param.Number(
        5.0,
        bounds=LOG_K_BOUNDS,
        step=0.1,
        label="support stiffness log₁₀(k / 1 N/m) [-]",
        doc="Lateral stiffness kxx = kyy of both supports on a log scale: 5 = 1e5 N/m (paper 001, Table 1), "
        "10 = practically rigid. Stiffer supports raise the critical speeds.",
    )
    support_damping = param.Number(
        20.0,
        bounds=(0.0, 500.0),
        step=1.0,
        label="support damping c [N s/m]",
        doc="Lateral damping cxx = cyy of both supports (paper 001: 20 N s/m). More damping lowers and "
        "widens the resonance peak of the run-up.",
    )
    crack_depth = param.Number(
        0.0,
        bounds=(0.0, MAX_DEPTH_RATIO),
        step=0.01,
        label="crack depth a/D [-]",
        doc=f"Depth of the transverse crack as a fraction of the diameter; 0 = healthy, {MAX_DEPTH_RATIO} is "
        "the deepest crack the strip compliance model accepts.",
    )
    crack_model: param.Selector[str] = param.Selector(
        default="open",
        objects=list(CRACK_MODELS),
        label="crack breathing model",
        doc="How the crack opens and closes during the run-up: always open, Mayes (smooth cosine), Gasch "
        "(switching), weight-dominated, or response-dependent (from the bending moment). The Campbell "
        "diagram uses the crack frozen open at shaft angle 0.",
    )
    crack_position = param.Number(
        0.5,
        bounds=(0.05, 0.95),
        step=0.01,
        label="crack position z/L [-]",
        doc="Axial position of the crack as a fraction of the shaft length (0.5 = mid-span); the crack lies "
        "in the finite element containing it.",
    )
    end_speed = param.Number(
        2500.0,
        bounds=(300.0, 6000.0),
        step=50.0,
        label="run-up end speed Ω [rpm]",
        doc="The run-up goes from rest to this speed and holds it briefly; the Campbell diagram and the "
        "unbalance response sweep 0 to this speed too.",
    )
    acceleration = param.Number(
        100.0,
        bounds=(20.0, 1000.0),
        step=10.0,
        label="angular acceleration α [rad/s²]",
        doc="Constant acceleration of the run-up. Slower run-ups pass the critical speed with a higher, "
        "sharper peak (and take longer to compute).",
    )
    unbalance = param.Boolean(
        True,
        label="unbalance on",
        doc="The preset's unbalance (paper 001: 3 g at 25 mm at mid-span; presets without one get "
        "7.5e-5 kg m at the disc or mid-span). Off: only gravity (and the crack) excite the rotor.",
    )
    compare = param.Boolean(
        True,
        label="compare with the healthy rotor",
        doc="Overlay the uncracked rotor's Campbell diagram and run-up and show the critical-speed shift "
        "and the peak change (only when a/D > 0).",
    )
    orbit_filter: param.Selector[str] = param.Selector(
        default="raw",
        objects=list(ORBIT_FILTERS),
        label="orbit shown",
        doc="The run-up orbit at the output node: raw (with the static sag and every order), or filtered to 1X "
        "or 2X by angle-domain order filtering; red dots mark the keyphasor (shaft angle 0).",
    )
    settings = param.ClassSelector(
        class_=FESettings,
        default=None,
        precedence=-1,
        doc="The frozen SI settings for the current field values (refreshed on every change).",
    )

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        self._refresh()

    def to_params(self) -> FESettings:
        """The frozen :class:`FESettings` (SI units) for the current values."""
        return FESettings(
            preset=str(self.preset),
            support_stiffness=10.0 ** float(self.log_support_stiffness),
            support_damping=float(self.support_damping),
            crack_depth=float(self.crack_depth),
            crack_model=str(self.crack_model),
            crack_position=float(self.crack_position),
            end_speed=rpm_to_rad_s(float(self.end_speed)),
            acceleration=float(self.acceleration),
            unbalance=bool(self.unbalance),
        )

    def current(self) -> FESettings:
        """The settings for the current values (``settings``, typed)."""
        settings = self.settings
        assert isinstance(settings, FESettings)  # set in __init__ and on every change
        return settings

    @param.depends("preset", watch=True)
    def _preset_supports(self) -> None:
        k, c = preset_supports(str(self.preset))
        low, high = LOG_K_BOUNDS
        damping_high = self.param.support_damping.bounds[1]
        self.param.update(
            log_support_stiffness=round(min(max(math.log10(k), low), high), 1) if k > 0 else low,
            support_damping=min(max(c, 0.0), damping_high),
        )

    @param.depends(
        "preset", "log_support_stiffness", "support_damping", "crack_depth", "crack_model", "crack_position",
        "end_speed", "acceleration", "unbalance", watch=True,
    )  # fmt: skip
    def _refresh(self) -> None:
        self.settings = self.to_params()
