"""The FE rotor page's form: widgets' values (display units) -> frozen SI settings -> a rotor file dict.

:class:`FERotorForm` holds what the sidebar can change, with bounds, units in the labels and a ``doc`` that the
widgets show as a tooltip. ``to_params()`` returns :class:`FESettings` (SI, hashable by value, so it keys the
caches of :mod:`app.fe.compute`), and :func:`rotor_data` turns settings into the rotor-file dictionary that
:func:`rotorlab.io.load_rotor` reads: the preset file with its supports, crack and unbalance replaced.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import tomllib
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache, partial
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
#: Breathing models that rotorlab builds on the area-moment cracked element only (paper 001 section moments).
AREA_MOMENT_MODELS = ("weight_dominated",)
#: Orbit views offered (label -> order kept; 0 = the raw orbit).
ORBIT_FILTERS: dict[str, float] = {"raw": 0.0, "1X": 1.0, "2X": 2.0}
#: Drives offered (label -> value of FESettings.drive).
DRIVES: dict[str, str] = {"prescribed speed ramp": "ramp", "motor torque (speed is an output)": "torque"}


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
    unbalance_factor : float
        Multiplier of every unbalance mass of the preset [-], > 0.
    support_anisotropy : float
        Ratio kyy / kxx of every support [-], > 0 (kxx = ``support_stiffness``).
    start_speed : float
        Speed at the start of the run [rad/s], >= 0; above ``end_speed`` the ramp is a run-down.
    drive : str
        ``"ramp"`` (prescribed speed, constant acceleration) or ``"torque"`` (a motor drives the spin).
    motor_torque : float
        Stall torque T0 of the linear motor line T = T0 (1 - speed / no-load speed) [N m], > 0.
    motor_duration : float
        Simulated time of a motor-driven run [s], > 0.
    gravity : bool
        Weight of the rotor (gravity along +X) on or off in the run-up.
    output_position : float
        Where the views read the response, as a fraction of the shaft length z/L [-] (the nearest node).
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
    unbalance_factor: float = 1.0
    support_anisotropy: float = 1.0
    start_speed: float = 0.0
    drive: str = "ramp"
    motor_torque: float = 0.2
    motor_duration: float = 5.0
    gravity: bool = True
    output_position: float = 0.5

    def __post_init__(self) -> None:
        if not known_preset(self.preset):
            raise ValueError(f"preset must be one of {tuple(PRESETS)} or an uploaded file, got {self.preset!r}")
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
        self._check_run()

    def _check_run(self) -> None:
        if not (math.isfinite(self.unbalance_factor) and self.unbalance_factor > 0.0):
            raise ValueError(f"unbalance_factor [-] must be > 0, got {self.unbalance_factor!r}")
        if not (math.isfinite(self.support_anisotropy) and self.support_anisotropy > 0.0):
            raise ValueError(f"support_anisotropy kyy/kxx [-] must be > 0, got {self.support_anisotropy!r}")
        if not (math.isfinite(self.start_speed) and self.start_speed >= 0.0):
            raise ValueError(f"start_speed [rad/s] must be >= 0, got {self.start_speed!r}")
        if self.drive not in DRIVES.values():
            raise ValueError(f"drive must be one of {tuple(DRIVES.values())}, got {self.drive!r}")
        if not (math.isfinite(self.motor_torque) and self.motor_torque > 0.0):
            raise ValueError(f"motor_torque [N m] must be > 0, got {self.motor_torque!r}")
        if not (math.isfinite(self.motor_duration) and self.motor_duration > 0.0):
            raise ValueError(f"motor_duration [s] must be > 0, got {self.motor_duration!r}")
        if not 0.0 <= self.output_position <= 1.0:
            raise ValueError(f"output_position z/L [-] must be in [0, 1], got {self.output_position!r}")

    @property
    def cracked(self) -> bool:
        """True when the shaft has a crack (a/D > 0)."""
        return self.crack_depth > 0.0

    @property
    def top_speed(self) -> float:
        """The highest speed of the run, also the top of the Campbell and unbalance sweeps [rad/s]."""
        return max(self.start_speed, self.end_speed)

    @property
    def run_down(self) -> bool:
        """True for a prescribed ramp from a higher start speed down to the end speed."""
        return self.drive == "ramp" and self.start_speed > self.end_speed


#: Uploaded rotor files of this process: key ("upload_" + content hash) -> (file name, parsed rotor file).
#: Content-addressed, so equal uploads share one entry and the caches of app.fe.compute (keyed by name) stay
#: valid; bounded by MAX_UPLOADS (the oldest are forgotten first).
_UPLOADS: dict[str, tuple[str, dict[str, Any]]] = {}
MAX_UPLOADS = 64
UPLOAD_PREFIX = "upload_"


def register_upload(filename: str, data: dict[str, Any]) -> str:
    """Keep an uploaded (already validated) rotor file and return its preset key."""
    digest = hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()[:12]
    key = UPLOAD_PREFIX + digest
    _keep(key, filename, data)
    return key


def _keep(key: str, filename: str, data: dict[str, Any]) -> None:
    _UPLOADS.pop(key, None)
    _UPLOADS[key] = (filename, copy.deepcopy(data))
    while len(_UPLOADS) > MAX_UPLOADS:
        _UPLOADS.pop(next(iter(_UPLOADS)))


def upload_entry(preset: str) -> tuple[str, str, dict[str, Any]] | None:
    """What another process needs to know the upload ``preset``: (key, file name, rotor file); None for a
    bundled preset. The uploads are kept per process, and the live views compute in the live process."""
    if preset not in _UPLOADS:
        return None
    filename, data = _UPLOADS[preset]
    return preset, filename, data


def with_upload(entry: tuple[str, str, dict[str, Any]] | None, fn: Callable[..., Any], *args: Any) -> Any:
    """``fn(*args)`` once the upload ``entry`` (:func:`upload_entry`; None: none) is known in this process too."""
    if entry is not None and entry[0] not in _UPLOADS:
        _keep(*entry)
    return fn(*args)


def portable(preset: str, fn: Callable[..., Any]) -> Callable[..., Any]:
    """``fn`` as a job for a worker process: picklable, and carrying the upload ``preset`` if it is one."""
    return partial(with_upload, upload_entry(preset), fn)


def known_preset(preset: str) -> bool:
    """True for a bundled preset or an upload of this process."""
    return preset in PRESETS or preset in _UPLOADS


def preset_label(preset: str) -> str:
    """The label of a bundled preset, or the file name of an upload."""
    return PRESETS[preset] if preset in PRESETS else f"uploaded file {_UPLOADS[preset][0]}"


@lru_cache(maxsize=len(PRESETS))
def _preset_file(preset: str) -> dict[str, Any]:
    with (PRESET_DIR / f"{preset}.toml").open("rb") as fh:
        return tomllib.load(fh)


def preset_data(preset: str) -> dict[str, Any]:
    """A fresh (deep) copy of a preset's (or upload's) rotor-file dictionary, SI units."""
    if preset in _UPLOADS:
        return copy.deepcopy(_UPLOADS[preset][1])
    return copy.deepcopy(_preset_file(preset))


def preset_supports(preset: str) -> tuple[float, float]:
    """The preset's first support: (kxx [N/m], cxx [N s/m])."""
    bearing = preset_data(preset)["bearing"][0]
    return float(bearing.get("kxx", 0.0)), float(bearing.get("cxx", 0.0))


