"""Orbital environment: the force field felt per unit mass in the orbital frame.

The orbital frame ``Oxyz`` (physics.md §1) has its origin on a circular Kepler orbit
of radius ``R0 = R_earth + altitude``, ``x`` along the flight direction, ``z`` to the
Earth's centre (nadir), ``y = z × x``; it turns with ``Omega = -w j``,
``w = sqrt(mu / R0^3)``.  Three fields are offered:

``hill`` (default, the paper's)
    linearised Clohessy–Wiltshire forces
    ``a = (2 w vz, -w^2 y, -2 w vx + 3 w^2 z)``;
``two_body``
    exact differential gravity in the rotating frame
    ``a = g(R_O + r) - g(R_O) - 2 Omega × v - Omega × (Omega × r)``,
    ``g(R) = -mu R / |R|^3``, ``R_O = -R0 k``;
``uniform``
    a constant acceleration vector and no frame rotation (ground rigs, lab checks).

:class:`Orbit` evaluates them on arrays from Python; the Numba kernels of the ANCF
model call :func:`field_terms` with the integer code and parameter vector that
:meth:`Orbit.kernel_parameters` returns, so both paths share one implementation.
"""

from __future__ import annotations

import math

import numpy as np

from tss_common.physics import MU_EARTH, R_EARTH, orbital_rate
from tss_dynamics.jit import njit

FIELD_CODES = {"hill": 0, "two_body": 1, "uniform": 2}
"""Integer code of each field in the Numba kernels."""


@njit(cache=True)
def field_rows(code, par, X, ir, iv, ia, J, iar, iav):
    """Acceleration per unit mass at one point and its Jacobians (physics.md §1).

    Works on rows of caller-owned scratch arrays so that the Numba hot loops create no
    array views: reads ``r = X[ir]``, ``v = X[iv]``, writes ``a = X[ia]``,
    ``d a / d r = J[iar]``, ``d a / d v = J[iav]``.

    Parameters
    ----------
    code : int
        Field code, see :data:`FIELD_CODES`.
    par : ndarray, shape (6,)
        ``[w, R0, mu, gx, gy, gz]``: orbital rate [rad/s], orbit radius [m],
        gravitational parameter [m^3/s^2] and the uniform field [m/s^2].
    X : ndarray, shape (k, 3)
        Rows: position [m], velocity [m/s] relative to the orbital frame; output row
        acceleration [m/s^2].
    ir, iv, ia : int
        Row indices in ``X``.
    J : ndarray, shape (k, 3, 3)
        Output matrices ``d a / d r`` [1/s^2] and ``d a / d v`` [1/s].
    iar, iav : int
        Indices in ``J``.
    """
    w = par[0]
    for i in range(3):
        for j in range(3):
            J[iar, i, j] = 0.0
            J[iav, i, j] = 0.0
    if code == 2:
        X[ia, 0] = par[3]
        X[ia, 1] = par[4]
        X[ia, 2] = par[5]
        return
    # Coriolis -2 Omega x v = 2 w (vz, 0, -vx), common to hill and two_body.
    J[iav, 0, 2] = 2.0 * w
    J[iav, 2, 0] = -2.0 * w
    w2 = w * w
    if code == 0:
        X[ia, 0] = 2.0 * w * X[iv, 2]
        X[ia, 1] = -w2 * X[ir, 1]
        X[ia, 2] = -2.0 * w * X[iv, 0] + 3.0 * w2 * X[ir, 2]
        J[iar, 1, 1] = -w2
        J[iar, 2, 2] = 3.0 * w2
        return
    # two_body: R = R_O + r with R_O = -R0 k (Earth's centre at +R0 k).
    r0 = par[1]
    mu = par[2]
    rx = X[ir, 0]
    ry = X[ir, 1]
    rz = X[ir, 2] - r0
    rn2 = rx * rx + ry * ry + rz * rz
    rn = math.sqrt(rn2)
    k3 = mu / (rn2 * rn)
    # g(R) - g(R_O) - Omega x (Omega x r);  g(R_O) = mu / R0^2 k,
    # -Omega x (Omega x r) = w^2 (x, 0, z).
    X[ia, 0] = -k3 * rx + 2.0 * w * X[iv, 2] + w2 * X[ir, 0]
    X[ia, 1] = -k3 * ry
    X[ia, 2] = -k3 * rz - mu / (r0 * r0) - 2.0 * w * X[iv, 0] + w2 * X[ir, 2]
    k5 = 3.0 * mu / (rn2 * rn2 * rn)
    for i in range(3):
        ri = rx if i == 0 else (ry if i == 1 else rz)
        for j in range(3):
            rj = rx if j == 0 else (ry if j == 1 else rz)
            J[iar, i, j] = k5 * ri * rj
        J[iar, i, i] -= k3
    J[iar, 0, 0] += w2
    J[iar, 2, 2] += w2


