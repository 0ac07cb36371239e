"""Unit tests for rotorlab.analyses.transient on the paper 001 FE rotor (intact)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from rotorlab.analyses.drives import ConstantSpeed, SpeedRamp
from rotorlab.analyses.harmonic import run_unbalance_response
from rotorlab.analyses.static import run_static
from rotorlab.analyses.transient import ElementCrack, TransientOptions, TransientOutputs, run_transient
from rotorlab.cracks.models import make_crack_model
from rotorlab.elements.bearing import Bearing
from rotorlab.elements.cracked_shaft import CrackedShaft
from rotorlab.integrate.newmark import NewmarkOptions
from rotorlab.materials import Material
from rotorlab.models.fe_rotor import FERotor, ShaftSegment, Unbalance

# Static start vs rotorlab.analyses.static (a different solve of the same K q = M g): rounding only.
STATIC_RTOL = 1e-9
# Issue: steady harmonic amplitude = long-time transient amplitude within 1 %.
STEADY_RTOL = 1e-2
# Modal reduction (8 modes + static corrections) vs the full model on the run-up peak: measured 5e-6;
# 1e-3 states the documented accuracy loss of the reduction for this rotor.
REDUCTION_RTOL = 1e-3
MID = 6  # mid-span node (paper 001)


def paper001_rotor(*, stiffness: float = 1e5, damping: float = 20.0) -> FERotor:
    """Paper 001 Table 1: L = 1.2 m, r = 25 mm, aluminium, 12 elements, 3 g at 25 mm at mid-span."""
    al = Material(density=2700.0, youngs_modulus=70e9, shear_modulus=70e9 / 2.66)
    seg = tuple(ShaftSegment(length=0.1, outer_diameter=0.05, material=al) for _ in range(12))
    b = Bearing(kxx=stiffness, kyy=stiffness, cxx=damping, cyy=damping)
    return FERotor(
        shaft=seg,
        bearings=((0, b), (12, b)),
        timoshenko=False,
        unbalances=(Unbalance(node=MID, mass=3e-3, radius=0.025),),
    )


def test_starts_from_static_equilibrium() -> None:
    rotor = paper001_rotor()
    res = run_transient(rotor, ConstantSpeed(speed=0.0), 0.01, options=TransientOptions(time_step=1e-3))
    sag = run_static(rotor).displacements
    np.testing.assert_allclose(res.x[0], sag[:, 0], rtol=STATIC_RTOL)
    # no step load: at rest under gravity the rotor stays where it is
    np.testing.assert_allclose(res.x[-1], sag[:, 0], rtol=1e-7)
    assert res.success and res.x.shape == (11, 13)


@pytest.mark.parametrize("ratio", [0.6, 1.0, 1.4], ids=lambda r: f"W/Wc={r}")
def test_long_constant_speed_run_equals_unbalance_response(ratio: float) -> None:
    rotor = paper001_rotor()
    speed = ratio * 166.22  # first critical of this rotor [rad/s]
    res = run_transient(
        rotor, ConstantSpeed(speed=speed), 4.0, outputs=TransientOutputs(nodes=(MID,)),
        options=TransientOptions(time_step=2e-4, gravity=0.0),
    )  # fmt: skip
    harm = run_unbalance_response(rotor, [speed])
    window = res.t > res.t[-1] - 10 * 2 * math.pi / speed
    basis = np.stack([np.cos(speed * res.t[window]), np.sin(speed * res.t[window])], axis=1)
    cx, *_ = np.linalg.lstsq(basis, res.x[window, 0], rcond=None)
    cy, *_ = np.linalg.lstsq(basis, res.y[window, 0], rcond=None)
    assert cx[0] - 1j * cx[1] == pytest.approx(harm.x[0, MID], rel=STEADY_RTOL)
    assert cy[0] - 1j * cy[1] == pytest.approx(harm.y[0, MID], rel=STEADY_RTOL)


def test_modal_reduction_keeps_the_run_up_peak() -> None:
    rotor = paper001_rotor()
    drive = SpeedRamp(start_speed=0.0, end_speed=314.16, acceleration=157.08)
    peaks = []
    for n_modes in (None, 8):
        res = run_transient(
            rotor, drive, 2.0, outputs=TransientOutputs(nodes=(MID,)),
            options=TransientOptions(time_step=2e-4, n_modes=n_modes),
        )  # fmt: skip
        assert res.success
        peaks.append(float(np.max(np.hypot(res.x[:, 0] - res.x[0, 0], res.y[:, 0]))))
    assert peaks[1] == pytest.approx(peaks[0], rel=REDUCTION_RTOL)


def test_bounded_growth_check_stops_cleanly() -> None:
    rotor = paper001_rotor()
    res = run_transient(
        rotor, ConstantSpeed(speed=166.22), 2.0, outputs=TransientOutputs(nodes=(MID,)),
        options=TransientOptions(time_step=2e-4, gravity=0.0, max_displacement=5e-5),
    )  # fmt: skip
    assert res.status == 1 and not res.success and "max_displacement" in res.message
    assert res.t[-1] < 2.0 and np.all(np.isfinite(res.x))


def test_options_validation() -> None:
    with pytest.raises(ValueError, match="bow_amplitude"):
        TransientOptions(bow_amplitude=-1.0)
    with pytest.raises(ValueError, match="nodes"):
        run_transient(paper001_rotor(), ConstantSpeed(speed=1.0), 0.01, outputs=TransientOutputs(nodes=(20,)))
    assert replace(TransientOptions(), n_modes=4).n_modes == 4


def paper001_crack(name: str, depth_ratio: float = 0.3) -> ElementCrack:
    """The issue-5 crack: a/D = 0.3 at mid-span (end of element 5, at node 6), flexibility element."""
    al = paper001_rotor().shaft[0].material
    shaft = CrackedShaft(length=0.1, radius=0.025, material=al, depth_ratio=depth_ratio, crack_position=0.1,
                         timoshenko=False)  # fmt: skip
    return ElementCrack(element=MID - 1, model=make_crack_model(name, shaft))


@pytest.mark.parametrize("n_modes", [None, 12], ids=["full", "12-modes"])
@pytest.mark.parametrize("name", ["mayes", "gasch", "open"])
def test_angle_only_crack_compiled_equals_python_loop(name: str, n_modes: int | None) -> None:
    """The compiled loop (loads and block evaluated per step from their shapes and trigonometric coefficients,
    unit modal mass) vs the Python loop (vectorised loads and blocks, mass products)."""
    rotor, crack = paper001_rotor(), paper001_crack(name)
    drive = SpeedRamp(start_speed=50.0, end_speed=200.0, acceleration=300.0)
    if name != "gasch":  # the kernel's fast paths are the ones taken (gasch: not a degree-3 polynomial)
        from rotorlab.analyses import transient as tr
        from rotorlab.analyses._transient_loads import make_load
        from rotorlab.integrate.system import SeparableLoad, TrigonometricBlock

        full = tr._full_model(rotor, crack)
        load = make_load(rotor, full.dofs, 9.81, (0.0, 0.0))
        model = full if n_modes is None else tr._reduce(full, n_modes, tr._load_shapes(rotor, full, load))
        assert isinstance(model.system.local_stiffness_batch, TrigonometricBlock)
        assert isinstance(tr._separable_load(load, model.basis), SeparableLoad)
        assert model.system.local_map is not None and model.system.local_map.shape[0] == 5  # torsion row dropped
        assert n_modes is None or np.array_equal(model.system.mass, np.eye(model.system.n))
    runs = []
    for compiled in (True, False):
        opts = TransientOptions(time_step=2e-4, n_modes=n_modes, newmark=NewmarkOptions(compiled=compiled))
        runs.append(run_transient(rotor, drive, 0.1, outputs=TransientOutputs(nodes=(MID,)), options=opts,
                                  crack=crack))  # fmt: skip
    scale = np.abs(runs[1].x).max()
    np.testing.assert_allclose(runs[0].x, runs[1].x, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(runs[0].y, runs[1].y, rtol=0, atol=1e-9 * scale)


#: The compiled torque drive solves the same fixed point to the same tolerances (1e-10 relative per step) with
#: the reference-inverse solve; over the run the histories differ by ~1e-12 of their size (measured 3e-13 to
#: 6e-12 for x, 2e-15 to 5e-14 for the speed), and the iteration counts are equal.
TORQUE_LOOPS_RTOL = 1e-9


@pytest.mark.parametrize("n_modes", [None, 8], ids=["full", "8-modes"])
@pytest.mark.parametrize("name", [None, "mayes", "response_dependent"], ids=["intact", "mayes", "response"])
def test_compiled_and_python_torque_drives_agree(
    name: str | None, n_modes: int | None, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A motor-driven spin-up with a 30 g unbalance (its reaction torque), gravity and a breathing crack (its
    stiffness-variation torque): the compiled loop and the readable one give the same speed and orbit."""
    from rotorlab.analyses.drives import LinearMotor, TorqueDrive
    from rotorlab.integrate import newmark

    rotor = replace(paper001_rotor(), unbalances=(Unbalance(node=MID, mass=30e-3, radius=0.025, phase=0.4),))
    crack = None if name is None else paper001_crack(name)
    drive = TorqueDrive(motor=LinearMotor(stall_torque=0.05, no_load_speed=330.0), initial_speed=20.0, drag=1e-4)
    runs = []
    for compiled in (True, False):
        opts = TransientOptions(time_step=5e-4, n_modes=n_modes, newmark=NewmarkOptions(compiled=compiled))
        with monkeypatch.context() as m:
            if compiled:  # the compiled loop really runs it
                m.setattr(newmark, "run_python", None)
            runs.append(run_transient(rotor, drive, 0.25, outputs=TransientOutputs(nodes=(MID,)), options=opts,
                                      crack=crack))  # fmt: skip
    fast, slow = runs
    assert fast.success and slow.success and fast.n_steps == slow.n_steps == 500
    assert fast.n_iterations == slow.n_iterations > 2 * fast.n_steps  # the spin's fixed point iterates
    assert slow.speed[-1] > 1.2 * slow.speed[0]  # it spins up (20 -> 25.5 rad/s)
    np.testing.assert_allclose(fast.speed, slow.speed, rtol=TORQUE_LOOPS_RTOL)
    np.testing.assert_allclose(fast.angle, slow.angle, rtol=TORQUE_LOOPS_RTOL)
    scale = np.abs(slow.x).max()
    np.testing.assert_allclose(fast.x, slow.x, rtol=0, atol=TORQUE_LOOPS_RTOL * scale)
    np.testing.assert_allclose(fast.y, slow.y, rtol=0, atol=TORQUE_LOOPS_RTOL * scale)


