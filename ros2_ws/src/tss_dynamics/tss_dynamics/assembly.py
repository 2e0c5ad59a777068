"""Assembly of the whole system (tether chain and end bodies) and its factorisation.

:func:`assemble_system` adds the tether elements (:func:`tss_dynamics.tether.assemble_chain`)
and the two bodies with their attachments (:func:`tss_dynamics.body_kernels.body_kernel`)
into the system vectors and, when asked, the band Jacobian (physics.md §4, the HHT
residual of :mod:`tss_dynamics.integrator`); :func:`factor_jacobian` factors it,
:func:`consistent_accelerations` solves for the accelerations and multipliers of a
state.
"""

from __future__ import annotations

import numpy as np
from tss_dynamics.jit import njit

from tss_dynamics.banded import KL, KU, KV, LDAB, band_lu, band_lu_nopivot, band_solve
from tss_dynamics.body_kernels import BP_MEMORY, body_gamma, body_kernel
from tss_dynamics.kernel_inputs import SystemOut, Vectors, Weights
from tss_dynamics.tether import assemble_chain, chain_workspace, prepare_tables

DOF_MULTIPLIER = 0
DOF_COORDINATE = 1
DOF_PRESCRIBED = 2
DOF_ROTATION = 3
"""Codes of the ``dyn`` array: a Lagrange multiplier, a free coordinate, a
coordinate whose acceleration is held at zero (the winch-exit slope of a tether whose
forces are ignored, see :class:`tss_dynamics.ancf.AncfModel`), or an Euler parameter
of a rigid body, whose configuration-dependent mass matrix takes the Arnold & Bruls
(2007) form of the HHT residual, ``M(q_{n+1}) (a_{n+1} + alpha q_ddot_n) + (1 + alpha)
F_{n+1}`` (the ``alpha q_ddot_n`` memory sits in the body's parameter row, see
:mod:`tss_dynamics.satellite`; for a constant ``M`` this equals the usual
``M a_{n+1} + (1 + alpha) F_{n+1} - alpha F_n``, which with a varying ``M`` would be
only first-order accurate)."""

PIVOT_THRESHOLD = 1e-10
"""Relative pivot size below which the pivot-free band LU falls back to pivoting."""


@njit(cache=True)
def assemble_system(sys, vec, lengths, v, vd, wts, want_jac, out, ws):
    """Inertial and force vectors, constraints and (optionally) the band Jacobian.

    Parameters
    ----------
    sys : System
        Layout, slot codes, tether and orbit parameters, body kinds and rows.
    vec : Vectors
        System vectors (multipliers stored in ``q`` at their slots).
    lengths : ndarray
        Element lengths [m].
    v, vd : float
        Pay-out velocity [m/s] and rate [m/s^2].
    wts : Weights
        ``cM, cK, cC``: weights of the Jacobian of the coordinate rows w.r.t.
        accelerations; ``lamc``: weight of the multiplier columns in the coordinate rows
        (``1 + alpha``).  The constraint rows' Jacobian is ``Phi_q``: the caller scales
        their residual by ``1 / (beta h^2)``, which cancels the ``beta h^2`` of
        ``dq / da``.
    want_jac : bool
    out : SystemOut
        Outputs: ``M a`` and ``F`` on the coordinate slots (0 elsewhere) [N], the
        constraint residual ``Phi`` (unscaled) on the multiplier slots [m], the band
        Jacobian (if ``want_jac``) and the axial force at the Gauss points [N].
    ws : ChainWorkspace
        Scratch from :func:`tss_dynamics.tether.chain_workspace`, prepared by
        :func:`tss_dynamics.tether.prepare_tables` for the same weights.
    """
    lay = sys.lay
    n = lay.size
    fin, fout, phi, ab, _ = out
    for i in range(n):
        fin[i] = 0.0
        fout[i] = 0.0
        phi[i] = 0.0
    if want_jac:
        for j in range(n):
            for i in range(ab.shape[0]):
                ab[i, j] = 0.0
    assemble_chain(lay, vec, lengths, v, vd, sys.tether, sys.field, wts, want_jac, out, ws)
    for body in range(2):
        if body == 0:
            slots = (lay.master, lay.lam_master, lay.node0)
        else:
            slots = (lay.sub, lay.lam_sub, lay.node0 + 6 * (lay.n_nodes - 1))
        body_kernel(sys.kinds[body], sys.bpar[body], slots, vec, sys.field, wts, want_jac, out)


@njit(cache=True)
def prescribe_rows(ab, dyn, n):
    """Replace the Jacobian rows of prescribed coordinates by identity rows."""
    for i in range(n):
        if dyn[i] == DOF_PRESCRIBED:
            for j in range(max(0, i - KL), min(n, i + KU + 1)):
                ab[KV + i - j, j] = 0.0
            ab[KV, i] = 1.0


