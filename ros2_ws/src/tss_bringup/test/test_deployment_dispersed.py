"""The default deployment under dispersions from bags: feedback reaches the planned end
state without slack where open loop goes slack (docs/closed-loop.md, "Deployment under
dispersions").

The shipped ``deployment-dispersed-open-loop`` / ``-closed-loop`` (10 m -> 600 m in
3000 s, ANCF-ALE, planned on the nominal dumbbell; flown with issue 18's evidence set: a
20 % heavier subsatellite ejected 0.05 m/s faster than planned, drawing the tether off
the reel, and drag; the winch exact), flown here to 3200 s (200 s of station keeping
after the plan) through ``./tss simulate``'s function into bags and read back with the
closed-loop table's reader.

References: the plan's own end state (from ``/tss/plan``), the issue's target band,
1 m and 1 deg, and the plan's 0.4 N tension bound.  Feedback: the length and angle at
the plan's end and at 3200 s within 1 m and 1 deg of the planned end state; no slack
sample in the whole run; the winch tension after the first 2 s within the plan's 0.4 N
(measured 0.16 N, at the plan's end).  The start peak (measured 0.17 N at t = 0.4 s) is
the step response of the 10 m tether's axial mode to the winch's constant deceleration
a (the LQR removing the 0.05 m/s excess): the reduced mass m on the tether spring, loaded
by m |a| from rest, peaks at no more than twice that with any damping, so it is bounded
by T(0) + 2 m |a| (a measured from the bag's winch velocity over the first second).
Open loop misses on slack and tension, not on the end state: it steps the winch from
the 0.847 m/s the reel turns at to the planned 0.797 m/s at t = 0 against the faster
subsatellite, which goes slack for more than 10 s after the first 2 s (measured 163 s)
and snaps the tether above the plan's 0.4 N (2.1 N at the winch in the 1 Hz bag); an
exact winch pays out the planned length (the integral of the planned velocity) to 1 cm.

The 1 % fast winch (``deployment-dispersed-winch-error-closed-loop``, a stress case
outside the evidence set) slackens the tether at the hand-over, where no controller
knows the error before its first command has run through the winch (docs): a 20 s run
of it checks that this slack lies within the first 2 s (two axial periods of the 10 m
tether) and lasts at most 1.5 s (measured 0.8 s here, 0.7 s in the 5000 s bag).
"""

import numpy as np
import pytest

from tss_bringup import closed_loop
from tss_bringup.analysis.bagdata import load_bag
from tss_bringup.analysis.metrics import slack_intervals, slack_mask
from tss_bringup.simulate import record_states, simulate
from tss_common.scenario import load_scenario

pytestmark = pytest.mark.long_module

END_S = 3200.0
WINCH_ERROR_END_S = 20.0


def fly(name, path):
    sc = load_scenario(name)
    d = sc.dispersion
    assert sc.model == "ancf" and d.ejection_velocity_error_m_s == 0.05
    assert d.subsatellite_mass_scale == 1.2 and d.disturbance.drag and d.ejection_draws_tether
    assert d.winch.velocity_scale == 1.0 and d.winch.velocity_bias_m_s == 0.0
    out = simulate(sc, path, end_time=END_S)
    assert out["success"], out
    return sc, closed_loop.row(path), closed_loop.read_plan(path)


def state_at(bag, t):
    i = int(np.searchsorted(bag.t, t - 1e-9))
    return bag.series["deployed_length"][i], np.degrees(bag.series["in_plane_angle"][i])


def test_feedback_reaches_the_planned_end_state_without_slack_where_open_loop_goes_slack(tmp_path):
    sc, fb, plan = fly("deployment-dispersed-closed-loop", tmp_path / "closed")
    _, ol, _ = fly("deployment-dispersed-open-loop", tmp_path / "open")
    keys = ("final_length_error_m", "final_angle_deg", "slack_time_s", "slack_after_start_s",
            "peak_tension_n", "peak_tension_after_start_n")
    print({k: (ol[k], fb[k]) for k in keys})
    length_end, theta_end = plan["length"][-1], np.degrees(plan["theta"][-1])
    bag = load_bag(tmp_path / "closed")
    for t in (plan["time"][-1], END_S):
        length, theta = state_at(bag, t)
        assert abs(length - length_end) < 1.0 and abs(theta - theta_end) < 1.0, (t, length, theta)
    assert fb["slack_time_s"] == 0.0 and not slack_mask(bag.series["slack_elements"]).any()
    tension, v = bag.series["tension_master"], bag.series["deployment_velocity"]
    assert tension[bag.t > closed_loop.START_S].max() <= sc.planner.tension_max_n
    m1, m2 = sc.master.mass_kg, sc.subsatellite.mass_kg * sc.dispersion.subsatellite_mass_scale
    decel = (v[0] - v[np.searchsorted(bag.t, 1.0)]) / 1.0
    start_peak = tension[bag.t <= closed_loop.START_S].max()
    assert decel > 0.0 and start_peak <= tension[0] + 2.0 * m1 * m2 / (m1 + m2) * decel
    assert abs(ol["final_length_error_m"]) < 0.01
    assert ol["slack_after_start_s"] > 10.0
    assert ol["peak_tension_n"] > sc.planner.tension_max_n


def test_a_winch_error_slackens_the_feedback_only_at_the_hand_over():
    sc = load_scenario("deployment-dispersed-winch-error-closed-loop")
    assert sc.dispersion.winch.velocity_scale == 1.01 and sc.winch.mode == "feedback"
    rec, summary = record_states(sc, end_time=WINCH_ERROR_END_S)
    assert summary.success and summary.final_time == pytest.approx(WINCH_ERROR_END_S)
    spans = slack_intervals(rec["t"], slack_mask(rec["slack_elements"]))
    print(spans)
    assert all(b <= closed_loop.START_S for _, b in spans)
    assert sum(b - a for a, b in spans) <= 1.5