def test_torque_drive_with_a_block_the_kernel_cannot_evaluate_runs_in_python(monkeypatch: pytest.MonkeyPatch) -> None:
    """Gasch's hinge is not a trigonometric polynomial: the torque drive then takes the readable loop."""
    from rotorlab.analyses.drives import ConstantTorque, TorqueDrive
    from rotorlab.integrate import _stepper, newmark

    calls = []

    def spy(*args: object) -> tuple[int, int]:
        calls.append(1)
        return _stepper.run_python(*args)  # type: ignore[arg-type]

    monkeypatch.setattr(newmark, "run_python", spy)
    drive = TorqueDrive(motor=ConstantTorque(torque=0.05), initial_speed=20.0)
    res = run_transient(paper001_rotor(), drive, 0.01, crack=paper001_crack("gasch"),
                        options=TransientOptions(time_step=5e-4, n_modes=8))  # fmt: skip
    assert res.success and calls == [1]


def test_unbalance_reaction_is_the_lagrange_torque() -> None:
    """The data form of the unbalance reaction equals ``-sum m e [(Y'' cos psi - X'' sin psi) + g sin psi]``."""
    from rotorlab.analyses._transient_loads import unbalance_reaction

    unbalances = (Unbalance(node=2, mass=3e-3, radius=0.025, phase=0.7), Unbalance(node=MID, mass=5e-3, radius=0.02))
    rotor = replace(paper001_rotor(), unbalances=unbalances)
    dofs = np.arange(rotor.n_dof)
    reaction = unbalance_reaction(rotor, dofs, 9.81)
    rng = np.random.default_rng(3)
    for angle in (0.0, 1.1, -2.5, 4.0):
        qdd = rng.normal(size=rotor.n_dof)
        expected = 0.0
        for u in unbalances:
            psi = angle + u.phase
            x_dd, y_dd = qdd[6 * u.node], qdd[6 * u.node + 1]
            expected -= u.mass * u.radius * (y_dd * math.cos(psi) - x_dd * math.sin(psi) + 9.81 * math.sin(psi))
        assert reaction(0.0, angle, np.zeros(rotor.n_dof), qdd) == pytest.approx(expected, rel=1e-13)


