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
