"""Re-planning in the ROS graph: the winch node asks the planner service for a plan from
the measured state (winch.feedback.replan_threshold_rad) at the same instant as the
offline runner, holds its stream until the answer, and the bag records the switch.

Reference: the offline run of the same scenario (tss_dynamics.runner with
tss_bringup.planning.replanner, the function the service's from_state request solves):
the same events at the same times, and the final length and angle within 1 mm and
1e-4 rad of it (the two plans come from the same solver on the same request).
"""

import json
import math

import yaml

from tss_bringup.bagio import custom_data, read_messages
from tss_bringup.mission import run_mission
from tss_bringup.planning import make_law, replanner
from tss_common.scenario import load_scenario
from tss_dynamics import runner

DOC = {"base": "smoke", "model": "dumbbell", "end_time_s": 3100.0,
       "initial": {"length_m": 600.0},
       "winch": {"control_period_s": 1.0, "mode": "feedback",
                 "feedback": {"replan_threshold_rad": math.radians(2.0)}},
       "deployment": {"kind": "plan"},
       "planner": {"objective": "improved", "final_length_m": 100.0, "duration_s": 3000.0,
                   "tension_min_n": 0.001, "tension_max_n": 0.4},
       "dispersion": {"initial_angle_error_rad": math.radians(3.0)}}


def test_graph_replans_as_the_offline_runner(tmp_path, ros_domain):
    path = tmp_path / "replan.yaml"
    path.write_text(yaml.safe_dump(DOC))
    bag = tmp_path / "bag"
    out = run_mission(str(path), bag, domain_id=ros_domain, show_progress=False)
    assert not out["failure"], out
    events = json.loads(custom_data(bag)["controller_events"])
    sc = load_scenario(str(path))
    nominal = load_scenario(str(path))
    nominal.dispersion = type(nominal.dispersion)()
    snaps = []
    offline = runner.run(sc, law=make_law(nominal), replanner=replanner(sc),
                         on_snapshot=snaps.append)
    assert [e[:2] for e in events] == [list(e[:2]) for e in offline.controller_events]
    assert [e[1] for e in events] == ["replan_requested", "replanned"]
    # the re-plan is republished on /tss/plan (latched) and lands in the bag after the
    # first plan, starting at the re-plan's time from the measured 3 deg
    plans = [m.msg for m in read_messages(bag, ["/tss/plan"])]
    assert len(plans) == 2
    assert abs(plans[1].time[0] - events[1][0]) < 1e-9
    assert abs(math.degrees(plans[1].in_plane_angle[0]) - 3.0) < 1e-6
    assert abs(plans[0].in_plane_angle[0]) < 1e-9
    last = [m.msg for m in read_messages(bag, ["/tss/tether/state"])][-1]
    print("graph", last.deployed_length, last.in_plane_angle, "offline",
          snaps[-1].deployed_length, snaps[-1].in_plane_angle)
    assert abs(last.deployed_length - snaps[-1].deployed_length) < 1e-3
    assert abs(last.in_plane_angle - snaps[-1].in_plane_angle) < 1e-4
