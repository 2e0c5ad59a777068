"""HHT-alpha for the index-3 DAE of the tethered system (physics.md §4).

Equations: ``M q'' + F(q, q', lambda, t) = 0`` with ``F = Phi_q^T lambda - Q``
(tether: mass-flow, visco-elastic and orbital forces; bodies: orbital forces and, for
rigid bodies, gyroscopic and gravity-gradient torques) and the constraints
``Phi(q) = 0`` (attachments; for rigid bodies also the unit norm of the Euler
parameters, whose multiplier sits in the body's block; a rigid body's inertial term
``M(q) a`` depends on ``q``, so its Jacobian weight there is ``beta h^2``, see
:mod:`tss_dynamics.satellite`).  Following Negrut, Rampalli, Ottarsson &
Sajdak (2007) the unknowns of a step are the accelerations ``a_{n+1}`` and the
multipliers ``lambda_{n+1}``; with Newmark

    q_{n+1} = q_n + h v_n + h^2 [(1/2 - beta) a_n + beta a_{n+1}]
    v_{n+1} = v_n + h [(1 - gamma) a_n + gamma a_{n+1}]

the residual is

    R_q   = M a_{n+1} + (1 + alpha) F_{n+1} - alpha F_n
    R_Phi = Phi(q_{n+1}) / (beta h^2)

(the constraint rows scaled by ``1 / (beta h^2)`` as in Negrut et al., which keeps
the iteration matrix well conditioned as ``h -> 0``), ``beta = (1 - alpha)^2 / 4``,
``gamma = (1 - 2 alpha) / 2``, ``alpha`` in [-1/3, 0].  Newton uses the exact
Jacobian

    [ M + (1+alpha) (beta h^2 F_q + gamma h F_v)   (1+alpha) Phi_q^T ]
    [ Phi_q                                         0                ]

in band storage (unknowns ordered body, multipliers, node 0 .. node N, multipliers,
body), factored by the banded LU of :mod:`tss_dynamics.banded`.

Convergence (relative, ``tol = integrator.newton_tolerance``):
``max |R_q| <= tol * F_ref`` with ``F_ref`` the largest inertial, force or axial-force
magnitude of the iterate, and ``max |Phi| * k_ref <= tol * F_ref`` with
``k_ref = EA / l_min`` the stiffness of the shortest element, on which a constraint
violation acts (``rhoA l_min / (beta h^2)`` with the tether forces off), so both
criteria measure force errors; a constraint violation at rounding level
(``1e-12 max |q|``) is accepted too.  A correction at rounding level
(``<= 1e-13 max |q|``) also ends the iteration.  A step whose Newton iteration does not
converge in ``max_newton_iterations`` (or stalls, :data:`STALL_ITERATIONS`) is
reported as failed and left undone; the caller halves the step
(:mod:`tss_dynamics.step_control`).
"""

from __future__ import annotations

import math

import numpy as np
from tss_dynamics.jit import njit

from tss_dynamics.banded import (KL, KU, KV, LDAB, band_lu, band_lu_nopivot, band_solve,
                                  band_solve_nopivot)
from tss_dynamics.satellite import BODY_RIGID, body_gamma, body_kernel
from tss_dynamics.tether import assemble_chain, prepare_tables

STATUS_DONE = 0
STATUS_INSERT = 1
STATUS_MERGE = 2
STATUS_RETRIEVED = 3
STATUS_FAILED = 4

# layout array indices (tss_dynamics.tether.Layout.kernel_array)
_L_MASTER, _L_MCOORD, _L_LAMM, _L_NODE0, _L_NN, _L_LAMS, _L_SUB, _L_SCOORD, _L_SIZE = range(9)

# integer parameters of hht_steps (ip)
IP_FCODE, IP_KIND_M, IP_KIND_S, IP_MAXIT, IP_JAC_AGE = range(5)
# float parameters of hht_steps (fp)
(FP_ALPHA, FP_TOL, FP_INSERT, FP_MERGE, FP_LMIN,
 FP_TCMD, FP_VCMD, FP_ACMD, FP_DNMAX, FP_SNAPFLOOR) = range(10)