def test_crack_must_match_the_rotor_element() -> None:
    rotor = paper001_rotor()
    al = rotor.shaft[0].material
    shaft = CrackedShaft(length=0.1, radius=0.03, material=al, depth_ratio=0.3, timoshenko=False)
    with pytest.raises(ValueError, match="intact element"):
        run_transient(rotor, ConstantSpeed(speed=10.0), 0.01, crack=ElementCrack(element=5,
                      model=make_crack_model("mayes", shaft)))  # fmt: skip


def test_crack_softens_the_rotor_static_sag() -> None:
    """Open crack at angle 0 (crack on the tension side) increases the sag; depth 0 gives the intact one."""
    rotor = paper001_rotor()
    opts = TransientOptions(time_step=1e-3)
    intact = run_transient(rotor, ConstantSpeed(speed=0.0), 0.002, options=opts)
    zero = run_transient(rotor, ConstantSpeed(speed=0.0), 0.002, options=opts, crack=paper001_crack("open", 0.0))
    cracked = run_transient(rotor, ConstantSpeed(speed=0.0), 0.002, options=opts, crack=paper001_crack("open"))
    np.testing.assert_allclose(zero.x[0], intact.x[0], rtol=1e-12)
    assert cracked.x[0, MID] > intact.x[0, MID] * (1.0 + 1e-4)