def preset_crack(preset: str) -> dict[str, Any] | None:
    """The file's ``[crack]`` as form values (depth, model, position z/L), or None."""
    data = preset_data(preset)
    crack = data.get("crack")
    if not crack:
        return None
    return {
        "crack_depth": float(crack["depth_ratio"]), "crack_model": str(crack.get("model", "open")),
        "crack_position": float(crack["position"]) / shaft_length(data),
    }  # fmt: skip


def shaft_length(data: dict[str, Any]) -> float:
    """Total shaft length of a rotor-file dictionary [m]."""
    return float(sum(float(s["length"]) for s in data["shaft"]))


def rotor_data(settings: FESettings, *, healthy: bool = False) -> dict[str, Any]:
    """The rotor-file dictionary for ``settings`` (``healthy``: the same rotor without its crack).

    Every support gets kxx = ``support_stiffness``, kyy = kxx ``support_anisotropy`` and cxx = cyy =
    ``support_damping`` (other
    coefficients as in the preset); the crack is a ``[crack]`` table at ``crack_position * L``.
    """
    data = preset_data(settings.preset)
    for bearing in data["bearing"]:
        bearing.update(kxx=settings.support_stiffness, kyy=settings.support_stiffness * settings.support_anisotropy)
        bearing.update(cxx=settings.support_damping, cyy=settings.support_damping)
    length = shaft_length(data)
    if not settings.unbalance:
        data.pop("unbalance", None)
    elif not data.get("unbalance"):
        data["unbalance"] = [{"position": _output_position(data), "mass": DEFAULT_UNBALANCE, "radius": 1.0}]
    for item in data.get("unbalance", []):
        item["mass"] = float(item["mass"]) * settings.unbalance_factor
    data.pop("crack", None)
    if settings.cracked and not healthy:
        data["crack"] = {
            "position": settings.crack_position * length,
            "depth_ratio": settings.crack_depth,
            "model": settings.crack_model,
        }
        if settings.crack_model in AREA_MOMENT_MODELS:
            data["crack"]["kind"] = "area_moment"
    return data


