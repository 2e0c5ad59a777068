"""The default deployment under dispersions from bags: feedback reaches the planned end
state without slack where open loop misses (docs/closed-loop.md, "Deployment under
dispersions").

The shipped ``deployment-dispersed-open-loop`` / ``-closed-loop`` (10 m -> 600 m in
3000 s, ANCF-ALE, planned on the nominal dumbbell; flown with a 20 % heavier
subsatellite ejected 0.05 m/s faster than planned, drawing the tether off the reel, a
winch 1 % fast and drag), flown here to 3200 s (200 s of station keeping after the
plan) through ``./tss simulate``'s function into bags and read back with the
closed-loop table's reader.

References: the plan's own end state (from ``/tss/plan``), the issue's target band,
1 m and 1 deg, and the plan's 0.4 N tension bound.  The tether starts at its
quasi-static tension, below 0.4 N (measured 1.7 mN: the ejection draws the tether, so
no strain rate and no 5 N snap at t = 0 as before).  Feedback: the length and angle at
3200 s within 1 m and 1 deg of the planned end state, no slack after the first 2 s (the
tether is slack only after the first command, whose velocity the winch's unknown 1 %
error overshoots by 8.5 mm/s at the hand-over: at most 1.5 s of it, measured 0.8 s),
and the winch tension below 1 N throughout (measured 0.47 N, the re-tensioning at
t = 1.1 s; 5 N before) and after the first 2 s within the plan's 0.4 N bound (0.16 N).
Open loop misses: its length ends more than 1 m off (the 1 % winch error on the 590 m
paid out: 5.9 m) and its tether is slack for more than 10 s after the first 2 s (it
steps the winch down to the planned pay-out against the faster ejection; measured 118 s).
"""

import numpy as np
import pytest

from tss_bringup import closed_loop
from tss_bringup.analysis.bagdata import load_bag
from tss_bringup.simulate import simulate
from tss_common.scenario import load_scenario

pytestmark = pytest.mark.long_module

END_S = 3200.0


def fly(name, path):
    sc = load_scenario(name)
    assert sc.model == "ancf" and sc.dispersion.ejection_velocity_error_m_s == 0.05
    out = simulate(sc, path, end_time=END_S)
    assert out["success"], out
    return closed_loop.row(path), closed_loop.read_plan(path)


def test_feedback_reaches_the_planned_end_state_without_slack_where_open_loop_misses(tmp_path):
    fb, plan = fly("deployment-dispersed-closed-loop", tmp_path / "closed")
    ol, _ = fly("deployment-dispersed-open-loop", tmp_path / "open")
    keys = ("final_length_error_m", "final_angle_deg", "slack_time_s", "slack_after_start_s",
            "peak_tension_n", "peak_tension_after_start_n")
    print({k: (ol[k], fb[k]) for k in keys})
    theta_end = np.degrees(plan["theta"][-1])
    assert abs(fb["final_length_error_m"]) < 1.0
    assert abs(fb["final_angle_deg"] - theta_end) < 1.0
    assert fb["slack_after_start_s"] == 0.0 and fb["slack_time_s"] <= 1.5
    bag = load_bag(tmp_path / "closed")
    assert bag.series["tension_master"][bag.t > 2.0].max() <= 0.4
    assert bag.series["tension_master"][0] < 0.4 and fb["peak_tension_n"] < 1.0
    assert abs(ol["final_length_error_m"]) > 1.0
    assert ol["slack_after_start_s"] > 10.0
