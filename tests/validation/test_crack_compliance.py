"""Open-crack strip compliance against independent numbers.

Sources
-------
1. C.A. Papadopoulos, A.D. Dimarogonas, "Coupled longitudinal and bending vibrations of a rotating shaft with
   an open crack", J. Sound Vib. 117(1) (1987) 81-93, section 2 (the integrals, eq. (2.6)).
2. The team's physics reference, section 2: dimensionless table computed independently with scipy dblquad
   (printed to 5-6 significant digits), and the ROSS table ``ross/faults/data/PAPADOPOULOS.csv``
   (Papadopoulos, JSV 278 (2004) 1205-1211), which agrees with it for c55 and c15.
3. Second method in this package: adaptive ``dblquad`` in the original variables
   (:func:`rotorlab.cracks.compliance.strip_integrals_quad`) vs the Gauss-Legendre integrator in the
   ``x = R sin(theta)``, ``alpha = H lambda`` variables.
"""

from __future__ import annotations

import numpy as np
import pytest

from rotorlab.cracks import compliance as cc

pytestmark = pytest.mark.validation

#: The reference table prints 5 decimals (6 for the mode II/III columns): half a unit of the last printed
#: digit, plus 1e-6 for its own dblquad accuracy (1e-9 relative of entries <= 8).
TABLE_ATOL = np.array([5e-6, 5e-6, 5e-6, 5e-6, 5e-7, 5e-7, 5e-6]) + 1e-6
#: dblquad is asked for 1e-10 relative; the Gauss rule converges to ~1e-15 (module constants).
QUAD_RTOL = 1e-9

# a/D: (c11, c15, c44, c55, (2/pi) int FII^2, (2/pi) int FIII^2, c66 at nu = 0.3), physics.md section 2
TABLE = {
    0.05: (0.00193, 0.00733, 0.00085, 0.02777, 0.001892, 0.001503, 0.00856),
    0.10: (0.01124, 0.04030, 0.00950, 0.14461, 0.010597, 0.008431, 0.04787),
    0.20: (0.07085, 0.22599, 0.10904, 0.72488, 0.058971, 0.047100, 0.26585),
    0.30: (0.23508, 0.66248, 0.49402, 1.89220, 0.160881, 0.129208, 0.72528),
    0.40: (0.63602, 1.57001, 1.65513, 3.97355, 0.330455, 0.266911, 1.49046),
    0.50: (1.64573, 3.50479, 5.26635, 7.79039, 0.588365, 0.476908, 2.65084),
}


@pytest.mark.parametrize("depth", sorted(TABLE), ids=[f"a/D={d}" for d in sorted(TABLE)])
def test_strip_integrals_match_reference_table(depth: float) -> None:
    i = cc.strip_integrals(depth)
    nu = 0.3
    c66 = i[8] + i[11] / (1.0 - nu)  # c66 E R^3 / (1 - nu^2)
    ours = (i[0], i[2], i[3], i[5], i[6], i[9], c66)
    ref = np.array(TABLE[depth])
    np.testing.assert_array_less(np.abs(np.array(ours) - ref), TABLE_ATOL)


@pytest.mark.parametrize("depth", [0.05, 0.23, 0.37, 0.48])
def test_gauss_integrator_matches_adaptive_dblquad(depth: float) -> None:
    """Two quadratures in different variables agree (a/D = 0.5 itself is checked against the table:
    dblquad reports round-off there because the strip height vanishes at the front ends)."""
    gauss = cc.strip_integrals(depth)
    quad = cc.strip_integrals_quad(depth)
    even = list(cc._EVEN)
    np.testing.assert_allclose(gauss[even], quad[even], rtol=QUAD_RTOL, atol=0.0)
    # odd integrands: dblquad over the symmetric front returns (numerically) zero
    assert np.all(np.abs(quad[list(cc.ODD_INTEGRALS)]) <= 1e-12 * np.max(np.abs(quad)))


def test_ross_c55_c15_at_a_over_r_one() -> None:
    """ROSS PAPADOPOULOS.csv at a/R = 1.00 prints c55 = 7.79039 and c15 = 3.50479 (6 digits)."""
    i = cc.strip_integrals(0.5)
    assert abs(i[5] - 7.79039) < 5e-6
    assert abs(i[2] - 3.50479) < 5e-6


def test_ross_c44_is_the_one_sided_half() -> None:
    """ROSS c44 (2.63318 at a/R = 1) integrates x >= 0 only: our half-front integral must equal it."""
    half = cc.strip_integrals(0.5, x_lo=0.0)
    assert abs(half[3] - 2.63318) < 5e-6
    whole = cc.strip_integrals(0.5)
    assert half[3] == pytest.approx(0.5 * whole[3], rel=1e-13)
