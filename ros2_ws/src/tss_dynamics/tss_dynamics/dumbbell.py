"""Three-dimensional dumbbell model: two point masses joined by a massless straight tether.

Equations (derived here from the per-unit-mass relative acceleration of physics.md §1)
---------------------------------------------------------------------------------------
The subsatellite's position relative to the master is ``r = L e_r`` with

    e_r = (cos(phi) sin(theta), sin(phi), cos(phi) cos(theta))

(``theta`` in-plane angle from the local vertical z, positive ahead in the flight
direction; ``phi`` out-of-plane angle; see
:func:`tss_dynamics.analytic.direction_frame` for ``e_theta``, ``e_phi``).  The tension
``T`` pulls the subsatellite towards the master and the master towards the
subsatellite, so the relative acceleration is (Hill field, physics.md §1)

    r'' = (2 w vz, -w^2 y, -2 w vx + 3 w^2 z) - (T / m) e_r,     m = m1 m2 / (m1 + m2).

Writing ``r''`` in the spherical basis (``r''.e_r = L'' - L phi'^2 - L cos^2(phi)
theta'^2`` and so on) and projecting the right-hand side on ``e_r``, ``e_theta``,
``e_phi`` gives, with ``W = theta' - w``:

    L''     = L [ phi'^2 + cos^2(phi) W^2 - w^2 + 3 w^2 cos^2(phi) cos^2(theta) ] - T/m
    theta'' = -2 (L'/L) W + 2 tan(phi) phi' W - 3 w^2 sin(theta) cos(theta)
    phi''   = -2 (L'/L) phi' - sin(phi) cos(phi) [ W^2 + 3 w^2 cos^2(theta) ]

With ``phi = phi' = 0`` these are exactly the planar equations of physics.md §2.
A disturbance force ``F`` on the subsatellite (``scenario.dispersion.disturbance``,
:func:`tss_dynamics.dispersion.disturbance_force`) adds ``F / m2`` to ``r''``: ``F.e_r / m2``
to ``L''`` (tension mode; in the length mode it raises the tension by ``m F.e_r / m2``),
``F.e_theta / (m2 L cos(phi))`` to ``theta''`` and ``F.e_phi / (m2 L)`` to ``phi''``.
Station keeping (``L' = 0``, ``theta = phi = 0``) needs ``T = 3 m w^2 L``; small
in-plane librations have the rate ``sqrt(3) w``, small out-of-plane ones ``2 w``.  The
``uniform`` field (ground rigs) is the same system with ``w = 0`` (a uniform gravity
does not act on the relative motion); ``two_body`` is refused.

Two ways to drive it
--------------------
*Tension as output* (``mode == "length"``, the default): the winch prescribes
``L(t)``: over each :meth:`DumbbellModel.advance` the pay-out velocity is
``v + a (t - t0)``, so ``L' = v`` at the start of the period and ``L'' = a``; the state
is then ``(theta, theta', phi, phi')`` and the tension follows from the radial equation,

    T = m ( L [ phi'^2 + cos^2(phi) W^2 - w^2 + 3 w^2 cos^2(phi) cos^2(theta) ] - L'' ).

It comes out negative when the prescribed motion would need the tether to push: it is
reported as is (and the element counted slack), not clipped — a rigid rod can push, a
tether cannot, and the sign is the useful diagnostic.

*Tension as input* (``mode == "tension"``, the planner's form): ``T(t)`` is given and
``L`` evolves by the radial equation.  :meth:`DumbbellModel.advance_tension` takes a
tension that is linear over the interval; a model built with ``tension=...`` (or from a
scenario with ``tether.tension_ignored: true``, then ``T = 0``: the paper's Sec. 5.1.1)
uses that constant tension in :meth:`advance`, where the winch command then only moves
the reported ``deployed_length``.

Tether-mass correction (optional, ``tether_mass=True``)
------------------------------------------------------
The reduced mass ``m`` is replaced everywhere by the effective mass of a straight
uniform tether of mass ``mt = rho A L`` between the end masses (Beletsky & Levin,
*Dynamics of Space Tether Systems*, 1993):

    m* = (m1 + mt/2)(m2 + mt/2) / (m1 + m2 + mt) - mt/6,

so the moment of inertia about the centre of mass is ``m* L^2``; because ``m*`` varies
with ``L`` the angular equations get ``2 L'/L -> 2 L'/L + m*'/m*`` (angular momentum
balance of ``m* L^2 W``; the momentum carried by tether leaving the winch is
neglected).  The reported tension is then an effective value, not the tension
distribution along a massive tether.

Singularities and integration
-----------------------------
The angles are undefined at ``L = 0`` and ``theta`` at ``phi = ±90 deg``.  The model
refuses ``L0 <= min_length_m`` (default 1 mm) and raises
:class:`~tss_dynamics.interface.SolverFailure` when ``L`` falls below that floor or
``|cos(phi)| < 1e-6`` (paper Sec. 5.1.1: the dumbbell fails near ``t = 5685 s`` where the
tension-free distance returns to zero).  Integration: the explicit Runge–Kutta 8(5,3)
pair of Dormand & Prince (DOP853, the tableau of :class:`scipy.integrate.DOP853`, with
scipy's error norm and step control), compiled with Numba: 100 000 advances of 0.1 s (a 10 000 s
mission at 10 Hz commands) take about 0.3 s, ~4 s through the runner with its
per-period snapshot; ``rtol = 1e-10``, ``atol = 1e-12``.  The step size is carried
from one advance to the next.
"""

