"""Loads of the FE rotor's transient run: unbalance, gravity (shaft and disc weight), residual bow.

All loads are built on the retained DOFs (``dofs``: indices into the global FE vector) and returned as one
vectorised callable ``F(t, angle, speed, acceleration) -> (m, n_kept)`` for the integrator.

* Unbalance ``m e`` at node ``i`` and angle ``theta`` from the shaft reference (angle ``psi = phi + theta``):
  ``F_X = m e (phi'^2 cos psi + phi'' sin psi)``, ``F_Y = m e (phi'^2 sin psi - phi'' cos psi)`` (the second
  term is the angular-acceleration load; physics reference section 3).
* Gravity along +X: ``M_w a_g`` with ``a_g = g`` in every ``ux`` (and pedestal X) DOF and ``M_w`` the mass of
  shaft, discs and pedestals (fluid added mass has no weight), as in ``rotorlab.analyses.static``.
* Residual bow ``b(z)`` (stress-free shape of the shaft, fixed in the rotating frame): the elastic force is
  ``K_shaft (q - b(phi))``, i.e. a load ``K_shaft b(phi) = cos(phi) K_shaft b_c + sin(phi) K_shaft b_s``
  where ``b_c`` is the bow in the X-Z plane and ``b_s`` the same shape turned by 90 degrees to the Y-Z plane.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import numpy.typing as npt
import scipy.linalg as sla

from rotorlab.integrate.system import AngleReaction, LoadFunction
from rotorlab.models.fe_rotor import FERotor, assemble, gravity_load

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]


def first_bending_shape(mass: FloatArray, stiffness: FloatArray, n_nodes: int) -> FloatArray:
    """First bending mode in the X-Z plane, global vector with max ``|ux| = 1`` [-] (ux and ry only).

    Solved on the planar (ux, ry) DOFs of the non-rotating rotor; rigid-body modes (zero frequency) skipped.
    """
    nodes = np.arange(n_nodes)
    plane = np.sort(np.concatenate([6 * nodes, 6 * nodes + 4]))
    k = stiffness[np.ix_(plane, plane)]
    m = mass[np.ix_(plane, plane)]
    lam, vec = sla.eigh(k, m)
    first = int(np.argmax(lam > 1e-10 * max(float(lam.max()), 1.0)))  # skip rigid-body modes (rounding-level)
    shape = np.zeros(mass.shape[0])
    shape[plane] = vec[:, first]
    ux = shape[0 : 6 * n_nodes : 6]
    return np.asarray(shape / ux[np.argmax(np.abs(ux))], dtype=np.float64)


def _turn_90(shape: FloatArray, n_nodes: int) -> FloatArray:
    """The X-Z plane shape (ux, ry) turned to the Y-Z plane: uy = ux, rx = -ry."""
    out = np.zeros_like(shape)
    out[1 : 6 * n_nodes : 6] = shape[0 : 6 * n_nodes : 6]
    out[3 : 6 * n_nodes : 6] = -shape[4 : 6 * n_nodes : 6]
    return out


def bow_loads(rotor: FERotor, amplitude: float, phase: float) -> tuple[FloatArray, FloatArray]:
    """Load vectors ``(f_c, f_s)`` [N, N m] with bow load ``cos(phi) f_c + sin(phi) f_s``.

    The bow is the first bending mode of the rotor scaled to ``amplitude`` [m] (largest lateral offset),
    its high point at ``phase`` [rad] from the shaft reference.
    """
    n = rotor.n_dof
    system = assemble(rotor)
    shape = amplitude * first_bending_shape(system.mass, system.stiffness, rotor.n_nodes)
    k_shaft = np.zeros((n, n))
    bare = assemble(replace(rotor, bearings=(), disks=(), fluid=()))
    k_shaft[: bare.stiffness.shape[0], : bare.stiffness.shape[0]] = bare.stiffness
    b_x, b_y = shape, _turn_90(shape, rotor.n_nodes)
    # b(phi) = cos(phi + phase) b_x + sin(phi + phase) b_y
    c, s = math.cos(phase), math.sin(phase)
    f_x, f_y = k_shaft @ b_x, k_shaft @ b_y
    return c * f_x + s * f_y, c * f_y - s * f_x


def make_load(rotor: FERotor, dofs: IntArray, gravity: float, bow: tuple[float, float]) -> LoadFunction:
    """Vectorised load ``F(t, angle, speed, acceleration)`` on the retained DOFs ``dofs``."""
    pos = {int(d): i for i, d in enumerate(dofs)}
    f_static = gravity_load(rotor, gravity)[dofs] if gravity != 0.0 else np.zeros(dofs.size)
    f_c, f_s = bow_loads(rotor, *bow) if bow[0] != 0.0 else (np.zeros(rotor.n_dof), np.zeros(rotor.n_dof))
    f_c, f_s = f_c[dofs], f_s[dofs]
    unb = [(pos[6 * u.node], pos[6 * u.node + 1], u.mass * u.radius, u.phase) for u in rotor.unbalances]

    def load(t: FloatArray, angle: FloatArray, speed: FloatArray, acc: FloatArray) -> FloatArray:
        out = np.empty((np.size(t), dofs.size))
        out[:] = f_static
        if bow[0] != 0.0:
            out += np.cos(angle)[:, None] * f_c + np.sin(angle)[:, None] * f_s
        w2 = speed**2
        for ix, iy, me, theta in unb:
            c, s = np.cos(angle + theta), np.sin(angle + theta)
            out[:, ix] += me * (w2 * c + acc * s)
            out[:, iy] += me * (w2 * s - acc * c)
        return out

    return load


def unbalance_reaction(rotor: FERotor, dofs: IntArray, gravity: float) -> AngleReaction:
    """Generalised torque of the unbalances on the spin ``Q(t, angle, q, q'')`` [N m] (Lagrange).

    ``Q = -sum m e [(Y'' cos psi - X'' sin psi) + g sin psi]`` with ``psi = phi + theta`` (gravity along +X).
    Expanding ``cos psi``, ``sin psi`` by the addition theorems gives the :class:`AngleReaction` form
    ``cos(phi) (s_c . q'' + k_c) + sin(phi) (s_s . q'' + k_s)``:
    ``s_c = -m e (cos theta e_Y - sin theta e_X)``, ``k_c = -m e g sin theta``,
    ``s_s = m e (sin theta e_Y + cos theta e_X)``, ``k_s = -m e g cos theta``.
    """
    pos = {int(d): i for i, d in enumerate(dofs)}
    shapes, constants = np.zeros((2, dofs.size)), np.zeros(2)
    for u in rotor.unbalances:
        ix, iy, me = pos[6 * u.node], pos[6 * u.node + 1], u.mass * u.radius
        c, s = math.cos(u.phase), math.sin(u.phase)
        shapes[0, iy] -= me * c
        shapes[0, ix] += me * s
        shapes[1, iy] += me * s
        shapes[1, ix] += me * c
        constants -= me * gravity * np.array([s, c])
    return AngleReaction(shapes=shapes, constants=constants)
