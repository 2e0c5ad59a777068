"""The planar dumbbell's equations of motion (physics.md §2), defined once.

In the orbital frame, for the distance ``L`` between two point masses of reduced mass
``m`` joined by a rigid tether of tension ``T``, in-plane angle ``theta`` from the local
vertical and orbit rate ``w``,

    L''     = L [(theta' - w)^2 - w^2 + 3 w^2 cos^2 theta] - T / m
    theta'' = -2 (L' / L) (theta' - w) - 3 w^2 sin theta cos theta

The planner solves them in scaled form (``w = 1``, ``L`` in units of the final length,
``T`` in units of ``m w^2 Lf``: :func:`tss_planner.problem.scaled_dynamics`), the
verification integrates them in SI units (:func:`tss_planner.verify.dumbbell_rhs`), and
the feedback winch linearises them (:mod:`tss_dynamics.feedback`).  The functions take
the trigonometric values or functions from their caller, so that the same expressions
serve floats, NumPy arrays and CasADi symbols.  (The dumbbell *model*,
:mod:`tss_dynamics.dumbbell`, is the general form: it adds the out-of-plane angle, the
tether's own mass and a disturbance force, in a compiled kernel; with all three zero
its equations are these.)
"""

from __future__ import annotations


def reduced_mass(m1: float, m2: float) -> float:
    """Reduced mass ``m = m1 m2 / (m1 + m2)`` of the dumbbell [kg].

    Parameters
    ----------
    m1, m2 : float
        Master and subsatellite masses [kg].
    """
    return m1 * m2 / (m1 + m2)


def radial_acceleration(length, theta_dot, cos_theta, w):
    """``L [(theta' - w)^2 - w^2 + 3 w^2 cos^2 theta]``: ``L''`` at zero tension [m/s^2].

    Parameters
    ----------
    length : float or array
        Distance L [m].
    theta_dot : float or array
        In-plane angle rate theta' [rad/s].
    cos_theta : float or array
        cos(theta) [-].
    w : float
        Orbit rate [rad/s].
    """
    return length * ((theta_dot - w) ** 2 - w * w + 3.0 * w * w * cos_theta * cos_theta)


def angular_acceleration(length, velocity, theta_dot, sin_theta, cos_theta, w):
    """``theta'' = -2 (L' / L)(theta' - w) - 3 w^2 sin theta cos theta`` [rad/s^2].

    Parameters
    ----------
    length, velocity : float or array
        L [m] and L' [m/s].
    theta_dot : float or array
        theta' [rad/s].
    sin_theta, cos_theta : float or array
        sin(theta), cos(theta) [-].
    w : float
        Orbit rate [rad/s].
    """
    return -2.0 * (velocity / length) * (theta_dot - w) - 3.0 * w * w * sin_theta * cos_theta


def rhs(y, tension_per_mass, w, sin, cos) -> list:
    """``(L', L'', theta', theta'')`` of the state ``y = (L, L', theta, theta')``.

    Parameters
    ----------
    y : sequence of 4
        ``(L [m], L' [m/s], theta [rad], theta' [rad/s])``.
    tension_per_mass : float or symbol
        T / m [m/s^2].
    w : float
        Orbit rate [rad/s].
    sin, cos : callable
        Trigonometric functions for the type of ``y`` (math, NumPy or CasADi).

    Returns
    -------
    list of 4
        [m/s, m/s^2, rad/s, rad/s^2].
    """
    length, velocity, theta, theta_dot = y[0], y[1], y[2], y[3]
    c = cos(theta)
    s = sin(theta)
    return [velocity, radial_acceleration(length, theta_dot, c, w) - tension_per_mass,
            theta_dot, angular_acceleration(length, velocity, theta_dot, s, c, w)]


def angular_acceleration_gradient(length, velocity, theta, theta_dot, w, sin, cos) -> list:
    """Partial derivatives of ``theta''`` by ``(L, L', theta, theta')`` (the last row of
    the feedback's ``A``: :mod:`tss_dynamics.feedback`).

    Parameters
    ----------
    length, velocity, theta, theta_dot : float
        L [m], L' [m/s], theta [rad], theta' [rad/s].
    w : float
        Orbit rate [rad/s].
    sin, cos : callable
        Trigonometric functions.

    Returns
    -------
    list of 4
        [1/s^2 per m, 1/s per m, 1/s^2, 1/s].
    """
    big_w = theta_dot - w
    return [2.0 * velocity * big_w / length ** 2, -2.0 * big_w / length,
            -3.0 * w * w * cos(2.0 * theta), -2.0 * velocity / length]
