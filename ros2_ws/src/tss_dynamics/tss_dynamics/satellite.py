"""End bodies (master satellite with the winch, subsatellite) and their attachments.

Each body owns a block of slots in the system vector (its coordinates, then its
internal multipliers) and is tied to a tether end node by the attachment constraint
(physics.md §4)

    Phi = r_node - (r_body + A(p) d) = 0          (3 rows, Lagrange multipliers lambda)

whose multipliers are the force the tether exerts on the body.  A body is described to
the Numba kernels by an integer ``kind`` and a parameter row (see
:data:`BODY_PARAMETERS`); :func:`body_kernel` dispatches on ``kind``.

:class:`PointMass` (``kind`` 0)
    three translational coordinates; ``A = I``, so the offset ``d`` is a fixed vector
    in the orbital frame (zero offsets: pure point-mass coupling).
:class:`RigidBody` (``kind`` 1)
    position ``r`` of the centre of mass in Oxyz and the Euler parameters
    ``p = [e0, e1, e2, e3]`` of the body axes relative to the orbital frame (7
    coordinates), plus the multiplier ``mu`` of the unit-norm constraint
    ``(p.p - 1) / 2 = 0`` (an index-3 constraint of the DAE like the attachments;
    Negrut, Rampalli, Ottarsson & Sajdak 2007; Haug 1989).  ``d`` is fixed in body
    axes.

Rigid-body equations (derivation and conventions: ``docs/attitude.md``).  With
``A(p) = (e0^2 - e.e) I + 2 e e^T + 2 e0 [e]x`` (body -> orbital axes, the
``geometry_msgs`` convention), ``G(p) = [-e, e0 I - [e]x]``, the angular velocity
relative to the orbital frame in body axes ``w_r = 2 G p_dot``, the frame's rate in
body axes ``W_b = A^T Omega`` (``Omega = -w j``; 0 for the ``uniform`` field) and the
absolute rate ``w_a = w_r + W_b``, Euler's equations ``J dw_a/dt + w_a x J w_a = n``
become, by virtual work (``delta pi = 2 G delta p``),

    4 G^T J G p_ddot + 2 G^T [J c + w_a x J w_a - n_gg] + Phi_p^T lambda + p mu' = 0

with ``c = W_b x w_r`` (``dW_b/dt``), the gravity-gradient torque
``n_gg = 3 w^2 (u x J u)``, ``u = A^T k`` the nadir in body axes (``hill``; the
``two_body`` field uses the exact ``3 mu_E (u x J u) / |rho|^5`` with ``rho`` from the
centre of mass to the Earth's centre and ``u = A^T rho``; ``uniform``: none) and the
tether torque ``d x A^T lambda`` inside ``Phi_p^T lambda = -grad_p (lambda . A(p) d)``.
``4 G^T J G`` is singular along ``p``; the kernel uses the mass matrix
``M(p) = 4 G^T J G + k p p^T``, ``k = 4 (Jx + Jy + Jz) / 3``, so that it is regular and
the band LU needs no pivoting: a term along ``p`` only redefines the norm multiplier
(``mu' = mu + k p.p_ddot``), the motion is the same.  Because ``M`` depends on ``p``,
HHT-alpha in the form ``M a_{n+1} + (1 + alpha) F_{n+1} - alpha F_n`` would be only
first-order accurate for these rows; they use the equivalent form of Arnold & Bruls
(2007, generalized-alpha with ``alpha_m = 0``)
``M(p_{n+1}) (a_{n+1} + alpha p_ddot_n) + (1 + alpha) F_{n+1} = 0`` with the true
accelerations ``p_ddot_n`` of the last step (for a constant mass matrix both forms are
the same), which is second order.  The translation is that of a
point mass (Coriolis and centrifugal terms in the orbit field).  Every Jacobian entry
is the exact derivative of these expressions as implemented (also off the unit
sphere, where ``A(p)`` is not a rotation).
"""

from __future__ import annotations

import math

import numpy as np
from tss_dynamics.jit import njit

from tss_dynamics.banded import KV
from tss_dynamics.orbit import field_terms

BODY_POINT_MASS = 0
BODY_RIGID = 1
BODY_PARAMETERS = 15
"""Length of a body's parameter row: ``[mass, dx, dy, dz, Jx, Jy, Jz, 0, s0, s1, s2, s3,
Fx, Fy, Fz]``; ``s = alpha p_ddot_n`` is the integrator's memory of a rigid body (see
:func:`body_kernel`), kept and updated by :func:`tss_dynamics.integrator.hht_steps`;
``F`` an external force at the centre of mass, orbital frame [N] (the disturbance of
:mod:`tss_dynamics.dispersion`, set by the model between steps)."""
BP_FORCE = 12
"""First slot of the external force ``F`` in a body's parameter row."""


