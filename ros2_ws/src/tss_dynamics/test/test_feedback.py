"""Feedback winch control (tss_dynamics.feedback): design checks, refusals, fallback
(the retrieval under dispersions: tss_bringup/test/test_retrieval.py).

References: the algebraic Riccati solution (a long station-keeping "plan" must give the
time-varying Riccati solution equal to it far from the end) and the continuity of the
commanded velocity through a fallback.
"""

import math

import numpy as np
import pytest

from tss_common.scenario import load_scenario
from tss_common.settings import SettingsError
from tss_dynamics import feedback, runner
from tss_dynamics.deployment import ConstantLaw, ProfileLaw


def station_keeping_law(length=600.0, duration=20000.0):
    t = np.linspace(0.0, duration, 201)
    z = np.zeros_like(t)
    cols = {"t_s": t, "length_m": np.full_like(t, length), "velocity_m_s": z, "theta_rad": z, "theta_dot_rad_s": z}
    return ProfileLaw(t, z, z, columns=cols)


def test_time_varying_riccati_tends_to_the_algebraic_solution():
    """On a constant plan the backward Riccati solution converges to P_inf: the gains at
    the start of a 20 000 s station keeping equal K_inf to 1e-6 (relative), and the
    end-state loop is stable."""
    sc = load_scenario("smoke", {"winch": {"mode": "feedback"}})
    d = feedback.design(station_keeping_law(), sc)
    assert np.all(d.final_poles.real < 0.0)
    np.testing.assert_allclose(d.gains[0], d.final_gain, rtol=1e-6)


def test_settings_that_cannot_work_are_refused():
    with pytest.raises(SettingsError, match="exceeds the control rate"):
        load_scenario("smoke", {"winch": {"mode": "feedback", "control_period_s": 0.5,
                                          "feedback": {"rate_hz": 4.0}}})
    # open loop ignores the feedback rate (a 5 s control period is fine there)
    load_scenario("smoke", {"winch": {"control_period_s": 5.0}})
    with pytest.raises(SettingsError, match="state_timeout_s = 0.4 s must exceed"):
        load_scenario("smoke", {"winch": {"mode": "feedback", "feedback": {"state_timeout_s": 0.4}}})
    with pytest.raises(SettingsError, match="acceleration_tolerance_m_s2"):
        load_scenario("smoke", {"winch": {"feedback": {"acceleration_tolerance_m_s2": -1.0}}})
    sc = load_scenario("smoke", {"winch": {"mode": "feedback"}})
    with pytest.raises(feedback.FeedbackDesignError, match="has no 't_s' column"):
        feedback.make_controller(ConstantLaw(0.1), sc)


def test_lost_state_falls_back_to_the_open_loop_plan_without_a_jump():
    """No state for longer than state_timeout_s: the switch is recorded, the correction
    dropped, and the commanded velocity stays continuous (no abrupt stop)."""
    sc = load_scenario("smoke", {"winch": {"mode": "feedback",
                                           "feedback": {"state_timeout_s": 2.0}}})
    ctl = feedback.FeedbackController(station_keeping_law(), sc)
    ctl.observe(0.0, 601.0, 0.0, 0.0, 0.0)          # 1 m long: a correction
    assert ctl.correction != 0.0
    cmds = [ctl.command(k) for k in range(60)]
    modes = [e[1] for e in ctl.events]
    assert modes == ["open_loop"] and ctl.events[0][0] == pytest.approx(2.1)
    for a, b in zip(cmds, cmds[1:]):
        assert b.velocity == pytest.approx(a.end_velocity, abs=1e-12)
    assert all(c.accepted for c in cmds)
    ctl.observe(6.0, 600.0, 0.0, 0.0, 0.0)
    assert [e[1] for e in ctl.events] == ["open_loop", "feedback"]


def test_measured_angle_rate_is_the_dumbbell_state_rate():
    """in_plane_angle_rate of a snapshot (from the body positions and velocities) equals
    the dumbbell's own theta' state to 1e-12 rad/s, mid-libration and while paying out."""
    from tss_dynamics.interface import in_plane_angle_rate
    from tss_dynamics.models import make_model

    sc = load_scenario("smoke", {"model": "dumbbell", "initial": {
        "length_m": 200.0, "in_plane_angle_rad": 0.1, "in_plane_rate_rad_s": 2e-4}})
    model = make_model(sc, initial_velocity=0.3)
    model.advance(100.0, 0.3, 0.0)
    assert in_plane_angle_rate(model.snapshot()) == pytest.approx(model.state["theta_rate"],
                                                                  abs=1e-12)


