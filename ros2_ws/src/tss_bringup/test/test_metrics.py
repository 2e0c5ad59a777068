"""Rebound metrics on synthetic signals whose answers are known in closed form.

Each test builds the signal from its definition (square wave, decaying sinusoid,
prescribed trajectory) and compares with the analytic value, at the tolerance the
sampling allows (stated per test).  Pure NumPy: no ROS needed.
"""

import math

import numpy as np
import pytest

from tss_bringup.analysis import libration, metrics
from tss_dynamics.interface import slack_count

W_500KM = math.sqrt(3.986004418e14 / (6371e3 + 500e3) ** 3)  # orbital rate at 500 km [rad/s]


def square_wave(t, period, on_from, on_to):
    """True where ``on_from <= t mod period < on_to``."""
    phase = np.mod(t, period)
    return (phase >= on_from) & (phase < on_to)


# ----------------------------------------------------------------------------- slack

def test_slack_intervals_of_a_square_wave_sampled_on_its_edges():
    t = np.arange(0.0, 400.0, 0.5)
    slack = square_wave(t, 100.0, 20.0, 50.0)
    mask = metrics.slack_mask(np.where(slack, 3, 0))
    s = metrics.slack_summary(t, mask)
    # Edges fall on samples, so the intervals are exact.
    assert s["intervals"] == [[20.0, 50.0], [120.0, 150.0], [220.0, 250.0], [320.0, 350.0]]
    assert s["count"] == 4
    assert s["total_duration_s"] == pytest.approx(4 * 30.0, abs=1e-12)
    assert (s["taut_to_slack"], s["slack_to_taut"]) == (4, 4)


def test_slack_intervals_off_the_sample_grid_within_one_sample():
    dt = 0.3
    t = np.arange(0.0, 1000.0, dt)
    mask = square_wave(t, 100.0, 20.0, 50.0)
    iv = metrics.slack_intervals(t, mask)
    assert len(iv) == 10
    for k, (a, b) in enumerate(iv):
        # Each end is late by less than one sample interval.
        assert 0.0 <= a - (100.0 * k + 20.0) < dt
        assert 0.0 <= b - (100.0 * k + 50.0) < dt
    total = sum(b - a for a, b in iv)
    assert total == pytest.approx(300.0, abs=10 * dt)


def test_slack_samples_are_those_with_a_slack_element_as_in_the_message():
    # the message's definition: slack_elements = elements with zero axial force
    axial = np.array([[0.05, 0.04], [0.0, 0.04], [0.05, 0.0], [0.0, 0.0], [0.01, 0.02]])
    counts = [slack_count(a) for a in axial]
    assert counts == [0, 1, 1, 2, 0]
    assert metrics.slack_mask(counts).tolist() == [False, True, True, True, False]


def test_record_starting_and_ending_slack():
    t = np.arange(0.0, 101.0, 1.0)
    mask = (t < 5) | (t >= 90)
    assert metrics.slack_intervals(t, mask) == [[0.0, 5.0], [90.0, 100.0]]
    # Starting slack is no taut->slack transition; ending slack has no slack->taut one.
    assert metrics.transitions(mask) == (1, 1)


def test_no_slack_and_all_slack():
    t = np.linspace(0.0, 10.0, 11)
    assert metrics.slack_summary(t, np.zeros(11, bool))["intervals"] == []
    s = metrics.slack_summary(t, np.ones(11, bool))
    assert s["intervals"] == [[0.0, 10.0]] and s["total_duration_s"] == 10.0
    assert (s["taut_to_slack"], s["slack_to_taut"]) == (0, 0)


# ----------------------------------------------------------------------------- phases

def test_deployment_end_from_a_braking_velocity_ramp():
    t = np.arange(0.0, 300.5, 0.5)
    v = np.clip(0.72 * (1.0 - t / 250.0), 0.0, None)  # the smoke scenario's table profile
    # v drops below 1 mm/s at t = 250 - 250e-3/0.72 = 249.65 s; the next sample is 250 s.
    assert metrics.detect_deployment_end(t, v) == 250.0
    assert metrics.detect_deployment_end(t, np.zeros(t.size)) == 0.0          # no deployment
    assert metrics.detect_deployment_end(t, np.full(t.size, 0.3)) == 300.0    # still deploying
    assert metrics.detect_deployment_end(t, -v) == 250.0                      # retrieval alike


