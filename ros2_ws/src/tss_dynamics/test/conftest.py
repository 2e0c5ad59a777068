"""Shared checks of the tss_dynamics tests."""

import numpy as np
import pytest

from tss_dynamics.banded import LDAB, band_to_dense
from tss_dynamics.assembly import DOF_COORDINATE, assemble_system
from tss_dynamics.integrator import HHTAlpha
from tss_dynamics.kernel_inputs import SystemOut, Vectors, Weights
from tss_dynamics.tether import chain_workspace


def assert_newton_jacobian_matches_finite_differences(model, integrator, q0=None, step_s: float = 0.05):
    """The ANCF model's analytic Newton Jacobian of the HHT residual against central
    finite differences of that residual, every row (rtol 1e-5, atol 1e-7 of the largest
    entry).  The unknowns are the accelerations of the coordinate rows and the values of
    the others (multipliers, prescribed rows); the state is the model's, with ``q0`` in
    place of its coordinates when given (e.g. quaternions off the unit sphere)."""
    hht = HHTAlpha(integrator)
    h, al, be, ga = step_s, hht.alpha, hht.beta, hht.gamma
    dyn, n = model._dyn, model.layout.size
    q0 = model.q.copy() if q0 is None else np.asarray(q0, dtype=float)
    v0, a0 = model.qd.copy(), model.qdd.copy()
    ws = chain_workspace(len(model._gx))
    coord = dyn != 0
    fn = np.where(dyn == DOF_COORDINATE, model.fn, 0.0)   # rotation rows: no alpha F_n

    def residual(z):
        a = np.where(coord, z, 0.0)
        q = np.where(coord, q0 + h * v0 + h * h * (0.5 - be) * a0 + be * h * h * a, z)
        v = np.where(coord, v0 + h * (1 - ga) * a0 + ga * h * a, 0.0)
        fin, fout, phi = np.zeros(n), np.zeros(n), np.zeros(n)
        ngp = np.zeros((model.layout.n_elements, len(model._gx)))
        ab = np.zeros((LDAB, n))
        wts = Weights(1.0, (1 + al) * be * h * h, (1 + al) * ga * h, 1 + al)
        assemble_system(model._sys, Vectors(q, v, a), model.lengths, 0.42, 0.01, wts, True,
                        SystemOut(fin, fout, phi, ab, ngp), ws)
        return np.where(coord, fin + (1 + al) * fout - al * fn, phi / (be * h * h)), ab

    z0 = np.where(coord, a0, q0)
    _, ab = residual(z0)
    dense = band_to_dense(ab, n)
    fd = np.zeros((n, n))
    for j in range(n):
        d = np.zeros(n)
        d[j] = 1e-4 * max(1.0, abs(z0[j]))
        fd[:, j] = (residual(z0 + d)[0] - residual(z0 - d)[0]) / (2 * d[j])
    np.testing.assert_allclose(dense, fd, rtol=1e-5, atol=1e-7 * np.abs(fd).max())


@pytest.fixture
def newton_jacobian_check():
    """:func:`assert_newton_jacobian_matches_finite_differences`, for the test modules."""
    return assert_newton_jacobian_matches_finite_differences
