"""Feedback winch control: a time-varying LQR tracking the plan (docs/closed-loop.md).

Model (planar dumbbell in length mode, physics.md §2): the winch sets the pay-out
acceleration ``u = L''`` (the command's feed-forward acceleration; the velocity is its
integral, so it stays continuous), and with ``x = (L, L', theta, theta')``

    L''     = u
    theta'' = -2 (L' / L) (theta' - w) - 3 w^2 sin(theta) cos(theta)

Linearised along the plan ``(L*, v*, theta*, theta*', u*)(t)``: ``dx' = A(t) dx + B du``
with ``W* = theta*' - w``,

    A = [[0, 1, 0, 0], [0, 0, 0, 0], [0, 0, 0, 1],
         [2 v* W* / L*^2, -2 W* / L*, -3 w^2 cos(2 theta*), -2 v* / L*]]
    B = [0, 1, 0, 0]^T.

The Coriolis term ``-2 (L' / L) W`` is the handle: paying out while the tether trails
pumps theta down, reeling in pumps it up (retrieval's instability).  Weighting ``u``
weights the tension change (``dT = -m du`` on the rigid tether), so the correction
does not jerk the tether.  The gains
are those of the finite-horizon LQR (Anderson & Moore, *Optimal Control: Linear
Quadratic Methods*, 1990, ch. 3) with ``J = int(dx^T Q dx + du^T R du) dt``: the
Riccati ODE

    -P' = A^T P + P A - P B R^-1 B^T P + Q

solved backwards from the plan's end with :func:`scipy.integrate.solve_ivp`, from
``P(tf) = P_inf``, the algebraic Riccati solution of the end state (station keeping,
:func:`scipy.linalg.solve_continuous_are`); after the plan the constant gain of
``P_inf`` holds the end state.  ``Q = diag(1/dL^2, 1/dv^2, 1/dtheta^2, 1/dtheta'^2)`` and
``R = 1/du^2`` (Bryson's rule, ``winch.feedback``).  The command is

    u = u*(t) - K(t) (x - x*(t)),     K = R^-1 B^T P,

sampled at ``winch.feedback.rate_hz`` and fed through the winch limits with a
continuous velocity (:class:`FeedbackController`); the acceleration is also kept where
the nominal dumbbell's tension at the sampled state stays within the plan's tension
bounds (:func:`tension_acceleration_bounds`), so the correction never slackens the
tether on the model it was designed on.  On a deployment, a tension guard from the
measured tether (span, span rate, tension at the winch) bounds the pay-out velocity so
that a flexible tether is neither paid out slack nor snatched above the plan's bound
(:meth:`FeedbackController._guard_window`, docs/closed-loop.md).  With
``winch.feedback.tension_ripple_n`` the correction ramps in at the tether's axial-mode
rate limit (:meth:`FeedbackController._rate_limited`); with ``start_velocity: measured``
the first command starts at the winch velocity of the state at t = 0.  The design refuses a Riccati
solve that fails or leaves P not positive semi-definite, and an end-state loop
``A - B K`` that is not asymptotically stable.

Re-planning (``winch.feedback.replan_threshold_rad`` > 0): a sample whose angle error
exceeds the threshold sets :attr:`FeedbackController.replan_request` once; whoever runs
the controller (the offline runner, the winch node) answers it through
:meth:`FeedbackController.replan_answer` with a plan from that state, which is then
tracked with gains designed along it.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from tss_common import planar_dumbbell
from tss_common.physics import orbital_rate
from tss_common.profile import COLUMN_OF
from tss_dynamics.interface import in_plane_angle_rate
from tss_dynamics.winch import WinchController

LOG = logging.getLogger(__name__)


class FeedbackDesignError(ValueError):
    """The feedback cannot be designed (no planned state, Riccati failure, unstable loop)."""




def plan_columns(law) -> dict:
    """The planned ``t, length, velocity, theta, theta_dot`` of a profile law [SI].

    Raises
    ------
    FeedbackDesignError
        When the law carries no planned state (a constant or table law).
    """
    cols = getattr(law, "columns", None) or {}
    out = {}
    for key in ("t", "length", "velocity", "theta", "theta_dot"):
        if COLUMN_OF[key] not in cols:
            raise FeedbackDesignError(
                f"winch.mode feedback tracks a planned state, but the deployment law has no "
                f"{COLUMN_OF[key]!r} column: use deployment.kind plan or profile")
        out[key] = np.asarray(cols[COLUMN_OF[key]], dtype=float)
    if out["t"].size < 2 or np.any(np.diff(out["t"]) <= 0.0):
        raise FeedbackDesignError("the plan needs at least two samples with increasing times")
    return out


_B = np.array([0.0, 1.0, 0.0, 0.0])


def linearisation(w, length, velocity, theta, theta_dot):
    """``A`` (4 x 4) and ``B`` (4,) of the module docstring at one planned state.

    Parameters
    ----------
    w : float
        Orbit rate [rad/s].
    length, velocity, theta, theta_dot : float
        Planned L [m], L' [m/s], theta [rad], theta' [rad/s].
    """
    row = planar_dumbbell.angular_acceleration_gradient(length, velocity, theta, theta_dot, w,
                                                        math.sin, math.cos)
    a = np.array([[0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0], row])
    return a, _B


@dataclass
class Design:
    """Gains of the time-varying LQR.

    Attributes
    ----------
    times : ndarray
        Plan sample times [s].
    reference : ndarray, shape (n, 4)
        Planned ``(L, L', theta, theta')`` [m, m/s, rad, rad/s]; after the plan
        ``(Lf, 0, 0, 0)``.
    gains : ndarray, shape (n, 4)
        ``K(t)`` [1/s^2, 1/s, m/s^2 per rad, m/s per rad].
    final_gain : ndarray, shape (4,)
        ``K_inf`` of the end state.
    final_poles : ndarray
        Eigenvalues of the end-state loop ``A - B K_inf`` [1/s].
    """

    times: np.ndarray
    reference: np.ndarray
    gains: np.ndarray
    final_gain: np.ndarray
    final_poles: np.ndarray

    def at(self, t: float):
        """``(x*, K)`` at time ``t``: interpolated in the plan, the end state after it."""
        if t >= self.times[-1]:
            return np.array([self.reference[-1, 0], 0.0, 0.0, 0.0]), self.final_gain
        t = max(t, float(self.times[0]))
        x = np.array([np.interp(t, self.times, self.reference[:, i]) for i in range(4)])
        k = np.array([np.interp(t, self.times, self.gains[:, i]) for i in range(4)])
        return x, k


def design(law, scenario) -> Design:
    """Design the gains from the plan of ``law`` (module docstring).

    Parameters
    ----------
    law : ProfileLaw
        The planned deployment (columns ``length``, ``theta``, ``theta_dot``).
    scenario : Scenario
        The nominal scenario: orbit rate and ``winch.feedback`` weights.

    Raises
    ------
    FeedbackDesignError
        No planned state, a failed or indefinite Riccati solution, an unstable end loop.
    """
    from scipy.integrate import solve_ivp
    from scipy.linalg import solve_continuous_are

    fb = scenario.winch.feedback
    w = orbital_rate(scenario.orbit.altitude_m) if scenario.orbit.field != "uniform" else 0.0
    cols = plan_columns(law)
    q = np.diag([fb.length_tolerance_m ** -2, fb.velocity_tolerance_m_s ** -2,
                 fb.angle_tolerance_rad ** -2, fb.rate_tolerance_rad_s ** -2])
    r_inv = fb.acceleration_tolerance_m_s2 ** 2
    t = cols["t"]
    a_f, b_f = linearisation(w, cols["length"][-1], 0.0, 0.0, 0.0)
    try:
        p_f = solve_continuous_are(a_f, b_f[:, None], q, np.array([[1.0 / r_inv]]))
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise FeedbackDesignError(f"the end-state Riccati equation has no solution: {exc}") from None
    k_f = r_inv * b_f @ p_f
    poles = np.linalg.eigvals(a_f - np.outer(b_f, k_f))
    if not np.all(poles.real < 0.0):
        raise FeedbackDesignError(f"the end-state closed loop is not stable (poles {poles})")

    def rhs(tau, p_flat):
        a, b = linearisation(w, *(np.interp(tau, t, cols[k]) for k in
                                  ("length", "velocity", "theta", "theta_dot")))
        p = p_flat.reshape(4, 4)
        pb = p @ b
        return -(a.T @ p + p @ a - r_inv * np.outer(pb, pb) + q).ravel()

    sol = solve_ivp(rhs, (t[-1], t[0]), p_f.ravel(), method="LSODA", t_eval=t[::-1],
                    rtol=1e-8, atol=1e-10 * float(np.max(np.abs(p_f))))
    if not sol.success or not np.all(np.isfinite(sol.y)):
        raise FeedbackDesignError(f"the Riccati ODE did not converge: {sol.message}")
    ps = sol.y.T[::-1].reshape(-1, 4, 4)
    ps = 0.5 * (ps + ps.transpose(0, 2, 1))
    low = np.linalg.eigvalsh(ps).min(axis=1)
    if np.any(low < -1e-8 * np.abs(ps).max(axis=(1, 2))):
        raise FeedbackDesignError("the Riccati solution lost positive semi-definiteness")
    gains = r_inv * np.einsum("i,nij->nj", _B, ps)
    ref = np.column_stack([cols["length"], cols["velocity"], cols["theta"], cols["theta_dot"]])
    return Design(t, ref, gains, k_f, poles)


class FeedbackController(WinchController):
    """:class:`WinchController` that adds the LQR correction to the planned velocity.

    :meth:`observe` hands it the measured state; every ``1 / rate_hz`` of simulation
    time the correction ``-K (x - x*)`` is recomputed from the latest state and held.
    Period k's command starts at the velocity the command reached (continuous) with the
    plan's secant acceleration plus the correction, clipped to the winch's acceleration
    and velocity limits, so the limiter accepts it.  Without a state for
    ``state_timeout_s`` the correction is dropped (open-loop plan, reached at the
    acceleration limit, never an abrupt stop), logged and kept in :attr:`events`.

    Parameters
    ----------
    law : ProfileLaw
    scenario : Scenario
        The nominal scenario (``winch`` and ``winch.feedback``).
    gains : Design, optional
        Default :func:`design` of ``law``.
    """

    def __init__(self, law, scenario, gains: Design | None = None):
        super().__init__(law, scenario.winch)
        self.settings = scenario.winch.feedback
        self.winch = scenario.winch
        self.design = design(law, scenario) if gains is None else gains
        self.sample_period = 1.0 / self.settings.rate_hz
        self.correction = 0.0
        """Acceleration correction ``-K (x - x*)`` held now [m/s^2]."""
        self.applied_correction = 0.0
        """The correction the commands apply, moved towards :attr:`correction` at the
        axial-mode rate limit (``winch.feedback.tension_ripple_n``) [m/s^2]."""
        self.mode = "feedback"
        self.events: list = []
        """``(t, mode, reason)`` of every switch between feedback and open loop."""
        self._last_state_t = 0.0
        self._next_sample = -math.inf
        self._state = None
        self._w = orbital_rate(scenario.orbit.altitude_m) if scenario.orbit.field != "uniform" else 0.0
        m1, m2 = scenario.master.mass_kg, scenario.subsatellite.mass_kg
        self._mass = planar_dumbbell.reduced_mass(m1, m2)
        self._tension = (scenario.planner.tension_min_n, scenario.planner.tension_max_n)
        self._scenario = scenario
        self._ea = scenario.tether.axial_stiffness_n
        self._plan_tension = _planned_tension(law, self.design.times, self._mass, self._w)
        self._guard = None
        self._start_velocity = None   # start_velocity measured: the winch's at t = 0
        self.replan_request = None
        """``(t, L, L', theta, theta')`` of a re-plan asked for and not yet answered, else
        None (``winch.feedback.replan_threshold_rad``; at most one per run)."""
        self._replan_asked = False

    def observe(self, t: float, length: float, velocity: float, theta: float,
                theta_dot: float, tether=None) -> None:
        """Take a measured state at time ``t`` [s, m, m/s, rad, rad/s]; used when a sample
        is due.  ``tether``: the measured ``(span, span_rate, tension)`` of the tether
        (:func:`tether_measurement`) for the tension guard (on a retrieval only its
        over-tension bound), None without one."""
        self._last_state_t = float(t)
        if self.mode != "feedback":
            self._switch(t, "feedback", "state input restored")
        if t + 1e-9 < self._next_sample:
            return
        self._next_sample = t + self.sample_period
        self._state = (float(length), float(theta), float(theta_dot))
        self._guard = None
        last = self.limiter.last
        if last is None and self.settings.start_velocity == "measured":
            self._start_velocity = float(velocity)   # no command yet: start where the winch turns
        if tether is not None:   # the window in command terms, less the winch's measured error
            offset = (last.end_velocity if last is not None else self._first_velocity()) - velocity
            lo, hi = self._guard_window(t, length, *tether)
            ref = self.design.reference
            if ref[-1, 0] < ref[0, 0]:
                hi = math.inf    # a retrieval: no slack take-up (docs/closed-loop.md)
            self._guard = (lo + offset, hi + offset)
        x_ref, k = self.design.at(t)
        dx = np.array([length, velocity, theta, theta_dot]) - x_ref
        self.correction = float(-k @ dx)
        limit = self.settings.replan_threshold_rad
        if (limit > 0.0 and not self._replan_asked and abs(dx[2]) > limit
                and t < self.design.times[-1] - self.sample_period):
            self._replan_asked = True
            self.replan_request = (float(t), float(length), float(velocity), float(theta),
                                   float(theta_dot))
            self._record(t, "replan_requested", f"angle error {math.degrees(dx[2]):.3g} deg > "
                         f"replan_threshold_rad = {limit:g} rad")

    def replan_answer(self, law=None, reason: str = "") -> None:
        """The answer to :attr:`replan_request`: a new plan from the requested state (a law
        with a planned state, mission time) is tracked from now on with gains designed
        along it; None (the planner refused, or the design failed) keeps the old plan.
        Either way logged and kept in :attr:`events`."""
        t = self.replan_request[0] if self.replan_request else self._last_state_t
        self.replan_request = None
        if law is not None:
            try:
                gains = design(law, self._scenario)
            except FeedbackDesignError as exc:
                law, reason = None, f"the new plan's feedback design failed: {exc}"
        if law is None:
            self._record(t, "replan_refused", reason or "no plan")
            return
        self.law, self.design = law, gains
        self._plan_tension = _planned_tension(law, gains.times, self._mass, self._w)
        if self._state is not None:
            length, theta, theta_dot = self._state
            x_ref, k = self.design.at(t)
            v = self.limiter.last.end_velocity if self.limiter.last is not None else float(
                law.velocity(t))
            self.correction = float(-k @ (np.array([length, v, theta, theta_dot]) - x_ref))
        self._record(t, "replanned", reason or "tracking the new plan")

    def _record(self, t, what, reason):
        self.events.append((float(t), what, reason))
        LOG.info("winch at t = %.6g s: %s (%s)", t, what, reason)

    def observe_snapshot(self, snap) -> None:
        """:meth:`observe` of a model snapshot (deployed length, winch velocity, in-plane
        angle and its rate, and the tether's span, span rate and tension at the winch)."""
        self.observe(snap.t, snap.deployed_length, snap.deployment_velocity, snap.in_plane_angle,
                     in_plane_angle_rate(snap),
                     tether_measurement(snap.node_positions, snap.node_velocities,
                                        snap.tension_master))

    def _guard_window(self, t, length, span, span_rate, tension):
        """``(lowest, highest)`` pay-out velocity the tension guard allows until the next
        sample [m/s] (module docstring); infinite where it does not act."""
        plan_t = float(np.interp(t, self.design.times, self._plan_tension))  # held past the end
        compliance = length / self._ea
        stretch = span - length
        lo, hi = -math.inf, math.inf
        gain = self.settings.slack_gain_1_s
        floor = self.settings.slack_guard_fraction * plan_t
        if floor > 0.0 and tension < floor and stretch < floor * compliance:
            hi = span_rate + gain * (stretch - floor * compliance)
        t_max = self._tension[1]
        if tension > t_max:
            lo = span_rate + gain * (stretch - t_max * compliance)
        return lo, hi

    def _first_velocity(self) -> float:
        """Where the first command starts (``winch.feedback.start_velocity``) [m/s]."""
        if self._start_velocity is not None:
            return self._start_velocity
        return float(self.law.velocity(0.0))

    def _rate_limited(self, target: float) -> float:
        """The applied correction one period on, moved towards ``target`` by at most
        ``pi dT / (m T_ax) P`` (``dT`` = ``tension_ripple_n``).

        A change ``du`` of the pay-out acceleration spread over a time ``tau`` leaves the
        tether's axial mode (period ``T_ax = 2 pi (m L / EA)^1/2``, the reduced mass ``m``
        on the spring ``EA / L``) ringing with at most ``m du |sin(pi tau / T_ax)| /
        (pi tau / T_ax) <= m du T_ax / (pi tau)`` of tension (the ramp response of an
        undamped oscillator); at the rate ``j = du / tau`` that is ``m j T_ax / pi``
        whatever ``du``, hence the limit ``j = pi dT / (m T_ax)``.  A step (no limit)
        rings with ``m du``."""
        ripple = self.settings.tension_ripple_n
        if ripple <= 0.0:
            return target
        length = self._state[0] if self._state is not None else float(self.design.reference[0, 0])
        t_ax = 2.0 * math.pi * math.sqrt(self._mass * max(length, 0.0) / self._ea)
        if t_ax <= 0.0:
            return target
        step = math.pi * ripple / (self._mass * t_ax) * self.period
        return self.applied_correction + min(max(target - self.applied_correction, -step), step)

    def _switch(self, t, mode, reason):
        self.mode = mode
        self.events.append((float(t), mode, reason))
        (LOG.warning if mode == "open_loop" else LOG.info)(
            "winch at t = %.6g s: %s (%s)", t, mode, reason)

    def _within_tension(self, a: float) -> float:
        """``a`` clipped so that the nominal dumbbell's tension at the last sampled state
        stays within the plan's bounds (``planner.tension_min_n`` .. ``tension_max_n``):
        on a short tether the slack margin is a few 1e-5 m/s^2, below any winch limit."""
        if self.mode != "feedback" or self._state is None:
            return a
        lo, hi = tension_acceleration_bounds(self._mass, self._w, *self._state, *self._tension)
        return min(max(a, lo), hi) if lo <= hi else a

    def horizon(self, k0: int, k1: int, end_time: float | None = None) -> list:
        """:meth:`command` of each period in turn: each request starts where the last
        applied command ended (:attr:`WinchLimiter.last`), so none is known before its
        predecessor is applied."""
        return [self.command(k, end_time) for k in range(k0, k1)]

    def requested(self, k: int) -> tuple[float, float]:
        t0, t1 = k * self.period, (k + 1) * self.period
        if self.mode == "feedback" and t0 - self._last_state_t > self.settings.state_timeout_s:
            self._switch(t0, "open_loop", f"no state for {t0 - self._last_state_t:.3g} s "
                         f"> state_timeout_s = {self.settings.state_timeout_s:g} s")
            self.correction = 0.0
        last = self.limiter.last
        v0 = last.end_velocity if last is not None else self._first_velocity()
        w = self.winch
        v0 = min(max(v0, w.velocity_min_m_s), w.velocity_max_m_s)
        a = (float(self.law.velocity(t1)) - float(self.law.velocity(t0))) / self.period
        self.applied_correction = self._rate_limited(self.correction)
        a = self._within_tension(a + self.applied_correction)
        v1 = v0 + a * self.period
        if self.mode == "feedback" and self._guard is not None:
            lo, hi = self._guard
            v1 = min(max(v1, lo), hi)
            self._guard = (-math.inf, hi)   # the over-tension match is one period's jump
        a = min(max((v1 - v0) / self.period, -w.acceleration_max_m_s2), w.acceleration_max_m_s2)
        v1 = min(max(v0 + a * self.period, w.velocity_min_m_s), w.velocity_max_m_s)
        return v0, (v1 - v0) / self.period


def tension_acceleration_bounds(mass, w, length, theta, theta_dot, t_min, t_max):
    """Pay-out accelerations that keep the dumbbell tension
    ``T = m (L [(theta' - w)^2 - w^2 + 3 w^2 cos^2 theta] - L'')`` (physics.md §2) in
    ``[t_min, t_max]``: ``(lower, upper)`` [m/s^2].

    Parameters
    ----------
    mass : float
        Reduced mass [kg].
    w : float
        Orbit rate [rad/s].
    length, theta, theta_dot : float
        [m], [rad], [rad/s].
    t_min, t_max : float
        Tension bounds [N].
    """
    radial = planar_dumbbell.radial_acceleration(length, theta_dot, math.cos(theta), w)
    return radial - t_max / mass, radial - t_min / mass


def _planned_tension(law, times, mass, w):
    """The plan's tension at ``times`` [N]: its ``tension`` column, else the dumbbell's
    (:func:`planar_dumbbell.radial_acceleration`) along the planned state."""
    cols = getattr(law, "columns", None) or {}
    if len(cols.get("tension_n", ())) == len(times):
        return np.asarray(cols["tension_n"], dtype=float)
    c = plan_columns(law)
    acc = np.asarray(law.acceleration(c["t"]), dtype=float)
    radial = planar_dumbbell.radial_acceleration(c["length"], c["theta_dot"], np.cos(c["theta"]), w)
    return mass * (radial - acc)


def tether_measurement(node_positions, node_velocities, tension: float):
    """``(span, span_rate, tension)`` of the tether for the tension guard: the distance
    between its end nodes (winch exit, subsatellite attachment) [m], its rate [m/s], and
    the tension at the winch [N].

    Parameters
    ----------
    node_positions, node_velocities : array_like, shape (n, 3)
        Tether nodes from the winch exit, orbital frame [m], [m/s] (a snapshot's, or
        ``TetherState``'s).
    tension : float
        Tension at the winch [N].
    """
    p = np.asarray(node_positions, dtype=float)
    v = np.asarray(node_velocities, dtype=float)
    rel, vel = p[-1] - p[0], v[-1] - v[0]
    span = float(np.linalg.norm(rel))
    return span, (float(rel @ vel) / span if span > 0.0 else 0.0), float(tension)


def make_controller(law, scenario) -> WinchController:
    """The winch controller of ``scenario.winch.mode`` for ``law``.

    Raises
    ------
    FeedbackDesignError
        When the feedback cannot be designed.
    """
    if scenario.winch.mode == "feedback":
        return FeedbackController(law, scenario)
    return WinchController(law, scenario.winch)


__all__ = ["Design", "FeedbackController", "FeedbackDesignError", "design",
           "linearisation", "make_controller", "plan_columns", "tension_acceleration_bounds",
           "tether_measurement"]