@pytest.mark.parametrize("phase", [0.0, 0.5 * math.pi], ids=["bow-X", "bow-Y"])
def test_residual_bow_on_rigid_supports_is_the_bow_shape(phase: float) -> None:
    """On (nearly) rigid supports a bowed shaft at rest carries no elastic load: it sits in its bow."""
    stiff = Bearing(kxx=1e13, kyy=1e13)
    rotor = replace(paper001_rotor(), bearings=((0, stiff), (12, stiff)))
    opts = TransientOptions(time_step=1e-3, gravity=0.0, bow_amplitude=1e-4, bow_phase=phase)
    res = run_transient(rotor, ConstantSpeed(speed=0.0), 0.002, outputs=TransientOutputs(nodes=(0, 3, MID)),
                        options=opts)  # fmt: skip
    along, across = (res.x, res.y) if phase == 0.0 else (res.y, res.x)
    # first bending mode of a pinned-pinned beam: sin(pi z / L); max 1e-4 at mid-span (1e-13/1e13 compliance)
    expected = 1e-4 * np.sin(np.pi * res.node_positions / 1.2)
    np.testing.assert_allclose(along[0], expected, rtol=0, atol=1e-4 * 2e-3)
    np.testing.assert_allclose(across[0], 0.0, atol=1e-12)


def test_rotor_file_crack_breathes_in_run_transient():
    """A rotor whose file has a [crack] runs with that crack breathing, exactly as with an explicit ElementCrack
    on the intact rotor (the frozen crack of ``assemble`` is not counted a second time)."""
    from rotorlab.io import load_rotor
    from rotorlab.models.fe_rotor import crack_model

    data = {
        "materials": {"steel": {"density": 7850.0, "youngs_modulus": 2.1e11, "poisson_ratio": 0.3}},
        "shaft": [{"length": 1.0, "outer_diameter": 0.05, "material": "steel", "elements": 6}],
        "disk": [{"position": 0.5, "mass": 10.0, "polar_inertia": 0.05, "diametral_inertia": 0.025}],
        "bearing": [{"position": 0.0, "kxx": 1e7, "kyy": 1e7}, {"position": 1.0, "kxx": 1e7, "kyy": 1e7}],
        "unbalance": [{"position": 0.5, "mass": 1e-3, "radius": 0.05}],
        "crack": {"position": 0.5, "depth_ratio": 0.3, "model": "mayes"},
    }
    cracked = load_rotor(data)
    drive = SpeedRamp(start_speed=0.0, end_speed=200.0, acceleration=400.0)
    options = TransientOptions(time_step=5e-4, n_modes=6)
    implicit = run_transient(cracked, drive, 0.2, options=options)
    explicit_crack = ElementCrack(element=cracked.crack.element, model=crack_model(cracked))
    intact = replace(cracked, crack=None)
    explicit = run_transient(intact, drive, 0.2, options=options, crack=explicit_crack)
    np.testing.assert_array_equal(implicit.x, explicit.x)
    healthy = run_transient(intact, drive, 0.2, options=options)
    assert np.abs(implicit.x - healthy.x).max() > 1e-3 * np.abs(healthy.x).max()
    with pytest.raises(ValueError, match="already has a crack"):
        run_transient(cracked, drive, 0.2, options=options, crack=explicit_crack)