from __future__ import annotations

import dataclasses
import math

import numba
import numpy as np
from scipy.integrate import DOP853 as _DOP853

from tss_dynamics.analytic import (check_point_masses, field_parameters, free_state,
                                   initial_centre_of_mass, initial_separation_rate,
                                   point_mass_snapshot, relative_from_angles)
from tss_dynamics.dispersion import disturbance_force
from tss_dynamics.interface import Probe, Snapshot, SolverFailure, TetherModel, make_probe

_STAGES = 12
_A = np.ascontiguousarray(_DOP853.A[:_STAGES, :_STAGES], dtype=np.float64)
_B = np.ascontiguousarray(_DOP853.B, dtype=np.float64)
_C = np.ascontiguousarray(_DOP853.C[:_STAGES], dtype=np.float64)
_E3 = np.ascontiguousarray(_DOP853.E3, dtype=np.float64)
_E5 = np.ascontiguousarray(_DOP853.E5, dtype=np.float64)

# layout of the parameter vector handed to the compiled right-hand side
_P_MODE, _P_W, _P_M1, _P_M2, _P_LAMBDA, _P_ACC, _P_T0, _P_TRATE, _P_TSTART = range(9)
_P_FC, _P_FP, _P_PHASE = 9, 12, 15     # disturbance: constant force (3), periodic amplitude (3), phase
_N_PAR = 16
_MODE_LENGTH, _MODE_TENSION = 0.0, 1.0

# status codes of _integrate
_OK, _BELOW_FLOOR, _POLE, _STEP_UNDERFLOW, _TOO_MANY_STEPS = range(5)
_COS_PHI_MIN = 1e-6


@numba.njit(cache=True)
def _effective_mass(length, m1, m2, lam):
    """(m*, dm*/dL) of the module docstring; the reduced mass when ``lam == 0``."""
    if lam == 0.0:
        return m1 * m2 / (m1 + m2), 0.0
    mt = lam * length
    a = m1 + 0.5 * mt
    b = m2 + 0.5 * mt
    s = m1 + m2 + mt
    ms = a * b / s - mt / 6.0
    dms = lam * (0.5 * (a + b) / s - a * b / (s * s) - 1.0 / 6.0)
    return ms, dms


@numba.njit(cache=True)
def _radial_term(y, w):
    """``L [phi'^2 + cos^2(phi) W^2 - w^2 + 3 w^2 cos^2(phi) cos^2(theta)]`` [m/s^2]."""
    cph = math.cos(y[4])
    cth = math.cos(y[2])
    big_w = y[3] - w
    return y[0] * (y[5] * y[5] + cph * cph * big_w * big_w - w * w
                   + 3.0 * w * w * cph * cph * cth * cth)


@numba.njit(cache=True)
def _disturbance(t, y, p):
    """Components ``(F.e_r, F.e_theta, F.e_phi) / m2`` of the disturbance force on the
    subsatellite, ``F = F_c + F_p cos(w t + phase)`` (orbital frame) [m/s^2]."""
    c = math.cos(p[_P_W] * t + p[_P_PHASE])
    fx = p[_P_FC] + p[_P_FP] * c
    fy = p[_P_FC + 1] + p[_P_FP + 1] * c
    fz = p[_P_FC + 2] + p[_P_FP + 2] * c
    sth, cth = math.sin(y[2]), math.cos(y[2])
    sph, cph = math.sin(y[4]), math.cos(y[4])
    m2 = p[_P_M2]
    f_r = (fx * cph * sth + fy * sph + fz * cph * cth) / m2
    f_t = (fx * cth - fz * sth) / m2
    f_p = (-fx * sph * sth + fy * cph - fz * sph * cth) / m2
    return f_r, f_t, f_p


