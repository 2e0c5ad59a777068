"""Retrieval on the flexible tethers from bags: open loop lets the libration grow, the
feedback keeps it bounded (docs/closed-loop.md, "Retrieval on the flexible models").

The shipped ``retrieval-ancf-open-loop`` / ``-closed-loop`` and their lumped variants
(600 m -> 100 m in 3000 s, planned on the nominal dumbbell, flown with a 3 deg initial
angle error, +20 % subsatellite mass, a 1 % fast winch and drag), through
``./tss simulate``'s function into bags, read back with the report's reader.

References and bounds: the plan's own angle (from ``/tss/plan``) and the initial error of
3 deg.  Grows: the open loop's largest angle error from the plan over the last 500 s of
the plan is more than twice the initial 3 deg (Coriolis pumping on retrieval; measured
17 deg on both models).  Bounded: the feedback's largest angle error over the whole plan
stays below 1.5 x 3 deg (measured 3.8 deg) and its end state is within 1 m and 0.5 deg
of the plan's.  The open loop also ends 5 m short (the 1 % winch error on the 500 m
reeled in, to 0.1 m) and over the plan's last 500 s its winch tension is below half
the plan's 1 mN floor more than 90 % of the time (measured 99 % and 100 %; the
feedback: less than 50 %, measured 18 % and 27 %), and an element is slack for more
than 150 s (measured 449 s ANCF-ALE, 408 s lumped; a count that moves by tens of
percent with small changes, as a tether hovering at zero tension does), the feedback's
for less than a quarter of that (4 s, 82 s: the lumped chain counts a segment slack
more readily at the plan's 1 mN floor).  The feedback's winch tension stays within the
plan's 0.4 N throughout (its correction ramps in at the axial-mode rate limit,
``winch.feedback.tension_ripple_n``; measured 0.34 N on both).  Retrieval through the
winch: the mesh ends with fewer nodes than it started (elements merged).
"""

import json
import math

import numpy as np
import pytest

from tss_bringup import closed_loop
from tss_bringup.analysis.bagdata import load_bag
from tss_bringup.simulate import simulate
from tss_common.scenario import load_scenario

INITIAL_ERROR_DEG = 3.0


def angle_errors(path):
    """(times, angle error from the plan [deg]) over the plan."""
    bag = load_bag(path)
    plan = closed_loop.read_plan(path)
    inside = bag.t <= plan["time"][-1]
    th = bag.series["in_plane_angle"][inside]
    ref = np.interp(bag.t[inside], plan["time"], plan["theta"])
    return bag, bag.t[inside], np.degrees(np.angle(np.exp(1j * (th - ref)))), plan["time"][-1]


def late_slack_s(bag, tf):
    """Time with a slack element over the last 500 s of the plan [s] (1 Hz samples)."""
    sel = (bag.t >= tf - 500.0) & (bag.t < tf)
    return float(np.count_nonzero(bag.series["slack_elements"][sel] > 0)) * float(
        np.median(np.diff(bag.t)))


def late_unloaded(bag, tf):
    """Fraction of the last 500 s of the plan with the winch tension below 0.5 mN, half
    the plan's 1 mN floor [-]."""
    sel = (bag.t >= tf - 500.0) & (bag.t < tf)
    return float(np.mean(bag.series["tension_master"][sel] < 5e-4))


@pytest.mark.parametrize("model", ["ancf", "lumped"])
def test_open_loop_libration_grows_while_feedback_holds_it(model, tmp_path):
    rows, err = {}, {}
    for mode in ("open", "closed"):
        sc = load_scenario(f"retrieval-{model}-{mode}-loop")
        assert sc.model == model and sc.dispersion.disturbance.drag
        out = simulate(sc, tmp_path / mode)
        assert out["success"], out
        rows[mode] = closed_loop.row(tmp_path / mode)
        err[mode] = angle_errors(tmp_path / mode)
    ol, fb = rows["open"], rows["closed"]
    print(model, {k: (ol[k], fb[k]) for k in ("final_length_error_m", "final_angle_deg",
                                              "max_angle_error_deg", "slack_time_s",
                                              "peak_tension_n")})
    bag, t, e_ol, tf = err["open"]
    assert abs(e_ol[t < 1.0]).max() == pytest.approx(INITIAL_ERROR_DEG, abs=0.05)
    assert np.abs(e_ol[t >= tf - 500.0]).max() > 2.0 * INITIAL_ERROR_DEG      # grows
    _, _, e_fb, _ = err["closed"]
    assert np.abs(e_fb).max() < 1.5 * INITIAL_ERROR_DEG                        # bounded
    assert abs(fb["final_length_error_m"]) < 1.0 and abs(fb["final_angle_deg"]) < 0.5
    assert fb["peak_tension_n"] <= 0.4          # the plan's bound (measured 0.34 N on both)
    assert abs(ol["final_length_error_m"] + 5.0) < 0.1
    slack_ol, slack_fb = late_slack_s(bag, tf), late_slack_s(err["closed"][0], tf)
    low_ol, low_fb = late_unloaded(bag, tf), late_unloaded(err["closed"][0], tf)
    print(model, "slack in the last 500 s of the plan:", slack_ol, slack_fb,
          "fraction below 0.5 mN:", low_ol, low_fb)
    assert slack_ol > 150.0 and slack_fb < 0.25 * slack_ol
    assert low_ol > 0.9 and low_fb < 0.5
    assert len(bag.nodes[-1]) < len(bag.nodes[0]) - 10          # merged through the winch
    flown = json.loads(json.dumps(fb["dispersion"]["flown"]))
    assert flown["disturbance_force_n_at_t0"][0] < 0.0          # drag, against the flight
    assert math.isclose(flown["subsatellite_mass_kg"], 1.2 * 43.5)