def test_deployment_end_precedence_option_plan_velocity():
    t = np.arange(0.0, 100.0, 1.0)
    v = np.where(t < 40, 1.0, 0.0)
    args = (t, 10 + np.cumsum(v), v, 10 + np.cumsum(v), np.zeros(t.size), np.full(t.size, 0.1),
            np.full(t.size, 0.1), np.zeros(t.size, dtype=int))
    assert metrics.compute_metrics(*args)["deployment_end_s"] == 40.0
    m = metrics.compute_metrics(*args, planned_end=metrics.plan_end(0.0, [0.0, 10.0, 45.0]))
    assert (m["deployment_end_s"], m["deployment_end_source"]) == (45.0, "plan")
    m = metrics.compute_metrics(*args, deployment_end=50.0, planned_end=45.0)
    assert (m["deployment_end_s"], m["deployment_end_source"]) == (50.0, "option")


# ----------------------------------------------------------------------------- rebound

def test_amplitude_and_decay_rate_of_a_decaying_sinusoid():
    t_d, length, amp0, lam, period = 3000.0, 600.0, 28.0, 1.0e-4, 347.0
    t = np.arange(0.0, 10000.0 + 0.5, 0.5)
    tau = np.clip(t - t_d, 0.0, None)
    d = length + amp0 * np.exp(-lam * tau) * np.sin(2 * np.pi * tau / period)
    r = metrics.rebound_metrics(t, d, np.full(t.size, length), t_d, window_s=1000.0)
    assert len(r["windows"]) == 7
    # In window [a, a + W] the half peak-to-peak lies between the envelope one period
    # after the window start and the envelope at its start (plus 0.1% for sampling).
    for a, _, x in r["windows"]:
        env = amp0 * math.exp(-lam * (a - t_d))
        assert env * math.exp(-lam * period) * 0.999 <= x <= env * 1.001
    # Exponential fit of the windows: the rate within 5 %, the last/first ratio within
    # the period factor.
    assert r["decay_rate_per_s"] == pytest.approx(lam, rel=0.05)
    assert r["decay_ratio"] == pytest.approx(math.exp(-lam * 6000.0), rel=1.0 - math.exp(-lam * period))
    # Deepest point: the first trough of A exp(-lam tau) sin(om tau), where
    # tan(om tau) = om / lam, om tau = pi + atan(om / lam); the 0.5 s grid misses it by
    # at most (om * 0.25 s)^2 / 2 ~ 1e-5 relative.
    om = 2 * np.pi / period
    tau_min = (math.pi + math.atan(om / lam)) / om
    deepest = amp0 * math.exp(-lam * tau_min) * abs(math.sin(om * tau_min))
    assert r["max_shortfall_m"] == pytest.approx(deepest, rel=2e-5)


def test_rigid_tether_has_no_rebound():
    t = np.arange(0.0, 5000.0, 1.0)
    length = np.minimum(10.0 + 0.2 * t, 600.0)
    r = metrics.rebound_metrics(t, length.copy(), length, 2950.0)
    assert r["amplitude_first_m"] == 0.0 and r["amplitude_last_m"] == 0.0
    assert r["decay_rate_per_s"] is None and r["decay_ratio"] is None


def test_one_sided_rebound_is_detected_with_half_its_depth():
    # Bounces of depth D below the taut distance: d = L - D |sin(pi tau / P)|, slack
    # whenever d < L.  Half peak-to-peak of d - L is D / 2.
    t = np.arange(0.0, 6000.0, 1.0)
    t_d, length, depth, period = 3000.0, 600.0, 20.0, 400.0
    tau = np.clip(t - t_d, 0.0, None)
    short = depth * np.abs(np.sin(np.pi * tau / period))
    d = length - short
    slack = (short > 0.5).astype(int)
    tension = np.where(slack > 0, 0.0, 0.09)
    m = metrics.compute_metrics(t, np.full(t.size, length), np.zeros(t.size), d, np.zeros(t.size),
                                tension, tension, slack, deployment_end=t_d, window_s=1000.0)
    rb = m["rebound"]
    assert rb["detected"] is True
    assert rb["amplitude_first_m"] == pytest.approx(depth / 2, rel=1e-3)
    # A bounce every P = 400 s: 3000 s of station keeping hold 7 whole bounces
    # (the 8th is cut by the end of the record while still slack).
    assert m["slack"]["station_keeping_slack_to_taut"] == 7
    # A centimetre-free flicker of the slack flag is no rebound.
    m2 = metrics.compute_metrics(t, np.full(t.size, length), np.zeros(t.size), np.full(t.size, length),
                                 np.zeros(t.size), tension, tension, slack, deployment_end=t_d)
    assert m2["slack"]["station_keeping_slack_to_taut"] == 7 and m2["rebound"]["detected"] is False