@numba.njit(cache=True)
def _tension(t, y, p):
    """Tether tension [N]: the input law, or the radial equation for a prescribed L''."""
    if p[_P_MODE] == _MODE_TENSION:
        return p[_P_T0] + p[_P_TRATE] * (t - p[_P_TSTART])
    ms, _ = _effective_mass(y[0], p[_P_M1], p[_P_M2], p[_P_LAMBDA])
    f_r, _, _ = _disturbance(t, y, p)
    return ms * (_radial_term(y, p[_P_W]) + f_r - p[_P_ACC])


@numba.njit(cache=True)
def _rhs(t, y, p, out):
    """d/dt of ``y = (L, L', theta, theta', phi, phi')`` (equations of the module docstring)."""
    w = p[_P_W]
    length, rate = y[0], y[1]
    sth, cth = math.sin(y[2]), math.cos(y[2])
    sph, cph = math.sin(y[4]), math.cos(y[4])
    big_w = y[3] - w
    ms, dms = _effective_mass(length, p[_P_M1], p[_P_M2], p[_P_LAMBDA])
    f_r, f_t, f_p = _disturbance(t, y, p)
    if p[_P_MODE] == _MODE_TENSION:
        tension = p[_P_T0] + p[_P_TRATE] * (t - p[_P_TSTART])
        acc = _radial_term(y, w) + f_r - tension / ms
    else:
        acc = p[_P_ACC]
    k = 2.0 * rate / length + dms * rate / ms
    out[0] = rate
    out[1] = acc
    out[2] = y[3]
    out[3] = (-k * big_w + 2.0 * (sph / cph) * y[5] * big_w - 3.0 * w * w * sth * cth
              + f_t / (length * cph))
    out[4] = y[5]
    out[5] = -k * y[5] - sph * cph * (big_w * big_w + 3.0 * w * w * cth * cth) + f_p / length


@numba.njit(cache=True)
def _rms(v, scale):
    s = 0.0
    for i in range(v.size):
        q = v[i] / scale[i]
        s += q * q
    return math.sqrt(s / v.size)


@numba.njit(cache=True)
def _initial_step(t, y, f0, p, rtol, atol, span):
    """Starting step of Hairer, Nørsett & Wanner (II.4), as scipy's ``select_initial_step``."""
    n = y.size
    scale = atol + np.abs(y) * rtol
    d0 = _rms(y, scale)
    d1 = _rms(f0, scale)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, span)
    y1 = y + h0 * f0
    f1 = np.empty(n)
    _rhs(t + h0, y1, p, f1)
    d2 = _rms(f1 - f0, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100.0 * h0, h1, span)


