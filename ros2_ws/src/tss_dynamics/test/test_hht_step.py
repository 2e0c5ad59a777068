"""The named parts of the HHT-alpha step (tss_dynamics.hht_step), each on its own, and
one whole step of tss_dynamics.integrator.hht_steps against a plain NumPy HHT step
(dense Newton on the same residual, no band LU, no Jacobian reuse)."""

import numpy as np
import pytest

from tss_common.scenario import load_scenario
from tss_dynamics.ancf import AncfModel
from tss_dynamics.assembly import DOF_COORDINATE, DOF_MULTIPLIER, DOF_PRESCRIBED, assemble_system
from tss_dynamics.banded import LDAB, band_to_dense
from tss_dynamics.hht_step import (MAX_SLOPE_CHANGE, TENSION_STEP_FRACTION, accept_step,
                                   apply_correction, commit_step, newton_correction, newton_residual,
                                   newton_solve, predict, remesh_signal, slope_change,
                                   step_coefficients)
from tss_dynamics.integrator import controls, hht_steps, step_workspace
from tss_dynamics.kernel_inputs import (STATUS_DONE, STATUS_INSERT, STATUS_MERGE, ST_JACOBIANS, ST_STEPS,
                                        Factorisation, State, SystemOut, Vectors, Weights)
from tss_dynamics.tether import chain_workspace, prepare_tables

V0 = 0.72          # pay-out velocity of the step [m/s]
A_CMD = -0.72 / 250.0


@pytest.fixture(scope="module")
def model():
    """A short deploying tether (smoke scenario: 10 m, point-mass ends)."""
    return AncfModel(load_scenario("smoke"), initial_velocity=V0)


def _state(m):
    return State(m.q.copy(), m.qd.copy(), m.qdd.copy(), m.fn.copy(), m.lengths.copy(),
                 m._ngp_state.copy())


def _fresh_factorisation(m):
    n = m.layout.size
    return Factorisation(np.zeros((LDAB, n)), np.zeros(n, dtype=np.int64), np.zeros(12))


def test_predictor_is_the_newmark_predictor():
    rng = np.random.default_rng(3)
    n = 9
    dyn = np.array([1, 1, 0, 1, 3, 0, 1, 2, 1], dtype=np.int64)
    q, qd, qdd = rng.normal(size=(3, n))
    alpha, h = -0.1, 0.05
    beta, gamma = (1 - alpha) ** 2 / 4, (1 - 2 * alpha) / 2
    coef = step_coefficients(alpha, h)
    assert (coef.beta, coef.gamma) == pytest.approx((beta, gamma), rel=1e-15)
    new = Vectors(np.full(n, np.nan), np.full(n, np.nan), np.full(n, np.nan))
    predict(dyn, (q, qd, qdd), coef, new)
    coord = dyn != 0
    # a_{n+1} = a_n, then Newmark's q and v; multipliers keep their value
    np.testing.assert_allclose(new.qdd[coord], qdd[coord], rtol=0, atol=0)
    np.testing.assert_allclose(new.q[coord], (q + h * qd + h * h * qdd / 2)[coord], rtol=1e-14)
    np.testing.assert_allclose(new.qd[coord], (qd + h * qdd)[coord], rtol=1e-14)
    np.testing.assert_array_equal(new.q[~coord], q[~coord])
    np.testing.assert_array_equal(new.qd[~coord], 0.0)


