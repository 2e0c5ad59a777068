"""End bodies (master satellite with the winch, subsatellite) and their attachments.

Each body owns a block of slots in the system vector (its coordinates, then its
internal multipliers) and is tied to a tether end node by the attachment constraint
(physics.md §4)

    Phi = r_node - (r_body + A(p) d) = 0          (3 rows, Lagrange multipliers lambda)

whose multipliers are the force the tether exerts on the body.  A body is described to
the Numba kernels by an integer ``kind`` and a parameter row (see
:data:`tss_dynamics.body_kernels.BODY_PARAMETERS`); :func:`tss_dynamics.body_kernels.body_kernel` dispatches on ``kind``.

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

The Numba kernels (body equations, attachments and their exact Jacobians) are in
:mod:`tss_dynamics.body_kernels`; this module is the bodies' Python side.
"""

from __future__ import annotations

import numpy as np

from tss_dynamics.body_kernels import (BODY_PARAMETERS, BODY_POINT_MASS, BODY_RIGID, BP_INERTIA,
                                       BP_MASS, BP_OFFSET, a_matrix)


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
    a_matrix(np.asarray(p, dtype=float), out)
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
        row[BP_MASS] = self.mass
        row[BP_OFFSET:BP_OFFSET + 3] = self.offset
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
        row[BP_INERTIA:BP_INERTIA + 3] = self.inertia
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
