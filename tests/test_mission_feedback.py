"""A feedback mission on the ROS graph: the winch node subscribes to /tss/tether/state,
tracks the served plan through a dispersed winch, and the bag says so.

Reference: the plan's end length; the 2 % fast winch alone would overshoot it by 2 % of
the 90 m paid out (1.8 m) open loop, the feedback must end within 1 m (its LQR weighs 1 m of length like 1 deg of angle)."""

import json

import numpy as np
import pytest
import yaml

from tss_bringup.bagio import custom_data, read_messages
from tss_bringup.mission import run_mission


def test_feedback_mission_holds_the_plan_through_a_fast_winch(tmp_path, ros_domain):
    doc = {"base": "smoke", "model": "dumbbell", "end_time_s": 3100.0,
           "winch": {"control_period_s": 1.0, "mode": "feedback"},
           "deployment": {"kind": "plan"},
           "planner": {"objective": "improved", "final_length_m": 100.0, "duration_s": 3000.0,
                       "tension_min_n": 0.0, "tension_max_n": 0.4},
           "dispersion": {"winch": {"velocity_scale": 1.02},
                          "initial_angle_error_rad": 0.03}}
    scenario = tmp_path / "feedback.yaml"
    scenario.write_text(yaml.safe_dump(doc))
    bag = tmp_path / "bag"
    out = run_mission(str(scenario), bag, domain_id=ros_domain, show_progress=False)
    assert not out["failure"], out
    plan = [m.msg for m in read_messages(bag, ["/tss/plan"])][-1]
    states = [m.msg for m in read_messages(bag, ["/tss/tether/state"])]
    assert abs(states[-1].deployed_length - plan.length[-1]) < 1.0
    assert any(abs(s.in_plane_angle_rate) > 0.0 for s in states)
    t_plan, v_plan = np.asarray(plan.time), np.asarray(plan.velocity)
    cmds = [m.msg for m in read_messages(bag, ["/tss/winch/command"])]
    diff = max(abs(c.velocity - np.interp(c.header.stamp.sec, t_plan, v_plan)) for c in cmds)
    assert diff > 1e-3          # the feedback corrected the plan
    meta = custom_data(bag)
    assert meta["winch_mode"] == "feedback"
    disp = json.loads(meta["dispersion"])
    assert disp["flown"]["winch_velocity_scale"] == pytest.approx(1.02)
    assert disp["nominal"]["in_plane_angle_rad"] == 0.0
    assert disp["flown"]["in_plane_angle_rad"] == pytest.approx(0.03)
    assert json.loads(meta["controller_events"]) == []   # the state never went missing


def test_a_winch_starting_from_the_measured_velocity_flies_as_offline(tmp_path, ros_domain):
    """``start_velocity: measured`` on an ejection that draws the tether off the reel: the
    dynamics node starts its model from the plan and publishes the state at t = 0 before
    the first command, so the graph's first command starts where the winch turns, as the
    offline runner's does. Reference: the offline run of the same scenario (the same first
    command to 1e-9 m/s, the same end state to 1 mm and 1e-4 rad)."""
    from tss_bringup.planning import make_law
    from tss_common.scenario import load_scenario
    from tss_dynamics import runner

    doc = {"base": "smoke", "model": "dumbbell", "end_time_s": 600.0,
           "winch": {"control_period_s": 1.0, "mode": "feedback",
                     "feedback": {"start_velocity": "measured"}},
           "deployment": {"kind": "plan"},
           "planner": {"objective": "improved", "final_length_m": 100.0, "duration_s": 3000.0,
                       "tension_min_n": 0.0, "tension_max_n": 0.4},
           "dispersion": {"ejection_velocity_error_m_s": 0.05, "ejection_draws_tether": True}}
    path = tmp_path / "measured.yaml"
    path.write_text(yaml.safe_dump(doc))
    bag = tmp_path / "bag"
    out = run_mission(str(path), bag, domain_id=ros_domain, show_progress=False)
    assert not out["failure"], out
    sc = load_scenario(str(path))
    nominal = load_scenario(str(path))
    nominal.dispersion = type(nominal.dispersion)()
    law = make_law(nominal)
    snaps, horizons = [], []
    runner.run(sc, law=law, on_snapshot=snaps.append, on_horizon=horizons.append)
    first = [m.msg for m in read_messages(bag, ["/tss/winch/command"])][0]
    state0 = [m.msg for m in read_messages(bag, ["/tss/tether/state"])][0]
    assert state0.header.stamp.sec == 0
    assert state0.deployment_velocity == pytest.approx(float(law.velocity(0.0)) + 0.05, abs=1e-6)
    assert abs(first.velocity - horizons[0][0].velocity) < 1e-9
    assert abs(first.velocity - state0.deployment_velocity) < 1e-9   # measured, not planned
    last = [m.msg for m in read_messages(bag, ["/tss/tether/state"])][-1]
    assert abs(last.deployed_length - snaps[-1].deployed_length) < 1e-3
    assert abs(last.in_plane_angle - snaps[-1].in_plane_angle) < 1e-4