def test_window_layout_short_station_keeping():
    t = np.arange(0.0, 300.5, 0.5)
    edges, amps = metrics.window_amplitudes(t, np.sin(t), 250.0, window_s=1000.0)
    np.testing.assert_allclose(edges, [250.0, 300.0])  # one window: the whole 50 s
    assert amps.size == 1
    edges, amps = metrics.window_amplitudes(t, np.sin(t), 300.0)
    assert edges.size == 0 and amps.size == 0             # a single sample: no window


# ----------------------------------------------------------------------------- tension

def test_tension_extrema_by_phase():
    t = np.arange(0.0, 6001.0, 1.0)
    tension = np.where(t <= 3000.0, 0.4 - 0.3 * t / 3000.0, 0.088 + 0.01 * np.sin(2 * np.pi * t / 500.0))
    e = metrics.extrema(t, tension, 3000.0)
    assert e["deployment"] == {"min": pytest.approx(0.1), "max": pytest.approx(0.4)}
    # sin(2 pi t / 500) reaches +-1 at t = 125 + 500 k and 375 + 500 k (samples).
    assert e["station_keeping"]["min"] == pytest.approx(0.078, abs=1e-12)
    assert e["station_keeping"]["max"] == pytest.approx(0.1, abs=1e-12)  # 0.1 at t = 3000 s (both phases)
    assert e["overall"] == {"min": pytest.approx(0.078), "max": pytest.approx(0.4)}
    assert metrics.extrema(t, tension, -1.0)["deployment"] == {"min": None, "max": None}


# ----------------------------------------------------------------------------- swing

def test_in_plane_swing_of_a_prescribed_trajectory():
    # Subsatellite at x = 180 sin(pi t / 3000), z = 10 + 590 t / 3000 during the
    # deployment: max |d sin(theta)| = max |x| = 180 m at t = 1500 s.  A larger swing
    # after the deployment end must not count.
    t = np.arange(0.0, 6001.0, 1.0)
    x = np.where(t <= 3000.0, 180.0 * np.sin(np.pi * t / 3000.0), 250.0 * np.sin(np.pi * (t - 3000) / 3000))
    z = np.where(t <= 3000.0, 10.0 + 590.0 * t / 3000.0, 600.0)
    swing, when = metrics.in_plane_swing(t, np.hypot(x, z), np.arctan2(x, z), 3000.0)
    assert swing == pytest.approx(180.0, rel=1e-12)
    assert when == 1500.0


def test_in_plane_amplitude_in_station_keeping():
    # Libration at sqrt(3) w about a 0.2 deg offset, amplitude 1.83 deg (paper Sec. 5.2.1).
    t = np.arange(0.0, 10001.0, 1.0)
    omega = math.sqrt(3.0) * W_500KM
    theta = np.radians(np.where(t < 3000.0, 30.0, 0.2 + 1.83 * np.sin(omega * (t - 3000.0))))
    half_pp, max_abs = metrics.angle_amplitude(t, theta, 3000.0)
    # Sampling at 1 s misses a peak by at most 1.83 (1 - cos(omega * 0.5 s)) ~ 1e-6 deg.
    assert half_pp == pytest.approx(1.83, abs=1e-5)
    assert max_abs == pytest.approx(2.03, abs=1e-5)


