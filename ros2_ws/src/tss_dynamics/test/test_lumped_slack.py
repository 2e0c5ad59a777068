"""Lumped-mass model: pay-out and retrieval balances, the slack law, a slack run to its end.

References: exact conservation of mass and momentum across a bead insertion and a merge
(physics.md §8: re-lumping plus a uniform velocity shift; tolerance 1e-12 relative);
conservation of the total momentum through a pay-out with insertions in a force-free
field (the momentum of the paid-out mass, physics.md §8; tolerance 1e-7 of m v); the
force-free flight of a slack tether whose damping term alone would pull
(``EA eps + c eps_dot > 0`` at ``eps < 0``; the law gives exactly N = 0); and the
slack deployment from rest (``slack-ramp-from-rest``, shortened) running to its end.
"""

import numpy as np
import pytest

from tss_common.scenario import load_scenario
from tss_dynamics.lumped import LumpedModel
from tss_dynamics.runner import run

FREE = {"orbit": {"field": "uniform", "uniform_acceleration_m_s2": [0.0, 0.0, 0.0]}}


def _balance(model):
    m = model.masses()
    return m.sum(), m @ model.V


def _deploying(**over):
    doc = {**FREE, "tether": {"element_length_m": 10.0, "insert_length_m": 15.0},
           "initial": {"length_m": 14.0, "separation_rate_m_s": 1.0}}
    doc.update(over)
    return load_scenario("default", doc)


def test_insertion_conserves_mass_and_momentum_and_keeps_the_strain():
    model = LumpedModel(_deploying(), initial_velocity=1.0)
    while model.insertions == 0:                     # 4 m winch segment + 1 m/s: at ~11 s
        model.advance(model.t + 0.1, 1.0)
    assert len(model.lengths) >= 3
    # one more insertion by hand, from a stretched and rotating winch segment
    e = (model.X[1] - model.X[0]) / np.linalg.norm(model.X[1] - model.X[0])
    model.lengths[0] = 16.0
    model.X[0] = model.X[1] - 16.0 * (1.0 + 1e-5) * e
    model.V[1:] += np.cross([0.0, 0.01, 0.0], model.X[1:] - model.X[0])
    eps_old = 1e-5
    mass, mom = _balance(model)
    model._insert()
    mass2, mom2 = _balance(model)
    assert mass2 == pytest.approx(mass, rel=1e-13)
    np.testing.assert_allclose(mom2, mom, rtol=0, atol=1e-12 * np.abs(mom).max())
    assert model.lengths[:2] == pytest.approx([6.0, 10.0])
    for j in (0, 1):
        eps = np.linalg.norm(model.X[j + 1] - model.X[j]) / model.lengths[j] - 1.0
        assert eps == pytest.approx(eps_old, rel=1e-6)


def test_pay_out_conserves_total_momentum_through_insertions():
    model = LumpedModel(_deploying(), initial_velocity=1.0)
    mass0, mom0 = _balance(model)
    for k in range(1, 301):
        model.advance(0.1 * k, 1.0)
    mass, mom = _balance(model)
    assert model.insertions >= 2
    assert mass == pytest.approx(mass0, rel=1e-13)
    scale = mass0 * 1.0
    np.testing.assert_allclose(mom, mom0, rtol=0, atol=1e-7 * scale)
    assert model.deployed_length == pytest.approx(14.0 + 30.0, rel=1e-12)


def test_retrieval_merges_beads_and_conserves_mass_and_momentum():
    model = LumpedModel(_deploying(initial={"length_m": 45.0, "separation_rate_m_s": -0.5}),
                        initial_velocity=-0.5)
    mass0, mom0 = _balance(model)
    n0 = len(model.lengths)
    for k in range(1, 101):
        model.advance(0.1 * k, -2.0)
    mass, mom = _balance(model)
    assert model.merges >= 1 and len(model.lengths) < n0
    assert model.deployed_length == pytest.approx(45.0 - 20.0, rel=1e-12)
    assert mass == pytest.approx(mass0, rel=1e-13)
    np.testing.assert_allclose(mom, mom0, rtol=0, atol=1e-7 * mass0 * 2.0)


def test_a_slack_segment_carries_no_force_not_even_damping():
    sc = load_scenario("paper-5.1.2", {**FREE, "initial": {"in_plane_angle_rad": 0.0,
                                                           "origin": "master"}})
    model = LumpedModel(sc, initial_velocity=0.0)
    s = np.concatenate([[0.0], np.cumsum(model.lengths)])
    u = np.array([0.0, 0.0, 1.0])
    eps0, rate = -1e-4, 2e-3                 # compressed, straightening at 2e-3 1/s
    model.X[:] = ((1.0 + eps0) * s)[:, None] * u
    model.V[:] = (rate * s)[:, None] * u
    model.mode[:] = 0
    assert model.EA * eps0 + sc.tether.damping_n_s * rate > 1.0   # the damping term would pull
    x0, v0 = model.X.copy(), model.V.copy()
    assert not model.axial_forces().any()
    model.advance(0.04, 0.0)                 # eps = -1e-4 + 2e-3 t stays < 0
    np.testing.assert_allclose(model.X, x0 + 0.04 * v0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(model.V, v0, rtol=0, atol=1e-14)
    snap = model.snapshot()
    assert not snap.axial_force.any() and snap.slack_elements == len(model.lengths)
    model.advance(0.1, 0.0)                  # eps > 0 from t = 0.05 s: taut, it pulls
    assert model.events >= len(model.lengths)
    assert model.V[-1, 2] < v0[-1, 2] - 1e-4                   # the subsatellite was held back


def test_slack_deployment_from_rest_runs_to_its_end():
    sc = load_scenario("slack-ramp-from-rest", {"model": "lumped", "end_time_s": 400.0})
    rows = []

    def check(snap):
        d = np.linalg.norm(np.diff(snap.node_positions, axis=0), axis=1)
        eps = d / np.diff(snap.node_arc_length) - 1.0
        assert not snap.axial_force[eps <= 0.0].any()          # slack: exactly no force
        assert snap.slack_elements == np.count_nonzero(snap.axial_force == 0.0)
        rows.append((snap.slack_elements, snap.deployed_length - snap.distance))

    summary = run(sc, on_snapshot=check)
    assert summary.success, summary.message
    assert summary.final_time == pytest.approx(400.0)
    slack = np.array(rows)
    assert np.count_nonzero(slack[:, 0]) > 300                   # it really is slack
    assert slack[-1, 1] > 5.0                                    # with a real shortfall L - d
