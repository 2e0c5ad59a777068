"""Retrieval under dispersions, open loop against feedback (docs/closed-loop.md).

References: the plan's own end state (the feedback must reach it within stated bounds)
and the open loop flown on the same dispersed system (which must miss it by far more:
reeling in pumps the libration up through the Coriolis term).
"""

import math

import numpy as np

from tss_bringup.planning import make_law
from tss_common.scenario import load_scenario
from tss_dynamics import runner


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
    lf = law.columns["length_m"][-1]
    t_plan = law.columns["t_s"]

    def errors(snaps):
        t = np.array([s.t for s in snaps])
        inside = t <= t_plan[-1]
        th = np.array([s.in_plane_angle for s in snaps])
        ref = np.interp(t[inside], t_plan, law.columns["theta_rad"])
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


def test_bags_of_both_modes_carry_plan_mode_and_dispersions(tmp_path):
    """./tss simulate's bags of the short retrieval (2 deg angle error, +20 % mass): the
    closed-loop table read back from them has the feedback within 1 m / 0.5 deg of the
    planned end, without slack, and the open loop more than 1.5 deg off and slack for more
    than 100 s; custom_data names
    the mode and both mass values (nominal 43.5 kg, flown 52.2 kg).  The plan keeps
    T >= 1 mN: a plan that rides T = 0 leaves a controller no margin against slack."""
    from tss_bringup import closed_loop
    from tss_bringup.simulate import simulate

    rows = {}
    for mode in ("open_loop", "feedback"):
        sc = load_scenario("default", {
            "model": "dumbbell", "end_time_s": 3200.0, "initial": {"length_m": 600.0},
            "planner": {"final_length_m": 100.0, "duration_s": 3000.0, "tension_min_n": 0.001},
            "winch": {"mode": mode, "control_period_s": 0.5},
            "dispersion": {"initial_angle_error_rad": math.radians(2.0),
                           "subsatellite_mass_scale": 1.2}})
        out = simulate(sc, tmp_path / mode)
        assert out["success"], out
        rows[mode] = closed_loop.row(tmp_path / mode)
    fb, ol = rows["feedback"], rows["open_loop"]
    assert fb["winch_mode"] == "feedback" and ol["winch_mode"] == "open_loop"
    assert fb["dispersion"]["nominal"]["subsatellite_mass_kg"] == 43.5
    assert abs(fb["dispersion"]["flown"]["subsatellite_mass_kg"] - 52.2) < 1e-9
    assert abs(fb["final_length_error_m"]) < 1.0 and abs(fb["final_angle_deg"]) < 0.5
    assert abs(ol["final_angle_deg"]) > 1.5 and ol["slack_time_s"] > 100.0
    assert fb["slack_time_s"] == 0.0
    print({k: (ol[k], fb[k]) for k in ("final_length_error_m", "final_angle_deg", "slack_time_s")})
    text = closed_loop.table([ol, fb])
    assert text.count("\n") == 4 and "| feedback |" in text
