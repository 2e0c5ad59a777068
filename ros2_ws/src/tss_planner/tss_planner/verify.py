"""Forward verification of a plan on the planar dumbbell (physics.md §2, §5).

The planner's product is only trusted after the dumbbell, written here independently
in SI units, has been integrated forward from the initial state under the planned
(interpolated) tension with ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-10), one
mesh interval at a time so that no step straddles a jump of the control polynomial.

Final-state error (metres), used for acceptance: with the verified final state
``(L, L', theta, theta')`` and the targets ``L = Lf``, ``L' = 0``, ``|theta| <= band``,
``|theta'| <= band w`` (the band applies to theta and to d theta / d tau),

    e = sqrt( dL^2 + (dL' / w)^2 + (Lf dtheta)^2 + (Lf dtheta' / w)^2 )

where each ``d`` is the distance of the verified value to its allowed set; velocities
are turned into metres by the orbit time scale ``1 / w`` (what they would drift over
one radian of orbit).  In scaled variables this is ``Lf`` times the Euclidean norm of
the scaled-state miss.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from tss_common import planar_dumbbell
from tss_planner.problem import DeploymentProblem
from tss_planner.transcription import Solution

RTOL = 1e-10
"""Relative tolerance of the verification integration [-]."""


def dumbbell_rhs(y, tension: float, mass: float, w: float) -> list:
    """Planar dumbbell in SI units (physics.md §2): :func:`tss_common.planar_dumbbell.rhs`.

    ``L'' = L [(theta' - w)^2 - w^2 + 3 w^2 cos^2 theta] - T / m``,
    ``theta'' = -2 (L' / L)(theta' - w) - 3 w^2 sin theta cos theta``.

    Parameters
    ----------
    y : sequence of 4
        ``(L [m], L' [m/s], theta [rad], theta' [rad/s])``.
    tension : float
        Tether tension T [N].
    mass : float
        Reduced mass m [kg].
    w : float
        Orbit rate [rad/s].

    Returns
    -------
    list of 4
        ``(L', L'', theta', theta'')`` [m/s, m/s^2, rad/s, rad/s^2].
    """
    return planar_dumbbell.rhs(y, tension / mass, w, math.sin, math.cos)


def final_state_error(y_final: np.ndarray, problem: DeploymentProblem) -> float:
    """Distance in metres of a final state to the target set (module docstring).

    Parameters
    ----------
    y_final : array_like, shape (4,)
        ``(L [m], L' [m/s], theta [rad], theta' [rad/s])`` at tf.
    problem : DeploymentProblem

    Returns
    -------
    float
        [m]; ``inf`` if the state is not finite.
    """
    y = np.asarray(y_final, dtype=float)
    if not np.all(np.isfinite(y)):
        return math.inf
    w = problem.orbit_rate_rad_s
    lf = problem.final_length_m
    band = problem.final_angle_band_rad
    d_len = y[0] - lf
    d_vel = y[1] / w
    d_th = max(abs(y[2]) - band, 0.0) * lf
    d_dth = max(abs(y[3]) / w - band, 0.0) * lf
    return float(math.sqrt(d_len ** 2 + d_vel ** 2 + d_th ** 2 + d_dth ** 2))


def state_distance_m(a: np.ndarray, b: np.ndarray, problem: DeploymentProblem) -> float:
    """Metre norm of the difference of two SI states (same weights as the error)."""
    w = problem.orbit_rate_rad_s
    lf = problem.final_length_m
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    return float(math.sqrt(d[0] ** 2 + (d[1] / w) ** 2 + (lf * d[2]) ** 2 + (lf * d[3] / w) ** 2))


def _atol(problem: DeploymentProblem) -> np.ndarray:
    lf = problem.final_length_m
    w = problem.orbit_rate_rad_s
    return RTOL * np.array([lf, w * lf, 1.0, w])


def _integrate_interval(solution: Solution, k: int, y0: np.ndarray, dense: bool):
    p = solution.problem
    m, w = p.reduced_mass_kg, p.orbit_rate_rad_s
    t0, t1 = solution.breaks_s[k], solution.breaks_s[k + 1]

    def rhs(t, y):
        return dumbbell_rhs(y, float(solution.tension(k, t)), m, w)

    def collapsed(t, y):  # stop if the tether length reaches zero (dumbbell singular)
        return y[0] - 1e-6 * p.final_length_m
    collapsed.terminal = True

    return solve_ivp(rhs, (t0, t1), y0, method="DOP853", rtol=RTOL, atol=_atol(p),
                     dense_output=dense, events=collapsed)


@dataclass
class Trajectory:
    """Verified (forward-integrated) trajectory, piecewise over the mesh intervals.

    Attributes
    ----------
    solution : Solution
        The plan whose tension drove the integration.
    pieces : list
        ``scipy`` dense outputs, one per interval.
    final_state : ndarray, shape (4,)
        State at tf, SI.
    final_state_error_m : float
        See the module docstring [m].
    complete : bool
        False when the integration stopped early (collapse or integrator failure).
    message : str
        Integrator message of the first failing interval, else ``""``.
    """

    solution: Solution
    pieces: list
    final_state: np.ndarray
    final_state_error_m: float
    complete: bool
    message: str = ""

    def sample(self, t: np.ndarray) -> dict:
        """Verified states, acceleration and tension at times ``t`` in ``[0, tf]``.

        Returns
        -------
        dict of ndarray
            ``t`` [s], ``length`` [m], ``velocity`` [m/s], ``acceleration`` [m/s^2]
            (from the dynamics at the sampled state), ``tension`` [N], ``theta`` [rad],
            ``theta_dot`` [rad/s].
        """
        if not self.complete:
            raise ValueError("the verification did not reach the final time; nothing to sample")
        t = np.atleast_1d(np.asarray(t, dtype=float))
        sol = self.solution
        p = sol.problem
        y = np.empty((t.size, 4))
        tension = np.empty(t.size)
        ks = sol.interval_of(t)
        for k in np.unique(ks):
            sel = ks == k
            y[sel] = self.pieces[int(k)](t[sel]).T
            tension[sel] = sol.tension(int(k), t[sel])
        w, m = p.orbit_rate_rad_s, p.reduced_mass_kg
        acc = planar_dumbbell.radial_acceleration(y[:, 0], y[:, 3], np.cos(y[:, 2]), w) - tension / m
        return {"t": t, "length": y[:, 0], "velocity": y[:, 1], "acceleration": acc,
                "tension": tension, "theta": y[:, 2], "theta_dot": y[:, 3]}


def integrate(solution: Solution) -> Trajectory:
    """Integrate the dumbbell from the plan's initial state under its tension.

    Parameters
    ----------
    solution : Solution
        A solved transcription.

    Returns
    -------
    Trajectory
    """
    p = solution.problem
    y = np.asarray(solution.initial_state, dtype=float)
    pieces = []
    nk = len(solution.breaks_s) - 1
    for k in range(nk):
        res = _integrate_interval(solution, k, y, dense=True)
        if res.status != 0 or not np.all(np.isfinite(res.y[:, -1])):
            why = res.message if res.status != 1 else "the tether length collapsed to zero"
            return Trajectory(solution, pieces, res.y[:, -1], math.inf, False,
                              f"interval {k}: {why}")
        pieces.append(res.sol)
        y = res.y[:, -1]
    return Trajectory(solution, pieces, y, final_state_error(y, p), True)


def local_errors(solution: Solution) -> np.ndarray:
    """Per-interval defect: integrate each interval from its own collocated start.

    The metre distance (:func:`state_distance_m`) between the integrated and the
    collocated end state of each interval; it tells where the mesh is too coarse.

    Parameters
    ----------
    solution : Solution

    Returns
    -------
    ndarray, shape (K,)
        [m]; ``inf`` where the integration failed.
    """
    p = solution.problem
    nk = len(solution.breaks_s) - 1
    out = np.empty(nk)
    for k in range(nk):
        start, end = solution.interval_states(k)
        res = _integrate_interval(solution, k, start, dense=False)
        out[k] = (state_distance_m(res.y[:, -1], end, p) if res.status == 0 else math.inf)
    return out
