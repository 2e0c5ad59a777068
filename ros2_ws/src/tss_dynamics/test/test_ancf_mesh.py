"""Node insertion and merging of the winch element (physics.md §3).

References: the tether mass is ``rhoA`` times the deployed length (exact); a split
rebuilds the same cubic on both parts, so mass, momentum and kinetic energy of the
tether (integrated with the material velocity ``S e_dot + S_dot e``) are unchanged to
rounding (tolerance 1e-12 relative); a deployment with insertions agrees with the same
deployment on a three times finer mesh (distance within 1 mm over 190 m, in-plane angle
within 1e-6 rad, mean tension of the last 100 s within 1 %); merging on retrieval keeps
the mass exact, and the momentum to rounding once the exit-slope rate is corrected
(plain Hermite merging: within 20 % of the merged part's momentum scale).
"""

import numpy as np
import pytest

from tss_common.scenario import load_scenario
from tss_dynamics.ancf import AncfModel
from tss_dynamics.interface import SolverFailure
from tss_dynamics.tether import (MIN_WINCH_LENGTH_M, chain_integrals, initial_lengths,
                                 merge_winch_element, split_winch_element)

V = 1.0


def deployment(element_length, **initial):
    return load_scenario("default", {
        "deployment": {"kind": "constant", "velocity_m_s": V},
        "initial": {"length_m": 10.0, **initial},
        "tether": {"element_length_m": element_length, "insert_length_m": 1.5 * element_length,
                   "merge_length_m": min(1.0, element_length / 3)}})


def tether_integrals(model, layout, vectors, lengths, v):
    out = np.zeros(8)
    q, qd = vectors[0], vectors[1]
    chain_integrals(layout.kernel_layout(), q, qd, lengths, v, model._tether, model._field, out)
    return out


def test_initial_lengths():
    np.testing.assert_allclose(initial_lengths(600.0, 30.0, 1.0), [30.0] * 20)
    np.testing.assert_allclose(initial_lengths(50.0, 30.0, 1.0), [20.0, 30.0])
    np.testing.assert_allclose(initial_lengths(60.5, 30.0, 1.0), [30.5, 30.0])
    np.testing.assert_allclose(initial_lengths(0.0, 30.0, 1.0), [MIN_WINCH_LENGTH_M])
    with pytest.raises(ValueError, match="negative"):
        initial_lengths(-1.0, 30.0, 1.0)


def test_split_conserves_mass_and_momentum_exactly():
    model = AncfModel(deployment(30.0), initial_velocity=V)
    model.advance(25.0, V)               # winch element 35 m, no split yet
    assert model.insertions == 0 and model.lengths[0] == pytest.approx(35.0)
    vecs = (model.q, model.qd, model.qdd)
    before = tether_integrals(model, model.layout, vecs, model.lengths, V)
    lay, new, lengths = split_winch_element(model.layout, vecs, model.lengths, 30.0, V, 0.0)
    after = tether_integrals(model, lay, new, lengths, V)
    assert lay.n_nodes == model.layout.n_nodes + 1
    np.testing.assert_allclose(lengths[:2], [5.0, 30.0])
    assert after[0] == pytest.approx(before[0], rel=1e-14)
    np.testing.assert_allclose(after[1:4], before[1:4], rtol=1e-12, atol=1e-15)
    assert after[4] == pytest.approx(before[4], rel=1e-12)       # kinetic energy
    # the same strain field; only its (non-polynomial) energy is integrated on other
    # intervals by the 5-point rule
    assert after[5] == pytest.approx(before[5], rel=1e-3)


def test_insertions_during_payout_keep_the_mass_exact():
    model = AncfModel(deployment(30.0), initial_velocity=V)
    rhoA = model._tp[0]
    for t in range(10, 101, 10):
        model.advance(float(t), V)
        assert model.integrals()["tether_mass"] == pytest.approx(rhoA * model.deployed_length,
                                                                 rel=1e-13)
    assert model.deployed_length == pytest.approx(110.0, rel=1e-12)
    assert model.insertions == 3
    assert np.all(model.lengths[1:] == 30.0) and 15.0 <= model.lengths[0] <= 45.0


