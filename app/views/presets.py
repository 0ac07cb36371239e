"""Presets that reproduce the figures of paper 000 (Papadopoulos & Dimarogonas 1987), each with a caption."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True, slots=True)
class Preset:
    """A named set of field values for the rotor and run forms, and what the resulting figure shows."""

    label: str
    rotor: dict[str, Any]
    run: dict[str, Any]
    caption: str


PRESETS: dict[str, Preset] = {
    "fig4": Preset(
        "Fig. 4: eigenvalues",
        {"crack_depth": 0.5, "damping_ratio": 0.0, "unbalance": True, "gravity": True},
        {"speed_range": (0.0, 3000.0), "operating_speed": 600.0, "duration": 3.0},
        "**Paper 000, Figure 4** (a/D = 0.5, undamped): the six eigenvalues in the Tondl-Dimentberg form. The "
        "healthy shaft's single critical speed (1 540 rpm) splits into two, one per direction of the crack "
        "section (here 1 420 and 1 460 rpm; the paper prints 136 and 161 rad/s, a wider split than the validated "
        "strip compliance gives, see tests/validation/test_papadopoulos_1987.py), and between them the free "
        "vibration grows (shaded band, red in the "
        "stability map): the instability of a shaft with unequal stiffnesses.",
    ),
    "fig5": Preset(
        "Fig. 5: unbalance",
        {"crack_depth": 0.5, "damping_ratio": 0.01, "unbalance": True, "gravity": False},
        {"speed_range": (0.0, 2500.0), "operating_speed": 1200.0, "duration": 3.0},
        "**Paper 000, Figure 5** (a/D = 0.5, ε₁ = 1 mm, ε₂ = 4 mm): the unbalance response in the three "
        "directions peaks at the two bending critical speeds (1 420 and 1 460 rpm here): ε₁ along ξ excites the "
        "weak direction, ε₂ along η the stiff one; the axial amplitude u exists only through the crack's "
        "coupling of bending with extension.",
    ),
    "fig6": Preset(
        "Fig. 6: disc weight",
        {"crack_depth": 0.5, "damping_ratio": 0.01, "unbalance": False, "gravity": True},
        {"speed_range": (0.0, 50000.0), "operating_speed": 720.0, "duration": 3.0},
        "**Paper 000, Figure 6** (disc weight only): a sub-critical resonance near half the first critical "
        "speed (eq. 3.13: 75 rad/s = 720 rpm here, 78 rad/s in the paper; a 2X vibration) and, far right, a "
        "second resonance at the longitudinal eigenvalue (paper: 4562 rad/s = 43 560 rpm; here 43 410 rpm) "
        "that only the crack's coupling excites.",
    ),
    "fig7": Preset(
        "Fig. 7: damped orbit",
        {"crack_depth": 0.5, "damping_ratio": 0.01, "unbalance": False, "gravity": True},
        {"speed_range": (0.0, 3000.0), "operating_speed": 720.0, "duration": 3.0},
        "**Paper 000, Figure 7** (disc weight only, near the sub-critical speed): the damped orbit of the "
        "disc in X-Y settles on a loop traced twice per revolution (2X, see the filtered 2X orbit and the "
        "spectrum), and the X-Y-Z trajectory shows the axial motion the crack couples in.",
    ),
    "healthy": Preset(
        "Healthy shaft",
        {"crack_depth": 0.0, "damping_ratio": 0.01, "unbalance": True, "gravity": True},
        {"speed_range": (0.0, 3000.0), "operating_speed": 720.0, "duration": 3.0},
        "**Reference: the uncracked shaft.** One critical speed (√(48EI/(L³m)) = 161 rad/s, about 1 540 rpm), no "
        "unstable band, no 2X response to the weight (the sag is a point), no axial motion.",
    ),
}