#: Tabulated vs exact response-dependent crack in a run-up: the table's interpolation error (<= 5e-5 of the
#: crack's stiffness change, itself ~40 % of the element's bending stiffness) moves the response by a few
#: 1e-7 of its size over 300 steps (measured); 1e-5 also bounds any loss in the compiled loop's iteration,
#: while a missing crack (the intact rotor) differs by ~1e-3 at mid-span, which the last assertion checks.
TABLE_RUN_RTOL = 1e-5


def test_response_dependent_run_up_table_matches_exact_evaluation() -> None:
    """run_transient's compiled table loop vs the Python loop with the exact open-front crack."""
    from rotorlab.cracks.models import ResponseDependentCrack

    rotor = paper001_rotor()
    al = rotor.shaft[0].material
    shaft = CrackedShaft(length=0.1, radius=0.025, material=al, depth_ratio=0.3, crack_position=0.1,
                         timoshenko=False)  # fmt: skip
    drive = SpeedRamp(start_speed=150.0, end_speed=200.0, acceleration=150.0)
    opts = TransientOptions(time_step=1e-4, n_modes=8)
    out = TransientOutputs(nodes=(MID,))
    runs = [
        run_transient(rotor, drive, 0.03, outputs=out, options=opts,
                      crack=ElementCrack(element=MID - 1, model=ResponseDependentCrack(shaft=shaft, tabulated=t)))
        for t in (True, False)
    ]  # fmt: skip
    intact = run_transient(rotor, drive, 0.03, outputs=out, options=opts)
    assert all(r.success for r in runs) and runs[0].n_steps == runs[1].n_steps == 300
    assert runs[0].n_iterations > runs[0].n_steps and runs[1].n_iterations > runs[1].n_steps
    scale = np.abs(runs[1].x).max()
    np.testing.assert_allclose(runs[0].x, runs[1].x, rtol=0, atol=TABLE_RUN_RTOL * scale)
    assert np.abs(intact.x - runs[1].x).max() > 100 * TABLE_RUN_RTOL * scale


def test_crack_block_forms_are_exact() -> None:
    """The node-2 form of every library model and the trigonometric form of the angle-only ones are exact."""
    from rotorlab.analyses import transient as tr

    al = paper001_rotor().shaft[0].material
    flex = CrackedShaft(length=0.1, radius=0.025, material=al, depth_ratio=0.3, crack_position=0.1,
                        timoshenko=False)  # fmt: skip
    area = CrackedShaft(length=0.1, radius=0.025, material=al, depth_ratio=0.3, kind="area_moment",
                        timoshenko=False)  # fmt: skip
    g = flex.rigid_transfer
    for name in ("open", "mayes", "gasch", "weight_dominated", "response_dependent"):
        model = make_crack_model(name, area if name == "weight_dominated" else flex)
        assert tr._rigid_body_free(model)
        dk = np.asarray(model.stiffness_change(2.0, np.linspace(-1e-3, 1e-3, 12)))
        np.testing.assert_allclose(g.T @ dk[6:, 6:] @ g, dk, rtol=0, atol=1e-9 * np.abs(dk).max())
    angles = np.linspace(-3.0, 9.0, 37)
    for name, polynomial in (("open", True), ("mayes", True), ("weight_dominated", False)):
        model = make_crack_model(name, area if name == "weight_dominated" else flex)

        def batch(a: np.ndarray, m: object = model) -> np.ndarray:
            k = np.asarray(m.stiffness(a))  # type: ignore[attr-defined]
            return k[:, 6:, 6:] - np.asarray(m.intact_stiffness)[6:, 6:]  # type: ignore[attr-defined]

        fitted = tr._trigonometric_batch(batch)
        assert (fitted is not None) is polynomial
        if fitted is not None:
            exact = batch(angles)
            np.testing.assert_allclose(fitted(angles), exact, rtol=0, atol=1e-12 * np.abs(exact).max())
