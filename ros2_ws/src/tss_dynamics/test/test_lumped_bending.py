"""Bending springs of the lumped-mass tether (tss_dynamics.lumped_bending).

References: the forces are the negative gradient of the bending energy
``E_b = sum EJ kappa^2 lbar / 2`` (central finite differences of E_b, step 1e-6 m,
tolerance 1e-6 of the largest force), at an ordinary and at a short winch segment;
the stiffness blocks are the Hessian of E_b at a straight chain (where the
Gauss-Newton form is exact; finite differences of the forces, tolerance 1e-6);
no force and no energy for a straight chain; the total energy (kinetic + strain +
bending) of an undamped chain in a force-free field with no pay-out is constant
(tolerance 1e-5 of the bending energy it starts with, integrator at tight
tolerances); and ``tether.bending: false`` switches it off.
"""

import numpy as np
import pytest

from tss_common.scenario import load_scenario
from tss_dynamics.lumped import LumpedModel
from tss_dynamics.lumped_bending import KB_DIAG, KB_UPPER, bending_forces

EJ = 1.5e-3
FREE = {"orbit": {"field": "uniform", "uniform_acceleration_m_s2": [0.0, 0.0, 0.0]}}
TIGHT = {"rtol": 1e-10, "atol_position_m": 1e-10, "atol_velocity_m_s": 1e-12,
         "strain_tolerance": 1e-10}


def _forces(X, lengths, l0, jac=False):
    F = np.zeros_like(X)
    K = np.zeros((2, X.shape[0], 3, 3))
    energy = bending_forces(X, lengths, l0, EJ, F, jac, K, np.empty(3), np.empty(3))
    return energy, F, K


def _bent_chain(n, rng, l0=None):
    lengths = np.full(n, 10.0)
    if l0 is not None:
        lengths[0] = l0
    s = np.concatenate([[0.0], np.cumsum(lengths)])
    X = np.stack([0.3 * np.sin(0.4 * s), 0.2 * np.cos(0.3 * s), s], axis=1)
    X += rng.normal(scale=0.5, size=X.shape)
    return X, lengths


@pytest.mark.parametrize("l0", [None, 0.05])
def test_forces_are_the_negative_gradient_of_the_bending_energy(l0):
    rng = np.random.default_rng(1)
    X, lengths = _bent_chain(6, rng, l0)
    _, F, _ = _forces(X, lengths, lengths[0])
    grad = np.zeros_like(X)
    h = 1e-6
    for i in range(X.shape[0]):
        for k in range(3):
            Xp, Xm = X.copy(), X.copy()
            Xp[i, k] += h
            Xm[i, k] -= h
            grad[i, k] = (_forces(Xp, lengths, lengths[0])[0]
                          - _forces(Xm, lengths, lengths[0])[0]) / (2.0 * h)
    assert np.abs(F).max() > 1e-6                      # a real bend
    np.testing.assert_allclose(F, -grad, rtol=0, atol=1e-6 * np.abs(F).max())
    np.testing.assert_allclose(F.sum(axis=0), 0.0, atol=1e-15)   # internal forces


def test_stiffness_is_the_hessian_at_a_straight_chain_and_a_straight_chain_is_free():
    lengths = np.array([4.0, 10.0, 10.0, 10.0])
    u = np.array([0.6, 0.0, 0.8])
    X = np.concatenate([[0.0], np.cumsum(lengths * 1.001)])[:, None] * u
    energy, F, K = _forces(X, lengths, lengths[0], jac=True)
    kh = EJ / 10.0                            # hinge stiffness; forces scale as kh / l
    assert abs(energy) < 1e-14 * kh and np.abs(F).max() < 1e-12 * kh / 10.0
    nb, h = X.shape[0], 1e-6
    for i in range(nb):
        for q in range(3):
            Xp, Xm = X.copy(), X.copy()
            Xp[i, q] += h
            Xm[i, q] -= h
            col = -(_forces(Xp, lengths, lengths[0])[1] - _forces(Xm, lengths, lengths[0])[1]) / (2 * h)
            scale = np.abs(col).max()
            assert scale > 0.0
            for r in range(nb):               # the block (r, i), column q
                if r == i:
                    blk = K[KB_DIAG, i]
                elif r == i - 1:
                    blk = K[KB_UPPER, r]
                elif r == i + 1:
                    blk = K[KB_UPPER, i].T
                else:
                    continue                  # outside the band: left out by design
                np.testing.assert_allclose(blk[:, q], col[r], rtol=0, atol=1e-6 * scale)



