"""Slack and taut again under the tension-only law (physics.md §3).

L0 = 100 m along the local vertical, the subsatellite separating at 0.2 m/s while the
winch pays out at 0.5 m/s for 20 s (6 m of slack), then stops.  While slack the tether
exerts no force, so the relative motion is the free Clohessy–Wiltshire motion
(physics.md §1, written here); the tether becomes taut again when that free distance
reaches the deployed length (110 m, at t* ~ 48 s).  References and tolerances:

* during the pay-out every Gauss point is slack (N = 0) and the distance follows free
  CW motion within 1 mm;
* the subsatellite end is first loaded again within 1.5 s of t*;
* once taut the tether stops and reverses the separation (the rebound), and the Jacobi
  integral (the damped tether only dissipates) does not grow: J(end) <= J(21 s) plus
  1e-3 of the relative kinetic energy.
"""

import math

import pytest
from scipy.optimize import brentq

from tss_common.scenario import load_scenario
from tss_dynamics.ancf import AncfModel

L0, SEP, PAYOUT, T_STOP = 100.0, 0.2, 0.5, 20.0


def cw_distance(t, w):
    """Free relative motion from (0, 0, L0) with velocity (0, 0, SEP)."""
    s, c = math.sin(w * t), math.cos(w * t)
    x = 6 * L0 * (w * t - s) + 2 * SEP * (1 - c) / w
    z = L0 * (4 - 3 * c) + SEP * s / w
    return math.hypot(x, z)


@pytest.fixture(scope="module")
def slack_run():
    # lightly damped tether (c = 100 N s), so the slack elements carry exactly zero force:
    # with c = 2000 N s the unstrained material entering at the winch exit sits in the
    # smoothing band and carries a few uN (see the test below)
    sc = load_scenario("default", {"deployment": {"kind": "constant", "velocity_m_s": 0.0},
                                   "initial": {"length_m": L0, "separation_rate_m_s": SEP},
                                   "tether": {"youngs_modulus_pa": 1e11, "damping_n_s": 100.0}})
    model = AncfModel(sc, initial_velocity=PAYOUT)
    rows = []
    t, dt = 0.0, 0.5
    while t < 80.0 - 1e-9:
        t += dt
        v = PAYOUT if t <= T_STOP + 1e-9 else 0.0
        model.advance(t, v)
        s = model.snapshot()
        rel_v = s.subsatellite.velocity - s.master.velocity
        rel = s.subsatellite.position - s.master.position
        rows.append({"t": t, "snap": s, "radial_rate": float(rel_v @ rel) / s.distance,
                     "jacobi": model.integrals()["jacobi"]})
    return model, rows


def test_slack_while_paying_out_faster_than_separation(slack_run):
    model, rows = slack_run
    w = model.orbit.w
    for r in rows:
        if 2.0 <= r["t"] <= T_STOP:
            s = r["snap"]
            assert s.slack_elements == len(s.axial_force)
            assert not s.axial_force.any() and s.tension_subsatellite == 0.0
            assert s.distance == pytest.approx(cw_distance(r["t"], w), abs=1e-3)
            assert s.deployed_length > s.distance + 0.25 * r["t"]


def test_taut_again_when_the_subsatellite_catches_up(slack_run):
    model, rows = slack_run
    w = model.orbit.w
    length = L0 + PAYOUT * T_STOP
    t_star = brentq(lambda t: cw_distance(t, w) - length, T_STOP, 80.0)
    # the snap: the subsatellite-end element pulls with more than 1 N (the snap peaks
    # at ~20 N; before it the slack tether's own waves make elements pull briefly
    # with ~0.1 N)
    first = next(r["t"] for r in rows if r["t"] > T_STOP + 2.0 and r["snap"].tension_subsatellite > 1.0)
    assert first == pytest.approx(t_star, abs=1.5)
    # the rebound: the taut tether turns the separation around
    assert max(r["radial_rate"] for r in rows if r["t"] < t_star - 2) > 0.19
    assert min(r["radial_rate"] for r in rows if r["t"] > t_star) < -0.1


def test_no_energy_gain_through_the_snap(slack_run):
    _, rows = slack_run
    j_before = next(r["jacobi"] for r in rows if r["t"] >= T_STOP + 1.0)
    kin = 0.5 * 40.0 * SEP ** 2
    assert rows[-1]["jacobi"] <= j_before + 1e-3 * kin


@pytest.mark.parametrize("law", ["tension_only", "tension_only_gated"])
def test_strongly_damped_slack_tether_is_force_free_to_the_smoothing_band(law):
    """With the calibrated c = 2000 N s, during the pay-out every element stays slack:
    the only force is a few uN in the winch element, whose fresh material enters
    unstrained, inside the smoothing band |eps| < 1e-7 (tolerance 10 uN, against the
    0.09 N of station keeping), and the motion is free CW within 1 mm - for the plain
    tension-only law and the strain-gated one alike.  Since that force is not zero,
    the winch element is not counted slack (the message's definition)."""
    sc = load_scenario("default", {"deployment": {"kind": "constant", "velocity_m_s": 0.0},
                                   "initial": {"length_m": L0, "separation_rate_m_s": SEP},
                                   "tether": {"damping_n_s": 2000.0, "material_law": law}})
    model = AncfModel(sc, initial_velocity=PAYOUT)
    w = model.orbit.w
    t = 0.0
    while t < T_STOP - 1e-9:
        t += 0.5
        model.advance(t, PAYOUT)
        if t >= 2.0:
            s = model.snapshot()
            assert not s.axial_force[1:].any() and s.tension_subsatellite == 0.0, t
            assert 0.0 <= s.axial_force[0] < 1e-5, t
            assert s.slack_elements == len(s.axial_force) - (s.axial_force[0] > 0.0), t
            assert s.distance == pytest.approx(cw_distance(t, w), abs=1e-3)