# statistics written by hht_steps (stats)
ST_STEPS, ST_ITERS, ST_RESID, ST_PHI, ST_LASTIT, ST_PIVOTED, ST_JACOBIANS, ST_REJECTED = range(8)
JACOBIAN_RATE = 0.3
"""A kept Jacobian is re-evaluated when a Newton correction reduces the residual by
less than this factor (0.1 gave 2.5 times more Jacobians, 0.6 more iterations, for the
same run time within 5 % on the paper Sec. 5.1.2 case)."""
MAX_SLOPE_CHANGE = 0.05
"""Largest change of a node's slope vector ``r'`` in one accepted step (a turn of about
3 degrees or a strain change of 5 %); a larger one rejects the step, which is retried
with half the step size."""
SNAP_FLOOR_FRACTION = 1.0 / 64.0
"""The axial-force change limit shrinks steps down to this fraction of ``step_s``."""
TENSION_STEP_FRACTION = 0.25
"""Relative part of the axial-force change allowed in one step (see
``integrator.max_tension_change_n`` for the absolute part)."""
JACOBIAN_TURN_RAD = 0.003
"""A kept Jacobian is also re-evaluated once a rigid body has turned by more than about
this angle relative to the orbital frame since the factorisation [rad]: its mass block
``4 G^T J G`` and its attachment coupling ``A(p) d`` turn with the body, and a kept
Jacobian a few per cent off costs a second Newton iteration in every step.  On the paper
Sec. 5.1.2 case (1000 s) with offset attachments: 0.78 s with 0.003 rad, 0.80 s with
0.005, 0.84 s with 0.01, 0.86 s with 0.001, 0.95 s with the age limit alone."""
MAX_BACKTRACKS = 3
"""Halvings of a Newton correction that raised the residual (line search), before the
iteration goes on from the last point reached."""
PIVOT_THRESHOLD = 1e-10
"""Relative pivot size below which the pivot-free band LU falls back to pivoting."""
STALL_ITERATIONS = 5
"""A Newton iteration that has not halved its smallest residual (in force units) for this
many passes is given up as failed before ``max_newton_iterations``: across the strain
gate of a slack Gauss point it cycles between slack and taut iterates, and the step
controller's halved step converges where more passes of the same step do not."""


@njit(cache=True)
def chain_workspace_nb(n_gauss):
    """:func:`tss_dynamics.tether.chain_workspace` inside Numba code."""
    return (np.empty((10, 4)), np.empty((12, 3)), np.empty((7, 3, 3)), np.empty((6, 6)),
            np.empty((6, 12)), np.zeros((2, 12)), np.empty((12, 12)), np.empty(n_gauss),
            np.zeros((n_gauss, 3, 4)), np.zeros((5, 4)), np.zeros((12, 12)), np.zeros(2))


class HHTAlpha:
    """Coefficients and settings of the HHT-alpha method.

    Parameters
    ----------
    settings : tss_common.scenario.IntegratorSettings
        ``step_s`` [s], ``alpha`` in [-1/3, 0], ``newton_tolerance``,
        ``max_newton_iterations``, ``min_step_s`` [s], ``jacobian_reuse_steps`` and
        ``max_tension_change_n`` [N].
    """

    def __init__(self, settings):
        alpha = float(settings.alpha)
        if not -1.0 / 3.0 - 1e-12 <= alpha <= 0.0:
            raise ValueError(f"HHT alpha must lie in [-1/3, 0], got {alpha}")
        if not settings.step_s > 0.0 or not settings.min_step_s > 0.0:
            raise ValueError("integrator step_s and min_step_s must be positive")
        if settings.min_step_s > settings.step_s:
            raise ValueError("integrator.min_step_s must not exceed step_s")
        self.alpha = alpha
        self.beta = (1.0 - alpha) ** 2 / 4.0
        self.gamma = (1.0 - 2.0 * alpha) / 2.0
        self.step = float(settings.step_s)
        self.min_step = float(settings.min_step_s)
        self.tolerance = float(settings.newton_tolerance)
        self.max_iterations = int(settings.max_newton_iterations)
        self.jacobian_reuse_steps = int(settings.jacobian_reuse_steps)
        self.max_tension_change = float(settings.max_tension_change_n)


