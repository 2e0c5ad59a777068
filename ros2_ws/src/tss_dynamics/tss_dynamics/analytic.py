"""Tension-free relative motion in closed form: the Clohessy–Wiltshire (Hill) solution.

This is the "analytical model" of the paper's verification (Zhang et al. 2022,
Sec. 5.1.1): with the tether force switched off, the subsatellite moves relative to the
master under the linearised orbital forces of physics.md §1 only,

    x'' =  2 w z'
    y'' = -w^2 y
    z'' = -2 w x' + 3 w^2 z

(orbital frame ``Oxyz``: x flight direction, z nadir, y = z × x).  :func:`cw_state`
gives the full closed-form state transition for an arbitrary initial relative state
``(r0, v0)``, not only the start-from-origin special case of physics.md §1.

The module also holds what the point-mass models (this one and
:mod:`tss_dynamics.dumbbell`) share: the orbit rate, the initial relative state built
from ``scenario.initial``, the free motion of the centre of mass and the construction
of a two-node :class:`~tss_dynamics.interface.Snapshot`.
"""

from __future__ import annotations

import math

import numpy as np

from tss_common.physics import orbital_rate
from tss_dynamics.deployment import make_law
from tss_dynamics.interface import BodyState, Snapshot, TetherModel, relative_angles, slack_count


def field_parameters(orbit, model: str) -> tuple[float, np.ndarray]:
    """Frame rate and uniform acceleration of the force field a point-mass model can use.

    Parameters
    ----------
    orbit : OrbitSettings
        ``scenario.orbit``.
    model : str
        Name of the asking model, for the error message.

    Returns
    -------
    w : float
        Rate of the orbital frame entering the Hill terms [rad/s]; 0 for ``uniform``.
    g : ndarray, shape (3,)
        Uniform acceleration felt by every mass [m/s^2]; zero for ``hill``.

    Raises
    ------
    ValueError
        For ``two_body``: the exact differential gravity does not separate into a
        relative and a centre-of-mass motion, so the point-mass reference models do not
        offer it (the ANCF-ALE model does).
    """
    if orbit.field == "hill":
        return orbital_rate(orbit.altitude_m), np.zeros(3)
    if orbit.field == "uniform":
        return 0.0, np.asarray(orbit.uniform_acceleration_m_s2, dtype=float)
    raise ValueError(f"orbit.field {orbit.field!r} is not supported by the {model} model: the "
                     f"exact two-body gravity couples the relative motion to the centre of mass; "
                     f"use orbit.field 'hill' (the paper's) or 'uniform', or model 'ancf'")