def test_tension_bound_of_the_correction_against_the_dumbbell_model():
    """At the upper acceleration bound for t_min the dumbbell model's own tension is
    t_min (1e-9 N), mid-libration at 50 m; at station keeping the bound is 3 w^2 L - t_min/m."""
    from tss_common.physics import orbital_rate
    from tss_dynamics.models import make_model

    sc = load_scenario("smoke", {"model": "dumbbell", "initial": {
        "length_m": 50.0, "in_plane_angle_rad": 0.2, "in_plane_rate_rad_s": -3e-4}})
    m1, m2 = sc.master.mass_kg, sc.subsatellite.mass_kg
    m, w = m1 * m2 / (m1 + m2), orbital_rate(sc.orbit.altitude_m)
    lo, hi = feedback.tension_acceleration_bounds(m, w, 50.0, 0.2, -3e-4, 1e-3, 0.4)
    for a, tension in ((hi, 1e-3), (lo, 0.4)):
        model = make_model(sc, initial_velocity=0.0, initial_acceleration=a)
        assert model.tension == pytest.approx(tension, abs=1e-9)
    lo, hi = feedback.tension_acceleration_bounds(m, w, 600.0, 0.0, 0.0, 0.0, 0.4)
    assert hi == pytest.approx(3 * w * w * 600.0, rel=1e-12)


def test_the_linearisation_is_the_derivative_of_the_planar_dumbbell():
    """feedback's A (its theta'' row) is the Jacobian of planar_dumbbell.rhs: compared
    with a complex-step derivative of the one definition of the equations (exact to
    round-off, so 1e-9 relative is a real check)."""
    import cmath

    from tss_common import planar_dumbbell
    from tss_dynamics.feedback import linearisation

    w = 1.1e-3
    for y in ([600.0, 0.2, 0.3, 2e-4], [12.0, -1.5, -0.8, -3e-3], [300.0, 0.0, 0.0, 0.0]):
        a, b = linearisation(w, *y)
        h = 1e-30
        for j in range(4):
            yc = [complex(v) for v in y]
            yc[j] += 1j * h
            f = planar_dumbbell.rhs(yc, 0.0, w, cmath.sin, cmath.cos)
            expected = f[3].imag / h
            assert a[3, j] == pytest.approx(expected, rel=1e-9, abs=1e-18)
        assert list(a[2]) == [0.0, 0.0, 0.0, 1.0] and list(b) == [0.0, 1.0, 0.0, 0.0]


def _guard_case(tension, span, span_rate, length=600.0):
    """A station-keeping plan at 600 m whose dumbbell tension is 3 m w^2 L; one sample with the given tether measurement; the next command's end velocity."""
    sc = load_scenario("smoke", {"winch": {"mode": "feedback", "control_period_s": 1.0,
                                           "feedback": {"rate_hz": 1.0}}})
    ctl = feedback.FeedbackController(station_keeping_law(length), sc)
    ctl.observe(0.0, length, 0.0, 0.0, 0.0, (span, span_rate, tension))
    cmd = ctl.command(0)
    return cmd.velocity + cmd.acceleration * cmd.duration, ctl, sc


def test_tension_guard_takes_up_slack_and_relieves_over_tension():
    """References: the guard's own law (docs/closed-loop.md) on hand-made measurements.
    A slack tether (no tension, span 0.1 m short of the paid-out 600 m, the subsatellite
    closing at 0.02 m/s): the winch reels in at the closing rate plus the gain times the
    shortfall, -0.02 - 0.2 (0.1 + floor stretch) m/s, where the LQR alone (on the 600 m
    length it measures, exactly the plan) commands 0.  Over-tension (1 N > the 0.4 N
    bound, the subsatellite separating at 0.05 m/s): the winch pays out at least at the
    separation rate less the gain times the stretch above the bound's, in one period.  A
    taut tether at the planned tension is left alone (the LQR's 0)."""
    v, ctl, sc = _guard_case(0.0, 599.9, -0.02)
    ea = sc.tether.axial_stiffness_n
    floor = 0.5 * ctl._plan_tension[0]
    from tss_common.physics import orbital_rate
    from tss_common.planar_dumbbell import reduced_mass
    w = orbital_rate(sc.orbit.altitude_m)
    m = reduced_mass(sc.master.mass_kg, sc.subsatellite.mass_kg)
    assert abs(ctl._plan_tension[0] - 3.0 * m * w * w * 600.0) < 1e-9 * ctl._plan_tension[0]
    expect = -0.02 + 0.2 * (-0.1 - floor * 600.0 / ea)
    assert abs(v - expect) < 1e-12, (v, expect)
    v, _, _ = _guard_case(1.0, 600.0 + 1.0 * 600.0 / ea, 0.05)
    expect = 0.05 + 0.2 * (1.0 - sc.planner.tension_max_n) * 600.0 / ea
    assert abs(v - expect) < 1e-12, (v, expect)
    t_plan = float(ctl._plan_tension[0])
    v, _, _ = _guard_case(t_plan, 600.0 + t_plan * 600.0 / ea, 0.0)
    assert abs(v) < 1e-12


def test_a_slack_gain_the_sampling_cannot_follow_is_refused():
    with pytest.raises(SettingsError, match="slack_gain_1_s = 2.5 1/s is not below"):
        load_scenario("smoke", {"winch": {"mode": "feedback", "feedback": {"slack_gain_1_s": 2.5}}})
    with pytest.raises(SettingsError, match="slack_guard_fraction"):
        load_scenario("smoke", {"winch": {"feedback": {"slack_guard_fraction": 1.5}}})