@njit(cache=True)
def assemble_system(lay, q, qd, qdd, lengths, v, vd, tp, ti, gx, gw, fcode, fpar,
                    kinds, bpar, cM, cK, cC, lamc, want_jac, fin, fout, phi, ab, ngp, ws):
    """Inertial and force vectors, constraints and (optionally) the band Jacobian.

    Parameters
    ----------
    lay : ndarray of int
        :meth:`tss_dynamics.tether.Layout.kernel_array`.
    q, qd, qdd : ndarray
        System vectors (multipliers stored in ``q`` at their slots).
    lengths : ndarray
        Element lengths [m].
    v, vd : float
        Pay-out velocity [m/s] and rate [m/s^2].
    tp, ti, gx, gw, fcode, fpar :
        Tether, quadrature and orbit parameters.
    kinds : ndarray of int, shape (2,)
        Body kinds (master, subsatellite).
    bpar : ndarray, shape (2, 15)
        Body parameter rows (:data:`tss_dynamics.satellite.BODY_PARAMETERS`).
    cM, cK, cC : float
        Weights of the Jacobian of the coordinate rows w.r.t. accelerations.
    lamc : float
        Weight of the multiplier columns in the coordinate rows (``1 + alpha``).
        The constraint rows' Jacobian is ``Phi_q``: the caller scales their residual
        by ``1 / (beta h^2)``, which cancels the ``beta h^2`` of ``dq / da``.
    want_jac : bool
    fin, fout : ndarray
        Outputs: ``M a`` and ``F`` on the coordinate slots (0 elsewhere) [N].
    phi : ndarray
        Output: constraint residual ``Phi`` (unscaled) on the multiplier slots [m].
    ab : ndarray
        Output: band Jacobian (if ``want_jac``).
    ngp : ndarray
        Output: axial force at the Gauss points [N].
    ws : tuple
        Scratch from :func:`tss_dynamics.tether.chain_workspace`, prepared by
        :func:`tss_dynamics.tether.prepare_tables` for the same ``cM, cK, cC``.
    """
    n = lay[_L_SIZE]
    for i in range(n):
        fin[i] = 0.0
        fout[i] = 0.0
        phi[i] = 0.0
    if want_jac:
        for j in range(n):
            for i in range(ab.shape[0]):
                ab[i, j] = 0.0
    node0 = lay[_L_NODE0]
    nn = lay[_L_NN]
    assemble_chain(node0, nn, q, qd, qdd, lengths, v, vd, tp, ti, gx, gw, fcode, fpar,
                   cM, cK, cC, want_jac, fin, fout, ab, ngp, ws)
    for body in range(2):
        if body == 0:
            ib = lay[_L_MASTER]
            il = lay[_L_LAMM]
            ia = node0
        else:
            ib = lay[_L_SUB]
            il = lay[_L_LAMS]
            ia = node0 + 6 * (nn - 1)
        body_kernel(kinds[body], bpar[body], q, qd, qdd, ib, il, ia, fcode, fpar,
                    cM, cK, cC, lamc, want_jac, fin, fout, phi, ab)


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


@njit(cache=True)
def _prescribe_rows(ab, dyn, n):
    """Replace the Jacobian rows of prescribed coordinates by identity rows."""
    for i in range(n):
        if dyn[i] == DOF_PRESCRIBED:
            for j in range(max(0, i - KL), min(n, i + KU + 1)):
                ab[KV + i - j, j] = 0.0
            ab[KV, i] = 1.0


@njit(cache=True)
def _turned(lay, kinds, q, jinfo):
    """Largest rotation of a rigid body since the kept factorisation, ``2 |p - p_J|``
    (the angle to first order) [rad]; 0 without rigid bodies."""
    out = 0.0
    for body in range(2):
        if kinds[body] != BODY_RIGID:
            continue
        ip = (lay[_L_MASTER] if body == 0 else lay[_L_SUB]) + 3
        d2 = 0.0
        for j in range(4):
            d2 += (q[ip + j] - jinfo[4 + 4 * body + j]) ** 2
        out = max(out, 2.0 * math.sqrt(d2))
    return out