# ---------------------------------------------------------------- quaternion algebra
def xyzw_to_p(xyzw) -> np.ndarray:
    """Euler parameters ``[e0, e1, e2, e3]`` of a ``[x, y, z, w]`` quaternion."""
    x, y, z, w = (float(c) for c in xyzw)
    return np.array([w, x, y, z])


def p_to_xyzw(p) -> np.ndarray:
    """``[x, y, z, w]`` quaternion of Euler parameters ``[e0, e1, e2, e3]``."""
    return np.array([p[1], p[2], p[3], p[0]], dtype=float)


def rotation_matrix(p) -> np.ndarray:
    """``A(p)``, body axes -> orbital axes, of Euler parameters ``[e0, e1, e2, e3]``."""
    out = np.empty((3, 3))
    _amat(np.asarray(p, dtype=float), out)
    return out


def rates_from_angular_velocity(p, omega) -> np.ndarray:
    """``p_dot = E(p)^T omega / 2`` for an angular velocity ``omega`` [rad/s] in the axes
    of the reference frame (``omega = 2 E(p) p_dot``, ``E = [-e, e0 I + [e]x]``)."""
    p = np.asarray(p, dtype=float)
    e0, e = p[0], p[1:]
    E = np.column_stack([-e, e0 * np.eye(3) + _skew_py(e)])
    return 0.5 * E.T @ np.asarray(omega, dtype=float)


def angular_velocity_from_rates(p, pd) -> np.ndarray:
    """``omega = 2 E(p) p_dot`` [rad/s], in the axes of the reference frame."""
    p = np.asarray(p, dtype=float)
    e0, e = p[0], p[1:]
    E = np.column_stack([-e, e0 * np.eye(3) + _skew_py(e)])
    return 2.0 * E @ np.asarray(pd, dtype=float)