def test_correction_and_commit_follow_newmark(model):
    """An acceleration correction moves q, v by beta h^2 and gamma h times it, so the
    iterate obeys Newmark's formulas for a_{n+1} = a_n + d; the commit makes it the
    state with F_{n+1}, the new winch length and the Gauss-point forces."""
    m = model
    st = _state(m)
    dyn = m._dyn
    n = dyn.shape[0]
    coef = step_coefficients(m.integrator.alpha, 0.05)
    h, beta, gamma = coef.h, coef.beta, coef.gamma
    new = Vectors(np.empty(n), np.empty(n), np.empty(n))
    predict(dyn, (st.q, st.qd, st.qdd), coef, new)
    d = np.random.default_rng(5).normal(size=n)
    apply_correction(dyn, new, d, 1.0, coef)
    coord = dyn != DOF_MULTIPLIER
    a1 = st.qdd + d
    np.testing.assert_allclose(new.qdd[coord], a1[coord], rtol=1e-14)
    q_newmark = st.q + h * st.qd + h * h * ((0.5 - beta) * st.qdd + beta * a1)
    v_newmark = st.qd + h * ((1 - gamma) * st.qdd + gamma * a1)
    np.testing.assert_allclose(new.q[coord], q_newmark[coord], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(new.qd[coord], v_newmark[coord], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(new.q[~coord], (st.q + d)[~coord], rtol=1e-15)
    out = SystemOut(np.zeros(n), np.arange(n, dtype=float) + 1.0, np.zeros(n),
                    np.zeros((LDAB, 1)), np.full_like(st.ngp, 7.0))
    commit_step(m._sys, st, new, out, 12.5, m.integrator.alpha)
    np.testing.assert_array_equal(st.q, new.q)
    np.testing.assert_array_equal(st.qd, new.qd)
    np.testing.assert_array_equal(st.qdd, new.qdd)
    np.testing.assert_array_equal(st.fn, np.where(dyn != DOF_MULTIPLIER, out.fout, 0.0))
    assert st.lengths[0] == 12.5
    np.testing.assert_array_equal(st.ngp, 7.0)


def _predicted_step(m, h):
    """One step of ``h`` [s] from the model's state up to the predictor: ``(ctl, coef,
    wts, state, fresh factorisation, workspace)`` with full Newton (a fresh Jacobian every
    iteration, tolerance 0)."""
    ctl = controls(m.integrator, 1e9, 0.0, 0.0, 0.0, V0, A_CMD)._replace(max_age=0, tol=0.0)
    coef = step_coefficients(ctl.alpha, h)
    lamc = 1.0 + ctl.alpha
    wts = Weights(1.0, lamc * coef.bh2, lamc * coef.gh, lamc)
    st = _state(m)
    fac = _fresh_factorisation(m)
    wk = step_workspace(m._sys, st, fac)
    prepare_tables(wk.ws, st.lengths[-1], m._sys.tether, m._sys.field, wts)
    wk.lengths[0] = st.lengths[0] + h * V0 + 0.5 * h * h * A_CMD
    predict(m._dyn, (st.q, st.qd, st.qdd), coef, wk.new)
    return ctl, coef, wts, st, fac, wk


def _newton_residuals(m, iterations, h=0.05):
    """Relative residual after each of ``iterations`` full-Newton corrections (a fresh
    Jacobian every iteration, tolerance 0) of one step of ``h`` [s]."""
    out = []
    for k in iterations:
        ctl, coef, wts, st, fac, wk = _predicted_step(m, h)
        res = newton_solve(m._sys, st.fn, wk, coef, wts, ctl._replace(max_iterations=k), fac,
                           1.0, V0 + A_CMD * h, np.zeros(8))[3]
        out.append(res)
    return np.array(out)


def test_residual_and_one_correction_are_a_dense_newton_step(model):
    """newton_residual is the HHT residual of the predicted iterate, written out with NumPy
    from the assembled forces; newton_correction with a fresh Jacobian solves the dense
    Newton system of that residual (numpy.linalg.solve) and applies it in full."""
    m = model
    h = 0.05
    ctl, coef, wts, st, fac, wk = _predicted_step(m, h)
    al, be = ctl.alpha, coef.beta
    a_pred = wk.new.qdd.copy()
    v1 = V0 + A_CMD * h
    res, con, qscale, fref = newton_residual(m._sys, st.fn, wk, coef, wts, v1, A_CMD, True)
    dyn, n = m._dyn, m.layout.size
    out = wk.out
    r = np.where(dyn == DOF_MULTIPLIER, out.phi / (be * h * h),
                 out.fin + (1 + al) * out.fout - al * np.where(dyn == DOF_COORDINATE, st.fn, 0.0))
    r = np.where(dyn == DOF_PRESCRIBED, 0.0, r)
    np.testing.assert_allclose(wk.rhs, -r, rtol=1e-13, atol=1e-13 * np.max(np.abs(r)))
    rows = dyn != DOF_MULTIPLIER
    assert res == pytest.approx(np.max(np.abs(r[rows])), rel=1e-13)
    assert con == pytest.approx(np.max(np.abs(out.phi[~rows])), rel=1e-13)
    assert qscale == np.max(np.abs(wk.new.q[rows])) and fref > 0.0
    dz = np.linalg.solve(band_to_dense(out.ab, n), -r)
    stats = np.zeros(8)
    code, fresh = newton_correction(m._sys, wk, coef, wts, v1, A_CMD, fac, stats, True, False)
    assert (code, fresh, stats[ST_JACOBIANS]) == (0, True, 1.0) and fac.jinfo[0] == 1.0
    np.testing.assert_allclose(wk.dlast, dz, rtol=0, atol=1e-9 * np.max(np.abs(dz)))
    coord = dyn != DOF_MULTIPLIER
    np.testing.assert_allclose(wk.new.qdd[coord], (a_pred + dz)[coord], rtol=0,
                               atol=1e-9 * np.max(np.abs(dz)))


def test_newton_converges_quadratically():
    # the symmetric material law: a smooth residual (the tension-only kinks of the
    # default law, inside its smoothing band at the start, make Newton only superlinear)
    smooth = AncfModel(load_scenario("smoke", {"tether": {"material_law": "symmetric"}}),
                       initial_velocity=V0)
    r = _newton_residuals(smooth, (0, 1, 2))
    assert np.all(np.isfinite(r))
    assert r[0] > 0.1                 # the predictor is far off: a_{n+1} = a_n
    # quadratic: the digits gained at least double per iteration (a Jacobian with an
    # error of 1 % would gain two digits per iteration), down to the rounding floor of
    # the relative residual (about 1e-11 here)
    assert r[1] <= r[0] ** 2 * 1e-6
    assert r[2] <= max(r[1] ** 2 * 1e3, 1e-10)


def test_acceptance_rejects_a_slope_jump_and_a_snap(model):
    m = model
    lay = m._lay
    ctl = controls(m.integrator, 1e9, 0.0, 0.0)
    h = m.integrator.step
    q = m.q
    ngp = m._ngp_state
    b = lay.node0 + 6 * (lay.n_nodes - 1) + 3      # slope of the last node
    for change, accepted in ((0.9 * MAX_SLOPE_CHANGE, True), (1.1 * MAX_SLOPE_CHANGE, False)):
        qn = q.copy()
        qn[b + 1] += change
        assert slope_change(lay, q, qn) == pytest.approx(change ** 2, rel=1e-9)
        assert accept_step(lay, q, qn, ngp, ngp, ctl, h) is accepted
    # an axial force jumping by more than the absolute + relative limit
    limit = ctl.max_tension_change
    assert limit > 0.0
    ngw = ngp.copy()
    ngw[0, 0] = ngp[0, 0] + 1.1 * (limit + TENSION_STEP_FRACTION * ngp[0, 0]) / (
        1.0 - 1.1 * TENSION_STEP_FRACTION)
    assert not accept_step(lay, q, q, ngp, ngw, ctl, h)
    # below the floor step the snap is accepted unresolved
    assert accept_step(lay, q, q, ngp, ngw, ctl, ctl.snap_floor)
    ngw[0, 0] = ngp[0, 0] + 0.9 * (limit + TENSION_STEP_FRACTION * ngp[0, 0])
    assert accept_step(lay, q, q, ngp, ngw, ctl, h)


def test_remesh_signal_at_the_insertion_and_merge_lengths(model):
    ctl = controls(model.integrator, 45.0, 10.0, 0.005)
    assert remesh_signal(5, 45.0 + 1e-9, 0.1, ctl) == STATUS_INSERT
    assert remesh_signal(5, 45.0, 0.1, ctl) == STATUS_DONE
    assert remesh_signal(5, 9.99, -0.1, ctl) == STATUS_MERGE
    assert remesh_signal(5, 9.99, 0.1, ctl) == STATUS_DONE     # deploying: no merge
    assert remesh_signal(2, 9.99, -0.1, ctl) == STATUS_DONE    # no neighbour to merge with


def _numpy_hht_step(m, h, ctl):
    """One HHT-alpha step by dense Newton on the residual of tss_dynamics.integrator's
    docstring, from the model's state (unknowns: coordinate accelerations and the
    multipliers' values)."""
    al = ctl.alpha
    be, ga = (1 - al) ** 2 / 4, (1 - 2 * al) / 2
    dyn, n = m._dyn, m.layout.size
    coord = dyn != DOF_MULTIPLIER
    q0, v0, a0 = m.q.copy(), m.qd.copy(), m.qdd.copy()
    fn = np.where(dyn == DOF_COORDINATE, m.fn, 0.0)
    lengths = m.lengths.copy()
    lengths[0] += h * V0 + 0.5 * h * h * A_CMD
    ws = chain_workspace(len(m._gx))
    wts = Weights(1.0, (1 + al) * be * h * h, (1 + al) * ga * h, 1 + al)

    def state(z):
        a = np.where(coord, z, 0.0)
        q = np.where(coord, q0 + h * v0 + h * h * ((0.5 - be) * a0 + be * a), z)
        v = np.where(coord, v0 + h * ((1 - ga) * a0 + ga * a), 0.0)
        return q, v, a

    def residual(z):
        q, v, a = state(z)
        out = SystemOut(np.zeros(n), np.zeros(n), np.zeros(n), np.zeros((LDAB, n)),
                        np.zeros_like(m._ngp_state))
        assemble_system(m._sys, Vectors(q, v, a), lengths, V0 + A_CMD * h, A_CMD, wts, True,
                        out, ws)
        r = np.where(coord, out.fin + (1 + al) * out.fout - al * fn, out.phi / (be * h * h))
        return r, band_to_dense(out.ab, n)

    z = np.where(coord, a0, q0)
    for _ in range(30):
        r, jac = residual(z)
        dz = np.linalg.solve(jac, -r)
        z = z + dz
        if np.max(np.abs(dz)) <= 1e-15 * (1.0 + np.max(np.abs(z))):
            break
    return state(z)


def test_one_step_matches_a_numpy_hht_step(model):
    m = model
    h = 0.05
    # full Newton to a tolerance near the rounding floor of the relative residual; no
    # axial-force change limit (the start from an unstretched tether pulls at once)
    ctl = controls(m.integrator, 1e9, 0.0, 0.0, 0.0, V0, A_CMD)._replace(
        max_age=0, tol=1e-10, max_tension_change=0.0)
    q_ref, v_ref, a_ref = _numpy_hht_step(m, h, ctl)
    st = _state(m)
    stats = np.zeros(8)
    status = hht_steps(m._sys, st, 0.0, h, 1, ctl, _fresh_factorisation(m), stats)
    assert status == STATUS_DONE and stats[ST_STEPS] == 1.0, stats
    coord = m._dyn != DOF_MULTIPLIER
    scale = np.max(np.abs(q_ref[coord]))
    np.testing.assert_allclose(st.q[coord], q_ref[coord], rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(st.qd[coord], v_ref[coord], rtol=0,
                               atol=1e-9 * np.max(np.abs(v_ref[coord])))
    np.testing.assert_allclose(st.qdd[coord], a_ref[coord], rtol=0,
                               atol=1e-7 * np.max(np.abs(a_ref[coord])))
    # multipliers: the attachment forces [N]
    np.testing.assert_allclose(st.q[~coord], q_ref[~coord], rtol=1e-7,
                               atol=1e-9 * np.max(np.abs(q_ref[~coord])))
