"""Orbital force fields (physics.md §1) against independent references.

References: the Hill/CW formula written out, the linearisation of the exact
``two_body`` field (their difference is second order in |r| / R0), an inertial Kepler
circle seen from the rotating frame (integrated with the ``two_body`` field), and
central finite differences for the Jacobians.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tss_common.physics import MU_EARTH, R_EARTH
from tss_common.scenario import OrbitSettings
from tss_dynamics.orbit import Orbit


def orbit(field="hill", altitude=500e3, g=(0.0, 0.0, 9.81)):
    return Orbit(OrbitSettings(altitude_m=altitude, field=field, uniform_acceleration_m_s2=list(g)))


def test_rate_and_period_of_500_km():
    o = orbit()
    r0 = R_EARTH + 500e3
    assert o.w == pytest.approx(math.sqrt(MU_EARTH / r0 ** 3), rel=1e-15)
    # physics.md §1: period ~5670 s at 500 km
    assert o.period == pytest.approx(5670.0, abs=5.0)


def test_hill_field_is_the_cw_formula():
    o = orbit()
    w = o.w
    rng = np.random.default_rng(1)
    r = rng.normal(scale=300.0, size=(7, 3))
    v = rng.normal(scale=0.5, size=(7, 3))
    ref = np.stack([2 * w * v[:, 2], -w * w * r[:, 1], -2 * w * v[:, 0] + 3 * w * w * r[:, 2]], axis=1)
    np.testing.assert_allclose(o.acceleration(r, v), ref, rtol=1e-14, atol=1e-20)


def test_uniform_field_is_constant():
    o = orbit("uniform", g=(0.1, -0.2, 9.81))
    a = o.acceleration(np.ones((4, 3)) * 100.0, np.ones((4, 3)))
    np.testing.assert_allclose(a, np.tile([0.1, -0.2, 9.81], (4, 1)))
    ar, av = o.jacobians(np.zeros(3), np.zeros(3))
    assert not ar.any() and not av.any()
    assert not o.rotating


def test_two_body_tends_to_hill_at_second_order():
    hill, exact = orbit("hill"), orbit("two_body")
    v = np.array([0.1, -0.05, 0.2])
    errs = []
    for scale in (1e3, 1e2, 1e1):
        r = np.array([0.6, -0.3, 0.8]) * scale
        errs.append(np.linalg.norm(exact.acceleration(r, v) - hill.acceleration(r, v)))
    # the neglected terms are O(w^2 |r|^2 / R0): ten times closer -> 100 times smaller
    assert errs[0] / errs[1] == pytest.approx(100.0, rel=0.02)
    assert errs[1] / errs[2] == pytest.approx(100.0, rel=0.02)
    # at O the exact field vanishes up to the rounding of g(R0) ~ 8.4 m/s^2
    np.testing.assert_allclose(exact.acceleration(np.zeros(3), np.zeros(3)), 0.0, atol=1e-14)


def test_two_body_follows_an_inertial_kepler_circle():
    """A point on a circular orbit 2 km lower, seen from the rotating frame."""
    o = orbit("two_body")
    r0, w = o.radius, o.w
    r1 = r0 - 2000.0
    w1 = math.sqrt(MU_EARTH / r1 ** 3)

    def rotating(t):
        # inertial plane: reference point at angle w t, particle at w1 t (same start
        # direction); orbital frame: x along flight, z to the Earth's centre.
        ang = (w1 - w) * t
        rel_x = r1 * math.sin(ang)
        rel_z = r0 - r1 * math.cos(ang)
        return np.array([rel_x, 0.0, rel_z])

    def velocity(t, dt=1e-3):
        return (rotating(t + dt) - rotating(t - dt)) / (2 * dt)

    def rhs(t, y):
        return np.concatenate([y[3:], o.acceleration(y[:3], y[3:])])

    y0 = np.concatenate([rotating(0.0), velocity(0.0)])
    sol = solve_ivp(rhs, (0.0, 2000.0), y0, rtol=1e-11, atol=1e-9, dense_output=True)
    for t in (500.0, 1000.0, 2000.0):
        # tolerance 1e-3 m over a drift of ~9 km
        np.testing.assert_allclose(sol.sol(t)[:3], rotating(t), atol=1e-3)


@pytest.mark.parametrize("field", ["hill", "two_body", "uniform"])
def test_jacobians_match_finite_differences(field):
    o = orbit(field)
    r = np.array([120.0, -40.0, 560.0])
    v = np.array([0.2, 0.01, -0.3])
    ar, av = o.jacobians(r, v)
    # steps of 1 m and 1 mm/s: the two_body field subtracts terms of ~8 m/s^2, so a
    # smaller position step would measure rounding; the truncation error of 1 m is
    # ~ w^2 / R0^2 ~ 1e-20 1/s^2.
    for j in range(3):
        dr = np.zeros(3)
        dr[j] = 1.0
        dv = np.zeros(3)
        dv[j] = 1e-3
        fd_r = (o.acceleration(r + dr, v) - o.acceleration(r - dr, v)) / 2.0
        fd_v = (o.acceleration(r, v + dv) - o.acceleration(r, v - dv)) / 2e-3
        np.testing.assert_allclose(ar[:, j], fd_r, rtol=1e-6, atol=1e-14)
        np.testing.assert_allclose(av[:, j], fd_v, rtol=1e-6, atol=1e-14)


def test_hill_potential_generates_the_position_forces():
    o = orbit()
    r = np.array([10.0, 20.0, 30.0])
    grad = np.array([(o.potential(r + d) - o.potential(r - d)) / 2e-3 for d in np.eye(3) * 1e-3])
    np.testing.assert_allclose(-grad, o.acceleration(r, np.zeros(3)), rtol=1e-8)


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="field"):
        Orbit(OrbitSettings(field="kepler"))
    with pytest.raises(ValueError, match="3 components"):
        orbit().acceleration(np.zeros(2), np.zeros(2))
    with pytest.raises(ValueError, match="hill"):
        orbit("two_body").potential(np.zeros(3))
