"""The lumped-mass tether model (``model: lumped``) against independent references.

- CW free flight: with the tether forces off every bead flies by the closed-form
  Clohessy–Wiltshire solution (:func:`tss_dynamics.analytic.cw_state`); tolerance 1e-7
  of the tether length.
- Libration (paper Sec. 5.1.2, 600 m, 9.7 deg, started at its quasi-static strain):
  the exact finite-amplitude period of a rigid straight tether in the Hill field,
  ``theta'' = -3 w^2 sin(theta) cos(theta)``, i.e. a pendulum in ``2 theta``:
  ``T = 4 K(sin^2 theta0) / (sqrt(3) w)`` (complete elliptic integral of the first
  kind with parameter m); independent of how the mass is spread along the line.
  Tolerance 2e-5 (the elastic tether is not rigid).
- Radial equilibrium: a hanging tether below a massive master carries
  ``N(s) = 3 w^2 [m2 L + rhoA (L^2 - s^2) / 2]`` (the continuum formula of
  test_ancf_radial); tolerance 1e-4 at each segment's midpoint.
"""

import math

import numpy as np
import pytest
from scipy.special import ellipk

from tss_common.scenario import load_scenario
from tss_dynamics.analytic import cw_state
from tss_dynamics.lumped import LumpedModel
from tss_dynamics.models import make_model

TIGHT = {"rtol": 1e-10, "atol_position_m": 1e-9, "atol_velocity_m_s": 1e-11}


def zero_crossings(t, y):
    i = np.nonzero(y[:-1] * y[1:] < 0.0)[0]
    return t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])


def test_registered_as_a_model():
    sc = load_scenario("paper-5.1.2", {"model": "lumped"})
    model = make_model(sc, initial_velocity=0.0)
    assert isinstance(model, LumpedModel) and model.name == "lumped"
    snap = model.snapshot()
    assert snap.model == "lumped"
    assert len(snap.node_positions) == len(snap.axial_force) + 1 == 21
    assert snap.node_arc_length[-1] == pytest.approx(600.0)


def test_rigid_bodies_are_refused_in_one_sentence():
    sc = load_scenario("paper-5.1.2", {"master": {"rigid": True}})
    with pytest.raises(ValueError, match="master.rigid: true is not supported"):
        LumpedModel(sc)


def test_free_flight_follows_cw_with_tension_ignored():
    sc = load_scenario("paper-5.1.2", {"tether": {"tension_ignored": True},
                                        "initial": {"in_plane_rate_rad_s": 2e-4},
                                        "lumped": TIGHT})
    model = LumpedModel(sc, initial_velocity=0.0)
    x0, v0 = model.X.copy(), model.V.copy()
    w = model.orbit.w
    for t in (500.0, 1500.0, 3000.0):
        model.advance(t, 0.0)
        for i in range(len(x0)):
            r, v = cw_state(t, x0[i], v0[i], w)
            np.testing.assert_allclose(model.X[i], r, rtol=0, atol=1e-7 * np.abs(r).max())
            np.testing.assert_allclose(model.V[i], v, rtol=0, atol=1e-7 * np.abs(v).max())
        assert not model.snapshot().axial_force.any()
    # the beads really moved apart from a straight line: the check is not trivial
    assert np.linalg.norm(model.X[-1] - x0[-1]) > 10.0


def test_exact_finite_amplitude_libration_period():
    sc = load_scenario("paper-5.1.2", {"initial": {"static_pretension": True}})
    model = LumpedModel(sc, initial_velocity=0.0)
    w = model.orbit.w
    th0 = sc.initial.in_plane_angle_rad
    exact = 4.0 * ellipk(math.sin(th0) ** 2) / (math.sqrt(3.0) * w)
    assert exact / (2 * math.pi / (math.sqrt(3.0) * w)) - 1 > 5e-3   # finite amplitude matters
    ts, theta = [], []
    for k in range(1, int(2.1 * exact / 5.0)):
        model.advance(5.0 * k, 0.0)
        ts.append(model.t)
        theta.append(model.snapshot().in_plane_angle)
    zc = zero_crossings(np.array(ts), np.array(theta))
    assert len(zc) == 4
    period = zc[2] - zc[0], zc[3] - zc[1]
    assert np.mean(period) == pytest.approx(exact, rel=2e-5)
    snap = model.snapshot()
    assert snap.slack_elements == 0 and snap.axial_force.min() > 0.05


def test_radial_equilibrium_tension_of_a_hanging_tether():
    sc = load_scenario("paper-5.1.2", {
        "initial": {"in_plane_angle_rad": 0.0, "origin": "master"},
        "master": {"mass_kg": 1e9}, "tether": {"damping_n_s": 9e4}})
    model = LumpedModel(sc, initial_velocity=0.0)
    model.advance(60.0, 0.0)
    n = model.axial_forces()
    arc = np.concatenate([[0.0], np.cumsum(model.lengths)])
    s = 0.5 * (arc[1:] + arc[:-1])
    w, L = model.orbit.w, 600.0
    ref = 3 * w * w * (sc.subsatellite.mass_kg * L + model.rhoA * (L * L - s * s) / 2)
    np.testing.assert_allclose(n, ref, rtol=1e-4)
    snap = model.snapshot()
    assert snap.tension_master > snap.tension_subsatellite > 0 and snap.slack_elements == 0
    assert np.linalg.norm(snap.subsatellite.velocity) < 1e-5


def test_bench_case_abrupt_stop_runs_the_lumped_model():
    import io
    import json
    from contextlib import redirect_stdout

    from tss_dynamics import bench
    buf = io.StringIO()
    with redirect_stdout(buf):
        bench.main(["--json", "--case", "abrupt_stop_1000m", "--model", "lumped",
                    "--sim-seconds", "3"])
    res = json.loads(buf.getvalue().strip().splitlines()[-1])
    assert res["name"] == "abrupt_stop_1000m" and res["model"] == "lumped" and res["success"]
    assert res["sim_seconds"] == pytest.approx(3.0) and res["steps"] >= 30


def test_bench_reports_a_failing_model_as_a_row(monkeypatch):
    from tss_dynamics import bench
    from tss_dynamics.interface import SolverFailure

    class Failing(LumpedModel):
        def advance(self, t_end, velocity, acceleration=0.0):
            if t_end > 1.0:
                raise SolverFailure("gave up on purpose")
            super().advance(t_end, velocity, acceleration)

    monkeypatch.setattr(bench, "make_model", lambda sc, name, **kw: Failing(sc, **kw))
    res = bench.run_case("abrupt_stop_1000m", sim_seconds=5.0, model="lumped")
    assert not res["success"] and res["message"] == "gave up on purpose"
    assert res["sim_seconds"] == pytest.approx(1.0)
    assert "FAILED at t = 1.0 s" in bench._line(res)