def test_stiffness_of_a_bent_hinge_is_the_gauss_newton_hessian():
    """One hinge (three beads) at 40 deg: the blocks against ``k J^T J`` with J the
    finite-difference Jacobian of ``r = bh - ah`` (E_b = k |r|^2 / 2)."""
    lengths = np.array([6.0, 9.0])
    X = np.array([[0.0, 0.0, 0.0], [0.3, 0.1, 6.0], [0.3 + 9.0 * np.sin(0.7), 0.4, 6.0 + 9.0 * np.cos(0.7)]])
    _, _, K = _forces(X, lengths, lengths[0], jac=True)

    def residual(Y):
        a, b = Y[1] - Y[0], Y[2] - Y[1]
        return b / np.linalg.norm(b) - a / np.linalg.norm(a)

    J = np.zeros((3, 9))
    for c in range(9):
        Yp, Ym = X.copy().ravel(), X.copy().ravel()
        Yp[c] += 1e-6
        Ym[c] -= 1e-6
        J[:, c] = (residual(Yp.reshape(3, 3)) - residual(Ym.reshape(3, 3))) / 2e-6
    H = EJ / 7.5 * J.T @ J
    blk = lambda r, c: H[3 * r:3 * r + 3, 3 * c:3 * c + 3]
    tol = 1e-6 * np.abs(H).max()
    for i in range(3):
        np.testing.assert_allclose(K[KB_DIAG, i], blk(i, i), rtol=0, atol=tol)
    for i in range(2):
        np.testing.assert_allclose(K[KB_UPPER, i], blk(i, i + 1), rtol=0, atol=tol)


def _chain_scenario(**tether):
    return load_scenario("default", {**FREE, "model": "lumped", "lumped": TIGHT,
                                     "deployment": {"kind": "constant", "velocity_m_s": 0.0},
                                     "tether": {"element_length_m": 10.0, "insert_length_m": 15.0,
                                                "damping_n_s": 0.0, **tether},
                                     "initial": {"length_m": 40.0, "separation_rate_m_s": 0.0}})


def _bend(model):
    """A gentle transverse bow (slack: chords shorter than the segments) and a swing."""
    s = np.concatenate([[0.0], np.cumsum(model.lengths)])
    x = 0.4 * np.sin(np.pi * s / s[-1])
    model.X[:, 0] = x
    model.X[:, 2] = s * 0.999
    model.V[:, 0] = 0.0
    model.V[:, 2] = 0.0
    model.V[1:-1, 1] = 2e-4 * np.sin(np.pi * s[1:-1] / s[-1])
    model.mode[:] = 0


def _energy(model):
    e = model.integrals()
    return e["kinetic"] + e["strain"] + e["bending"]


def test_undamped_chain_with_bending_keeps_its_energy():
    model = LumpedModel(_chain_scenario(), initial_velocity=0.0)
    _bend(model)
    e0, b0 = _energy(model), model.integrals()["bending"]
    assert b0 > 1e-8
    x0 = model.X[2, 0]
    for k in range(1, 201):
        model.advance(1.0 * k, 0.0)
    assert abs(model.X[2, 0] - x0) > 0.01               # it moved: bending straightens it
    assert model.integrals()["kinetic"] > 0.01 * b0
    assert abs(_energy(model) - e0) < 1e-5 * b0


def test_the_bending_setting_switches_it_off():
    on = LumpedModel(_chain_scenario(), initial_velocity=0.0)
    off = LumpedModel(_chain_scenario(bending=False), initial_velocity=0.0)
    for model in (on, off):
        _bend(model)
    assert on.EJ == pytest.approx(3e10 * np.pi * 1e-12 / 64, rel=1e-12)
    assert off.EJ == 0.0 and off.integrals()["bending"] == 0.0
    x0 = off.X.copy()
    on.advance(20.0, 0.0)
    off.advance(20.0, 0.0)
    # without bending the slack chain flies force-free (its shape only drifts with V)
    np.testing.assert_allclose(off.X, x0 + 20.0 * off.V, rtol=0, atol=1e-9)
    assert np.abs(on.X - off.X).max() > 1e-3
