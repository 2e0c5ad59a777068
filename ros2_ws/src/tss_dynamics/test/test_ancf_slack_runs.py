"""Slack scenarios users write run through, and what the state reports is consistent.

* ``slack-ramp-from-rest`` (pay-out ramped from rest, faster than the gravity gradient
  can separate the satellites): before the regular bending measure (element.py) the
  run stopped at t = 133.9 s, where the slack excess of the single winch element
  compressed its slope towards ``|r'| = 0`` and the geometric curvature
  ``|r' x r''| / |r'|^3`` blew up.  Here it must pass that point at the default
  settings, and while the tether is wholly slack the distance must follow the free
  Clohessy–Wiltshire motion (no force, damping included), within 1 mm.
* Every snapshot of a slack run obeys the message's definitions: an element counted
  slack carries zero axial force, an element that pulls is not counted, and the end
  tensions are the end elements' forces (exactly zero when those are slack).
* The bending measure ``k^2 = |r' x r''|^2`` and its gradient are regular at
  ``|r'| = 0`` (finite values for a folded slope), and equal the geometric
  ``kappa^2`` at unit stretch.
"""

import math

import numpy as np
import pytest

from tss_common.scenario import load_scenario
from tss_dynamics.ancf import AncfModel
from tss_dynamics.deployment import make_law
from tss_dynamics.element_elastic import bending_measure

T_OLD_FAILURE = 133.9


def cw_free(t, w, z0, zd0):
    """Free CW relative motion from (0, 0, z0) with velocity (0, 0, zd0) [m]."""
    s, c = math.sin(w * t), math.cos(w * t)
    x = 2 * zd0 * (1 - c) / w + 6 * z0 * (w * t - s)
    z = z0 * (4 - 3 * c) + zd0 * s / w
    return math.hypot(x, z)


@pytest.fixture(scope="module")
def ramp_run():
    sc = load_scenario("slack-ramp-from-rest", {"end_time_s": 200.0})
    law = make_law(sc)
    model = AncfModel(sc, initial_velocity=law.velocity(0.0))
    period = sc.winch.control_period_s
    rows = []
    t = 0.0
    for k in range(int(round(200.0 / period))):
        model.advance(t + period, law.velocity(t), law.acceleration(t))
        t = (k + 1) * period
        if (k + 1) % 10 == 0:
            rows.append(model.snapshot())
    return sc, model, rows


def test_ramp_from_rest_runs_past_the_old_failure(ramp_run):
    sc, model, rows = ramp_run
    assert model.t == pytest.approx(200.0)
    assert rows[-1].t > T_OLD_FAILURE + 60.0
    # the pay-out outran the separation: well over a metre of slack at the end
    assert rows[-1].deployed_length - rows[-1].distance > 1.0


def test_wholly_slack_tether_flies_free_cw(ramp_run):
    sc, model, rows = ramp_run
    w = model.orbit.w
    slack = [s for s in rows if s.slack_elements == len(s.axial_force) and s.t > 60.0]
    assert len(slack) > 50
    # the satellites started 10 m apart at rest along the vertical; with no tether
    # force at all they fly the free CW motion (the tether's own 8 g changes the
    # centre of mass by less than this tolerance)
    for s in slack:
        assert s.distance == pytest.approx(cw_free(s.t, w, 10.0, 0.0), abs=1e-3), s.t


def test_slack_count_and_end_tensions_agree_with_the_axial_forces(ramp_run):
    _, _, rows = ramp_run
    for s in rows:
        assert s.slack_elements == int(np.count_nonzero(s.axial_force <= 0.0))
        if s.axial_force[0] == 0.0:
            assert s.tension_master == 0.0
        if s.axial_force[-1] == 0.0:
            assert s.tension_subsatellite == 0.0


def _bending(a, b):
    return bending_measure(a, b)


def test_bending_measure_is_regular_at_a_folded_slope_and_geometric_at_unit_stretch():
    b = np.array([0.0, 0.3, -0.2])
    f0, ga, gb = _bending(np.zeros(3), b)
    assert f0 == 0.0 and np.all(np.isfinite(ga)) and np.all(np.isfinite(gb))
    a = np.array([0.6, 0.0, 0.8])           # unit slope
    f1, _, _ = _bending(a, b)
    kappa2 = float(np.linalg.norm(np.cross(a, b)) ** 2 / np.linalg.norm(a) ** 6)
    assert f1 == pytest.approx(kappa2, rel=1e-14)
    # gradient by central differences
    h = 1e-6
    for i in range(3):
        d = np.zeros(3)
        d[i] = h
        fd_a = (_bending(a + d, b)[0] - _bending(a - d, b)[0]) / (2 * h)
        fd_b = (_bending(a, b + d)[0] - _bending(a, b - d)[0]) / (2 * h)
        _, ga, gb = _bending(a, b)
        assert ga[i] == pytest.approx(fd_a, abs=1e-8)
        assert gb[i] == pytest.approx(fd_b, abs=1e-8)


# issue 12's reversal case: a pay-out to 45 m at 0.72 m/s, a reversal within 1.5 s that
# snaps the tether (33 N), then a retrieval at 0.05 m/s into a heap (the subsatellite
# drifts back to 2 m from the master, L - d up to 26 m of 36 m) and out to a last snap
REVERSAL = {"end_time_s": 600.0,
            "deployment": {"kind": "table",
                           "table": [[0.0, 0.72], [48.7, 0.72], [50.24, -0.05], [600.0, -0.05]]}}


def _reversal_record(model_name):
    from tss_dynamics import runner
    from tss_dynamics.models import make_model

    sc = load_scenario("smoke", dict(REVERSAL, model=model_name))
    model = make_model(sc)
    rows = []
    summary = runner.run(sc, model=model, on_snapshot=lambda s: rows.append(
        (s.t, s.deployed_length - s.distance, float(np.max(s.axial_force, initial=0.0)))))
    return summary, model, np.array(rows)


def test_a_retrieval_into_a_heap_flies_as_the_lumped_model():
    """The reversal case ran into a Newton failure at 241.9 s (30 m elements): a folded
    winch element's Gauss point turning taut at 0.29 /s switches the damping force
    ``c eps_dot`` = 570 N on within a strain of 1e-7.  A step that fails so at the
    smallest step is taken once more without the damping (``AncfModel._undamped_step``,
    physics.md §9).  Reference: the lumped model of the same case (beads and
    tension-only springs, converged: 26.08 / 26.06 / 26.05 m of largest shortfall at
    30 / 10 / 5 m beads): the largest shortfall within 1 %, the last snap within 3 s,
    and no spurious heap force (a chord gate of the damping, tried instead, gave 1-90 N
    in the heap)."""
    ancf, model, a = _reversal_record("ancf")
    lumped, _, b = _reversal_record("lumped")
    assert ancf.success and lumped.success, (ancf.message, lumped.message)
    assert a[-1, 0] == pytest.approx(600.0)
    # a last resort, a few steps of ~1e-5 s (3 here; none under the stock Ubuntu numpy,
    # scipy and numba, whose rounding flies the case past the failure by itself)
    assert model.undamped_steps <= 10
    assert a[:, 1].max() == pytest.approx(b[:, 1].max(), rel=0.01)
    heap = (a[:, 0] > 100.0) & (a[:, 0] < 500.0)
    assert a[heap, 2].max() < 0.1 and b[heap, 2].max() < 1e-3
    last_snap = [r[(r[:, 0] > 500.0) & (r[:, 2] > 1.0), 0].min() for r in (a, b)]
    assert abs(last_snap[0] - last_snap[1]) <= 3.0