@njit(cache=True)
def _keep_attitudes(lay, kinds, q, jinfo):
    """Store the rigid bodies' Euler parameters of a new factorisation in ``jinfo``."""
    for body in range(2):
        if kinds[body] != BODY_RIGID:
            continue
        ip = (lay[_L_MASTER] if body == 0 else lay[_L_SUB]) + 3
        for j in range(4):
            jinfo[4 + 4 * body + j] = q[ip + j]


@njit(cache=True)
def _update_memory(lay, kinds, bpar, qdd, alpha):
    """After a committed step: ``s_{n+1} = alpha p_ddot_{n+1}`` of every rigid body, with
    the true accelerations ``p_ddot_{n+1} = (a_{n+1} + s_n) / (1 + alpha)`` (from
    ``a_{n+1} = (1 + alpha) p_ddot_{n+1} - alpha p_ddot_n``, Arnold & Bruls 2007)."""
    for body in range(2):
        if kinds[body] != BODY_RIGID:
            continue
        ip = (lay[_L_MASTER] if body == 0 else lay[_L_SUB]) + 3
        for j in range(4):
            bpar[body, 8 + j] = alpha * (qdd[ip + j] + bpar[body, 8 + j]) / (1.0 + alpha)


@njit(cache=True)
def _force_ref(dyn, fin, fout, ngp):
    ref = 0.0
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
def consistent_accelerations(lay, dyn, q, qd, qdd, lengths, v, vd, tp, ti, gx, gw,
                             fcode, fpar, kinds, bpar, fn, ngp):
    """Accelerations and multipliers consistent with ``(q, qd)`` at one instant.

    Solves ``M a + Phi_q^T lambda = Q``, ``Phi_q a = gamma`` (``gamma = 0`` for the
    point-mass attachments, which are linear in the coordinates; the velocity terms of
    a rigid body's attachment and unit-norm constraints otherwise, see
    :func:`tss_dynamics.satellite.body_gamma`); writes ``a`` into ``qdd``, ``lambda`` into the
    multiplier slots of ``q`` and ``F = Phi_q^T lambda - Q`` into ``fn``.

    Returns
    -------
    int
        0 on success, otherwise the LAPACK-style singular-pivot code.

    The rigid bodies' integrator memory ``bpar[:, 8:12]`` is reset to 0 (the solve
    needs it so); the caller sets it to ``alpha`` times the accelerations found.
    """
    n = lay[_L_SIZE]
    for body in range(2):
        for j in range(8, 12):
            bpar[body, j] = 0.0
    fin = np.empty(n)
    fout = np.empty(n)
    phi = np.empty(n)
    ab = np.empty((LDAB, n))
    ipiv = np.empty(n, dtype=np.int64)
    ws = chain_workspace_nb(gx.shape[0])
    prepare_tables(ws, lengths[-1], tp, gx, gw, fcode, fpar, 1.0, 0.0, 0.0)
    for i in range(n):
        if dyn[i]:
            qdd[i] = 0.0
        else:
            q[i] = 0.0
    assemble_system(lay, q, qd, qdd, lengths, v, vd, tp, ti, gx, gw, fcode, fpar,
                    kinds, bpar, 1.0, 0.0, 0.0, 1.0, True, fin, fout, phi, ab, ngp, ws)
    _prescribe_rows(ab, dyn, n)
    rhs = np.empty(n)
    for i in range(n):
        coord = dyn[i] == DOF_COORDINATE or dyn[i] == DOF_ROTATION
        rhs[i] = -(fin[i] + fout[i]) if coord else 0.0
    body_gamma(kinds[0], bpar[0], q, qd, lay[_L_MASTER], lay[_L_LAMM], rhs)
    body_gamma(kinds[1], bpar[1], q, qd, lay[_L_SUB], lay[_L_LAMS], rhs)
    info = band_lu(ab, n, KL, KU, ipiv)
    if info != 0:
        return info
    band_solve(ab, n, KL, KU, ipiv, rhs)
    for i in range(n):
        if dyn[i]:
            qdd[i] = rhs[i]
        else:
            q[i] = rhs[i]
    assemble_system(lay, q, qd, qdd, lengths, v, vd, tp, ti, gx, gw, fcode, fpar,
                    kinds, bpar, 1.0, 0.0, 0.0, 1.0, False, fin, fout, phi, ab, ngp, ws)
    for i in range(n):
        fn[i] = fout[i] if dyn[i] else 0.0
    return 0


