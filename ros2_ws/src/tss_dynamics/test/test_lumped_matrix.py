"""Semismooth update of the lumped model's Newton matrix (tss_dynamics.lumped_matrix).

Reference: the matrix assembled and factored from scratch (``factor_matrix``) with the
Jacobian blocks evaluated at the new point (``chain_forces`` with ``jac``).  After
``switch_segments`` at a point where some segments stopped pulling, the switched
segments' blocks equal the fresh ones (zero) and the updated factorisation solves like
the fresh one: the same solution of ``S x = r`` to 1e-12 of its size.
"""

import numpy as np

from tss_common.scenario import load_scenario
from tss_dynamics import lumped_kernels as lk
from tss_dynamics import lumped_matrix as lm
from tss_dynamics import lumped_trbdf2 as lt
from tss_dynamics.lumped import LumpedModel

HD = 0.02


def _chain():
    sc = load_scenario("default", {"model": "lumped", "tether": {"element_length_m": 10.0},
                                   "initial": {"length_m": 70.0}})
    model = LumpedModel(sc, initial_velocity=0.0)
    nb = model.X.shape[0]
    s = np.concatenate([[0.0], np.cumsum(model.lengths)])
    X = np.stack([0.2 * np.sin(0.3 * s), 0.1 * np.cos(0.2 * s), s * 1.001], axis=1)
    V = np.zeros((nb, 3))
    return model, X, V


def _factored(model, X, V, act, W, B):
    m = np.empty(X.shape[0])
    lk.bead_masses(model.lengths, model.lengths[0], 0.0, model._p, m)
    G, H, AR, AV, KB = B[lt.B_G], B[lt.B_H], B[lt.B_AR], B[lt.B_AV], B[lt.B_KB:lt.B_KB + 2]
    mode = np.ones(X.shape[0] - 1, dtype=np.int64)
    wrong = lk.chain_forces(X, V, model.lengths, model.lengths[0], 0.0, mode, m, model._p,
                            model._fcode, model._fpar, W[lt.W_F], True, G, H, AR, AV, KB,
                            np.empty((3, 3)), np.empty((2, 3, 3)), act)
    assert wrong == 0
    assert lm.factor_matrix(m, G, H, AR, AV, KB, HD, B[lt.B_D], B[lt.B_LO], B[lt.B_UP],
                            B[lt.B_DINV], B[lt.B_C])
    return m, mode


def _solve(B, r):
    out = np.empty_like(r)
    lm.block_solve(B[lt.B_DINV], B[lt.B_C], B[lt.B_LO], r, out)
    return out


def test_switch_segments_matches_a_fresh_factorisation():
    model, X, V = _chain()
    nb = X.shape[0]
    W, B, act, _ = lt.workspace(nb)
    m, mode = _factored(model, X, V, act, W, B)
    assert act[0].all()                          # every segment stretched and pulling
    # beads 3 and 5 fall back fast: segments 2 and 4 shorten (EA eps + c eps_dot < 0) and
    # stop pulling, segments 3 and 5 stretch faster and keep pulling
    V1 = V.copy()
    V1[3, 2] -= 1.0
    V1[5, 2] -= 1.0
    G, H, AR, AV, KB = B[lt.B_G], B[lt.B_H], B[lt.B_AR], B[lt.B_AV], B[lt.B_KB:lt.B_KB + 2]
    wrong = lk.chain_forces(X, V1, model.lengths, model.lengths[0], 0.0, mode, m, model._p,
                            model._fcode, model._fpar, W[lt.W_F], False, G, H, AR, AV, KB,
                            np.empty((3, 3)), np.empty((2, 3, 3)), act)
    assert wrong == 2 and list(np.flatnonzero(act[1] == 0)) == [2, 4]
    switched, regular = lm.switch_segments(X, V1, model.lengths, model.lengths[0], 0.0, mode,
                                           model._p, act, G, H, HD, B[lt.B_D], B[lt.B_LO],
                                           B[lt.B_UP], B[lt.B_DINV], B[lt.B_C], np.empty(3))
    assert switched and regular and list(np.flatnonzero(act[0] == 0)) == [2, 4]
    # reference: the blocks of the switched segments at V1, everything else as before
    W2, B2, act2, _ = lt.workspace(nb)
    _factored(model, X, V1, act2, W2, B2)
    np.testing.assert_array_equal(act[0], act2[0])
    for j in (2, 4):
        np.testing.assert_array_equal(B[lt.B_G][j], 0.0)
        np.testing.assert_array_equal(B2[lt.B_G][j], 0.0)
    ref = B.copy()
    assert lm.factor_matrix(m, ref[lt.B_G], ref[lt.B_H], ref[lt.B_AR], ref[lt.B_AV],
                            ref[lt.B_KB:lt.B_KB + 2], HD, ref[lt.B_D], ref[lt.B_LO], ref[lt.B_UP],
                            ref[lt.B_DINV], ref[lt.B_C])
    r = np.random.default_rng(3).normal(size=(nb, 3))
    x, x_ref = _solve(B, r), _solve(ref, r)
    np.testing.assert_allclose(x, x_ref, rtol=0, atol=1e-12 * np.abs(x_ref).max())
    # and it is not the old matrix's solution
    W0, B0, act0, _ = lt.workspace(nb)
    _factored(model, X, V, act0, W0, B0)
    assert np.abs(_solve(B0, r) - x_ref).max() > 1e-3 * np.abs(x_ref).max()
