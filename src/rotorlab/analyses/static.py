"""Static deflection of an FE rotor under its own weight (the sag that drives crack breathing).

Solves ``K q = M g`` with gravity along +X (CONTRIBUTING.md frames), i.e. the load vector is the mass matrix
applied to a uniform acceleration ``g`` in every ``ux`` DOF (consistent loads of the shaft, disks, pedestals
and fluid added mass are excluded: added mass carries no weight). The axial and torsional rigid-body DOFs of
node 0 are held (``uz``, ``rz``); gravity is lateral, so these restraints carry no load.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import scipy.linalg

from rotorlab.models.fe_rotor import FERotor, assemble, gravity_load

__all__ = ["StaticResult", "run_static", "STANDARD_GRAVITY"]

FloatArray = npt.NDArray[np.float64]

STANDARD_GRAVITY = 9.80665
"""Standard acceleration of gravity [m/s^2]."""


@dataclass(frozen=True, slots=True, kw_only=True)
class StaticResult:
    """Gravity sag.

    Attributes
    ----------
    node_positions : ndarray, shape (n_nodes,)
        Axial node coordinates [m].
    displacements : ndarray, shape (n_nodes, 6)
        Nodal (ux, uy, uz, rx, ry, rz) [m, rad].
    bearing_forces : ndarray, shape (n_bearings, 2)
        Force of each bearing on the shaft (X, Y) [N]; their X sum balances the weight.
    weight : float
        Total weight of shaft, disks and pedestals [N].
    """

    node_positions: FloatArray
    displacements: FloatArray
    bearing_forces: FloatArray
    weight: float

    @property
    def max_deflection(self) -> float:
        """Largest lateral deflection magnitude [m]."""
        return float(np.max(np.hypot(self.displacements[:, 0], self.displacements[:, 1])))


def run_static(rotor: FERotor, *, gravity: float = STANDARD_GRAVITY) -> StaticResult:
    """Deflection under gravity along +X.

    Parameters
    ----------
    rotor : FERotor
        The model; its bearings must restrain lateral rigid-body motion.
    gravity : float
        Acceleration of gravity [m/s^2].

    Returns
    -------
    StaticResult
    """
    system = assemble(rotor)
    n = rotor.n_dof
    load = gravity_load(rotor, gravity)
    free = np.setdiff1d(np.arange(n), np.union1d([2, 5], system.constrained))
    k_free = system.stiffness[np.ix_(free, free)]
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", scipy.linalg.LinAlgWarning)
            q_free = scipy.linalg.solve(k_free, load[free], assume_a="sym")
    except (np.linalg.LinAlgError, scipy.linalg.LinAlgWarning) as exc:
        raise ValueError("run_static: the bearings do not restrain the rotor laterally (K is singular)") from exc
    q = np.zeros(n)
    q[free] = q_free
    forces = []
    ped_k = 0
    for node, b in rotor.bearings:
        u = q[6 * node : 6 * node + 2]
        if b.has_pedestal:
            u = u - q[6 * rotor.n_nodes + 2 * ped_k : 6 * rotor.n_nodes + 2 * ped_k + 2]
            ped_k += 1
        forces.append(-b.lateral_stiffness() @ u)
    return StaticResult(
        node_positions=system.node_positions,
        displacements=q[: 6 * rotor.n_nodes].reshape(-1, 6).copy(),
        bearing_forces=np.array(forces).reshape(-1, 2),
        weight=float(np.sum(load)),
    )