def cw_state(t, r0, v0, w: float):
    """Closed-form Clohessy–Wiltshire state at time ``t`` from an arbitrary initial state.

    Solution of the Hill equations of physics.md §1 without external force, written
    in the orbital frame (x flight, z nadir); with ``c = cos(w t)``, ``s = sin(w t)``:

        x  = x0 + 6 (w t - s) z0 + (2/w)(1 - c) vz0 + ((4 s - 3 w t)/w) vx0
        y  = c y0 + (s/w) vy0
        z  = (4 - 3 c) z0 + (s/w) vz0 - (2/w)(1 - c) vx0
        vx = 6 w (1 - c) z0 + 2 s vz0 + (4 c - 3) vx0
        vy = -w s y0 + c vy0
        vz = 3 w s z0 + c vz0 - 2 s vx0

    With ``r0 = 0``, ``v0 = (0, 0, v0)`` this is physics.md §1's
    ``z = (v0/w) sin(w t)``, ``x = (2 v0/w)(1 - cos(w t))``.  ``w = 0`` gives the
    force-free straight line ``r0 + v0 t``.

    Parameters
    ----------
    t : float or array_like, shape (n,)
        Time since the initial state [s].
    r0, v0 : array_like, shape (3,)
        Initial position [m] and velocity [m/s] relative to the orbital frame.
    w : float
        Orbit rate [rad/s], >= 0.

    Returns
    -------
    r, v : ndarray, shape (3,) or (n, 3)
        Position [m] and velocity [m/s] at ``t``.
    """
    r0 = np.asarray(r0, dtype=float)
    v0 = np.asarray(v0, dtype=float)
    if r0.shape != (3,) or v0.shape != (3,):
        raise ValueError("cw_state needs r0 and v0 of shape (3,)")
    if not (math.isfinite(w) and w >= 0.0):
        raise ValueError(f"the orbit rate w must be finite and >= 0, got {w!r}")
    x0, y0, z0 = (float(q) for q in r0)
    vx0, vy0, vz0 = (float(q) for q in v0)
    if isinstance(t, (int, float)) and w > 0.0:  # scalar fast path (runner: every period)
        wt = w * float(t)
        c, s = math.cos(wt), math.sin(wt)
        return (np.array([x0 + 6.0 * (wt - s) * z0 + (2.0 / w) * (1.0 - c) * vz0
                          + ((4.0 * s - 3.0 * wt) / w) * vx0,
                          c * y0 + (s / w) * vy0,
                          (4.0 - 3.0 * c) * z0 + (s / w) * vz0 - (2.0 / w) * (1.0 - c) * vx0]),
                np.array([6.0 * w * (1.0 - c) * z0 + 2.0 * s * vz0 + (4.0 * c - 3.0) * vx0,
                          -w * s * y0 + c * vy0,
                          3.0 * w * s * z0 + c * vz0 - 2.0 * s * vx0]))
    tt = np.asarray(t, dtype=float)
    scalar = tt.ndim == 0
    tt = np.atleast_1d(tt)
    if w == 0.0:
        r = r0[None, :] + tt[:, None] * v0[None, :]
        v = np.broadcast_to(v0, r.shape).copy()
    else:
        wt = w * tt
        c, s = np.cos(wt), np.sin(wt)
        r = np.empty((tt.size, 3))
        v = np.empty((tt.size, 3))
        r[:, 0] = x0 + 6.0 * (wt - s) * z0 + (2.0 / w) * (1.0 - c) * vz0 + ((4.0 * s - 3.0 * wt) / w) * vx0
        r[:, 1] = c * y0 + (s / w) * vy0
        r[:, 2] = (4.0 - 3.0 * c) * z0 + (s / w) * vz0 - (2.0 / w) * (1.0 - c) * vx0
        v[:, 0] = 6.0 * w * (1.0 - c) * z0 + 2.0 * s * vz0 + (4.0 * c - 3.0) * vx0
        v[:, 1] = -w * s * y0 + c * vy0
        v[:, 2] = 3.0 * w * s * z0 + c * vz0 - 2.0 * s * vx0
    if scalar:
        return r[0], v[0]
    return r, v


def free_state(t, r0, v0, w: float, g=None):
    """Free motion of a point mass: :func:`cw_state` plus a uniform field ``g t^2 / 2``.

    Parameters
    ----------
    t : float or array_like
        Time since the initial state [s].
    r0, v0 : array_like, shape (3,)
        Initial position [m] and velocity [m/s].
    w : float
        Orbit rate [rad/s] (0 for the ``uniform`` field).
    g : array_like, shape (3,), optional
        Uniform acceleration [m/s^2] (only meaningful with ``w = 0``).

    Returns
    -------
    r, v : ndarray
        As :func:`cw_state`.
    """
    if (g is None or not np.any(g)) and not (np.any(r0) or np.any(v0)):
        shape = np.shape(t) + (3,)
        return np.zeros(shape), np.zeros(shape)  # a centre of mass at rest at O stays there
    r, v = cw_state(t, r0, v0, w)
    if g is not None and np.any(np.asarray(g) != 0.0):
        g = np.asarray(g, dtype=float)
        tt = np.asarray(t, dtype=float)
        if tt.ndim == 0:
            r = r + 0.5 * g * float(tt) ** 2
            v = v + g * float(tt)
        else:
            r = r + 0.5 * tt[:, None] ** 2 * g[None, :]
            v = v + tt[:, None] * g[None, :]
    return r, v