def _output_position(data: dict[str, Any]) -> float:
    """Where the response is read [m]: the first unbalance, else the heaviest-looking (first) disc, else mid-span."""
    if data.get("unbalance"):
        return float(data["unbalance"][0]["position"])
    if data.get("disk"):
        return float(data["disk"][0]["position"])
    return 0.5 * shaft_length(data)


#: The form fields FESettings is made of (the others, compare and orbit_filter, only choose what is drawn).
_SETTINGS_INPUTS = (
    "preset", "log_support_stiffness", "support_damping", "crack_depth", "crack_model", "crack_position",
    "end_speed", "acceleration", "unbalance", "unbalance_factor", "support_anisotropy", "start_speed", "drive",
    "motor_torque", "motor_duration", "gravity", "output_position",
)  # fmt: skip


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
    support_anisotropy = param.Number(
        1.0,
        bounds=(0.25, 4.0),
        step=0.05,
        label="support anisotropy kyy/kxx [-]",
        doc="Horizontal over vertical support stiffness (kxx = k of the slider above, kyy = ratio x k); 1 = "
        "isotropic. Anisotropic supports split each X/Y pair of natural frequencies, give elliptical orbits and "
        "a backward 1X line in the full spectrum.",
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
    drive: param.Selector[str] = param.Selector(
        default="ramp",
        objects=DRIVES,
        label="drive",
        doc="Prescribed speed ramp: the speed goes from the start to the end speed at the angular acceleration "
        "below (a run-down if start > end). Motor torque: a motor of stall torque T0 (line T = T0 (1 - Ω / "
        "1.2 Ω_end)) spins the rotor's polar inertia from the start speed; the speed is then an output and a "
        "weak motor can be captured at the critical speed (Sommerfeld effect).",
    )
    start_speed = param.Number(
        0.0,
        bounds=(0.0, 6000.0),
        step=50.0,
        label="start speed Ω₀ [rpm]",
        doc="Speed at the start of the run. Above the end speed the prescribed ramp is a run-down (the "
        "rotor decelerates through its critical speed); the Campbell diagram sweeps 0 to the larger of the two.",
    )
    end_speed = param.Number(
        2500.0,
        bounds=(300.0, 6000.0),
        step=50.0,
        label="end speed Ω_end [rpm]",
        doc="The run goes from the start speed to this speed and holds it briefly (motor drive: 1/1.2 of the "
        "motor's no-load speed); the Campbell diagram and the unbalance response sweep 0 to the top speed.",
    )
    acceleration = param.Number(
        100.0,
        bounds=(20.0, 1000.0),
        step=10.0,
        label="angular acceleration α [rad/s²]",
        doc="Constant acceleration (or deceleration) of the prescribed ramp. Slower runs pass the critical "
        "speed with a higher, sharper peak (and take longer to compute).",
    )
    motor_torque = param.Number(
        0.2,
        bounds=(0.005, 2.0),
        step=0.005,
        label="motor stall torque T₀ [N m]",
        doc="Torque of the motor at rest (motor drive only). The paper 001 rotor (polar inertia 2e-3 kg m²) "
        "needs ~0.03 N m to get through its first critical speed; below that it stays captured there.",
    )
    motor_duration = param.Number(
        5.0,
        bounds=(1.0, 8.0),
        step=0.5,
        label="motor run time t_end [s]",
        doc="How long the motor-driven run is simulated (motor drive only); the run-up cost grows with it "
        "(about 0.3 s of computing per simulated second).",
    )
    gravity = param.Boolean(
        True,
        label="gravity on",
        doc="The rotor's weight (g = 9.81 m/s² along +X, vertical) in the run: it sags the shaft and makes a "
        "crack breathe (weight-dominated 2X). Off: only the unbalance (and a bow) excite the rotor.",
    )
    unbalance = param.Boolean(
        True,
        label="unbalance on",
        doc="The preset's unbalance (paper 001: 3 g at 25 mm at mid-span; presets without one get "
        "7.5e-5 kg m at the disc or mid-span). Off: only gravity (and the crack) excite the rotor.",
    )
    unbalance_factor = param.Number(
        1.0,
        bounds=(0.5, 30.0),
        step=0.5,
        label="unbalance × preset's [-]",
        doc="Multiplies the unbalance mass (paper 001: 3 g at 25 mm). A large unbalance under a weak motor "
        "shows the Sommerfeld effect: the whirl at the critical speed absorbs the drive torque.",
    )
    compare = param.Boolean(
        True,
        label="compare with the healthy rotor",
        doc="Overlay the uncracked rotor's Campbell diagram and run-up and show the critical-speed shift "
        "and the peak change (only when a/D > 0).",
    )
    output_position = param.Number(
        0.5,
        bounds=(0.0, 1.0),
        step=0.01,
        label="output position z/L [-]",
        doc="Where the run-up views and the unbalance response read the rotor (the nearest node; 0 and 1 are "
        "the supports). Mid-span (0.5) is node 6 of the paper 001 rotor, its δ₆.",
    )
    mode_number = param.Integer(
        1,
        bounds=(1, 8),
        label="mode number [-]",
        doc="Which mode the 3D mode-shape view draws, counted from the lowest damped natural frequency "
        "(X/Y pairs of an isotropic rotor come as backward then forward whirl).",
    )
    mode_speed = param.Number(
        1000.0,
        bounds=(0.0, 6000.0),
        step=50.0,
        label="mode-shape speed Ω [rpm]",
        doc="Spin speed at which the mode shape is computed: the gyroscopic coupling ΩG splits each pair "
        "into a backward and a forward whirling mode, and the crack is frozen open at shaft angle 0.",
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
            unbalance_factor=float(self.unbalance_factor),
            support_anisotropy=float(self.support_anisotropy),
            start_speed=rpm_to_rad_s(float(self.start_speed)),
            drive=str(self.drive),
            motor_torque=float(self.motor_torque),
            motor_duration=float(self.motor_duration),
            gravity=bool(self.gravity),
            output_position=float(self.output_position),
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
        values: dict[str, Any] = {
            "log_support_stiffness": round(min(max(math.log10(k), low), high), 1) if k > 0 else low,
            "support_damping": min(max(c, 0.0), damping_high),
        }
        crack = preset_crack(str(self.preset))
        if crack is not None and 0.0 < crack["crack_depth"] <= MAX_DEPTH_RATIO and crack["crack_model"] in CRACK_MODELS:
            lo, hi = self.param.crack_position.bounds
            values.update(crack, crack_position=min(max(crack["crack_position"], lo), hi))
        self.param.update(**values)

    def add_preset(self, key: str) -> None:
        """Offer ``key`` (an upload) in this form's preset menu."""
        objects = list(self.param.preset.objects)
        if key not in objects:
            self.param.preset.objects = [*objects, key]

    @param.depends(*_SETTINGS_INPUTS, watch=True)
    def _refresh(self) -> None:
        self.settings = self.to_params()