def test_run_with_insertions_agrees_with_a_finer_mesh():
    def run(el):
        model = AncfModel(deployment(el), initial_velocity=V)
        tension = []
        for t in range(10, 181, 10):
            model.advance(float(t), V)
            if t > 80:
                tension.append(model.snapshot().axial_force.mean())
        return model, model.snapshot(), np.mean(tension)

    coarse, a, ta = run(30.0)
    fine, b, tb = run(10.0)
    assert fine.insertions > 3 * coarse.insertions - 3
    assert a.distance == pytest.approx(b.distance, abs=1e-3)
    assert a.in_plane_angle == pytest.approx(b.in_plane_angle, abs=1e-6)
    assert ta == pytest.approx(tb, rel=0.01)


def test_merge_on_retrieval():
    # the subsatellite comes in with the tether (separation rate = retrieval speed)
    model = AncfModel(deployment(30.0, length_m=100.0, separation_rate_m_s=-0.1),
                      initial_velocity=-0.1)
    rhoA = model._tp[0]
    nodes0 = model.layout.n_nodes
    # retrieve 50 m slowly (0.1 m/s): the winch element (10 m at the start) merges twice
    vecs = (model.q, model.qd, model.qdd)
    t = 0.0
    while t < 500.0 - 1e-9:
        t += 5.0
        model.advance(t, -0.1)
        assert model.integrals()["tether_mass"] == pytest.approx(rhoA * model.deployed_length,
                                                                 rel=1e-13)
    assert model.deployed_length == pytest.approx(50.0, rel=1e-12)
    assert model.merges == 2 and model.layout.n_nodes == nodes0 - 2
    # a merge in isolation: mass exact; plain Hermite merging changes the momentum at
    # the order of the interpolation error (the lateral velocity along 31 m is not
    # cubic), the exit-slope-rate correction restores it to rounding
    vecs = (model.q, model.qd, model.qdd)
    before = tether_integrals(model, model.layout, vecs, model.lengths, -0.1)
    lay, plain, lengths = merge_winch_element(model.layout, vecs, model.lengths,
                                              conserve_momentum=False)
    lay, fixed, lengths = merge_winch_element(model.layout, vecs, model.lengths, -0.1,
                                              model._tether)
    a_plain = tether_integrals(model, lay, plain, lengths, -0.1)
    a_fixed = tether_integrals(model, lay, fixed, lengths, -0.1)
    p_scale = model._tp[0] * model.deployed_length * 0.1
    assert a_fixed[0] == pytest.approx(before[0], rel=1e-14)
    assert np.linalg.norm(a_plain[1:4] - before[1:4]) < 0.2 * p_scale
    assert np.linalg.norm(a_fixed[1:4] - before[1:4]) < 1e-12 * p_scale


def test_full_retrieval_stops_with_a_clear_error():
    model = AncfModel(deployment(30.0, length_m=2.0, separation_rate_m_s=-0.5),
                      initial_velocity=-0.5)
    with pytest.raises(SolverFailure, match="retrieved"):
        model.advance(10.0, -0.5)
    assert model.t < 4.0 and model.deployed_length < 0.02


def test_deployment_from_zero_length_with_tension():
    """L0 = 0 starts from the 1 cm winch element and deploys with the tether forces on."""
    sc = load_scenario("default", {"deployment": {"kind": "constant", "velocity_m_s": 0.5},
                                   "initial": {"length_m": 0.0}})
    model = AncfModel(sc, initial_velocity=0.5)
    model.advance(60.0, 0.5)
    s = model.snapshot()
    assert s.deployed_length == pytest.approx(MIN_WINCH_LENGTH_M + 30.0, rel=1e-9)
    assert s.distance == pytest.approx(30.0, rel=0.01)
    assert model.insertions == 0 and np.isfinite(s.tension_subsatellite)