def test_libration_at_constant_distance_is_the_linear_libration():
    # Small libration at constant d: theta = theta0 cos(sqrt(3) w t), but for the
    # nonlinear frequency shift -theta0^2/4, a phase drift of 2.4e-6 rad over 5000 s.
    t = np.arange(0.0, 6001.0, 1.0)
    theta0 = 0.01
    omega = math.sqrt(3.0) * W_500KM
    sampled = theta0 * np.cos(omega * t)
    theta = libration.libration_from_distance(t, np.full(t.size, 600.0), sampled, 1000.0, W_500KM)
    assert theta.size == 5001
    assert np.max(np.abs(theta - sampled[1000:])) < 4e-6


def test_libration_driven_by_a_length_law_matches_the_dumbbell_equation():
    # The momentum form against the dumbbell's own form (physics.md §2),
    # theta'' = -2 (L'/L) (theta' - w) - 3 w^2 sin(theta) cos(theta), with a smooth
    # pay-out and a fast radial bounce of 5 m (the rebound's kind of forcing).
    from scipy.integrate import solve_ivp

    w = W_500KM
    t = np.arange(0.0, 4001.0, 0.25)

    def length(tt):
        return 600.0 + 0.01 * tt - 5.0 * np.abs(np.sin(2.0 * math.pi * tt / 97.0))

    def length_dot(tt):
        s = np.sin(2.0 * math.pi * tt / 97.0)
        return 0.01 - 5.0 * np.sign(s) * np.cos(2.0 * math.pi * tt / 97.0) * 2.0 * math.pi / 97.0

    def rhs(tt, y):
        return [y[1], -2.0 * length_dot(tt) / length(tt) * (y[1] - w) - 3.0 * w * w * math.sin(y[0]) * math.cos(y[0])]

    ref = solve_ivp(rhs, (0.0, t[-1]), [0.02, 0.0], t_eval=t, max_step=0.25, rtol=1e-10, atol=1e-13).y[0]
    sampled = np.where(t == 0.0, 0.02, ref)
    sampled[1] = 0.02  # a flat start: theta'(0) = 0 from the samples
    theta = libration.libration_from_distance(t, length(t), sampled, 0.0, w)
    # linear interpolation of the 0.25 s samples of the bounce: errors of ~1e-4 of its depth
    assert np.max(np.abs(theta - ref)) < 2e-5
    # ... and the bounce matters: without it the angle differs by far more
    calm = libration.libration_from_distance(t, 600.0 + 0.01 * t, sampled, 0.0, w)
    assert np.max(np.abs(calm - ref)) > 1e-3


# ----------------------------------------------------------------------------- errors

def test_bad_input_is_refused_with_a_sentence():
    t = np.arange(5.0)
    with pytest.raises(ValueError, match="increase strictly"):
        metrics.slack_intervals(np.array([0.0, 1.0, 1.0]), np.zeros(3, bool))
    with pytest.raises(ValueError, match="has 4 samples but the time array has 5"):
        metrics.in_plane_swing(t, np.ones(4), np.ones(5), 2.0)
    with pytest.raises(ValueError, match="non-empty"):
        metrics.detect_deployment_end([], [])
    with pytest.raises(ValueError, match="window length must be positive"):
        metrics.window_amplitudes(t, t, 0.0, window_s=0.0)
    with pytest.raises(ValueError, match="finite"):
        metrics.compute_metrics(t, t, t, t, t, t, t, t, deployment_end=float("nan"))
    with pytest.raises(ValueError, match="distance must stay positive"):
        libration.libration_from_distance(t, t, t, 1.0, W_500KM)
    with pytest.raises(ValueError, match="fewer than two samples"):
        libration.libration_from_distance(t, t + 1.0, t, 4.0, W_500KM)


def test_no_tension_share_counts_only_where_the_dumbbell_pushes_before_the_end():
    from tss_bringup.analysis.transients import no_tension_share, pushing_samples

    t = np.arange(6.0)
    dumbbell = np.array([0.1, -0.02, -0.02, -0.005, -0.02, -0.02])   # pushes at 1, 2, 4, 5
    least = np.array([0.5, 0.0, 0.002, 0.0, 0.0009, 0.0])
    push = pushing_samples(t, dumbbell, 5.0)                         # 5 is after the end
    assert push.tolist() == [False, True, True, False, True, False]
    assert no_tension_share(push, least) == pytest.approx(2.0 / 3.0)  # 1 and 4 below 1 mN
    assert no_tension_share(np.zeros(6, bool), least) == 0.0
