"""How the feedback winch starts and changes its command on a flexible tether
(tss_dynamics.feedback, docs/closed-loop.md): the axial-mode rate limit of the LQR
correction (``winch.feedback.tension_ripple_n``) and the first command's velocity
(``winch.feedback.start_velocity``).

Reference for the rate limit: the tether's axial mode as an independent model, the
reduced mass on the spring ``EA / L`` driven by the commanded pay-out acceleration,
integrated with :func:`scipy.integrate.solve_ivp`; the tension ringing it is left with
after the correction has ramped in must stay within the ripple asked for (10 % for the
piecewise-constant commands), while the unlimited correction (a step) rings with
``m du`` (the step response of an undamped oscillator, 5 %).
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tss_common.planar_dumbbell import reduced_mass
from tss_common.scenario import load_scenario
from tss_dynamics import feedback
from tss_dynamics.deployment import ProfileLaw

LENGTH = 600.0


def station_keeping_law(length=LENGTH, duration=20000.0):
    t = np.linspace(0.0, duration, 201)
    z = np.zeros_like(t)
    cols = {"t_s": t, "length_m": np.full_like(t, length), "velocity_m_s": z, "theta_rad": z, "theta_dot_rad_s": z}
    return ProfileLaw(t, z, z, columns=cols)


def _corrections(ripple, periods=400):
    """The applied corrections of ``periods`` commands after one sample 5 m long of the
    600 m station keeping (a correction that reels in), and the scenario."""
    sc = load_scenario("smoke", {"winch": {"mode": "feedback", "control_period_s": 0.5,
                                           "feedback": {"rate_hz": 0.01, "slack_gain_1_s": 0.0,
                                                        "state_timeout_s": 1e6,
                                                        "tension_ripple_n": ripple}}})
    ctl = feedback.FeedbackController(station_keeping_law(), sc)
    ctl.observe(0.0, LENGTH + 5.0, 0.0, 0.0, 0.0)
    out = []
    for k in range(periods):
        ctl.command(k)
        out.append(ctl.applied_correction)
    return np.array(out), ctl.correction, sc


def _ringing(u, period, m, k):
    """Largest |T - m u_end| of the oscillator ``m x'' = -m u(t) - k x`` (T = k x, from rest
    at the initial quasi-static stretch) after ``u`` has settled [N]."""
    edges = np.arange(len(u) + 1) * period
    x, v = -m * u[0] / k * 0.0, 0.0
    t_all, x_all = [], []
    for i, ui in enumerate(u):
        sol = solve_ivp(lambda t, y: [y[1], -ui - k / m * y[0]], (edges[i], edges[i + 1]),
                        [x, v], rtol=1e-10, atol=1e-14, max_step=period / 10)
        x, v = sol.y[0, -1], sol.y[1, -1]
        t_all.append(sol.t), x_all.append(sol.y[0])
    t, x = np.concatenate(t_all), np.concatenate(x_all)
    settled = np.flatnonzero(np.abs(np.diff(u)) > 0.0)
    t_settled = edges[settled[-1] + 2] if settled.size else 0.0
    sel = t >= t_settled
    return float(np.max(np.abs(k * x[sel] + m * u[-1])))


def test_axial_rate_limit_keeps_the_ringing_within_the_ripple():
    ripple = 0.02
    u, target, sc = _corrections(ripple)
    m = reduced_mass(sc.master.mass_kg, sc.subsatellite.mass_kg)
    ea = sc.tether.axial_stiffness_n
    t_ax = 2.0 * math.pi * math.sqrt(m * LENGTH / ea)
    step = math.pi * ripple / (m * t_ax) * 0.5
    assert abs(u[-1] - target) < 1e-15 and abs(m * target) > 5.0 * ripple   # fully ramped in
    assert np.max(np.abs(np.diff(np.concatenate([[0.0], u])))) <= step * (1.0 + 1e-12)
    assert _ringing(u, 0.5, m, ea / LENGTH) <= 1.1 * ripple
    u_step, target_step, _ = _corrections(0.0, periods=60)
    assert u_step[0] == target_step                                         # no limit: a step
    assert _ringing(u_step, 0.5, m, ea / LENGTH) == pytest.approx(m * abs(target_step), rel=0.05)


def test_first_command_starts_at_the_measured_or_the_planned_velocity():
    """``start_velocity: measured``: the first command starts at the winch velocity of the
    state at t = 0 (0.05 m/s here, a free reel); ``plan``: at the plan's (0), whatever the
    state says; without a state at all, at the plan's either way."""
    for start, expect in (("measured", 0.05), ("plan", 0.0)):
        sc = load_scenario("smoke", {"winch": {"mode": "feedback", "control_period_s": 1.0,
                                               "feedback": {"rate_hz": 1.0,
                                                            "start_velocity": start}}})
        ctl = feedback.FeedbackController(station_keeping_law(), sc)
        ctl.observe(0.0, LENGTH, 0.05, 0.0, 0.0)
        assert ctl.command(0).velocity == expect
        blind = feedback.FeedbackController(station_keeping_law(), sc)
        assert blind.command(0).velocity == 0.0