def _skew_py(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


@njit(cache=True)
def _amat(p, A):
    e0, e1, e2, e3 = p[0], p[1], p[2], p[3]
    s = e0 * e0 - e1 * e1 - e2 * e2 - e3 * e3
    A[0, 0] = s + 2.0 * e1 * e1
    A[1, 1] = s + 2.0 * e2 * e2
    A[2, 2] = s + 2.0 * e3 * e3
    A[0, 1] = 2.0 * (e1 * e2 - e0 * e3)
    A[1, 0] = 2.0 * (e1 * e2 + e0 * e3)
    A[0, 2] = 2.0 * (e1 * e3 + e0 * e2)
    A[2, 0] = 2.0 * (e1 * e3 - e0 * e2)
    A[1, 2] = 2.0 * (e2 * e3 - e0 * e1)
    A[2, 1] = 2.0 * (e2 * e3 + e0 * e1)


@njit(cache=True)
def _gmat(p, G):
    """``G(p) = [-e, e0 I - [e]x]`` (3 x 4); ``G(p) y = -G(y) p``."""
    e0, e1, e2, e3 = p[0], p[1], p[2], p[3]
    G[0, 0] = -e1
    G[1, 0] = -e2
    G[2, 0] = -e3
    G[0, 1] = e0
    G[0, 2] = e3
    G[0, 3] = -e2
    G[1, 1] = -e3
    G[1, 2] = e0
    G[1, 3] = e1
    G[2, 1] = e2
    G[2, 2] = -e1
    G[2, 3] = e0


@njit(cache=True)
def _skew(v, S):
    S[0, 0] = 0.0
    S[1, 1] = 0.0
    S[2, 2] = 0.0
    S[0, 1] = -v[2]
    S[0, 2] = v[1]
    S[1, 0] = v[2]
    S[1, 2] = -v[0]
    S[2, 0] = -v[1]
    S[2, 1] = v[0]


@njit(cache=True)
def _dav(p, v, sign, D):
    """Exact ``d(A(p) v)/dp`` (``sign = 1``) or ``d(A(p)^T v)/dp`` (``sign = -1``), 3 x 4.

    ``A^(T) v = (e0^2 - e.e) v + 2 e (e.v) +- 2 e0 (e x v)``.
    """
    e0 = p[0]
    e = p[1:4]
    ev = e[0] * v[0] + e[1] * v[1] + e[2] * v[2]
    exv0 = e[1] * v[2] - e[2] * v[1]
    exv1 = e[2] * v[0] - e[0] * v[2]
    exv2 = e[0] * v[1] - e[1] * v[0]
    D[0, 0] = 2.0 * (e0 * v[0] + sign * exv0)
    D[1, 0] = 2.0 * (e0 * v[1] + sign * exv1)
    D[2, 0] = 2.0 * (e0 * v[2] + sign * exv2)
    for i in range(3):
        for j in range(3):
            D[i, 1 + j] = 2.0 * (e[i] * v[j] - v[i] * e[j])
        D[i, 1 + i] += 2.0 * ev
    # -+ 2 e0 [v]x  (d(e x v)/de = -[v]x)
    D[0, 2] += -sign * 2.0 * e0 * -v[2]
    D[0, 3] += -sign * 2.0 * e0 * v[1]
    D[1, 1] += -sign * 2.0 * e0 * v[2]
    D[1, 3] += -sign * 2.0 * e0 * -v[0]
    D[2, 1] += -sign * 2.0 * e0 * -v[1]
    D[2, 2] += -sign * 2.0 * e0 * v[0]


@njit(cache=True)
def _atv(A, v, out):
    for i in range(3):
        out[i] = A[0, i] * v[0] + A[1, i] * v[1] + A[2, i] * v[2]


@njit(cache=True)
def _cross(a, b, out):
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


# ---------------------------------------------------------------- bodies (Python side)
class PointMass:
    """A satellite treated as a point mass at its centre of mass.

    Parameters
    ----------
    name : str
        ``master`` or ``subsatellite``.
    settings : tss_common.scenario.BodySettings
        ``mass_kg`` [kg] and ``attachment_offset_m`` [m] are used; the offset is held
        fixed in the orbital frame (no attitude).

    Attributes
    ----------
    kind : int
        Kernel dispatch code (0).
    n_coordinates : int
        Generalised coordinates of the body (3: position in Oxyz).
    n_internal : int
        Internal constraint multipliers of the body (0).
    """

    kind = BODY_POINT_MASS
    n_coordinates = 3
    n_internal = 0
    rigid = False

    def __init__(self, name: str, settings):
        if not settings.mass_kg > 0.0:
            raise ValueError(f"{name}: mass must be positive, got {settings.mass_kg} kg")
        self.name = name
        self.mass = float(settings.mass_kg)
        self.offset = np.array(settings.attachment_offset_m, dtype=float)

    @property
    def n_block(self) -> int:
        """Slots of the body in the system vector (coordinates + internal multipliers)."""
        return self.n_coordinates + self.n_internal

    def parameters(self) -> np.ndarray:
        """The body's kernel parameter row (see :data:`BODY_PARAMETERS`)."""
        row = np.zeros(BODY_PARAMETERS)
        row[0] = self.mass
        row[1:4] = self.offset
        return row

    def initial_block(self, position, velocity) -> tuple[np.ndarray, np.ndarray]:
        """Slots and their rates for a centre of mass at ``position`` [m] moving with
        ``velocity`` [m/s] (relative to the orbital frame)."""
        return np.asarray(position, float).copy(), np.asarray(velocity, float).copy()

    def initial_coordinates(self, position, velocity) -> tuple[np.ndarray, np.ndarray]:
        """Alias of :meth:`initial_block` (a point mass has no internal multipliers)."""
        return self.initial_block(position, velocity)

    def initial_anchor(self) -> tuple[np.ndarray, np.ndarray]:
        """Attachment point relative to the centre of mass in orbital axes [m] and its
        velocity relative to the centre of mass [m/s] at t = 0."""
        return self.offset.copy(), np.zeros(3)

    def attachment_point(self, coords) -> np.ndarray:
        """Tether attachment point ``r + d`` of the body [m]."""
        return np.asarray(coords[:3], float) + self.offset

    def attitude(self, block, rates) -> tuple[np.ndarray, np.ndarray]:
        """Quaternion ``[x, y, z, w]`` relative to the orbital frame (identity) and
        angular velocity relative to it in orbital axes (zero) [rad/s]."""
        return np.array([0.0, 0.0, 0.0, 1.0]), np.zeros(3)

    def rotational_integrals(self, block, rates, w: float, field: str) -> tuple[float, float]:
        """Rotational kinetic and potential energy (none for a point mass) [J]."""
        return 0.0, 0.0


class RigidBody(PointMass):
    """A satellite as a rigid body: centre of mass and Euler parameters (physics.md §4).

    Parameters
    ----------
    name : str
        ``master`` or ``subsatellite``.
    settings : tss_common.scenario.BodySettings
        ``mass_kg`` [kg], ``inertia_kg_m2`` (principal moments about body x, y, z,
        positive and satisfying the triangle inequality) [kg m^2],
        ``attachment_offset_m`` (body axes) [m], ``attitude_xyzw`` (body axes relative
        to the orbital frame) and ``angular_velocity_rad_s`` (relative to the orbital
        frame, orbital axes) [rad/s].

    Attributes
    ----------
    kind : int
        Kernel dispatch code (1).
    n_coordinates : int
        7: position in Oxyz [m] and ``p = [e0, e1, e2, e3]``.
    n_internal : int
        1: multiplier of the unit-norm constraint.
    inertia : ndarray, shape (3,)
        Principal moments [kg m^2].
    """

    kind = BODY_RIGID
    n_coordinates = 7
    n_internal = 1
    rigid = True

    def __init__(self, name: str, settings):
        super().__init__(name, settings)
        J = np.array(settings.inertia_kg_m2, dtype=float)
        if J.shape != (3,) or not np.all(np.isfinite(J)) or not np.all(J > 0.0):
            raise ValueError(f"{name}.inertia_kg_m2 must be three positive principal moments "
                             f"for a rigid body, got {list(settings.inertia_kg_m2)} kg m^2")
        for i in range(3):
            if J[i] > J[(i + 1) % 3] + J[(i + 2) % 3] + 1e-12 * J.sum():
                raise ValueError(f"{name}.inertia_kg_m2 = {J.tolist()} kg m^2 is not a physical "
                                 "inertia: each principal moment must not exceed the sum of "
                                 "the other two")
        q = np.array(settings.attitude_xyzw, dtype=float)
        if q.shape != (4,) or not np.all(np.isfinite(q)) or abs(np.linalg.norm(q) - 1.0) > 1e-6:
            raise ValueError(f"{name}.attitude_xyzw must be a unit quaternion, got {q.tolist()}")
        om = np.array(settings.angular_velocity_rad_s, dtype=float)
        if om.shape != (3,) or not np.all(np.isfinite(om)):
            raise ValueError(f"{name}.angular_velocity_rad_s must be 3 finite numbers [rad/s]")
        self.inertia = J
        self.p0 = xyzw_to_p(q / np.linalg.norm(q))
        self.omega0 = om

    def parameters(self) -> np.ndarray:
        row = super().parameters()
        row[4:7] = self.inertia
        return row

    def initial_block(self, position, velocity) -> tuple[np.ndarray, np.ndarray]:
        """``[r, p, mu = 0]`` and ``[v, p_dot, 0]`` for the initial attitude and rate."""
        block = np.zeros(8)
        rates = np.zeros(8)
        block[:3] = position
        rates[:3] = velocity
        block[3:7] = self.p0
        rates[3:7] = rates_from_angular_velocity(self.p0, self.omega0)
        return block, rates

    def initial_anchor(self) -> tuple[np.ndarray, np.ndarray]:
        arm = rotation_matrix(self.p0) @ self.offset
        return arm, np.cross(self.omega0, arm)

    def attachment_point(self, coords) -> np.ndarray:
        """Tether attachment point ``r + A(p) d`` of the body [m]."""
        coords = np.asarray(coords, float)
        return coords[:3] + rotation_matrix(coords[3:7]) @ self.offset

    def attitude(self, block, rates) -> tuple[np.ndarray, np.ndarray]:
        """Quaternion ``[x, y, z, w]`` of the body axes relative to the orbital frame
        (normalised for output) and the angular velocity relative to the orbital frame
        in orbital axes, ``2 E(p) p_dot`` [rad/s]."""
        p = np.asarray(block[3:7], float)
        pd = np.asarray(rates[3:7], float)
        return p_to_xyzw(p / np.linalg.norm(p)), angular_velocity_from_rates(p, pd)

    def rotational_integrals(self, block, rates, w: float, field: str) -> tuple[float, float]:
        """Rotational parts of the Jacobi integral (see ``docs/attitude.md``) [J].

        Returns
        -------
        (kinetic, potential) : (float, float)
            ``(1/2) w_r^T J w_r`` with ``w_r`` relative to the orbital frame (body axes)
            and, under the ``hill`` field, ``-(1/2) W_b^T J W_b + (3/2) w^2 u^T J u``
            (centrifugal and gravity-gradient potential, ``W_b = -w A^T j``,
            ``u = A^T k``); 0 for the other fields.
        """
        p = np.asarray(block[3:7], float)
        pd = np.asarray(rates[3:7], float)
        e0, e = p[0], p[1:]
        G = np.column_stack([-e, e0 * np.eye(3) - _skew_py(e)])
        wr = 2.0 * G @ pd
        J = self.inertia
        kin = 0.5 * float(wr @ (J * wr))
        if field != "hill":
            return kin, 0.0
        A = rotation_matrix(p)
        Wb = -w * A[1, :]
        u = A[2, :]
        return kin, -0.5 * float(Wb @ (J * Wb)) + 1.5 * w * w * float(u @ (J * u))


def make_body(name: str, settings):
    """:class:`RigidBody` if ``settings.rigid`` else :class:`PointMass`."""
    return RigidBody(name, settings) if settings.rigid else PointMass(name, settings)


# ---------------------------------------------------------------- kernels
@njit(cache=True)
def body_kernel(kind, bp, q, qd, qdd, ib, il, ia, fcode, fpar, cM, cK, cC, lamc, want_jac,
                fin, fout, phi, ab):
    """Body equations and attachment constraint of one end body (physics.md §4).

    Adds into the system vectors: the body rows (``fin`` inertial, ``fout`` the rest;
    the multiplier force is ``Phi_q^T lambda``), ``+lambda`` on the attached node's
    position rows, the constraint residuals ``Phi`` on the multiplier slots (``phi``)
    and, if ``want_jac``, the exact Jacobian ``cM d/da + cK d/dq + cC d/dv`` of the
    coordinate rows (multiplier columns weighted by ``lamc``; the ``p``-dependence of a
    rigid body's inertial term by ``cK / lamc = beta h^2``, as ``fin`` is not weighted
    by ``1 + alpha``) and ``Phi_q`` in the constraint rows, in band storage.

    Parameters
    ----------
    kind : int
        :data:`BODY_POINT_MASS` or :data:`BODY_RIGID`.
    bp : ndarray, shape (15,)
        Parameter row ``[mass (kg), offset (m, 3), Jx, Jy, Jz (kg m^2), 0, s (4), F (N, 3)]``;
        ``s = alpha p_ddot_n`` [1/s^2], added to the Euler-parameter accelerations that
        the rigid body's mass matrix multiplies (0 outside HHT steps); ``F`` an external
        force on the centre of mass (orbital frame), independent of the state.
    q, qd, qdd : ndarray
        System vectors (multipliers in ``q``).
    ib, il, ia : int
        Slots of the body block, of the attachment multipliers and of the attached
        node's position.
    fcode, fpar :
        Orbit field (:func:`tss_dynamics.orbit.field_terms`).
    cM, cK, cC, lamc : float
        Jacobian weights (``lamc = 1 + alpha``; ``cK = lamc beta h^2``).
    want_jac : bool
    fin, fout, phi : ndarray
        System vectors, added to [N, N m, m].
    ab : ndarray
        Band storage (:mod:`tss_dynamics.banded`), added to.
    """
    if kind == BODY_RIGID:
        _rigid_kernel(bp, q, qd, qdd, ib, il, ia, fcode, fpar, cM, cK, cC, lamc, want_jac,
                      fin, fout, phi, ab)
    else:
        _point_kernel(bp, q, qd, qdd, ib, il, ia, fcode, fpar, cM, cK, cC, lamc, want_jac,
                      fin, fout, phi, ab)


@njit(cache=True)
def body_gamma(kind, bp, q, qd, ib, il, rhs):
    """Right-hand side ``Phi_q q_ddot = gamma`` of the constraints at acceleration level.

    Point mass: 0.  Rigid body: the attachment ``gamma = 2 A(p_dot) d`` (``A(p) d`` is
    quadratic in ``p``) and the norm ``gamma = -p_dot . p_dot``; written into ``rhs``
    at the multiplier slots.
    """
    for i in range(3):
        rhs[il + i] = 0.0
    if kind != BODY_RIGID:
        return
    A = np.empty((3, 3))
    pd = qd[ib + 3:ib + 7]
    _amat(pd, A)
    for i in range(3):
        rhs[il + i] = 2.0 * (A[i, 0] * bp[1] + A[i, 1] * bp[2] + A[i, 2] * bp[3])
    rhs[ib + 7] = -(pd[0] * pd[0] + pd[1] * pd[1] + pd[2] * pd[2] + pd[3] * pd[3])


@njit(cache=True, inline="always")
def _translation_residual(m, q, qd, qdd, ib, il, ia, fcode, fpar, fin, fout, Ar, Av, fext):
    """Translation rows of a body (point mass or rigid): ``m a - m a_orb(r, v) - lambda -
    F`` on the body, ``+lambda`` on the attached node; fills the field Jacobians ``Ar``,
    ``Av``.  ``fext``: the external force ``F`` [N] (constant: no Jacobian)."""
    fa = np.empty(3)
    field_terms(fcode, fpar, q[ib:ib + 3], qd[ib:ib + 3], fa, Ar, Av)
    for i in range(3):
        lam = q[il + i]
        fin[ib + i] += m * qdd[ib + i]
        fout[ib + i] += -m * fa[i] - lam - fext[i]
        fout[ia + i] += lam


@njit(cache=True, inline="always")
def _translation_jacobian(m, ib, il, ia, cM, cK, cC, lamc, Ar, Av, ab):
    """Band entries of the translation rows and of ``dPhi/dr = -I``, ``dPhi/dr_node = I``."""
    for i in range(3):
        for j in range(3):
            ab[KV + i - j, ib + j] += -m * (cK * Ar[i, j] + cC * Av[i, j])
        ab[KV, ib + i] += cM * m
        ab[KV + ib - il, il + i] -= lamc           # body rows, multiplier columns
        ab[KV + ia - il, il + i] += lamc           # node rows
        ab[KV + il - ib, ib + i] -= 1.0            # dPhi/dr
        ab[KV + il - ia, ia + i] += 1.0            # dPhi/dr_node


@njit(cache=True)
def _point_kernel(bp, q, qd, qdd, ib, il, ia, fcode, fpar, cM, cK, cC, lamc, want_jac,
                  fin, fout, phi, ab):
    """Point mass: ``m a - m a_orb(r, v) - lambda`` and ``Phi = r_node - r - d``."""
    m = bp[0]
    Ar = np.empty((3, 3))
    Av = np.empty((3, 3))
    _translation_residual(m, q, qd, qdd, ib, il, ia, fcode, fpar, fin, fout, Ar, Av,
                          bp[BP_FORCE:BP_FORCE + 3])
    for i in range(3):
        phi[il + i] = q[ia + i] - q[ib + i] - bp[1 + i]
    if not want_jac:
        return
    _translation_jacobian(m, ib, il, ia, cM, cK, cC, lamc, Ar, Av, ab)


@njit(cache=True)
def _rigid_kernel(bp, q, qd, qdd, ib, il, ia, fcode, fpar, cM, cK, cC, lamc, want_jac,
                  fin, fout, phi, ab):
    """Rigid body (see the module docstring): translation as a point mass, rotation in
    Euler parameters with the norm constraint, attachment at ``r + A(p) d``."""
    m = bp[0]
    d = bp[1:4]
    Jd = bp[4:7]
    kaug = 4.0 * (Jd[0] + Jd[1] + Jd[2]) / 3.0
    ip = ib + 3
    imu = ib + 7
    # ---- translation (as a point mass)
    Ar = np.empty((3, 3))
    Av = np.empty((3, 3))
    _translation_residual(m, q, qd, qdd, ib, il, ia, fcode, fpar, fin, fout, Ar, Av,
                          bp[BP_FORCE:BP_FORCE + 3])
    # ---- rotation
    p = q[ip:ip + 4]
    pd = qd[ip:ip + 4]
    pa = qdd[ip:ip + 4]
    lam = q[il:il + 3]
    mu = q[imu]
    A = np.empty((3, 3))
    G = np.empty((3, 4))
    _amat(p, A)
    _gmat(p, G)
    w = fpar[0] if fcode != 2 else 0.0
    Om = np.zeros(3)
    Om[1] = -w
    Wb = np.empty(3)
    _atv(A, Om, Wb)
    # x = a + s: the acceleration the mass matrix multiplies (Arnold-Bruls form)
    x = np.empty(4)
    for j in range(4):
        x[j] = pa[j] + bp[8 + j]
    wr = np.zeros(3)
    ar = np.zeros(3)
    for i in range(3):
        for j in range(4):
            wr[i] += 2.0 * G[i, j] * pd[j]
            ar[i] += 2.0 * G[i, j] * x[j]
    wa = wr + Wb
    c = np.empty(3)
    _cross(Wb, wr, c)
    Jwa = Jd * wa
    gy = np.empty(3)
    _cross(wa, Jwa, gy)
    # gravity gradient: u = A^T rho, n = s (u x J u)
    rho = np.zeros(3)
    s = 0.0
    rn2 = 1.0
    if fcode == 0:
        rho[2] = 1.0
        s = 3.0 * w * w
    elif fcode == 1:
        rho[0] = -q[ib]
        rho[1] = -q[ib + 1]
        rho[2] = fpar[1] - q[ib + 2]
        rn2 = rho[0] * rho[0] + rho[1] * rho[1] + rho[2] * rho[2]
        s = 3.0 * fpar[2] / (rn2 * rn2 * math.sqrt(rn2))
    u = np.empty(3)
    _atv(A, rho, u)
    Ju = Jd * u
    uJu = np.empty(3)
    _cross(u, Ju, uJu)
    y = Jd * c + gy - s * uJu
    # d(lambda . A d)/dp = DA(p, d)^T lambda
    DAd = np.empty((3, 4))
    _dav(p, d, 1.0, DAd)
    Jar = Jd * ar
    px = p[0] * x[0] + p[1] * x[1] + p[2] * x[2] + p[3] * x[3]
    Ad = np.empty(3)
    for i in range(3):
        Ad[i] = A[i, 0] * d[0] + A[i, 1] * d[1] + A[i, 2] * d[2]
    for j in range(4):
        gin = 0.0
        gout = 0.0
        gl = 0.0
        for i in range(3):
            gin += G[i, j] * Jar[i]
            gout += G[i, j] * y[i]
            gl += DAd[i, j] * lam[i]
        fin[ip + j] += 2.0 * gin + kaug * p[j] * px
        fout[ip + j] += 2.0 * gout + p[j] * mu - gl
    phi[imu] = 0.5 * (p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3] - 1.0)
    for i in range(3):
        phi[il + i] = q[ia + i] - q[ib + i] - Ad[i]
    if not want_jac:
        return
    # ---- Jacobian
    _translation_jacobian(m, ib, il, ia, cM, cK, cC, lamc, Ar, Av, ab)
    cKin = cK / lamc   # fin is not weighted by 1 + alpha
    S = np.empty((3, 3))
    T3 = np.empty((3, 3))
    # dwr/dp = -2 G(pd); dWb/dp = DAT(p, Om); dwa/dp = sum
    Gpd = np.empty((3, 4))
    _gmat(pd, Gpd)
    Gpa = np.empty((3, 4))
    _gmat(x, Gpa)
    DWb = np.empty((3, 4))
    _dav(p, Om, -1.0, DWb)
    Du = np.empty((3, 4))
    _dav(p, rho, -1.0, Du)
    # Gm = [wa]x J - [J wa]x  (d(wa x J wa)/dwa);  Hn = s ([u]x J - [J u]x)
    Gm = np.empty((3, 3))
    _skew(wa, S)
    _skew(Jwa, T3)
    for i in range(3):
        for j in range(3):
            Gm[i, j] = S[i, j] * Jd[j] - T3[i, j]
    Hn = np.empty((3, 3))
    _skew(u, S)
    _skew(Ju, T3)
    for i in range(3):
        for j in range(3):
            Hn[i, j] = s * (S[i, j] * Jd[j] - T3[i, j])
    SW = np.empty((3, 3))
    _skew(Wb, SW)
    Swr = np.empty((3, 3))
    _skew(wr, Swr)
    # dy/dp = J (SW dwr - Swr dWb) + Gm (dwr + dWb) - Hn Du ;  dy/dpd = (J SW + Gm) 2 G
    dyp = np.zeros((3, 4))
    dyv = np.zeros((3, 4))
    for i in range(3):
        for j in range(4):
            acc_p = 0.0
            acc_v = 0.0
            for k in range(3):
                dwr = -2.0 * Gpd[k, j]
                dwb = DWb[k, j]
                acc_p += (Jd[i] * (SW[i, k] * dwr - Swr[i, k] * dwb) + Gm[i, k] * (dwr + dwb)
                          - Hn[i, k] * Du[k, j])
                acc_v += (Jd[i] * SW[i, k] + Gm[i, k]) * 2.0 * G[k, j]
            dyp[i, j] = acc_p
            dyv[i, j] = acc_v
    # K(x) = [[0, -x^T], [x, -[x]x]] with G(p)^T x = K(x) p
    Ky = np.empty((4, 4))
    Kj = np.empty((4, 4))
    _kmat(y, Ky)
    _kmat(Jar, Kj)
    # Q of lambda . A(p) d = p^T Q p
    Qm = np.empty((4, 4))
    _qform(lam, d, Qm)
    for a_ in range(4):
        for b_ in range(4):
            gjg = 0.0      # (G^T J G)[a, b]
            gjga = 0.0     # (G^T J G(x))[a, b]
            gdp = 0.0      # (G^T dy/dp)[a, b]
            gdv = 0.0
            for k in range(3):
                gjg += G[k, a_] * Jd[k] * G[k, b_]
                gjga += G[k, a_] * Jd[k] * Gpa[k, b_]
                gdp += G[k, a_] * dyp[k, b_]
                gdv += G[k, a_] * dyv[k, b_]
            val = (cM * (4.0 * gjg + kaug * p[a_] * p[b_])
                   + cKin * (2.0 * Kj[a_, b_] - 4.0 * gjga + kaug * p[a_] * x[b_])
                   + cK * (2.0 * Ky[a_, b_] + 2.0 * gdp - 2.0 * Qm[a_, b_])
                   + cC * 2.0 * gdv)
            if a_ == b_:
                val += cK * mu + cKin * kaug * px
            ab[KV + a_ - b_, ip + b_] += val
        # multiplier columns: mu and lambda (Phi_p^T = -DA(p, d)^T)
        ab[KV + ip + a_ - imu, imu] += lamc * p[a_]
        for j in range(3):
            ab[KV + ip + a_ - (il + j), il + j] += -lamc * DAd[j, a_]
        # constraint rows: norm p^T, attachment -DA(p, d)
        ab[KV + imu - (ip + a_), ip + a_] += p[a_]
        for i in range(3):
            ab[KV + il + i - (ip + a_), ip + a_] += -DAd[i, a_]
    if fcode == 1:
        # two_body: the torque depends on r: dn/dr = (u x J u) 5 s rho^T / |rho|^2 - Hn A^T
        dyr = np.empty((3, 3))
        for i in range(3):
            for j in range(3):
                hat = Hn[i, 0] * A[j, 0] + Hn[i, 1] * A[j, 1] + Hn[i, 2] * A[j, 2]
                dyr[i, j] = -(s * uJu[i] * 5.0 * rho[j] / rn2 - hat)
        for a_ in range(4):
            for j in range(3):
                val = 0.0
                for k in range(3):
                    val += G[k, a_] * dyr[k, j]
                ab[KV + ip + a_ - (ib + j), ib + j] += cK * 2.0 * val