def direction_frame(theta: float, phi: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit vectors of the tether direction and its two angles (physics.md §2).

    ``e_r = (cos phi sin theta, sin phi, cos phi cos theta)`` so that
    ``theta = atan2(x, z)`` and ``phi = asin(y / |r|)`` as in
    :func:`~tss_dynamics.interface.relative_angles`;
    ``e_theta = (cos theta, 0, -sin theta)`` (= d e_r/d theta / cos phi) and
    ``e_phi = (-sin phi sin theta, cos phi, -sin phi cos theta)`` (= d e_r/d phi).

    Parameters
    ----------
    theta, phi : float
        In-plane and out-of-plane angle [rad].

    Returns
    -------
    e_r, e_theta, e_phi : ndarray, shape (3,)
    """
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(phi), math.sin(phi)
    e_r = np.array([cp * st, sp, cp * ct])
    e_t = np.array([ct, 0.0, -st])
    e_p = np.array([-sp * st, cp, -sp * ct])
    return e_r, e_t, e_p


def relative_from_angles(length, length_rate, theta, theta_rate, phi, phi_rate):
    """Relative position and velocity of the subsatellite from the dumbbell coordinates.

    ``r = L e_r``, ``v = L' e_r + L cos(phi) theta' e_theta + L phi' e_phi``
    (see :func:`direction_frame`).

    Parameters
    ----------
    length, length_rate : float
        Distance L [m] and its rate L' [m/s].
    theta, theta_rate : float
        In-plane angle [rad] and its rate relative to the orbital frame [rad/s].
    phi, phi_rate : float
        Out-of-plane angle [rad] and its rate [rad/s].

    Returns
    -------
    r, v : ndarray, shape (3,)
        Master→subsatellite position [m] and velocity [m/s].
    """
    e_r, e_t, e_p = direction_frame(theta, phi)
    r = length * e_r
    v = length_rate * e_r + length * math.cos(phi) * theta_rate * e_t + length * phi_rate * e_p
    return r, v


def initial_separation_rate(scenario, initial_velocity=None) -> float:
    """Initial rate of change of the distance L'(0) [m/s].

    ``scenario.initial.separation_rate_m_s`` when set, else ``initial_velocity`` when
    given, else the deployment law's velocity at t = 0 (``deployment.kind: plan`` needs
    ``initial_velocity``: the core does not run the planner; the runner passes it).

    Parameters
    ----------
    scenario : Scenario
    initial_velocity : float, optional
        Winch velocity at t = 0 [m/s].

    Returns
    -------
    float
        [m/s]
    """
    if scenario.initial.separation_rate_m_s is not None:
        return float(scenario.initial.separation_rate_m_s)
    if initial_velocity is not None:
        v = float(initial_velocity)
        if not math.isfinite(v):
            raise ValueError(f"initial_velocity must be finite, got {initial_velocity!r}")
        return v
    return float(make_law(scenario).velocity(0.0))


def check_point_masses(scenario, model: str) -> None:
    """Refuse scenarios the point-mass models cannot represent (rigid bodies, offsets).

    Raises
    ------
    ValueError
        When either body has ``rigid: true`` or a non-zero ``attachment_offset_m``.
    """
    for name in ("master", "subsatellite"):
        body = getattr(scenario, name)
        if body.rigid or any(c != 0.0 for c in body.attachment_offset_m):
            raise ValueError(
                f"the {model} model treats both satellites as point masses joined at their "
                f"centres of mass; {name}.rigid / {name}.attachment_offset_m are not supported "
                f"(use model 'ancf' for the rigid-body scenarios of paper Sec. 5.3)")


def initial_relative_state(scenario, separation_rate: float) -> tuple[np.ndarray, np.ndarray]:
    """Master→subsatellite position and velocity at t = 0 from ``scenario.initial``.

    Parameters
    ----------
    scenario : Scenario
    separation_rate : float
        L'(0) [m/s], see :func:`initial_separation_rate`.

    Returns
    -------
    r0, v0 : ndarray, shape (3,)
        [m], [m/s] in the orbital frame.
    """
    ini = scenario.initial
    return relative_from_angles(ini.length_m, separation_rate, ini.in_plane_angle_rad,
                                ini.in_plane_rate_rad_s, ini.out_of_plane_angle_rad,
                                ini.out_of_plane_rate_rad_s)


def initial_centre_of_mass(scenario, r0, v0) -> tuple[np.ndarray, np.ndarray]:
    """Centre of mass position and velocity at t = 0 (``initial.origin``).

    ``center_of_mass``: the centre of mass is at O at rest (it then stays there under
    the Hill field).  ``master``: the master is at O at rest, so the centre of mass
    starts at ``m2/(m1 + m2) r0`` with velocity ``m2/(m1 + m2) v0``.  The tether's
    own mass is not counted.

    Parameters
    ----------
    scenario : Scenario
    r0, v0 : array_like, shape (3,)
        Initial relative state [m], [m/s].

    Returns
    -------
    c0, vc0 : ndarray, shape (3,)
    """
    if scenario.initial.origin == "center_of_mass":
        return np.zeros(3), np.zeros(3)
    m1, m2 = scenario.master.mass_kg, scenario.subsatellite.mass_kg
    f = m2 / (m1 + m2)
    return f * np.asarray(r0, dtype=float), f * np.asarray(v0, dtype=float)


def point_mass_snapshot(*, t, model, scenario, deployed_length, deployment_velocity,
                        r, v, c, vc, tension) -> Snapshot:
    """Two-node snapshot of a point-mass model (master = node 0, subsatellite = node 1).

    The satellites sit at ``c - m2/M r`` and ``c + m1/M r`` (``M = m1 + m2``); the
    tether is one straight element with axial force ``tension``; it is counted slack
    when ``tension <= 0``.  Attitudes stay at their initial values with zero rate.

    Parameters
    ----------
    t : float
        [s]
    model : str
    scenario : Scenario
    deployed_length, deployment_velocity : float
        Winch length [m] and pay-out velocity [m/s].
    r, v : ndarray, shape (3,)
        Master→subsatellite position [m] and velocity [m/s].
    c, vc : ndarray, shape (3,)
        Centre of mass position [m] and velocity [m/s].
    tension : float
        Tether tension [N] (may be negative for a prescribed-length dumbbell).

    Returns
    -------
    Snapshot
    """
    m1, m2 = scenario.master.mass_kg, scenario.subsatellite.mass_kg
    f1, f2 = m2 / (m1 + m2), m1 / (m1 + m2)
    p1, p2 = c - f1 * r, c + f2 * r
    u1, u2 = vc - f1 * v, vc + f2 * v
    theta, phi = relative_angles(r)
    tension = float(tension)
    return Snapshot(
        t=float(t), model=model, deployed_length=float(deployed_length),
        deployment_velocity=float(deployment_velocity), distance=float(np.linalg.norm(r)),
        in_plane_angle=theta, out_of_plane_angle=phi,
        node_positions=np.array([p1, p2]), node_velocities=np.array([u1, u2]),
        node_arc_length=np.array([0.0, float(deployed_length)]),
        axial_force=np.array([tension]), tension_master=tension, tension_subsatellite=tension,
        slack_elements=slack_count([tension]),
        master=BodyState("master", p1, u1, np.array(scenario.master.attitude_xyzw, dtype=float)),
        subsatellite=BodyState("subsatellite", p2, u2,
                               np.array(scenario.subsatellite.attitude_xyzw, dtype=float)),
    )


class AnalyticModel(TetherModel):
    """Tension-free relative motion in closed form (paper Sec. 5.1.1, physics.md §1).

    The subsatellite moves relative to the master by :func:`cw_state` from the initial
    state of ``scenario.initial`` whatever the winch does; the winch command only
    advances the reported ``deployed_length`` (``L0 + integral v dt``).  Tension is
    zero, so the single element is reported slack.  The centre of mass moves freely
    (:func:`initial_centre_of_mass`).

    Parameters
    ----------
    scenario : Scenario
        Uses ``orbit`` (``hill`` or ``uniform``), the masses and ``initial``.
    initial_velocity : float, optional
        Winch velocity at t = 0 [m/s], used for L'(0) when
        ``initial.separation_rate_m_s`` is null (see :func:`initial_separation_rate`).
    """

    name = "analytic"

    def __init__(self, scenario, initial_velocity=None):
        check_point_masses(scenario, self.name)
        self._scenario = scenario
        self._w, self._g = field_parameters(scenario.orbit, self.name)
        rate = initial_separation_rate(scenario, initial_velocity)
        self._r0, self._v0 = initial_relative_state(scenario, rate)
        self._c0, self._vc0 = initial_centre_of_mass(scenario, self._r0, self._v0)
        self._t = 0.0
        self._length = float(scenario.initial.length_m)
        self._velocity = float(initial_velocity) if initial_velocity is not None else rate

    @property
    def t(self) -> float:
        return self._t

    def advance(self, t_end: float, velocity: float, acceleration: float = 0.0) -> None:
        """Move to ``t_end`` [s]; the command [m/s, m/s^2] only moves the winch length."""
        dt = float(t_end) - self._t
        if not dt >= 0.0:
            raise ValueError(f"advance needs t_end >= t = {self._t} s, got {t_end!r}")
        if not (math.isfinite(velocity) and math.isfinite(acceleration)):
            raise ValueError(f"winch command must be finite, got {velocity!r}, {acceleration!r}")
        self._length += velocity * dt + 0.5 * acceleration * dt * dt
        self._velocity = velocity + acceleration * dt
        self._t = float(t_end)

    def relative_state(self, t=None):
        """Master→subsatellite position [m] and velocity [m/s] at ``t`` (default: now)."""
        return cw_state(self._t if t is None else t, self._r0, self._v0, self._w)

    def snapshot(self) -> Snapshot:
        r, v = self.relative_state()
        c, vc = free_state(self._t, self._c0, self._vc0, self._w, self._g)
        return point_mass_snapshot(t=self._t, model=self.name, scenario=self._scenario,
                                   deployed_length=self._length,
                                   deployment_velocity=self._velocity,
                                   r=r, v=v, c=c, vc=vc, tension=0.0)