@njit(cache=True)
def field_terms(code, par, r, v, a, a_r, a_v):
    """Array form of :func:`field_rows`: ``a``, ``d a / d r``, ``d a / d v`` at ``r``, ``v``.

    Parameters
    ----------
    code : int
    par : ndarray, shape (6,)
    r, v : ndarray, shape (3,)
        Position [m] and velocity [m/s].
    a : ndarray, shape (3,)
        Output [m/s^2].
    a_r, a_v : ndarray, shape (3, 3)
        Outputs [1/s^2], [1/s].
    """
    X = np.empty((3, 3))
    J = np.empty((2, 3, 3))
    for i in range(3):
        X[0, i] = r[i]
        X[1, i] = v[i]
    field_rows(code, par, X, 0, 1, 2, J, 0, 1)
    for i in range(3):
        a[i] = X[2, i]
        for j in range(3):
            a_r[i, j] = J[0, i, j]
            a_v[i, j] = J[1, i, j]


class Orbit:
    """The reference orbit and its force field (physics.md §1).

    Parameters
    ----------
    settings : tss_common.scenario.OrbitSettings
        ``altitude_m`` [m], ``field`` (``hill``, ``two_body`` or ``uniform``) and
        ``uniform_acceleration_m_s2`` [m/s^2].

    Attributes
    ----------
    radius : float
        Orbit radius ``R0 = R_earth + altitude`` [m].
    w : float
        Orbital rate ``sqrt(mu / R0^3)`` [rad/s]; also reported for the ``uniform``
        field, which does not use it.
    period : float
        ``2 pi / w`` [s].
    field : str
    """

    def __init__(self, settings):
        if settings.field not in FIELD_CODES:
            raise ValueError(f"unknown orbit field {settings.field!r}; "
                             f"choose one of {sorted(FIELD_CODES)}")
        if not settings.altitude_m > 0.0:
            raise ValueError(f"orbit altitude must be positive, got {settings.altitude_m} m")
        self.field = settings.field
        self.radius = R_EARTH + float(settings.altitude_m)
        self.w = orbital_rate(settings.altitude_m)
        self.period = 2.0 * math.pi / self.w
        self.uniform_acceleration = np.array(settings.uniform_acceleration_m_s2, dtype=float)
        self.code = FIELD_CODES[self.field]

    @property
    def rotating(self) -> bool:
        """Whether the frame rotates (every field but ``uniform``)."""
        return self.code != FIELD_CODES["uniform"]

    def kernel_parameters(self) -> tuple[int, np.ndarray]:
        """``(code, par)`` for :func:`field_terms` and the Numba model kernels."""
        g = self.uniform_acceleration
        par = np.array([self.w, self.radius, MU_EARTH, g[0], g[1], g[2]], dtype=float)
        return self.code, par

    def _eval(self, r, v):
        r = np.asarray(r, dtype=float)
        v = np.asarray(v, dtype=float)
        if r.shape[-1] != 3 or v.shape[-1] != 3:
            raise ValueError("positions and velocities must have 3 components in the last axis")
        r, v = np.broadcast_arrays(r, v)
        shape = r.shape[:-1]
        rr = r.reshape(-1, 3)
        vv = v.reshape(-1, 3)
        code, par = self.kernel_parameters()
        a = np.empty_like(rr)
        ar = np.empty((rr.shape[0], 3, 3))
        av = np.empty((rr.shape[0], 3, 3))
        for i in range(rr.shape[0]):
            field_terms(code, par, rr[i], vv[i], a[i], ar[i], av[i])
        return a.reshape(shape + (3,)), ar.reshape(shape + (3, 3)), av.reshape(shape + (3, 3))

    def acceleration(self, r, v):
        """Acceleration per unit mass of points at ``r`` moving with ``v``.

        Parameters
        ----------
        r, v : array_like, shape (..., 3)
            Positions [m] and velocities [m/s] in the orbital frame (broadcast).

        Returns
        -------
        ndarray, shape (..., 3)
            [m/s^2]
        """
        return self._eval(r, v)[0]

    def jacobians(self, r, v):
        """``d a / d r`` [1/s^2] and ``d a / d v`` [1/s], each of shape (..., 3, 3)."""
        _, ar, av = self._eval(r, v)
        return ar, av

    def potential(self, r):
        """Potential per unit mass of the ``hill`` field, ``-(3/2) w^2 z^2 + (1/2) w^2 y^2``.

        Together with the kinetic energy relative to the rotating frame it forms the
        Jacobi integral, conserved by any motion under this field (the Coriolis force
        does no work).

        Parameters
        ----------
        r : array_like, shape (..., 3)
            Positions [m].

        Returns
        -------
        ndarray, shape (...)
            [J/kg]
        """
        if self.field != "hill":
            raise ValueError("potential() is only defined for the 'hill' field")
        r = np.asarray(r, dtype=float)
        w2 = self.w ** 2
        return -1.5 * w2 * r[..., 2] ** 2 + 0.5 * w2 * r[..., 1] ** 2