@njit(cache=True, inline="always")
def force_reference(dyn, out):
    """Largest inertial, force or Gauss-point axial-force magnitude of an assembly [N]
    (the scale of the relative Newton residual)."""
    ref = 0.0
    fin, fout, _, _, ngp = out     # unpacked once: no reference counting in the loop
    for i in range(dyn.shape[0]):
        if dyn[i]:
            a = abs(fin[i])
            b = abs(fout[i])
            if a > ref:
                ref = a
            if b > ref:
                ref = b
    for k in range(ngp.shape[0]):
        for j in range(ngp.shape[1]):
            a = abs(ngp[k, j])
            if a > ref:
                ref = a
    return ref


@njit(cache=True)
def factor_jacobian(sys, vec, lengths, v, vd, wts, out, ws, ipiv):
    """Factor the assembled band Jacobian in ``out.ab``; on a tiny pivot re-assemble it at
    ``vec`` and use partial pivoting (pivots in ``ipiv``).  Returns 0 (no interchanges),
    1 (pivoted) or -1 (singular)."""
    n = sys.lay.size
    prescribe_rows(out.ab, sys.dyn, n)
    if band_lu_nopivot(out.ab, n, KL, KU, PIVOT_THRESHOLD) == 0:
        return 0
    assemble_system(sys, vec, lengths, v, vd, wts, True, out, ws)
    prescribe_rows(out.ab, sys.dyn, n)
    if band_lu(out.ab, n, KL, KU, ipiv) != 0:
        return -1
    return 1


@njit(cache=True)
def consistent_accelerations(sys, st, v, vd):
    """Accelerations and multipliers consistent with ``(q, qd)`` at one instant.

    Solves ``M a + Phi_q^T lambda = Q``, ``Phi_q a = gamma`` (``gamma = 0`` for the
    point-mass attachments, which are linear in the coordinates; the velocity terms of
    a rigid body's attachment and unit-norm constraints otherwise, see
    :func:`tss_dynamics.body_kernels.body_gamma`) for the state ``st``
    (:class:`~tss_dynamics.kernel_inputs.State`) at pay-out velocity ``v`` [m/s] and
    rate ``vd`` [m/s^2]; writes ``a`` into ``qdd``, ``lambda`` into the multiplier
    slots of ``q``, ``F = Phi_q^T lambda - Q`` into ``fn`` and the Gauss-point axial
    forces into ``ngp``.

    Returns
    -------
    int
        0 on success, otherwise the LAPACK-style singular-pivot code.

    The rigid bodies' integrator memory ``bpar[:, 8:12]`` is reset to 0 (the solve
    needs it so); the caller sets it to ``alpha`` times the accelerations found.
    """
    lay = sys.lay
    dyn = sys.dyn
    q, qd, qdd, fn, lengths, ngp = st
    n = lay.size
    for body in range(2):
        for j in range(BP_MEMORY, BP_MEMORY + 4):
            sys.bpar[body, j] = 0.0
    out = SystemOut(np.empty(n), np.empty(n), np.empty(n), np.empty((LDAB, n)), ngp)
    ipiv = np.empty(n, dtype=np.int64)
    wts = Weights(1.0, 0.0, 0.0, 1.0)
    ws = chain_workspace(sys.tether.gx.shape[0])
    prepare_tables(ws, lengths[-1], sys.tether, sys.field, wts)
    vec = Vectors(q, qd, qdd)
    for i in range(n):
        if dyn[i]:
            qdd[i] = 0.0
        else:
            q[i] = 0.0
    assemble_system(sys, vec, lengths, v, vd, wts, True, out, ws)
    prescribe_rows(out.ab, dyn, n)
    rhs = np.empty(n)
    fin, fout, _, ab, _ = out
    for i in range(n):
        coord = dyn[i] == DOF_COORDINATE or dyn[i] == DOF_ROTATION
        rhs[i] = -(fin[i] + fout[i]) if coord else 0.0
    body_gamma(sys.kinds[0], sys.bpar[0], q, qd, lay.master, lay.lam_master, rhs)
    body_gamma(sys.kinds[1], sys.bpar[1], q, qd, lay.sub, lay.lam_sub, rhs)
    info = band_lu(ab, n, KL, KU, ipiv)
    if info != 0:
        return info
    band_solve(ab, n, KL, KU, ipiv, rhs)
    for i in range(n):
        if dyn[i]:
            qdd[i] = rhs[i]
        else:
            q[i] = rhs[i]
    assemble_system(sys, vec, lengths, v, vd, wts, False, out, ws)
    for i in range(n):
        fn[i] = fout[i] if dyn[i] else 0.0
    return 0
