"""Re-planning from the measured state in feedback mode (winch.feedback.replan_threshold_rad).

Case: the 600 m -> 100 m retrieval in 3000 s (dumbbell), flown with a 3 deg initial
angle error against a 2 deg threshold: the first state asks for one plan from the
measured state (t = 0, theta = 3 deg) to the same end state and time; the feedback then
tracks that plan.  References: the new plan's own start state (the measured one) and
end state (the nominal one, within the planner's 1 deg end band); bounds: the flown
angle within 0.5 deg of the new plan over the whole plan (against 3 deg from the old plan
at the start; the dumbbell flies the plan exactly once it starts from the measured
state), and at the plan's end time within 0.1 m and 0.05 deg of the new plan's end.  The switch is logged and in the bag's controller_events.
"""

import json
import math

import numpy as np

from tss_bringup import closed_loop
from tss_bringup.analysis.bagdata import bag_custom_data, load_bag
from tss_bringup.bagio import read_messages
from tss_bringup.planning import make_law, replanner
from tss_bringup.simulate import simulate
from tss_common.scenario import load_scenario
from tss_dynamics import runner

OVER = {"model": "dumbbell", "end_time_s": 3200.0, "initial": {"length_m": 600.0},
        "planner": {"final_length_m": 100.0, "duration_s": 3000.0, "tension_min_n": 0.001},
        "winch": {"mode": "feedback", "control_period_s": 0.5,
                  "feedback": {"replan_threshold_rad": math.radians(2.0)}},
        "dispersion": {"initial_angle_error_rad": math.radians(3.0)}}


def test_one_replan_from_the_measured_state_is_tracked(tmp_path):
    sc = load_scenario("default", OVER)
    law = make_law(load_scenario("default", {**OVER, "dispersion": {}}))
    snaps, asked = [], []
    plan_of = replanner(sc)

    def spy(request):
        asked.append(request)
        out = plan_of(request)
        asked.append(out[0])
        return out

    summary = runner.run(sc, law=law, on_snapshot=snaps.append, replanner=spy)
    assert summary.success
    kinds = [e[1] for e in summary.controller_events]
    assert kinds == ["replan_requested", "replanned"], summary.controller_events
    (t0, length, velocity, theta, theta_dot), new = asked
    assert t0 == 0.0 and abs(math.degrees(theta) - 3.0) < 1e-9
    cols = new.columns
    assert abs(cols["theta_rad"][0] - theta) < 1e-6 and abs(cols["length_m"][0] - length) < 1e-6
    t = np.array([s.t for s in snaps])
    th = np.array([s.in_plane_angle for s in snaps])
    inside = t <= cols["t_s"][-1]
    err = np.degrees(np.abs(th[inside] - np.interp(t[inside], cols["t_s"], cols["theta_rad"])))
    end = snaps[int(np.argmin(np.abs(t - cols["t_s"][-1])))]
    d_len = end.deployed_length - cols["length_m"][-1]
    d_th = math.degrees(end.in_plane_angle - cols["theta_rad"][-1])
    print(f"largest angle error from the new plan {err.max():.2e} deg; at its end "
          f"{d_len:.3e} m, {d_th:.3e} deg; new plan ends at {cols['length_m'][-1]:.3f} m, "
          f"{math.degrees(cols['theta_rad'][-1]):.3f} deg")
    assert err.max() < 0.5
    assert abs(d_len) < 0.1 and abs(d_th) < 0.05
    assert abs(cols["length_m"][-1] - 100.0) < 0.1
    assert abs(cols["theta_rad"][-1]) <= sc.planner.final_angle_band_rad + 1e-6


def test_simulate_records_the_replan_in_the_bag(tmp_path):
    out = simulate(load_scenario("default", OVER), tmp_path / "bag")
    assert out["success"], out
    events = json.loads(bag_custom_data(tmp_path / "bag")["controller_events"])
    assert [e[1] for e in events] == ["replan_requested", "replanned"]
    row = closed_loop.row(tmp_path / "bag")
    assert abs(row["final_length_error_m"]) < 1.0
    # the re-plan is on /tss/plan after the first plan, at its request time, starting
    # from the measured 3 deg; the report compares against it (the plan flown), so the
    # flight's largest angle error from the plan is the tracking error (< 0.5 deg as in
    # the offline test), not the 3 deg from the first plan
    plans = [(m.log_time_ns, m.msg) for m in read_messages(tmp_path / "bag", ["/tss/plan"])]
    assert len(plans) == 2
    (ns0, first), (ns1, second) = plans
    t_replan = events[1][0]
    assert ns1 == round(t_replan * 1e9) and second.time[0] == t_replan
    assert abs(first.in_plane_angle[0]) < 1e-9
    assert abs(math.degrees(second.in_plane_angle[0]) - 3.0) < 1e-6
    assert load_bag(tmp_path / "bag").plan["plans"] == 2
    assert row["max_angle_error_deg"] < 0.5
    assert abs(math.degrees(closed_loop.read_plan(tmp_path / "bag")["theta"][0]) - 3.0) < 1e-6


def test_a_negative_threshold_is_refused_with_the_entry_named():
    import pytest
    from tss_common.settings import SettingsError

    with pytest.raises(SettingsError, match="winch.feedback.replan_threshold_rad"):
        load_scenario("default", {"winch": {"feedback": {"replan_threshold_rad": -0.1}}})


def test_the_plan_flown_is_the_first_plan_up_to_the_replan_then_the_replan():
    """planning.flown_plan on two hand-made profiles (mission-time samples): the first
    plan's samples before the re-plan's first time, then the re-plan's; a field one of
    them leaves empty is empty in the result."""
    from tss_bringup.planning import flown_plan
    from tss_common import ros

    t1, t2 = np.arange(0.0, 11.0), np.arange(4.5, 12.0)
    first = ros.profile_message(0.0, "improved", t1, 10 + t1, t1 * 0 + 1, t1 * 0, t1 * 0 + 0.1,
                                    t1 * 0.01, t1 * 0, 1.0, 0.0)
    second = ros.profile_message(4.5, "improved", t2, 20 + t2, t2 * 0 + 2, t2 * 0, [],
                                     t2 * 0.02, t2 * 0, 2.0, 0.0)
    plan = flown_plan([first, second])
    assert plan["plans"] == 2 and plan["starts"] == [0.0, 4.5] and plan["stamp_s"] == 0.0
    np.testing.assert_array_equal(plan["time"], np.concatenate([t1[:5], t2]))
    np.testing.assert_array_equal(plan["length"], np.concatenate([10 + t1[:5], 20 + t2]))
    np.testing.assert_allclose(plan["theta"], np.concatenate([t1[:5] * 0.01, t2 * 0.02]))
    assert plan["tension"].size == 0
    assert flown_plan([]) is None
