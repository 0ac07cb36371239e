"""Harmonic balance of the breathing (Mayes) crack vs long transient runs; sub-critical resonances.

Independent method: the HHT/Newmark time integration of ``run_transient`` at constant speed (started from the
static sag, run for 4 s = 13 decay times of the first mode), with the 0X..3X content extracted by a
least-squares fit of cos/sin of the shaft angle over the last 10 revolutions. Known result checked
(Al-Shudeifat & Butcher, J. Sound Vib. 330 (2011) 526-544; Gasch 1993): the breathing crack under gravity
gives sub-critical resonances of the 2X and 3X components at 1/2 and 1/3 of the critical speed.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from tests.unit.test_transient import MID, paper001_crack, paper001_rotor

from rotorlab.analyses.drives import ConstantSpeed
from rotorlab.analyses.harmonic import run_harmonic_balance, run_unbalance_response
from rotorlab.analyses.transient import TransientOptions, TransientOutputs, run_transient

pytestmark = pytest.mark.validation

# Measured HB-vs-transient differences at 83 and 120 rad/s: 0X 1e-7, 1X 3e-5, 2X 1.7e-3, 3X 6e-3 (the 3X is
# 1e-4 of the 1X, so the transient's residual decay and its O((k W h)^2) phase error weigh more there).
RTOL = {0: 1e-5, 1: 1e-3, 2: 1e-2, 3: 2e-2}
# The sub-resonance peak lies within the sweep resolution (2 %) plus the small shift of the crack-softened
# critical (< 0.5 %); 3 % bounds both. H = 8: converged (H = 10 agrees to 1e-7; see run_harmonic_balance).
SUBCRITICAL_RTOL = 3e-2


def _transient_harmonics(speed: float) -> list[complex]:
    res = run_transient(
        paper001_rotor(), ConstantSpeed(speed=speed), 4.0, outputs=TransientOutputs(nodes=(MID,)),
        options=TransientOptions(time_step=1e-4), crack=paper001_crack("mayes"),
    )  # fmt: skip
    assert res.success
    sel = res.t > res.t[-1] - 10 * 2 * math.pi / speed
    ph = res.angle[sel]
    basis = np.stack([np.ones(sel.sum())] + [f(k * ph) for k in (1, 2, 3) for f in (np.cos, np.sin)], axis=1)
    c, *_ = np.linalg.lstsq(basis, res.x[sel, 0], rcond=None)
    return [complex(c[0])] + [complex(c[2 * k - 1] - 1j * c[2 * k]) for k in (1, 2, 3)]


@pytest.mark.parametrize("speed", [83.0, 120.0], ids=lambda w: f"W={w}")
def test_harmonic_balance_matches_long_transient(speed: float) -> None:
    hb = run_harmonic_balance(paper001_rotor(), paper001_crack("mayes"), [speed], n_harmonics=8)
    tr = _transient_harmonics(speed)
    for k in range(4):
        assert hb.x[0, k, MID] == pytest.approx(tr[k], rel=RTOL[k]), f"{k}X"


@pytest.mark.parametrize(("order", "label"), [(2, "2X at 1/2"), (3, "3X at 1/3")], ids=["2X", "3X"])
def test_subcritical_resonances(order: int, label: str) -> None:
    rotor = paper001_rotor()
    grid = np.linspace(20.0, 300.0, 2801)
    critical = float(grid[np.argmax(np.abs(run_unbalance_response(rotor, grid).x[:, MID]))])
    speeds = critical / order * np.linspace(0.88, 1.12, 13)
    hb = run_harmonic_balance(rotor, paper001_crack("mayes"), speeds, n_harmonics=8)
    amp = np.abs(hb.x[:, order, MID])
    peak = float(speeds[np.argmax(amp)])
    assert peak == pytest.approx(critical / order, rel=SUBCRITICAL_RTOL), label
    assert amp.max() > 5.0 * min(amp[0], amp[-1])  # a resonance, not a slope