@numba.njit(cache=True)
def _integrate(y, t, t_end, h, p, rtol, atol, min_length, max_steps, a_tab, b_tab, c_tab, e3, e5):
    """Advance ``y`` in place from ``t`` to ``t_end`` with adaptive DOP853 steps.

    Returns ``(status, t, h_next, steps)``; on a status other than ``_OK`` ``y`` and ``t``
    hold the last accepted state.
    """
    if not t_end > t:
        return _OK, t, h, 0
    n = y.size
    k_st = np.empty((_STAGES + 1, n))
    ys = np.empty(n)
    y_new = np.empty(n)
    _rhs(t, y, p, k_st[0])
    if h <= 0.0:
        h = _initial_step(t, y, k_st[0], p, rtol, atol, t_end - t)
    steps = 0
    while t < t_end:
        if steps >= max_steps:
            return _TOO_MANY_STEPS, t, h, steps
        h_min = 10.0 * (np.nextafter(abs(t), np.inf) - abs(t))
        rejected = False
        while True:
            span = t_end - t
            truncated = h >= span
            h_try = span if truncated else h
            for s in range(1, _STAGES):
                for i in range(n):
                    acc = 0.0
                    for j in range(s):
                        acc += a_tab[s, j] * k_st[j, i]
                    ys[i] = y[i] + h_try * acc
                _rhs(t + c_tab[s] * h_try, ys, p, k_st[s])
            for i in range(n):
                acc = 0.0
                for j in range(_STAGES):
                    acc += b_tab[j] * k_st[j, i]
                y_new[i] = y[i] + h_try * acc
            _rhs(t + h_try, y_new, p, k_st[_STAGES])
            err5 = 0.0
            err3 = 0.0
            for i in range(n):
                sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                q5 = 0.0
                q3 = 0.0
                for j in range(_STAGES + 1):
                    q5 += e5[j] * k_st[j, i]
                    q3 += e3[j] * k_st[j, i]
                err5 += (q5 / sc) ** 2
                err3 += (q3 / sc) ** 2
            if err5 == 0.0 and err3 == 0.0:
                err = 0.0
            else:
                err = h_try * err5 / math.sqrt((err5 + 0.01 * err3) * n)
            if not math.isfinite(err):
                err = 1e300
            if err < 1.0:
                factor = 10.0 if err == 0.0 else min(10.0, 0.9 * err ** (-1.0 / 8.0))
                if rejected:
                    factor = min(1.0, factor)
                h_next = h_try * factor
                if truncated and not rejected:
                    h_next = max(h_next, h)
                t = t_end if truncated else t + h_try
                for i in range(n):
                    y[i] = y_new[i]
                    k_st[0, i] = k_st[_STAGES, i]
                h = h_next
                break
            h = h_try * max(0.2, 0.9 * err ** (-1.0 / 8.0))
            rejected = True
            if h < h_min:
                return _STEP_UNDERFLOW, t, h, steps
        steps += 1
        if y[0] < min_length:
            return _BELOW_FLOOR, t, h, steps
        if abs(math.cos(y[4])) < _COS_PHI_MIN:
            return _POLE, t, h, steps
    return _OK, t, h, steps


