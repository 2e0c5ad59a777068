"""Retrieval under dispersions, open loop against feedback (docs/closed-loop.md).

References: the plan's own end state (the feedback must reach it within stated bounds)
and the open loop flown on the same dispersed system (which must miss it by far more:
reeling in pumps the libration up through the Coriolis term).
"""

import math

import numpy as np

from tss_bringup.planning import make_law
from tss_dynamics import runner
from tss_dynamics.scenario import load_scenario


def retrieval(mode, **dispersion):
    over = {"model": "dumbbell", "end_time_s": 3200.0,
            "initial": {"length_m": 600.0},
            "planner": {"final_length_m": 100.0, "duration_s": 3000.0},
            "winch": {"mode": mode, "control_period_s": 0.5}, "dispersion": dispersion}
    sc = load_scenario("default", over)
    law = make_law(load_scenario("default", {**over, "dispersion": {}}))
    snaps = []
    summary = runner.run(sc, law=law, on_snapshot=snaps.append)
    return law, summary, snaps


def test_retrieval_under_dispersions_feedback_holds_the_plan_where_open_loop_misses():
    """600 m -> 100 m in 3000 s, flown with a 3 deg initial angle error, +20 % subsatellite
    mass and a 1 % fast winch.  Bounds: the feedback ends within 1 m and 0.5 deg of the
    planned end state and its largest angle error from the plan stays below 4.5 deg
    (1.5 x the initial 3 deg); the open loop ends 5 m short (the winch error, to 0.1 m) and more than 5 deg off."""
    disp = {"initial_angle_error_rad": math.radians(3.0), "subsatellite_mass_scale": 1.2,
            "winch": {"velocity_scale": 1.01}}
    law, fb_sum, fb = retrieval("feedback", **disp)
    _, ol_sum, ol = retrieval("open_loop", **disp)
    assert fb_sum.success and ol_sum.success
    lf = law.columns["length"][-1]
    t_plan = law.columns["t"]

    def errors(snaps):
        t = np.array([s.t for s in snaps])
        inside = t <= t_plan[-1]
        th = np.array([s.in_plane_angle for s in snaps])
        ref = np.interp(t[inside], t_plan, law.columns["theta"])
        return (abs(snaps[-1].deployed_length - lf), math.degrees(abs(th[-1])),
                math.degrees(np.max(np.abs(th[inside] - ref))))

    fb_len, fb_end, fb_max = errors(fb)
    ol_len, ol_end, ol_max = errors(ol)
    print(f"feedback: {fb_len:.3f} m, {fb_end:.3f} deg, {fb_max:.3f} deg; "
          f"open loop: {ol_len:.3f} m, {ol_end:.3f} deg, {ol_max:.3f} deg")
    assert fb_len < 1.0 and fb_end < 0.5
    assert fb_max < 4.5
    # the 1 % fast winch alone pays in 1 % x 500 m = 5 m too much
    assert abs(ol_len - 5.0) < 0.1 and ol_end > 5.0
