"""End bodies (master satellite with the winch, subsatellite) and their attachments.

Each body owns a block of generalised coordinates in the system vector and is tied to
a tether end node by the attachment constraint (physics.md §4)

    Phi = r_node - (r_body + R(q) d) = 0          (3 rows, Lagrange multipliers lambda)

whose multipliers are the force the tether exerts on the body.  A body is described to
the Numba kernels by an integer ``kind`` and a parameter row (see
:data:`BODY_PARAMETERS`); :func:`body_kernel` dispatches on ``kind``.

Implemented: :class:`PointMass` (``kind`` 0), three translational coordinates,
``R(q) = I`` so the offset ``d`` is a fixed vector in the orbital frame (with zero
offsets, pure point-mass coupling).  Extension point for a rigid body: a subclass sets
``kind = 1``, ``n_coordinates = 7`` (position + quaternion) and
``n_internal = 1`` (unit-norm multiplier), fills the inertia in its parameter row, and
a ``kind == 1`` branch in :func:`body_kernel` adds ``R(q) d`` and its Jacobian to the
attachment, the gyroscopic and gravity-gradient terms and the quaternion constraint.
The system layout (:class:`tss_dynamics.tether.Layout`) already reserves
``n_coordinates + n_internal`` slots per body and the band solver's width accommodates
up to 8 of them.
"""

from __future__ import annotations

import numpy as np
from tss_dynamics.jit import njit

from tss_dynamics.orbit import field_terms

BODY_POINT_MASS = 0
BODY_PARAMETERS = 8
"""Length of a body's parameter row: ``[mass, dx, dy, dz, Jx, Jy, Jz, 0]``."""


class PointMass:
    """A satellite treated as a point mass at its centre of mass.

    Parameters
    ----------
    name : str
        ``master`` or ``subsatellite``.
    settings : tss_dynamics.scenario.BodySettings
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

    def __init__(self, name: str, settings):
        if not settings.mass_kg > 0.0:
            raise ValueError(f"{name}: mass must be positive, got {settings.mass_kg} kg")
        self.name = name
        self.mass = float(settings.mass_kg)
        self.offset = np.array(settings.attachment_offset_m, dtype=float)

    def parameters(self) -> np.ndarray:
        """The body's kernel parameter row (see :data:`BODY_PARAMETERS`)."""
        row = np.zeros(BODY_PARAMETERS)
        row[0] = self.mass
        row[1:4] = self.offset
        return row

    def initial_coordinates(self, position, velocity) -> tuple[np.ndarray, np.ndarray]:
        """Generalised coordinates and rates for a centre of mass at ``position`` [m]
        moving with ``velocity`` [m/s]."""
        return np.asarray(position, float).copy(), np.asarray(velocity, float).copy()

    def attachment_point(self, coords) -> np.ndarray:
        """Tether attachment point ``r + d`` of the body [m]."""
        return np.asarray(coords[:3], float) + self.offset


@njit(cache=True)
def body_kernel(kind, bp, qb, vb, ab, lam, qn, fcode, fpar, cM, cK, cC, fin, fout,
                jb, jbl, jnl, jlb, phi):
    """Body equations and attachment constraint of one end body (physics.md §4).

    Residual contributions (``fin`` inertial, ``fout`` the rest, both on the body's
    coordinates): ``m a_b`` and ``-m a_orb(r_b, v_b) - lambda``; the attached node's
    position rows receive ``+lambda`` (added by the caller from ``lam``); the
    constraint ``Phi = r_node - r_b - d``.

    Parameters
    ----------
    kind : int
        Body kind (0: point mass).
    bp : ndarray, shape (8,)
        Parameter row ``[mass (kg), offset (m, 3), ...]``.
    qb, vb, ab : ndarray
        Body coordinates [m], rates [m/s] and second rates [m/s^2].
    lam : ndarray, shape (3,)
        Attachment multipliers: force of the tether on the body [N].
    qn : ndarray, shape (3,)
        Position of the attached node [m].
    fcode, fpar :
        Orbit field (:func:`tss_dynamics.orbit.field_terms`).
    cM, cK, cC : float
        Jacobian weights (``cM M + cK d/dq + cC d/dv``).
    fin, fout : ndarray, shape (n_coordinates,)
        Outputs [N].
    jb : ndarray, shape (n, n)
        Output: Jacobian of the body rows w.r.t. the body coordinates.
    jbl : ndarray, shape (n, 3)
        Output: d(fout)/d(lambda) (the caller scales by 1 + alpha).
    jnl : ndarray, shape (3, 3)
        Output: d(node rows)/d(lambda).
    jlb : ndarray, shape (3, n)
        Output: dPhi/d(body coordinates); dPhi/d(node position) is the identity.
    phi : ndarray, shape (3,)
        Output: constraint residual [m].
    """
    m = bp[0]
    fa = np.empty(3)
    Ar = np.empty((3, 3))
    Av = np.empty((3, 3))
    field_terms(fcode, fpar, qb, vb, fa, Ar, Av)
    for i in range(3):
        fin[i] = m * ab[i]
        fout[i] = -m * fa[i] - lam[i]
        phi[i] = qn[i] - qb[i] - bp[1 + i]
        for j in range(3):
            jb[i, j] = -m * (cK * Ar[i, j] + cC * Av[i, j])
            jbl[i, j] = 0.0
            jnl[i, j] = 0.0
            jlb[i, j] = 0.0
        jb[i, i] += cM * m
        jbl[i, i] = -1.0
        jnl[i, i] = 1.0
        jlb[i, i] = -1.0