class DumbbellModel(TetherModel):
    """3-D dumbbell of the module docstring, implementing :class:`TetherModel`.

    Parameters
    ----------
    scenario : Scenario
        Uses ``orbit`` (``hill`` or ``uniform``), ``master.mass_kg``,
        ``subsatellite.mass_kg``, ``initial`` (L0, theta0, theta0', phi0, phi0',
        separation rate, origin) and, with ``tether_mass``, the tether's density and
        diameter; ``tether.tension_ignored`` selects the tension mode with ``T = 0``.
    initial_velocity : float, optional
        Winch velocity at t = 0 [m/s]: L'(0) when ``initial.separation_rate_m_s`` is
        null (otherwise the deployment law is evaluated at t = 0).
    initial_acceleration : float, optional
        L''(0) used for the tension of the t = 0 snapshot in the length mode [m/s^2].
    tension : float, optional
        Constant tether tension [N]: selects the tension mode (L free).
    tether_mass : bool
        Apply the effective-mass correction of the module docstring.
    min_length_m : float
        Floor of L below which the model is singular [m].
    rtol, atol : float
        Tolerances of the DOP853 integration.
    max_steps : int
        Most integration steps in one advance before :class:`SolverFailure`.

    Raises
    ------
    ValueError
        For an unsupported scenario (two-body field, rigid bodies, attachment offsets),
        ``L0 <= min_length_m`` or ``|phi0|`` at 90 deg.
    """

    name = "dumbbell"

    def __init__(self, scenario, *, initial_velocity=None, initial_acceleration=0.0, tension=None,
                 tether_mass=False, min_length_m=1e-3, rtol=1e-10, atol=1e-12,
                 max_steps=1_000_000):
        check_point_masses(scenario, self.name)
        w, g = field_parameters(scenario.orbit, self.name)
        ini = scenario.initial
        if not (min_length_m > 0.0 and math.isfinite(min_length_m)):
            raise ValueError(f"min_length_m must be a positive length, got {min_length_m!r}")
        if not ini.length_m > min_length_m:
            raise ValueError(
                f"the dumbbell model is singular at L = 0: initial.length_m = {ini.length_m} m "
                f"must exceed its floor {min_length_m} m (paper Sec. 5.1.1 starts the dumbbell "
                f"at L0 = 0.01 m; the analytic and ancf models accept L0 = 0)")
        if abs(math.cos(ini.out_of_plane_angle_rad)) < _COS_PHI_MIN:
            raise ValueError("initial.out_of_plane_angle_rad at ±90 deg: the in-plane angle is "
                             "undefined there (dumbbell pole singularity)")
        self._scenario = scenario
        self._g = g
        self._min_length = float(min_length_m)
        self._rtol, self._atol = float(rtol), float(atol)
        self._max_steps = int(max_steps)
        rate = initial_separation_rate(scenario, initial_velocity)
        self._y = np.array([ini.length_m, rate, ini.in_plane_angle_rad, ini.in_plane_rate_rad_s,
                            ini.out_of_plane_angle_rad, ini.out_of_plane_rate_rad_s], dtype=float)
        r0, v0 = relative_from_angles(*self._y)
        self._c0, self._vc0 = initial_centre_of_mass(scenario, r0, v0)
        lam = 0.0
        if tether_mass:
            t_set = scenario.tether
            lam = t_set.mass_per_length_kg_m
        if tension is None and scenario.tether.tension_ignored:
            tension = 0.0
        if tension is not None and not math.isfinite(float(tension)):
            raise ValueError(f"tension must be finite, got {tension!r}")
        self._mode = "length" if tension is None else "tension"
        self._p = np.zeros(_N_PAR)
        self._p[_P_MODE] = _MODE_LENGTH if tension is None else _MODE_TENSION
        self._p[_P_W] = w
        self._p[_P_M1] = scenario.master.mass_kg
        self._p[_P_M2] = scenario.subsatellite.mass_kg
        self._p[_P_LAMBDA] = lam
        self._p[_P_ACC] = float(initial_acceleration)
        self._p[_P_T0] = 0.0 if tension is None else float(tension)
        dist = scenario.dispersion.disturbance
        if dist.active:
            self._p[_P_FC:_P_FC + 3] = disturbance_force(
                dataclasses.replace(dist, periodic_force_n=[0.0, 0.0, 0.0]),
                scenario.orbit.altitude_m, 0.0)
            self._p[_P_FP:_P_FP + 3] = dist.periodic_force_n
            self._p[_P_PHASE] = dist.periodic_phase_rad
        self._t = 0.0
        self._h = 0.0
        self._winch_length = float(ini.length_m)
        self._winch_velocity = float(initial_velocity) if initial_velocity is not None else rate
        self._constant_tension = 0.0 if tension is None else float(tension)
        self.steps = 0
        """Integration steps taken since construction."""

    # ---------------------------------------------------------------- properties
    @property
    def t(self) -> float:
        return self._t

    @property
    def mode(self) -> str:
        """``length`` (winch prescribes L, T is an output) or ``tension`` (T given)."""
        return self._mode

    @property
    def orbit_rate(self) -> float:
        """w of the Hill terms [rad/s] (0 for the uniform field)."""
        return float(self._p[_P_W])

    @property
    def reduced_mass(self) -> float:
        """m (or m* with the tether-mass correction) at the current length [kg]."""
        return float(_effective_mass(self._y[0], self._p[_P_M1], self._p[_P_M2],
                                     self._p[_P_LAMBDA])[0])

    @property
    def state(self) -> dict:
        """Current ``length`` [m], ``length_rate`` [m/s], ``theta`` [rad], ``theta_rate``
        [rad/s], ``phi`` [rad], ``phi_rate`` [rad/s]."""
        keys = ("length", "length_rate", "theta", "theta_rate", "phi", "phi_rate")
        return dict(zip(keys, map(float, self._y)))

    @property
    def tension(self) -> float:
        """Tether tension now [N]; negative when a prescribed L(t) would need a push."""
        return float(_tension(self._t, self._y, self._p))

    # ---------------------------------------------------------------- stepping
    def _check_span(self, t_end):
        t_end = float(t_end)
        if not (math.isfinite(t_end) and t_end >= self._t):
            raise ValueError(f"advance needs a finite t_end >= t = {self._t} s, got {t_end!r}")
        return t_end

    def _run(self, t_end):
        status, t, h, steps = _integrate(self._y, self._t, t_end, self._h, self._p, self._rtol,
                                         self._atol, self._min_length, self._max_steps,
                                         _A, _B, _C, _E3, _E5)
        self._t, self._h = float(t), float(h)
        self.steps += int(steps)
        if status == _OK:
            self._t = t_end
            return
        where = f"at t = {self._t:.6g} s"
        if status == _BELOW_FLOOR:
            msg = (f"dumbbell model: the distance L = {self._y[0]:.3g} m fell below its floor "
                   f"{self._min_length:g} m {where}; the dumbbell's angles are singular at L = 0 "
                   f"(physics.md §2, paper Sec. 5.1.1)")
        elif status == _POLE:
            msg = (f"dumbbell model: the out-of-plane angle reached ±90 deg {where}, where the "
                   f"in-plane angle is undefined")
        elif status == _STEP_UNDERFLOW:
            msg = (f"dumbbell model: the integration step shrank to nothing {where} "
                   f"(L = {self._y[0]:.3g} m); the motion is singular or non-finite")
        else:
            msg = f"dumbbell model: more than {self._max_steps} steps in one advance {where}"
        raise SolverFailure(msg)

    def advance(self, t_end: float, velocity: float, acceleration: float = 0.0) -> None:
        """Integrate to ``t_end`` under the winch command (:meth:`TetherModel.advance`).

        Length mode: ``L' = velocity`` at the current time and ``L'' = acceleration``
        until ``t_end``; the tension follows.  Tension mode: the constant tension of the
        construction acts and the command only moves the reported deployed length.

        Parameters
        ----------
        t_end : float
            [s], >= :attr:`t`.
        velocity : float
            Pay-out velocity at the current time [m/s].
        acceleration : float
            Pay-out acceleration over the interval [m/s^2].

        Raises
        ------
        SolverFailure
            When L falls below the floor or the integration cannot proceed.
        """
        t_end = self._check_span(t_end)
        velocity, acceleration = float(velocity), float(acceleration)
        if not (math.isfinite(velocity) and math.isfinite(acceleration)):
            raise ValueError(f"winch command must be finite, got {velocity!r}, {acceleration!r}")
        dt = t_end - self._t
        if self._mode == "length":
            l_start = self._y[0]
            self._y[1] = velocity
            self._p[_P_MODE] = _MODE_LENGTH
            self._p[_P_ACC] = acceleration
            self._run(t_end)
            # L(t) is a polynomial: pin it to the exact value against round-off drift
            self._y[0] = l_start + velocity * dt + 0.5 * acceleration * dt * dt
            self._y[1] = velocity + acceleration * dt
            self._winch_length = self._y[0]
            self._winch_velocity = self._y[1]
        else:
            self._p[_P_T0], self._p[_P_TRATE] = self._constant_tension, 0.0
            self._p[_P_TSTART] = self._t
            self._run(t_end)
            self._winch_length += velocity * dt + 0.5 * acceleration * dt * dt
            self._winch_velocity = velocity + acceleration * dt

    def advance_tension(self, t_end: float, tension: float, tension_rate: float = 0.0) -> None:
        """Integrate to ``t_end`` with a given tension ``T = tension + tension_rate (t - t0)``.

        The planner's form of the dumbbell: L evolves by the radial equation.  Usable
        in either mode; the reported deployed length becomes L itself, and until the next
        :meth:`advance` the reported tension is this law's.  A later :meth:`advance`
        returns to the model's own mode (length: the winch; tension: the constant
        tension of the construction).

        Parameters
        ----------
        t_end : float
            [s], >= :attr:`t`.
        tension : float
            Tension at the current time [N].
        tension_rate : float
            dT/dt over the interval [N/s].
        """
        t_end = self._check_span(t_end)
        tension, tension_rate = float(tension), float(tension_rate)
        if not (math.isfinite(tension) and math.isfinite(tension_rate)):
            raise ValueError(f"tension must be finite, got {tension!r}, {tension_rate!r}")
        self._p[_P_MODE] = _MODE_TENSION
        self._p[_P_T0], self._p[_P_TRATE], self._p[_P_TSTART] = tension, tension_rate, self._t
        self._run(t_end)
        self._winch_length, self._winch_velocity = float(self._y[0]), float(self._y[1])

    # ---------------------------------------------------------------- output
    def relative_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Master→subsatellite position [m] and velocity [m/s] now."""
        return relative_from_angles(*self._y)

    def probe(self) -> Probe:
        """:meth:`snapshot`'s probe without the snapshot: one straight element carrying
        :attr:`tension` (the runner probes every control period)."""
        tension = self.tension
        r, _ = self.relative_state()
        return make_probe(self._t, self._winch_length, float(np.linalg.norm(r)), tension, tension,
                          np.array([tension]))

    def snapshot(self) -> Snapshot:
        r, v = self.relative_state()
        c, vc = free_state(self._t, self._c0, self._vc0, self.orbit_rate, self._g)
        return point_mass_snapshot(t=self._t, model=self.name, scenario=self._scenario,
                                   deployed_length=self._winch_length,
                                   deployment_velocity=self._winch_velocity,
                                   r=r, v=v, c=c, vc=vc, tension=self.tension)
