"""Closed-form CW solution and the analytic model (physics.md §1, paper Sec. 5.1.1).

References: the Hill ODE itself (finite-difference residual), an independent
``solve_ivp`` integration of it, physics.md §1's start-from-origin formula, and the
superposition principle (tension-free satellites move independently).
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tss_common.physics import orbital_rate
from tss_common.scenario import load_scenario, scenario_from_dict
from tss_common.settings import SettingsError
from tss_dynamics.analytic import AnalyticModel, cw_state

W = orbital_rate(500e3)
PERIOD = 2.0 * math.pi / W


def hill_acceleration(r, v, w):
    """physics.md §1: a = (2 w vz, -w^2 y, -2 w vx + 3 w^2 z), arrays of shape (n, 3)."""
    return np.stack([2 * w * v[..., 2], -w * w * r[..., 1],
                     -2 * w * v[..., 0] + 3 * w * w * r[..., 2]], axis=-1)


STATES = [
    ([0.0, 0.0, 0.0], [0.0, 0.0, 0.2]),
    ([10.0, -3.0, 25.0], [0.05, 0.01, -0.2]),
    ([-120.0, 40.0, 7.0], [-0.3, 0.2, 0.1]),
]


def test_orbit_period_is_the_papers():
    # physics.md §1: ~5670 s at 500 km (the paper's dumbbell fails near 5685 s)
    assert PERIOD == pytest.approx(5668.1, abs=1.0)


@pytest.mark.parametrize("r0,v0", STATES)
def test_cw_satisfies_hill_ode(r0, v0):
    """Central differences of the closed form against the Hill ODE, over two orbits."""
    t = np.linspace(1.0, 2 * PERIOD, 401)
    h = 0.5
    r, v = cw_state(t, r0, v0, W)
    rp, vp = cw_state(t + h, r0, v0, W)
    rm, vm = cw_state(t - h, r0, v0, W)
    drdt = (rp - rm) / (2 * h)
    dvdt = (vp - vm) / (2 * h)
    acc = hill_acceleration(r, v, W)
    # truncation error of the central difference ~ h^2/6 w^2 |v|, round-off ~ eps |r| / h
    vscale = np.abs(v).max() + 1e-12
    ascale = np.abs(acc).max() + 1e-15
    assert np.abs(drdt - v).max() < 1e-6 * vscale
    assert np.abs(dvdt - acc).max() < 1e-5 * ascale
    r0_, v0_ = cw_state(0.0, r0, v0, W)
    np.testing.assert_allclose(r0_, r0, atol=1e-12)
    np.testing.assert_allclose(v0_, v0, atol=1e-12)


@pytest.mark.parametrize("r0,v0", STATES)
def test_cw_matches_numerical_integration(r0, v0):
    def rhs(t, y):
        return np.concatenate([y[3:], hill_acceleration(y[:3], y[3:], W)])

    t = np.linspace(0.0, 2 * PERIOD, 200)
    sol = solve_ivp(rhs, (0, t[-1]), np.r_[r0, v0], method="DOP853", rtol=1e-12, atol=1e-12,
                    t_eval=t)
    r, v = cw_state(t, r0, v0, W)
    scale = np.abs(sol.y[:3]).max()
    assert np.abs(r - sol.y[:3].T).max() < 1e-8 * scale
    assert np.abs(v - sol.y[3:].T).max() < 1e-8 * np.abs(sol.y[3:]).max()


def test_start_from_origin_special_case():
    """physics.md §1: z = (v0/w) sin(w t), x = (2 v0/w)(1 - cos(w t)), y = 0."""
    t = np.linspace(0, PERIOD, 50)
    r, _ = cw_state(t, [0, 0, 0], [0, 0, 0.2], W)
    np.testing.assert_allclose(r[:, 2], 0.2 / W * np.sin(W * t), atol=1e-9)
    np.testing.assert_allclose(r[:, 0], 2 * 0.2 / W * (1 - np.cos(W * t)), atol=1e-9)
    np.testing.assert_allclose(r[:, 1], 0.0, atol=0)


def test_scalar_and_array_agree_and_zero_rate_is_a_straight_line():
    r0, v0 = STATES[1]
    ra, va = cw_state(np.array([123.4]), r0, v0, W)
    rs, vs = cw_state(123.4, r0, v0, W)
    np.testing.assert_allclose(rs, ra[0], rtol=1e-13, atol=1e-12)
    np.testing.assert_allclose(vs, va[0], rtol=1e-13, atol=1e-15)
    r, v = cw_state(10.0, r0, v0, 0.0)
    np.testing.assert_allclose(r, np.array(r0) + 10.0 * np.array(v0))
    np.testing.assert_allclose(v, v0)
    with pytest.raises(ValueError, match="orbit rate"):
        cw_state(1.0, r0, v0, -1.0)
    with pytest.raises(ValueError, match="shape"):
        cw_state(1.0, [0, 0], v0, W)


@pytest.mark.parametrize("origin", ["center_of_mass", "master"])
def test_analytic_model_satellites_move_freely(origin):
    """Tension-free: each satellite follows its own CW motion (superposition)."""
    sc = scenario_from_dict({
        "base": "default", "model": "analytic",
        "initial": {"length_m": 50.0, "in_plane_angle_rad": 0.3, "out_of_plane_angle_rad": 0.1,
                    "in_plane_rate_rad_s": 1e-4, "separation_rate_m_s": 0.05, "origin": origin},
        "deployment": {"kind": "constant", "velocity_m_s": 0.05}})
    model = AnalyticModel(sc)
    s0 = model.snapshot()
    if origin == "master":
        np.testing.assert_allclose(s0.master.position, 0.0, atol=1e-12)
        np.testing.assert_allclose(s0.master.velocity, 0.0, atol=1e-15)
    else:
        m1, m2 = sc.master.mass_kg, sc.subsatellite.mass_kg
        com = (m1 * s0.master.position + m2 * s0.subsatellite.position) / (m1 + m2)
        np.testing.assert_allclose(com, 0.0, atol=1e-12)
    assert s0.distance == pytest.approx(50.0)
    assert s0.in_plane_angle == pytest.approx(0.3)
    assert s0.out_of_plane_angle == pytest.approx(0.1)
    for t_end in (500.0, 3000.0, 7000.0):
        model.advance(t_end, 0.05, 0.0)
        s = model.snapshot()
        for body0, body in ((s0.master, s.master), (s0.subsatellite, s.subsatellite)):
            r, v = cw_state(t_end, body0.position, body0.velocity, W)
            np.testing.assert_allclose(body.position, r, atol=1e-9)
            np.testing.assert_allclose(body.velocity, v, atol=1e-12)
        assert s.deployed_length == pytest.approx(50.0 + 0.05 * t_end)
        assert s.tension_master == 0.0 and s.slack_elements == 1
        assert s.node_positions.shape == (2, 3)


def test_analytic_model_accepts_l0_zero_and_refuses_two_body():
    sc = load_scenario("paper-5.1.1")
    model = AnalyticModel(sc)
    model.advance(PERIOD / 4, 0.2)
    s = model.snapshot()
    assert s.distance == pytest.approx(math.hypot(0.2 / W, 2 * 0.2 / W), rel=1e-9)
    bad = load_scenario("paper-5.1.1", {"orbit": {"field": "two_body"}})
    with pytest.raises(ValueError, match="two_body"):
        AnalyticModel(bad)
    with pytest.raises(ValueError, match="t_end"):
        model.advance(1.0, 0.2)
    with pytest.raises(SettingsError):
        load_scenario("paper-5.1.1", {"orbit": {"field": "kepler"}})
