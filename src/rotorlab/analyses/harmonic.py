r"""Steady harmonic (synchronous) response of a linear rotor versus spin speed: Bode and polar data.

For a force :math:`F(t) = \mathrm{Re}\{\hat F(\Omega)\, e^{i\Omega t}\}` the steady response of
:math:`M\ddot q + (C + \Omega G)\dot q + K q = F` is :math:`q = \mathrm{Re}\{\hat q\, e^{i\Omega t}\}` with

.. math:: \left[K - \Omega^2 M + i\Omega (C + \Omega G)\right] \hat q = \hat F(\Omega).

An unbalance ``m e`` at angle ``theta`` (shaft angle ``Omega t``) gives, on its node's X and Y DOFs,
:math:`\hat F_X = m e \Omega^2 e^{i\theta}`, :math:`\hat F_Y = -i\, m e \Omega^2 e^{i\theta}` (forward whirl).
Amplitude ``|q_hat|`` [m] and phase ``arg q_hat`` [rad] (the response leads the angle-0 reference by it; a
lag is negative) at every DOF are returned for all speeds at once. Memory: the sweep writes into one
preallocated ``(s, k)`` output of the ``k`` requested DOFs and keeps no per-speed ``n x n`` (direct) or
``(s, 2n)`` (modal) temporaries (``run_unbalance_response`` asks only for the nodes' X and Y).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from rotorlab.analyses.static import STANDARD_GRAVITY
from rotorlab.analyses.transient import ElementCrack, _full_model
from rotorlab.integrate.system import SecondOrderSystem
from rotorlab.models.fe_rotor import FERotor, assemble, gravity_load

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]


@dataclass(frozen=True, slots=True, kw_only=True)
class HarmonicResult:
    """Steady synchronous response versus speed.

    Attributes
    ----------
    speeds : ndarray, shape (s,)
        Spin speeds [rad/s].
    response : ndarray of complex, shape (s, n)
        Complex amplitude ``q_hat`` at every DOF [m, rad]; ``q(t) = Re(q_hat exp(i speed t))``.
    """

    speeds: FloatArray
    response: ComplexArray

    @property
    def amplitude(self) -> FloatArray:
        """Amplitude ``|q_hat|`` [m, rad], shape (s, n)."""
        return np.abs(self.response)

    @property
    def phase(self) -> FloatArray:
        """Phase ``arg q_hat`` [rad] in ``(-pi, pi]``, shape (s, n)."""
        return np.angle(self.response)

    def whirl_radius(self, dof_x: int, dof_y: int) -> FloatArray:
        """Semi-major axis of the elliptic orbit of the (X, Y) DOF pair [m], shape (s,)."""
        zx, zy = self.response[:, dof_x], self.response[:, dof_y]
        forward = 0.5 * np.abs(zx - 1j * zy)
        backward = 0.5 * np.abs(zx + 1j * zy)
        return np.asarray(forward + backward, dtype=np.float64)


def unbalance_force(n: int, dof_x: int, dof_y: int, mass_radius: float, phase: float = 0.0) -> ComplexArray:
    """Complex force per unit speed squared of an unbalance [N s^2 = kg m].

    Parameters
    ----------
    n : int
        Number of DOFs.
    dof_x, dof_y : int
        Global indices of the node's X and Y translations.
    mass_radius : float
        Unbalance ``m e`` [kg m].
    phase : float
        Angle of the unbalance from the shaft's angle-0 reference [rad].
    """
    if not np.isfinite(mass_radius):
        raise ValueError(f"mass_radius must be finite [kg m], got {mass_radius!r}")
    f = np.zeros(n, dtype=np.complex128)
    f[dof_x] += mass_radius * np.exp(1j * phase)
    f[dof_y] += -1j * mass_radius * np.exp(1j * phase)
    return f


def harmonic_response(
    system: SecondOrderSystem,
    speeds: npt.ArrayLike,
    force: npt.ArrayLike,
    *,
    scale_with_speed_squared: bool = True,
    method: str = "direct",
) -> HarmonicResult:
    """Steady synchronous response at each speed (linear system; the local block of ``system`` is ignored).

    Parameters
    ----------
    system : SecondOrderSystem
        Linear rotor ``M, C, G, K``.
    speeds : array_like, shape (s,)
        Spin speeds [rad/s].
    force : array_like of complex, shape (n,)
        ``F_hat`` [N] or, with ``scale_with_speed_squared``, ``F_hat / speed^2`` [kg m] (unbalance).
    scale_with_speed_squared : bool
        Multiply ``force`` by ``speed^2`` (unbalance forcing).
    method : {"direct", "modal"}
        ``"direct"``: one LU solve per speed. ``"modal"``: one eigendecomposition of the
        linearised pencil, then a modal sum per speed (much faster for many speeds; agrees with
        ``"direct"`` to ~1e-10 relative on well-conditioned rotors, see tests/unit/test_transient_harmonic.py).

    Returns
    -------
    HarmonicResult
        Complex amplitudes at every DOF.
    """
    w = np.atleast_1d(np.asarray(speeds, dtype=np.float64))
    f = np.asarray(force, dtype=np.complex128)
    if w.ndim != 1 or not np.all(np.isfinite(w)):
        raise ValueError("speeds must be a finite 1-D array [rad/s]")
    if f.shape != (system.n,):
        raise ValueError(f"force must have shape ({system.n},), got {f.shape}")
    if method not in ("direct", "modal"):
        raise ValueError(f"method must be 'direct' or 'modal', got {method!r}")
    return HarmonicResult(speeds=w, response=_sweep(system, w, f, scale_with_speed_squared, None, method))


def _sweep(
    system: SecondOrderSystem,
    w: FloatArray,
    f: ComplexArray,
    squared: bool,
    rows: npt.NDArray[np.intp] | None,
    method: str,
) -> ComplexArray:
    """Complex response ``(s, k)`` at the DOFs ``rows`` (all if None) of :func:`harmonic_response`."""
    if method not in ("direct", "modal"):
        raise ValueError(f"method must be 'direct' or 'modal', got {method!r}")
    sel = np.arange(system.n, dtype=np.intp) if rows is None else rows
    if method == "modal":
        return _modal_sweep(system, w, f, squared, sel)
    return _direct_sweep(system, w, f, squared, sel)


def _direct_sweep(
    system: SecondOrderSystem, w: FloatArray, f: ComplexArray, squared: bool, rows: npt.NDArray[np.intp]
) -> ComplexArray:
    """One LU solve per speed (one ``n x n`` complex work matrix, refilled in place)."""
    n = system.n
    out = np.empty((w.size, rows.size), dtype=np.complex128)
    m, k, c = system.mass, system.stiffness, system.damping_matrix
    g = system.gyroscopic
    dyn = np.empty((n, n), dtype=np.complex128)
    re, im = dyn.real, dyn.imag
    for i, speed in enumerate(w):
        np.multiply(m, -(speed**2), out=re)  # K - W^2 M
        re += k
        if g is None:
            np.multiply(c, speed, out=im)  # W (C + W G)
        else:
            np.multiply(g, speed, out=im)
            im += c
            im *= speed
        q = np.linalg.solve(dyn, f)
        out[i] = q[rows] * (speed**2 if squared else 1.0)
    return out


#: Speeds per block of the modal sum: bounds its ``(block, 2 n)`` complex work array.
_MODAL_BLOCK = 64


def _modal_sweep(
    system: SecondOrderSystem, w: FloatArray, f: ComplexArray, squared: bool, rows: npt.NDArray[np.intp]
) -> ComplexArray:
    """Same solve through one eigendecomposition of the speed-linearised pencil (no solve per speed).

    ``K + i W C - W^2 (M - i G)`` is quadratic in the speed ``W``; with ``p = W q`` it becomes ``A - W B`` with
    ``A = [[K, 0], [0, I]]``, ``B = [[-i C, M - i G], [I, 0]]``, and ``B^-1 = [[0, I], [P, i P C]]`` with
    ``P = (M - i G)^-1``, so ``B^-1 A = [[0, I], [P K, i P C]]`` and ``B^-1 [F; 0] = [0; P F]`` come from one
    ``n x n`` solve. With ``B^-1 A = V diag(lam) V^-1``, ``q_d = sum_j V_dj c_j / (lam_j - W)`` with
    ``c = V^-1 [0; P F]``: one ``2n`` eigenproblem, then ``O(n k)`` per speed for the ``k`` requested DOFs,
    summed in blocks of speeds (no ``(s, 2n)`` or ``(s, n)`` temporary).
    """
    n = system.n
    mg = system.mass.astype(np.complex128)
    if system.gyroscopic is not None:
        mg.imag -= system.gyroscopic
    rhs = np.empty((n, 2 * n + 1), dtype=np.complex128)
    rhs[:, :n] = system.stiffness
    rhs[:, n : 2 * n] = 1j * system.damping_matrix
    rhs[:, 2 * n] = f
    sol = np.linalg.solve(mg, rhs)  # [P K, i P C, P F]
    del mg, rhs
    pencil = np.zeros((2 * n, 2 * n), dtype=np.complex128)
    pencil[n:] = sol[:, : 2 * n]
    pf = sol[:, 2 * n].copy()
    del sol
    pencil[np.arange(n), np.arange(n, 2 * n)] = 1.0
    lam, vec = np.linalg.eig(pencil)
    del pencil
    y = np.zeros(2 * n, dtype=np.complex128)
    y[n:] = pf
    coef = np.linalg.solve(vec, y)
    weights = vec[rows].T * coef[:, None]  # (2n, k): V_dj c_j
    del vec
    out = np.empty((w.size, rows.size), dtype=np.complex128)  # allocated once the 2n x 2n matrices are freed
    # lam_j - W_i for a block of speeds as the product [1, -W_i] @ [lam; 1] (exact: products with 1), then an
    # elementwise reciprocal: a broadcast column or a real operand in a ufunc would make numpy allocate
    # iteration buffers of ~0.1-0.2 MB per call (measured with tracemalloc)
    m = min(_MODAL_BLOCK, w.size)
    block, left, right = (np.empty(shape, dtype=np.complex128) for shape in ((m, 2 * n), (m, 2), (2, 2 * n)))
    right[0], right[1] = lam, 1.0
    left[:, 0] = 1.0
    scale = (w**2 if squared else np.ones_like(w)).astype(np.complex128)
    for b in range(0, w.size, _MODAL_BLOCK):
        e = min(b + _MODAL_BLOCK, w.size)
        t, o = block[: e - b], out[b:e]
        left[: e - b, 1] = -w[b:e]
        np.matmul(left[: e - b], right, out=t)
        np.reciprocal(t, out=t)
        np.matmul(t, weights, out=o)
        np.multiply(o, scale[b:e, None], out=o)
    return out


def static_response(system: SecondOrderSystem, force: npt.ArrayLike) -> FloatArray:
    """Static displacement ``K^-1 F`` [m, rad] under a constant load (gravity) [N]."""
    f = np.asarray(force, dtype=np.float64)
    return np.asarray(np.linalg.solve(system.stiffness, f), dtype=np.float64)


@dataclass(frozen=True, slots=True, kw_only=True)
class UnbalanceResponseResult:
    """Steady unbalance response of an FE rotor at every node (Bode and polar data).

    Attributes
    ----------
    speeds : ndarray, shape (s,)
        Spin speeds [rad/s].
    node_positions : ndarray, shape (n_nodes,)
        Axial node coordinates [m].
    x, y : ndarray of complex, shape (s, n_nodes)
        Complex amplitudes of the X and Y displacements [m]: ``X(t) = Re(x exp(i speed t))``.
    """

    speeds: FloatArray
    node_positions: FloatArray
    x: ComplexArray
    y: ComplexArray

    def amplitude(self, direction: str = "x") -> FloatArray:
        """Amplitude [m] of the ``"x"`` or ``"y"`` displacement, shape (s, n_nodes)."""
        return np.abs(self.x if direction == "x" else self.y)

    def phase(self, direction: str = "x") -> FloatArray:
        """Phase [rad] of the ``"x"`` or ``"y"`` displacement, shape (s, n_nodes)."""
        return np.angle(self.x if direction == "x" else self.y)

    @property
    def whirl_radius(self) -> FloatArray:
        """Semi-major axis of the orbit at every node [m], shape (s, n_nodes)."""
        return np.asarray(0.5 * (np.abs(self.x - 1j * self.y) + np.abs(self.x + 1j * self.y)), dtype=np.float64)


def run_unbalance_response(rotor: FERotor, speeds: npt.ArrayLike, *, method: str = "modal") -> UnbalanceResponseResult:
    """Steady response of an FE rotor to its unbalances (``rotor.unbalances``) at each speed.

    Solved on the lateral DOF family (the elements do not couple it with axial and torsional motion).

    Parameters
    ----------
    rotor : FERotor
        The model.
    speeds : array_like, shape (s,)
        Spin speeds [rad/s].
    method : {"modal", "direct"}
        Solution method of :func:`harmonic_response`.
    """
    fe = assemble(rotor)
    lat = fe.families["lateral"].astype(np.intp)
    ix = np.ix_(lat, lat)
    system = SecondOrderSystem(
        mass=fe.mass[ix], stiffness=fe.stiffness[ix], damping=fe.damping[ix], gyroscopic=fe.gyroscopic[ix]
    )
    node_positions = fe.node_positions
    del fe, ix  # the full 6-DOF-per-node matrices are not needed during the sweep
    pos = {int(d): i for i, d in enumerate(lat)}
    force = np.zeros(lat.size, dtype=np.complex128)
    for u in rotor.unbalances:
        force += unbalance_force(lat.size, pos[6 * u.node], pos[6 * u.node + 1], u.mass * u.radius, u.phase)
    w = np.atleast_1d(np.asarray(speeds, dtype=np.float64))
    if w.ndim != 1 or not np.all(np.isfinite(w)):
        raise ValueError("speeds must be a finite 1-D array [rad/s]")
    ix_x = np.array([pos[6 * i] for i in range(rotor.n_nodes)], dtype=np.intp)
    out = _sweep(system, w, force, True, np.concatenate([ix_x, ix_x + 1]), method)
    nn = rotor.n_nodes
    return UnbalanceResponseResult(speeds=w, node_positions=node_positions, x=out[:, :nn], y=out[:, nn:])


@dataclass(frozen=True, slots=True, kw_only=True)
class HarmonicBalanceResult:
    """Periodic response of a rotor with an angle-dependent (breathing) crack, per harmonic of the speed.

    Attributes
    ----------
    speeds : ndarray, shape (s,)
        Spin speeds [rad/s].
    harmonics : ndarray of int, shape (H + 1,)
        Orders ``k = 0 .. H`` (0: static part, 1: 1X, 2: 2X, ...).
    node_positions : ndarray, shape (n_nodes,)
        Axial node coordinates [m].
    x, y : ndarray of complex, shape (s, H + 1, n_nodes)
        ``X(t) = Re sum_k x[:, k] exp(i k speed t)`` [m] (shaft angle ``speed * t``); ``|x[:, k]|`` is the kX
        amplitude and ``angle(x[:, k])`` its phase [rad].
    """

    speeds: FloatArray
    harmonics: npt.NDArray[np.intp]
    node_positions: FloatArray
    x: ComplexArray
    y: ComplexArray


def _stiffness_harmonics(batch: object, n_samples: int, max_order: int) -> ComplexArray:
    """Fourier coefficients ``D_m`` (m = -max_order .. max_order) of the local block ``dK(angle)``."""
    theta = 2.0 * np.pi * np.arange(n_samples) / n_samples
    samples = np.asarray(batch(theta))  # type: ignore[operator]
    m = np.arange(-max_order, max_order + 1)
    return np.asarray(np.einsum("mj,jab->mab", np.exp(-1j * np.outer(m, theta)), samples) / n_samples)


def _hb_matrix(system: SecondOrderSystem, d_m: ComplexArray, speed: float, h: int) -> ComplexArray:
    """Block matrix of the harmonic-balance equations for orders -h..h."""
    n = system.n
    lm = system.local_map
    assert lm is not None
    g = np.zeros((n, n)) if system.gyroscopic is None else system.gyroscopic
    size = 2 * h + 1
    a = np.zeros((size * n, size * n), dtype=np.complex128)
    mid = (d_m.shape[0] - 1) // 2
    for i, k in enumerate(range(-h, h + 1)):
        w = k * speed
        a[i * n : (i + 1) * n, i * n : (i + 1) * n] = (
            system.stiffness - w**2 * system.mass + 1j * w * (system.damping_matrix + speed * g)
        )
        for j, el in enumerate(range(-h, h + 1)):
            if abs(k - el) <= mid:
                a[i * n : (i + 1) * n, j * n : (j + 1) * n] += lm.T @ d_m[mid + k - el] @ lm
    return a


def run_harmonic_balance(
    rotor: FERotor,
    crack: ElementCrack,
    speeds: npt.ArrayLike,
    *,
    n_harmonics: int = 8,
    gravity: float = STANDARD_GRAVITY,
) -> HarmonicBalanceResult:
    """Steady periodic response with a breathing crack by harmonic balance (linear periodic system).

    With an angle-only breathing model the stiffness is ``K + L^T dK(speed t) L``, a trigonometric polynomial
    of the angle (Mayes: orders <= 3, physics reference 1b), so the periodic response to gravity (0X) and
    unbalance (1X) is ``q = sum_{|k|<=H} q_k exp(i k speed t)`` with
    ``[K - (k W)^2 M + i k W (C + W G)] q_k + sum_m L^T D_m L q_{k-m} = F_k``, solved as one linear system per
    speed. ``dK`` is sampled at 64 angles (exact for orders < 32). Truncation: on the paper 001 rotor with a
    Mayes crack (a/D = 0.3) ``H = 8`` and ``H = 10`` agree to 1e-7 at the 2X and 3X sub-resonances, while
    ``H = 6`` shows a spurious truncation peak just below ``W_c / 2`` (7 % too high); hence the default 8.

    Parameters
    ----------
    rotor : FERotor
        The model with its unbalances.
    crack : ElementCrack
        Angle-only breathing crack (not response-dependent).
    speeds : array_like, shape (s,)
        Spin speeds [rad/s].
    n_harmonics : int
        Truncation order ``H``.
    gravity : float
        Acceleration of gravity along +X [m/s^2].

    References
    ----------
    M. A. Al-Shudeifat, E. A. Butcher, J. Sound Vib. 330 (2011) 526-544 (harmonic balance of the breathing
    crack; sub-critical resonances at 1/2 and 1/3 of the critical speed).
    """
    if crack.model.response_dependent:
        raise ValueError("run_harmonic_balance needs an angle-only crack model (not response_dependent)")
    if n_harmonics < 1:
        raise ValueError(f"n_harmonics must be >= 1, got {n_harmonics!r}")
    model = _full_model(rotor, crack)
    system, dofs, h = model.system, model.dofs, n_harmonics
    d_m = _stiffness_harmonics(system.local_stiffness_batch, 64, 2 * h)
    pos = {int(d): i for i, d in enumerate(dofs)}
    f_g = gravity_load(rotor, gravity)[dofs]
    w = np.atleast_1d(np.asarray(speeds, dtype=np.float64))
    n = system.n
    out = np.empty((w.size, h + 1, n), dtype=np.complex128)
    for s_i, speed in enumerate(w):
        rhs = np.zeros((2 * h + 1, n), dtype=np.complex128)
        rhs[h] = f_g
        for u in rotor.unbalances:
            amp = 0.5 * u.mass * u.radius * speed**2 * np.exp(1j * u.phase)
            rhs[h + 1, pos[6 * u.node]] += amp
            rhs[h + 1, pos[6 * u.node + 1]] += -1j * amp
        rhs[h - 1] = np.conj(rhs[h + 1])
        q = np.linalg.solve(_hb_matrix(system, d_m, float(speed), h), rhs.ravel()).reshape(2 * h + 1, n)
        out[s_i, 0] = q[h]
        out[s_i, 1:] = 2.0 * q[h + 1 :]
    ix = np.array([pos[6 * i] for i in range(rotor.n_nodes)], dtype=np.intp)
    return HarmonicBalanceResult(
        speeds=w, harmonics=np.arange(h + 1), node_positions=rotor.node_positions,
        x=out[:, :, ix], y=out[:, :, ix + 1],
    )  # fmt: skip
