"""A short mission whose profile comes from the planner service: the winch asks
planner_node, publishes the answer latched on /tss/plan, and its commands follow it."""

import numpy as np
import pytest
import yaml

from tss_bringup.bagio import read_messages
from tss_bringup.mission import run_mission


def test_planned_mission_flies_the_served_plan(tmp_path, ros_domain):
    scenario = tmp_path / "planned.yaml"
    scenario.write_text(yaml.safe_dump({
        # a planned 10 m -> 100 m deployment needs about half an orbit to end at rest
        # on the vertical; 1 s control periods keep the lockstep run short
        "base": "smoke", "end_time_s": 3100.0, "output": {"rate_hz": 0.1},
        "winch": {"control_period_s": 1.0},
        "deployment": {"kind": "plan"},
        "planner": {"objective": "improved", "final_length_m": 100.0, "duration_s": 3000.0,
                    "tension_min_n": 0.0, "tension_max_n": 0.4}}))
    bag = tmp_path / "bag"
    out = run_mission(str(scenario), bag, domain_id=ros_domain, show_progress=False)
    assert not out["failure"], out
    plans = [m.msg for m in read_messages(bag, ["/tss/plan"])]
    assert len(plans) == 1 and plans[0].objective == "improved"
    plan = plans[0]
    assert plan.final_state_error < 0.1
    assert plan.length[0] == pytest.approx(10.0, abs=1e-6) and plan.length[-1] == pytest.approx(100.0, abs=0.1)
    t_plan, v_plan = np.asarray(plan.time), np.asarray(plan.velocity)
    cmds = {}
    for m in read_messages(bag, ["/tss/winch/command"]):
        st = m.msg.header.stamp
        cmds[round(st.sec + 1e-9 * st.nanosec, 9)] = m.msg.velocity
    for t in t_plan[t_plan <= 3000.0]:
        assert cmds[round(float(t), 9)] == pytest.approx(v_plan[int(round(t))], abs=1e-12), t
    states = [m.msg for m in read_messages(bag, ["/tss/tether/state"])]
    assert states[-1].deployed_length == pytest.approx(100.0, abs=0.05)