@njit(cache=True)
def _kmat(x, K):
    """``K(x)`` with ``G(p)^T x = K(x) p``: ``[[0, -x^T], [x, -[x]x]]``."""
    K[0, 0] = 0.0
    for i in range(3):
        K[0, 1 + i] = -x[i]
        K[1 + i, 0] = x[i]
        K[1 + i, 1 + i] = 0.0
    K[1, 2] = x[2]
    K[1, 3] = -x[1]
    K[2, 1] = -x[2]
    K[2, 3] = x[0]
    K[3, 1] = x[1]
    K[3, 2] = -x[0]


@njit(cache=True)
def _qform(lam, d, Q):
    """Symmetric ``Q`` with ``lambda . A(p) d = p^T Q p``:
    ``Q00 = lambda.d``, ``Q0e = d x lambda``, ``Qee = -(lambda.d) I + lambda d^T + d lambda^T``."""
    ld = lam[0] * d[0] + lam[1] * d[1] + lam[2] * d[2]
    Q[0, 0] = ld
    dxl0 = d[1] * lam[2] - d[2] * lam[1]
    dxl1 = d[2] * lam[0] - d[0] * lam[2]
    dxl2 = d[0] * lam[1] - d[1] * lam[0]
    Q[0, 1] = dxl0
    Q[1, 0] = dxl0
    Q[0, 2] = dxl1
    Q[2, 0] = dxl1
    Q[0, 3] = dxl2
    Q[3, 0] = dxl2
    for i in range(3):
        for j in range(3):
            Q[1 + i, 1 + j] = lam[i] * d[j] + d[i] * lam[j]
        Q[1 + i, 1 + i] -= ld
