"""Unit tests of the Cardan twin-rotor model and run_cardan: validation, conservation laws, limits,
and the paper's two integrators against each other."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

from rotorlab.analyses.cardan import cardan_energy, cardan_initial_state, run_cardan
from rotorlab.cracks.models import mayes_breathing
from rotorlab.elements.fluid import FluidProperties, fluid_coefficients
from rotorlab.models import _cardan_kernel as kernel
from rotorlab.models._cardan_crack import CardanCrack, open_crack_losses
from rotorlab.models.cardan import (
    FLUID_MODAL_FACTOR,
    CardanRotor,
    CardanShaft,
    MotorDrive,
    load_cardan_preset,
    pack_parameters,
    preset_crack,
)

PRESET = Path(__file__).resolve().parents[2] / "assets" / "presets" / "paper002_cardan.toml"
SPEED = 157.07963267948966  # 1500 rpm [rad/s]


cosine_breathing = mayes_breathing  # (1 + cos alpha)/2: smooth, open at alpha = 0 (physics reference 1b)


def shaft(**kw: float) -> CardanShaft:
    base = {
        "disc_mass": 20.0,
        "disc_inertia": 0.62,
        "eccentricity": 1e-5,
        "length": 1.0,
        "radius": 0.0146,
        "torsional_stiffness": 5800.0,
        "torsional_damping": 15.77,
    }
    return CardanShaft(**{**base, **kw})


def test_preset_loads_with_paper_numbers() -> None:
    rotor = load_cardan_preset(PRESET)
    assert rotor.motor.inertia == 12.091
    assert rotor.drive.disc_inertia == rotor.driven.disc_inertia == 0.62
    assert rotor.drive.torsional_stiffness == rotor.driven.torsional_stiffness == 5800.0
    assert rotor.drive.torsional_damping == rotor.driven.torsional_damping == 15.77
    assert rotor.motor.reference_speed == pytest.approx(SPEED, rel=1e-15)
    assert rotor.fluid is not None
    assert load_cardan_preset(PRESET, with_fluid=False).fluid is None
    crack = preset_crack(PRESET, model="mayes")
    assert crack is not None
    loss_xi, _ = open_crack_losses(depth_ratio=0.3, radius=0.0146, length=1.0, youngs_modulus=2.1e11, poisson_ratio=0.3)
    assert crack.table[0, 0] == pytest.approx(loss_xi, rel=1e-12)  # open at alpha = 0


@pytest.mark.parametrize(
    ("field", "value"),
    [("disc_mass", 0.0), ("length", -1.0), ("damping_ratio", -0.1), ("torsional_stiffness", math.inf)],
)
def test_shaft_validation_names_field(field: str, value: float) -> None:
    with pytest.raises(ValueError, match=field):
        shaft(**{field: value})


def test_rotor_validation() -> None:
    motor = MotorDrive(inertia=12.091, reference_speed=SPEED)
    with pytest.raises(ValueError, match="misalignment"):
        CardanRotor(drive=shaft(), driven=shaft(), motor=motor, misalignment=2.0)
    with pytest.raises(ValueError, match="reference_speed"):
        MotorDrive(inertia=1.0, reference_speed=0.0)
    k0 = shaft().bending_stiffness
    with pytest.raises(ValueError, match="k0"):
        CardanRotor(
            drive=shaft(),
            driven=shaft(),
            motor=motor,
            crack=CardanCrack.from_breathing(cosine_breathing, loss_xi=k0, loss_eta=0.0),
        )
    with pytest.raises(ValueError, match="outer_radius"):
        CardanRotor(
            drive=shaft(),
            driven=shaft(),
            motor=motor,
            fluid=FluidProperties(density=900.0, viscosity=0.5, outer_radius=0.01),
        )
    with pytest.raises(ValueError, match="method"):
        run_cardan(CardanRotor(drive=shaft(), driven=shaft(), motor=motor), duration=0.01, method="Euler")  # type: ignore[arg-type]


def test_fixed_frame_and_rotating_frame_crack_tables_agree() -> None:
    """Mayes-type crack with dk_eta = 0: its exact fixed-frame harmonics (physics reference 1b) must be
    rotated back to the rotating-frame table diag(dk f, 0)."""
    dk, k0 = 8000.0, 3.6e5

    def fixed(phi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        kxx = k0 - dk * (0.25 + 0.375 * np.cos(phi) + 0.25 * np.cos(2 * phi) + 0.125 * np.cos(3 * phi))
        kyy = k0 - dk * (0.25 + 0.125 * np.cos(phi) - 0.25 * np.cos(2 * phi) - 0.125 * np.cos(3 * phi))
        kxy = -dk * (0.125 * np.sin(phi) + 0.25 * np.sin(2 * phi) + 0.125 * np.sin(3 * phi))
        return kxx, kyy, kxy

    a = CardanCrack.from_fixed_frame(fixed, uncracked=k0, size=256).table
    b = CardanCrack.from_breathing(cosine_breathing, loss_xi=dk, loss_eta=0.0, size=256).table
    assert np.allclose(a, b, rtol=0.0, atol=1e-9 * k0)  # trigonometric identities; round-off of k0 only


def _conservative_rotor(crack: CardanCrack | None) -> CardanRotor:
    """No damping, no motor/load torque, no secondary moments; large unbalance to stress the coupling."""
    drive = shaft(damping_ratio=0.0, torsional_damping=0.0, eccentricity=2e-3, disc_inertia=0.62)
    driven = shaft(damping_ratio=0.0, torsional_damping=0.0, eccentricity=1e-3, unbalance_phase=1.0)
    motor = MotorDrive(inertia=0.2, reference_speed=20.0)  # small rotational energy: sharper test
    return CardanRotor(drive=drive, driven=driven, motor=motor, misalignment=0.35, crack=crack, secondary_moments=False)


# Uncracked (smooth RHS): DOP853 at rtol 1e-12 keeps the energy to ~1e-10 J while ~0.3 J of lateral energy is
# exchanged; 1e-6 of it leaves a margin of ~1000.
ENERGY_TOL_SMOOTH = 1e-6
# Cracked: the tabulated (piecewise-linear) stiffness makes the RHS only C0, so DOP853 stalls at ~3e-6 J; the
# crack torque -dV/dPhi does ~3e-2 J of work, so 1e-3 of that work fails if the torque is dropped or wrong.
ENERGY_TOL_CRACK = 1e-3


@pytest.mark.parametrize("cracked", [False, True], ids=["uncracked", "cosine-crack"])
def test_undamped_unforced_rotor_conserves_energy(cracked: bool) -> None:
    loss = 0.2 * shaft().bending_stiffness
    crack = CardanCrack.from_breathing(cosine_breathing, loss_xi=loss, loss_eta=0.3 * loss) if cracked else None
    rotor = _conservative_rotor(crack)
    y0 = cardan_initial_state(rotor)
    y0[1], y0[9], y0[6] = 1e-3, 0.05, 0.01  # lateral and torsional offsets: energy must flow around
    result = run_cardan(
        rotor, duration=0.5, method="DOP853", rtol=1e-12, atol=1e-14, sample_time=1e-3, initial_state=y0
    )
    assert result.success
    drift = np.ptp(cardan_energy(rotor, result))
    if not cracked:
        exchanged = np.ptp(0.5 * rotor.drive.bending_stiffness * (result.x1**2 + result.y1**2))
        assert exchanged > 0.1  # [J] the test has something to conserve
        assert drift < ENERGY_TOL_SMOOTH * exchanged
        return
    p, table = pack_parameters(rotor)
    torque = np.array(
        [
            kernel.crack_forces(p, table, a, b, th)[2]
            for a, b, th in zip(result.x1, result.y1, result.drive_angle, strict=True)
        ]
    )
    work = cumulative_trapezoid(torque * result.drive_speed, result.t, initial=0.0)
    assert np.ptp(work) > 1e-2  # [J]
    assert drift < ENERGY_TOL_CRACK * np.ptp(work)


def test_zero_misalignment_decouples_the_driven_shaft_laterally() -> None:
    """beta = 0 and a balanced driven disc: nothing can move disc 2 off its static sag, even with a cracked,
    unbalanced, torque-ripple-driven drive side. With beta > 0 the secondary moments do move it."""
    rotor = dataclasses.replace(
        load_cardan_preset(PRESET, crack=preset_crack(PRESET, model="mayes")),
        driven=dataclasses.replace(load_cardan_preset(PRESET).driven, eccentricity=0.0),
    )
    aligned = run_cardan(dataclasses.replace(rotor, misalignment=0.0), duration=0.5)
    sag = rotor.driven.disc_mass * rotor.gravity / rotor.driven.bending_stiffness
    assert np.max(np.abs(aligned.x2 - sag)) < 1e-15 + 1e-12 * sag  # exact: no force reaches disc 2
    assert np.max(np.abs(aligned.y2)) == 0.0
    misaligned = run_cardan(rotor, duration=0.5)
    assert np.ptp(misaligned.y2) > 1e-6  # [m]


def test_steady_torques_and_speeds() -> None:
    rotor = load_cardan_preset(PRESET)
    result = run_cardan(rotor, duration=3.0)
    late = result.t > 1.0
    assert result.success
    assert np.mean(result.driven_speed[late]) == pytest.approx(SPEED, rel=1e-3)  # regulator, mean g = 1
    # mean of (E7): <KT2 phi2> = -TL (CT2 phi2' and the gravity-unbalance torque average out)
    assert np.mean(result.torsion_driven[late]) * 5800.0 == pytest.approx(-100.0, rel=2e-2)
    assert result.laminar
    coeffs = fluid_coefficients(radius=0.0146, frequency=SPEED, density=900.0, viscosity=0.5, outer_radius=0.0346)
    assert result.reynolds == pytest.approx(coeffs.reynolds, rel=1e-15)
    assert result.added_mass == pytest.approx(FLUID_MODAL_FACTOR * 1.0 * coeffs.added_mass_per_length, rel=1e-15)
    assert not result.states.flags.writeable


# RK4 with the paper's 1 ms step resolves the dominant 1X (omega dt = 0.16) with a global error ~ (omega dt)^4 / 100;
# observed max deviation from DOP853 (rtol 1e-10) over 1 s: 3e-5 of the peak-to-peak value. 2e-4 allows
# platform differences while still failing for any modelling difference between the two paths.
RK4_VS_DOP853_TOL = 2e-4


def test_rk4_at_1ms_agrees_with_dop853() -> None:
    rotor = load_cardan_preset(PRESET, crack=preset_crack(PRESET, model="mayes"))
    fixed = run_cardan(rotor, duration=1.0, method="RK4", time_step=1e-3)
    adaptive = run_cardan(rotor, duration=1.0, method="DOP853", rtol=1e-10, atol=1e-13, sample_time=1e-3)
    assert adaptive.success
    for name in ("x1", "y1", "x2", "torsion_drive", "torsion_driven"):
        a, b = getattr(fixed, name), getattr(adaptive, name)
        assert np.max(np.abs(a - b)) < RK4_VS_DOP853_TOL * np.ptp(b), name


# Same-window spectra of force and response at one frequency: ratio equals the receptance up to leakage of
# neighbouring lines (Hann, 2 s window) and the tiny speed ripple; observed <= 7e-6, asserted 1e-4.
RECEPTANCE_RTOL = 1e-4


@pytest.mark.parametrize("beta_deg", [5.0, 15.0])
def test_secondary_moments_drive_lateral_2x_through_the_receptance(beta_deg: float) -> None:
    """Recompute the joint force from the simulated torque with the Python joint module and check that the
    kernel's 2X lateral response of both discs is that force times the disc receptance."""
    from rotorlab.models._cardan_joint import bending_moments, speed_ratio

    rotor = dataclasses.replace(load_cardan_preset(PRESET, with_fluid=False), misalignment=math.radians(beta_deg))
    result = run_cardan(rotor, duration=4.0, time_step=5e-4, sample_time=1e-3)
    keep = result.t >= 2.0
    th1 = result.drive_angle[keep]
    tau2 = 5800.0 * result.torsion_driven[keep] + 15.77 * result.states[keep, 13]
    torque_in = -speed_ratio(th1, rotor.misalignment) * tau2
    m1x, m1y, m2x, m2y = bending_moments(th1, rotor.misalignment, torque_in)
    forces = {"x1": -3.0 * m1y, "y1": 3.0 * m1x, "x2": 3.0 * m2y, "y2": -3.0 * m2x}  # L = 1 m
    window = np.hanning(th1.size)
    freqs = np.fft.rfftfreq(th1.size, 1e-3)
    omega2 = 2.0 * np.mean(result.drive_speed[keep])
    line = np.argmin(np.abs(freqs - omega2 / (2.0 * np.pi)))
    for name, force in forces.items():
        shaft_ = rotor.drive if name.endswith("1") else rotor.driven
        k, m, c = shaft_.bending_stiffness, shaft_.disc_mass, shaft_.lateral_damping
        receptance = 1.0 / (k - m * omega2**2 + 1j * c * omega2)
        response = np.fft.rfft(getattr(result, name)[keep] * window)[line]
        excitation = np.fft.rfft(force * window)[line]
        assert response / excitation == pytest.approx(receptance, rel=RECEPTANCE_RTOL), name


def test_speed_ramp_starts_from_rest() -> None:
    rotor = load_cardan_preset(PRESET, with_fluid=False)
    ramped = dataclasses.replace(rotor, motor=dataclasses.replace(rotor.motor, ramp_time=1.0))
    result = run_cardan(ramped, duration=2.0)
    assert result.motor_speed[0] == 0.0
    # Rigid-drive-line closed form of a proportional loop tracking a ramp r t (feed-forward = load):
    # omega = r t - r tau (1 - exp(-t/tau)), tau = (JM + J1 + J2)/kv. Torsional flexibility and the 10 N m
    # ripple (speed ripple 0.02 rad/s) stay below 1 %.
    tau = (12.091 + 0.62 + 0.62) / 70.0
    rate = SPEED / 1.0
    for i in (200, 500, 900):
        t = result.t[i]
        expected = rate * t - rate * tau * (1.0 - math.exp(-t / tau))
        assert result.motor_speed[i] == pytest.approx(expected, rel=1e-2)
    assert np.mean(result.drive_speed[-500:]) == pytest.approx(SPEED, rel=5e-3)