@njit(cache=True)
def _factor(lay, dyn, qn, qdn, qddn, ln, v1, a_cmd, tp, ti, gx, gw, fcode, fpar, kinds, bpar,
            cK, cC, lamc, fin, fout, phi, ab, ngp, ws, ipiv):
    """Factor the assembled band Jacobian in ``ab``; on a tiny pivot re-assemble and use
    partial pivoting.  Returns 0 (no interchanges), 1 (pivoted) or -1 (singular)."""
    n = lay[_L_SIZE]
    _prescribe_rows(ab, dyn, n)
    if band_lu_nopivot(ab, n, KL, KU, PIVOT_THRESHOLD) == 0:
        return 0
    assemble_system(lay, qn, qdn, qddn, ln, v1, a_cmd, tp, ti, gx, gw, fcode, fpar,
                    kinds, bpar, 1.0, cK, cC, lamc, True, fin, fout, phi, ab, ngp, ws)
    _prescribe_rows(ab, dyn, n)
    if band_lu(ab, n, KL, KU, ipiv) != 0:
        return -1
    return 1


@njit(cache=True)
def hht_steps(lay, dyn, q, qd, qdd, fn, lengths, t0, h, nsteps, tp, ti, gx, gw, fpar,
              bpar, ip, fp, stats, ngp, ab, ipiv, jinfo):
    """Advance up to ``nsteps`` HHT-alpha steps of size ``h`` from ``t0``.

    The state ``(q, qd, qdd, fn, lengths)`` is updated in place after every converged
    step; a failed step leaves it at the last converged one.  The winch law is
    ``v(t) = v_cmd + a_cmd (t - t_cmd)`` (``fp``), so the winch element length moves by
    ``h v_n + h^2 a_cmd / 2`` per step (exact for that law).

    Jacobian reuse (``ip[IP_JAC_AGE]`` = largest age in steps, 0 = full Newton with a
    fresh Jacobian at every iteration): the factorised exact Jacobian is kept across
    iterations and steps while every Newton correction reduces the residual at least by
    :data:`JACOBIAN_RATE`; otherwise it is re-evaluated at the current iterate.  A step that fails
    with a reused Jacobian is retried once with a fresh one.

    Parameters
    ----------
    lay, dyn : ndarray
        Layout array and the code of every slot (``DOF_MULTIPLIER``,
        ``DOF_COORDINATE``, ``DOF_PRESCRIBED``).
    q, qd, qdd, fn : ndarray
        System state and ``F_n``.
    lengths : ndarray
        Element lengths [m]; ``lengths[0]`` is advanced.
    t0, h : float
        Start time and step [s].
    nsteps : int
    tp, ti, gx, gw, fpar, bpar :
        Model parameters; the rigid bodies' integrator memory in ``bpar[:, 8:12]``
        (``alpha p_ddot_n``) is updated with every committed step.
    ip : ndarray of int
        ``[field code, master kind, subsatellite kind, max Newton iterations, max
        Jacobian age]``.
    fp : ndarray
        ``[alpha, tol, insert length, merge length, min winch length, t_cmd, v_cmd,
        a_cmd, largest axial-force change per step (0: no limit), smallest step the
        axial-force limit may ask for]``.
    stats : ndarray
        Output ``[steps done, Newton iterations, last relative residual, last |Phi|,
        iterations of the last step, factorisations with row interchanges, Jacobian
        evaluations, steps rejected by the slope-change limit]`` (the counters are
        added to).
    ngp : ndarray
        Axial force at the Gauss points of the current state [N]: read (for the
        tension-change limit) and updated with every accepted step.
    ab, ipiv, jinfo : ndarray
        Band storage and pivots of the kept factorisation and
        ``[valid, its step h, its age, pivoted, p of the master (4), p of the
        subsatellite (4)]`` (the Euler parameters at the factorisation, used only for
        rigid bodies, see :data:`JACOBIAN_TURN_RAD`); owned by the caller, which sets
        ``jinfo[0] = 0`` when the mesh changes.

    Returns
    -------
    int
        ``STATUS_DONE``, ``STATUS_INSERT`` / ``STATUS_MERGE`` (a mesh change is due
        after the last step), ``STATUS_RETRIEVED`` (the winch element would vanish) or
        ``STATUS_FAILED`` (Newton did not converge, or a slope changed by more than
        :data:`MAX_SLOPE_CHANGE`; the step was not taken).
    """
    n = lay[_L_SIZE]
    nn = lay[_L_NN]
    fcode = ip[IP_FCODE]
    kinds = np.empty(2, dtype=np.int64)
    kinds[0] = ip[IP_KIND_M]
    kinds[1] = ip[IP_KIND_S]
    maxit = ip[IP_MAXIT]
    max_age = ip[IP_JAC_AGE]
    alpha = fp[FP_ALPHA]
    tol = fp[FP_TOL]
    beta = (1.0 - alpha) ** 2 / 4.0
    gamma = (1.0 - 2.0 * alpha) / 2.0
    bh2 = beta * h * h
    gh = gamma * h
    cK = (1.0 + alpha) * bh2
    cC = (1.0 + alpha) * gh
    lamc = 1.0 + alpha
    cphi = 1.0 / bh2
    qn = np.empty(n)
    qdn = np.empty(n)
    qddn = np.empty(n)
    fin = np.empty(n)
    fout = np.empty(n)
    phi = np.empty(n)
    rhs = np.empty(n)
    dlast = np.zeros(n)
    ws = chain_workspace_nb(gx.shape[0])
    prepare_tables(ws, lengths[-1], tp, gx, gw, fcode, fpar, 1.0, cK, cC)
    ln = lengths.copy()
    ngw = np.empty_like(ngp)
    dn_abs = fp[FP_DNMAX]
    # a kept Jacobian stays valid for the same step (to rounding: callers split
    # control periods into equal steps, recomputed every call)
    jac_valid = jinfo[0] != 0.0 and abs(jinfo[1] - h) <= 1e-9 * h and max_age > 0
    age = int(jinfo[2])
    pivoted = jinfo[3] != 0.0
    stats[ST_STEPS] = 0.0
    t_cmd = fp[FP_TCMD]
    v_cmd = fp[FP_VCMD]
    a_cmd = fp[FP_ACMD]
    status = STATUS_DONE
    for step in range(nsteps):
        tn = t0 + step * h
        t1 = t0 + (step + 1) * h
        vn = v_cmd + a_cmd * (tn - t_cmd)
        v1 = v_cmd + a_cmd * (t1 - t_cmd)
        l_new = lengths[0] + h * vn + 0.5 * h * h * a_cmd
        if l_new < fp[FP_LMIN]:
            status = STATUS_RETRIEVED
            break
        for k in range(lengths.shape[0]):
            ln[k] = lengths[k]
        ln[0] = l_new
        # stiffness a constraint violation acts on: the shortest element (or, with the
        # tether forces off, its inertia over one step)
        kref = tp[1] / ln.min() if ti[1] != 0 else tp[0] * ln.min() / bh2
        if jac_valid and (age >= max_age or _turned(lay, kinds, q, jinfo) > JACOBIAN_TURN_RAD):
            jac_valid = False
        converged = False
        finite = True
        iters = 0
        res = 0.0
        con = 0.0
        for attempt in range(2):
            # predictor: a_{n+1} = a_n, lambda_{n+1} = lambda_n
            for i in range(n):
                if dyn[i]:
                    a = qdd[i]
                    qddn[i] = a
                    qn[i] = q[i] + h * qd[i] + h * h * (0.5 - beta) * qdd[i] + bh2 * a
                    qdn[i] = qd[i] + h * (1.0 - gamma) * qdd[i] + gh * a
                else:
                    qn[i] = q[i]
                    qdn[i] = 0.0
                    qddn[i] = 0.0
            stale_used = False
            kept = jac_valid    # this attempt starts from a Jacobian of earlier steps
            res_prev = np.inf
            finite = True
            iters = 0
            frac = 1.0          # part of the last correction dlast applied
            backtracks = 0
            last_fresh = False  # dlast was computed with a fresh Jacobian
            best = np.inf       # smallest residual of this attempt [N] and passes since
            since = 0
            for it in range(maxit + 1):
                need = (not jac_valid) or max_age == 0
                assemble_system(lay, qn, qdn, qddn, ln, v1, a_cmd, tp, ti, gx, gw, fcode, fpar,
                                kinds, bpar, 1.0, cK, cC, lamc, need, fin, fout, phi, ab, ngw, ws)
                fref = _force_ref(dyn, fin, fout, ngw)
                if fref < 1e-300:
                    fref = 1e-300
                res = 0.0
                con = 0.0
                qscale = 0.0
                for i in range(n):
                    if dyn[i] != DOF_MULTIPLIER and abs(qn[i]) > qscale:
                        qscale = abs(qn[i])
                    if dyn[i] == DOF_COORDINATE or dyn[i] == DOF_ROTATION:
                        r = fin[i] + (1.0 + alpha) * fout[i]
                        if dyn[i] == DOF_COORDINATE:
                            r -= alpha * fn[i]
                        rhs[i] = -r
                        if abs(r) > res:
                            res = abs(r)
                    elif dyn[i] == DOF_PRESCRIBED:
                        rhs[i] = 0.0
                    else:
                        rhs[i] = -phi[i] * cphi
                        if abs(phi[i]) > con:
                            con = abs(phi[i])
                if not (math.isfinite(res) and math.isfinite(con)):
                    finite = False
                    break
                res /= fref
                if res <= tol and (con * kref <= tol * fref or con <= 1e-12 * (1.0 + qscale)):
                    converged = True
                    break
                if it == maxit:
                    break
                if res * fref < 0.5 * best:
                    best = res * fref
                    since = 0
                else:
                    since += 1
                    if since >= STALL_ITERATIONS:
                        break
                if last_fresh and res > res_prev and backtracks < MAX_BACKTRACKS:
                    # line search: the last correction raised the residual (an iterate
                    # across the tension-only kinks); take back half of what is applied
                    back = 0.5 * frac
                    frac -= back
                    backtracks += 1
                    for i in range(n):
                        d = back * dlast[i]
                        if dyn[i]:
                            qddn[i] -= d
                            qn[i] -= bh2 * d
                            qdn[i] -= gh * d
                        else:
                            qn[i] -= d
                    continue
                frac = 1.0
                backtracks = 0
                if not need and it >= 1 and res > JACOBIAN_RATE * res_prev:
                    # slow with the kept Jacobian: evaluate it at this iterate
                    assemble_system(lay, qn, qdn, qddn, ln, v1, a_cmd, tp, ti, gx, gw, fcode,
                                    fpar, kinds, bpar, 1.0, cK, cC, lamc, True,
                                    fin, fout, phi, ab, ngw, ws)
                    need = True
                if need:
                    code = _factor(lay, dyn, qn, qdn, qddn, ln, v1, a_cmd, tp, ti, gx, gw, fcode,
                                   fpar, kinds, bpar, cK, cC, lamc, fin, fout, phi, ab, ngw,
                                   ws, ipiv)
                    stats[ST_JACOBIANS] += 1.0
                    if code < 0:
                        finite = False
                        jac_valid = False
                        break
                    pivoted = code == 1
                    if code == 1:
                        stats[ST_PIVOTED] += 1.0
                    jac_valid = True
                    age = 0
                    _keep_attitudes(lay, kinds, qn, jinfo)
                else:
                    stale_used = True
                if pivoted:
                    band_solve(ab, n, KL, KU, ipiv, rhs)
                else:
                    band_solve_nopivot(ab, n, KL, KU, rhs)
                iters += 1
                res_prev = res
                for i in range(n):
                    dlast[i] = rhs[i]
                last_fresh = need
                dqmax = 0.0
                qmax = 0.0
                for i in range(n):
                    d = rhs[i]
                    if dyn[i]:
                        qddn[i] += d
                        qn[i] += bh2 * d
                        qdn[i] += gh * d
                        if abs(bh2 * d) > dqmax:
                            dqmax = abs(bh2 * d)
                        if abs(qn[i]) > qmax:
                            qmax = abs(qn[i])
                    else:
                        qn[i] += d
                if dqmax <= 1e-13 * (1.0 + qmax):
                    assemble_system(lay, qn, qdn, qddn, ln, v1, a_cmd, tp, ti, gx, gw, fcode,
                                    fpar, kinds, bpar, 1.0, cK, cC, lamc, False,
                                    fin, fout, phi, ab, ngw, ws)
                    converged = True
                    break
            stats[ST_ITERS] += iters
            if converged and finite:
                break
            if not stale_used or not kept:
                break    # a retry from the same fresh start would repeat this attempt
            jac_valid = False    # retry the step once with a fresh Jacobian
        if not converged or not finite:
            stats[ST_LASTIT] = iters
            stats[ST_RESID] = res
            status = STATUS_FAILED
            break
        # step acceptance: no tangent r' may turn or stretch by more than
        # MAX_SLOPE_CHANGE in one step (a slack tether snapping taut otherwise lets a
        # large step jump to a folded solution of the nonsmooth equations)
        node0 = lay[_L_NODE0]
        dslope = 0.0
        for k in range(nn):
            b = node0 + 6 * k + 3
            d2 = 0.0
            for i in range(3):
                d2 += (qn[b + i] - q[b + i]) ** 2
            if d2 > dslope:
                dslope = d2
        # and no axial force may change by more than dn_abs + 25 % in one step: a slack
        # tether snapping taut is a stiff impact, which large HHT steps integrate with
        # an energy gain; the limit makes the step resolve it, down to the floor step
        # (below it the limp material's micro-impacts are accepted unresolved)
        snap = False
        if dn_abs > 0.0 and h > fp[FP_SNAPFLOOR] * (1.0 + 1e-9):
            for k in range(ngw.shape[0]):
                for j in range(ngw.shape[1]):
                    a_old = ngp[k, j]
                    a_new = ngw[k, j]
                    if abs(a_new - a_old) > dn_abs + TENSION_STEP_FRACTION * max(a_old, a_new):
                        snap = True
        if snap or dslope > MAX_SLOPE_CHANGE * MAX_SLOPE_CHANGE:
            stats[ST_LASTIT] = iters
            stats[ST_RESID] = res
            stats[ST_REJECTED] += 1.0
            status = STATUS_FAILED
            break
        # commit
        for i in range(n):
            q[i] = qn[i]
            qd[i] = qdn[i]
            qdd[i] = qddn[i]
            fn[i] = fout[i] if dyn[i] else 0.0
        lengths[0] = l_new
        _update_memory(lay, kinds, bpar, qdd, alpha)
        for k in range(ngw.shape[0]):
            for j in range(ngw.shape[1]):
                ngp[k, j] = ngw[k, j]
        age += 1
        stats[ST_STEPS] += 1.0
        stats[ST_RESID] = res
        stats[ST_PHI] = con
        stats[ST_LASTIT] = iters
        if nn >= 3 and lengths[0] < fp[FP_MERGE] and v1 < 0.0:
            status = STATUS_MERGE
            break
        if lengths[0] > fp[FP_INSERT]:
            status = STATUS_INSERT
            break
    jinfo[0] = 1.0 if jac_valid else 0.0
    jinfo[1] = h
    jinfo[2] = age
    jinfo[3] = 1.0 if pivoted else 0.0
    return status
