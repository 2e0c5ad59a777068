"""The in-plane libration that a measured distance drives: the reference that explains
how the rebound moves the station-keeping swing (paper Sec. 5.2.1, conclusion 2).

:func:`libration_from_distance` integrates the angular-momentum balance of two point
masses on a central force (physics.md §2) driven by a sampled distance;
:func:`libration_balance` drives it with an ANCF-ALE bag's distance and with its
deployed length (the libration without the bounce).  Used by the reproduction, the
calibration study and the paper-claim tests.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

from tss_bringup.analysis.metrics import check_series, check_times
from tss_common.physics import orbital_rate
from tss_common.scenario import load_scenario


def libration_from_distance(t, distance, in_plane_angle, t_start: float, orbit_rate: float) -> np.ndarray:
    """In-plane angle of two point masses on a central force, driven by their distance.

    The tether force acts along the line of the satellites, slack or taut, so it exerts
    no torque about their centre of mass; only the gravity gradient does (physics.md
    §2, the dumbbell with the measured distance ``d`` in place of ``L``)::

        h = d^2 (theta' - w),     h' = -3 w^2 d^2 sin(theta) cos(theta)

    Integrated from ``t_start`` with ``d(t)`` interpolated linearly between the samples
    (no derivative of the sampled distance is needed) and ``theta'(t_start)`` from the
    sampled angle.  Driven by a run's own distance it reproduces the run's libration up
    to the tether's mass; driven by the deployed length instead, it gives the libration
    the run would have had without its radial bounce.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, strictly increasing [s].
    distance : array_like, shape (n,)
        Distance between the satellites (or any length law to drive with) [m], > 0.
    in_plane_angle : array_like, shape (n,)
        Sampled in-plane angle theta [rad]: its value and slope at ``t_start`` start
        the integration.
    t_start : float
        Start [s], within the samples.
    orbit_rate : float
        Orbital rate w [rad/s].

    Returns
    -------
    numpy.ndarray, shape (m,)
        theta [rad] at the samples ``t >= t_start`` (the first one at or after it).
    """
    t = check_times(t)
    d = check_series(t, distance, "the distance")
    th = check_series(t, in_plane_angle, "the in-plane angle")
    if not np.all(d > 0.0):
        raise ValueError("the distance must stay positive")
    i0 = int(np.searchsorted(t, t_start))
    if i0 >= t.size - 1:
        raise ValueError(f"t_start = {t_start:g} s leaves fewer than two samples")
    w = float(orbit_rate)
    theta_dot = float(np.gradient(th, t)[i0])

    def rhs(tt, y):
        dd = np.interp(tt, t, d)
        return [y[1] / dd ** 2 + w, -3.0 * w * w * dd * dd * math.sin(y[0]) * math.cos(y[0])]

    sol = solve_ivp(rhs, (t[i0], t[-1]), [th[i0], d[i0] ** 2 * (theta_dot - w)], t_eval=t[i0:],
                    max_step=float(np.min(np.diff(t[i0:]))), rtol=1e-9, atol=1e-12)
    if not sol.success:
        raise RuntimeError(f"the libration integration failed: {sol.message}")
    return sol.y[0]


def libration_balance(ancf, scenario_name: str = "paper-5.2.1-optimal") -> dict:
    """The station-keeping angle of an ANCF-ALE bag against the angular-momentum balance
    of a central force (:func:`libration_from_distance`) from the state at the
    stop, driven by the bag's distance d(t) and by its deployed length L(t) (no bounce).

    Returns
    -------
    dict
        ``t`` [s], ``measured``, ``with_distance``, ``with_length`` [rad], over
        ``t >= t_d``.
    """
    w = orbital_rate(load_scenario(scenario_name).orbit.altitude_m)
    s, t, td = ancf.series, ancf.t, ancf.metrics["deployment_end_s"]
    sk = t >= t[int(np.searchsorted(t, td))]
    return {"t": t[sk], "measured": s["in_plane_angle"][sk],
            "with_distance": libration_from_distance(t, s["distance"], s["in_plane_angle"], td, w),
            "with_length": libration_from_distance(t, s["deployed_length"], s["in_plane_angle"], td, w)}
