"""The dumbbell of the verifier and of the transcription against independent references:
the Cartesian Hill equations, the Clohessy–Wiltshire closed form, station keeping and
the Jacobi integral (physics.md §1, §2)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tss_planner.problem import DeploymentProblem, orbit_rate, scaled_dynamics
from tss_planner.verify import dumbbell_rhs, final_state_error

W = orbit_rate(500e3)
M = 40.0


def hill_acceleration(r, v, tension, mass):
    """Hill/CW relative acceleration in the orbital plane plus the tether pull (§1)."""
    x, z = r
    vx, vz = v
    d = math.hypot(x, z)
    return np.array([2 * W * vz - tension / mass * x / d,
                     -2 * W * vx + 3 * W * W * z - tension / mass * z / d])


def test_dumbbell_equals_the_cartesian_hill_equations():
    rng = np.random.default_rng(1)
    for _ in range(20):
        L, dL = rng.uniform(1, 1000), rng.normal(0, 2)
        th, dth = rng.uniform(-1.4, 1.4), rng.normal(0, 3 * W)
        T = rng.uniform(0, 0.5)
        r = L * np.array([math.sin(th), math.cos(th)])
        e_r = r / L
        e_t = np.array([math.cos(th), -math.sin(th)])  # d e_r / d theta
        v = dL * e_r + L * dth * e_t
        a = hill_acceleration(r, v, T, M)
        # polar components of the Cartesian acceleration
        ddL = a @ e_r + L * dth ** 2
        ddth = (a @ e_t - 2 * dL * dth) / L
        got = dumbbell_rhs([L, dL, th, dth], T, M, W)
        assert got[1] == pytest.approx(ddL, rel=1e-10, abs=1e-15)
        assert got[3] == pytest.approx(ddth, rel=1e-10, abs=1e-18)
        assert got[0] == dL and got[2] == dth


def test_scaled_dynamics_is_the_si_dumbbell_in_scaled_units():
    lf = 600.0
    rng = np.random.default_rng(2)
    for _ in range(10):
        y = [rng.uniform(5, 900), rng.normal(0, 1), rng.uniform(-1, 1), rng.normal(0, 2 * W)]
        T = rng.uniform(0, 0.4)
        x = [y[0] / lf, y[1] / (W * lf), y[2], y[3] / W]
        f = scaled_dynamics(x, T / (M * W * W * lf), np.sin, np.cos)
        si = dumbbell_rhs(y, T, M, W)
        assert f[1] * W * W * lf == pytest.approx(si[1], rel=1e-10, abs=1e-16)
        assert f[3] * W * W == pytest.approx(si[3], rel=1e-10, abs=1e-18)


def test_station_keeping_tension_holds_the_vertical():
    L = 600.0
    acc = dumbbell_rhs([L, 0.0, 0.0, 0.0], 3 * M * W * W * L, M, W)
    assert acc == pytest.approx([0.0, 0.0, 0.0, 0.0], abs=1e-18)


def test_tension_free_dumbbell_follows_the_clohessy_wiltshire_solution():
    z0, vz0 = 10.0, 0.2  # on the vertical, separating along z (paper Sec. 5.1.1)
    t = np.linspace(0, 3000.0, 31)
    sol = solve_ivp(lambda _, y: dumbbell_rhs(y, 0.0, M, W), (0, t[-1]), [z0, vz0, 0.0, 0.0],
                    method="DOP853", rtol=1e-11, atol=1e-12, t_eval=t)
    # CW closed form, x0 = vx0 = 0: xdot = 2 w z + c1, z = -2 c1/w + A cos + B sin
    c1 = -2 * W * z0
    A, B = z0 + 2 * c1 / W, vz0 / W
    z = -2 * c1 / W + A * np.cos(W * t) + B * np.sin(W * t)
    x = -3 * c1 * t + 2 * A * np.sin(W * t) + 2 * B * (1 - np.cos(W * t))
    assert np.max(np.abs(sol.y[0] - np.hypot(x, z))) < 1e-6
    assert np.max(np.abs(sol.y[2] - np.arctan2(x, z))) < 1e-9


@pytest.mark.parametrize("v0", [0.0, 0.5, 2.0, 10.0])
def test_minimum_deployment_time_is_below_the_free_flight_time(v0):
    """No tension is the fastest way out (Jacobi integral); the bound must not exceed it."""
    p = DeploymentProblem(initial_length_m=10.0, final_length_m=600.0,
                          initial_velocity_max_m_s=v0, orbit_rate_rad_s=W)

    def reached(_, y):
        return y[0] - 600.0
    reached.terminal = True
    sol = solve_ivp(lambda _, y: dumbbell_rhs(y, 0.0, M, W), (0, 20000.0), [10.0, v0, 0.0, 0.0],
                    method="DOP853", rtol=1e-10, atol=1e-10, events=reached)
    assert sol.t_events[0].size == 1
    bound = p.minimum_deployment_time_s()
    assert 0 < bound <= sol.t_events[0][0]


def test_final_state_error_norm():
    p = DeploymentProblem(final_length_m=600.0, orbit_rate_rad_s=W, final_angle_band_rad=0.01)
    y = [603.0, 4.0 * W, 0.015, 0.0]  # 3 m long, 4 m per rad drift, 0.005 rad past the band
    assert final_state_error(y, p) == pytest.approx(math.sqrt(9 + 16 + 9), rel=1e-12)
    assert final_state_error([600.0, 0.0, -0.01, 0.005 * W], p) == 0.0
    assert final_state_error([math.nan, 0, 0, 0], p) == math.inf
