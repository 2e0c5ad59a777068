"""The named parts of one HHT-alpha step (physics.md §4; the method is described in
:mod:`tss_dynamics.integrator`, which strings these parts together in
:func:`tss_dynamics.integrator.hht_steps`).

* :func:`predict`: the Newmark predictor ``a_{n+1} = a_n``, ``lambda_{n+1} = lambda_n``;
* :func:`newton_solve`: Newton on the accelerations and multipliers, with the kept
  Jacobian reused while it converges fast enough (:data:`JACOBIAN_RATE`) and a line
  search across the tension-only kinks; each pass evaluates the residual
  (:func:`newton_residual`, :func:`hht_residual`) and takes one correction
  (:func:`newton_correction`, :func:`apply_correction`);
* :func:`solve_step`: predictor and Newton, retried once with a fresh Jacobian when a
  kept one failed;
* :func:`accept_step`: the two acceptance tests, slope change (:func:`slope_change`)
  and axial-force change (:func:`tension_jump`);
* :func:`commit_step`: the converged iterate becomes the state;
* :func:`remesh_signal`: a node insertion or merge is due.
"""

from __future__ import annotations

import math

import numpy as np
from tss_dynamics.jit import njit

from tss_dynamics.assembly import (DOF_COORDINATE, DOF_MULTIPLIER, DOF_PRESCRIBED, DOF_ROTATION,
                                   assemble_system, factor_jacobian, force_reference)
from tss_dynamics.banded import KL, KU, band_solve, band_solve_nopivot
from tss_dynamics.body_kernels import BODY_RIGID, BP_MEMORY
from tss_dynamics.kernel_inputs import (ST_ITERS, ST_JACOBIANS, ST_PIVOTED, STATUS_DONE,
                                        STATUS_INSERT, STATUS_MERGE, TI_AXIAL, TP_EA, TP_RHOA,
                                        StepCoefficients)

JACOBIAN_RATE = 0.3
"""A kept Jacobian is re-evaluated when a Newton correction reduces the residual by
less than this factor (0.1 gave 2.5 times more Jacobians, 0.6 more iterations, for the
same run time within 5 % on the paper Sec. 5.1.2 case)."""
MAX_SLOPE_CHANGE = 0.05
"""Largest change of a node's slope vector ``r'`` in one accepted step (a turn of about
3 degrees or a strain change of 5 %); a larger one rejects the step, which is retried
with half the step size."""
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
STALL_ITERATIONS = 5
"""A Newton iteration that has not halved its smallest residual (in force units) for this
many passes is given up as failed before ``max_newton_iterations``: across the strain
gate of a slack Gauss point it cycles between slack and taut iterates, and the step
controller's halved step (:mod:`tss_dynamics.step_control`) converges where more passes
of the same step do not."""


@njit(cache=True, inline="always")
def step_coefficients(alpha, h):
    """:class:`~tss_dynamics.kernel_inputs.StepCoefficients` of HHT-alpha for step ``h`` [s]."""
    beta = (1.0 - alpha) ** 2 / 4.0
    gamma = (1.0 - 2.0 * alpha) / 2.0
    bh2 = beta * h * h
    return StepCoefficients(h, alpha, beta, gamma, bh2, gamma * h, 1.0 / bh2)


@njit(cache=True, inline="always")
def predict(dyn, cur, coef, new):
    """Newmark predictor from the state ``cur`` into ``new`` (both
    :class:`~tss_dynamics.kernel_inputs.Vectors`): ``a_{n+1} = a_n`` and

        q_{n+1} = q_n + h v_n + h^2 [(1/2 - beta) a_n + beta a_{n+1}]
        v_{n+1} = v_n + h [(1 - gamma) a_n + gamma a_{n+1}]

    on the coordinate slots; a multiplier keeps its value (rate and acceleration 0)."""
    q, qd, qdd = cur
    qn, qdn, qddn = new
    h = coef.h
    beta = coef.beta
    gamma = coef.gamma
    bh2 = coef.bh2
    gh = coef.gh
    for i in range(dyn.shape[0]):
        if dyn[i]:
            a = qdd[i]
            qddn[i] = a
            qn[i] = q[i] + h * qd[i] + h * h * (0.5 - beta) * qdd[i] + bh2 * a
            qdn[i] = qd[i] + h * (1.0 - gamma) * qdd[i] + gh * a
        else:
            qn[i] = q[i]
            qdn[i] = 0.0
            qddn[i] = 0.0


@njit(cache=True, inline="always")
def hht_residual(dyn, qn, out, fn, coef, rhs):
    """The HHT residual of an assembled iterate, negated into ``rhs``.

    ``R_q = M a_{n+1} + (1 + alpha) F_{n+1} - alpha F_n`` on the coordinate rows (the
    Arnold-Bruls form without ``- alpha F_n`` on the rotation rows), 0 on prescribed
    rows and ``Phi(q_{n+1}) / (beta h^2)`` on the constraint rows.

    Returns
    -------
    (float, float, float)
        ``max |R_q|`` [N], ``max |Phi|`` [m] and ``max |q|`` over the coordinates.
    """
    alpha = coef.alpha
    cphi = coef.cphi
    fin, fout, phi, _, _ = out     # unpacked once: no reference counting in the loop
    res = 0.0
    con = 0.0
    qscale = 0.0
    for i in range(dyn.shape[0]):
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
    return res, con, qscale


@njit(cache=True, inline="always")
def apply_correction(dyn, new, d, scale, coef):
    """Add ``scale`` times the Newton correction ``d`` (accelerations and multipliers) to
    the iterate ``new``, moving ``q`` and ``v`` by ``beta h^2`` and ``gamma h`` times it.
    Returns the largest position change and ``max |q|`` of the coordinates [m]."""
    qn, qdn, qddn = new
    bh2 = coef.bh2
    gh = coef.gh
    dqmax = 0.0
    qmax = 0.0
    for i in range(dyn.shape[0]):
        di = scale * d[i]
        if dyn[i]:
            qddn[i] += di
            qn[i] += bh2 * di
            qdn[i] += gh * di
            if abs(bh2 * di) > dqmax:
                dqmax = abs(bh2 * di)
            if abs(qn[i]) > qmax:
                qmax = abs(qn[i])
        else:
            qn[i] += di
    return dqmax, qmax


@njit(cache=True, inline="always")
def attitude_slot(sys, body):
    """Slot of the Euler parameters ``p`` of end body ``body`` (0: master, 1: subsatellite)
    in the system vector, or -1 when that body is not rigid."""
    if sys.kinds[body] != BODY_RIGID:
        return -1
    return (sys.lay.master if body == 0 else sys.lay.sub) + 3


@njit(cache=True, inline="always")
def keep_attitudes(sys, q, jinfo):
    """Store the rigid bodies' Euler parameters of a new factorisation in ``jinfo``."""
    for body in range(2):
        ip = attitude_slot(sys, body)
        if ip < 0:
            continue
        for j in range(4):
            jinfo[4 + 4 * body + j] = q[ip + j]


@njit(cache=True, inline="always")
def turned(sys, q, jinfo):
    """Largest rotation of a rigid body since the kept factorisation, ``2 |p - p_J|``
    (the angle to first order) [rad]; 0 without rigid bodies."""
    out = 0.0
    for body in range(2):
        ip = attitude_slot(sys, body)
        if ip < 0:
            continue
        d2 = 0.0
        for j in range(4):
            d2 += (q[ip + j] - jinfo[4 + 4 * body + j]) ** 2
        out = max(out, 2.0 * math.sqrt(d2))
    return out


@njit(cache=True, inline="always")
def _refactor(sys, wk, wts, v1, a_cmd, fac, stats):
    """Factor the Jacobian assembled at the iterate; record it in ``fac.jinfo`` (valid,
    age 0, pivoted, attitudes).  Returns False when it is singular."""
    code = factor_jacobian(sys, wk.new, wk.lengths, v1, a_cmd, wts, wk.out, wk.ws, fac.ipiv)
    stats[ST_JACOBIANS] += 1.0
    if code < 0:
        fac.jinfo[0] = 0.0
        return False
    fac.jinfo[3] = 1.0 if code == 1 else 0.0
    if code == 1:
        stats[ST_PIVOTED] += 1.0
    fac.jinfo[0] = 1.0
    fac.jinfo[2] = 0.0
    keep_attitudes(sys, wk.new.q, fac.jinfo)
    return True


@njit(cache=True, inline="always")
def newton_residual(sys, fn, wk, coef, wts, v1, a_cmd, jacobian):
    """Assemble the iterate ``wk.new`` (with its Jacobian when ``jacobian``) and its HHT
    residual into ``wk.rhs`` (:func:`hht_residual`).

    Returns
    -------
    (float, float, float, float)
        ``max |R_q|`` [N], ``max |Phi|`` [m], ``max |q|`` of the coordinates and the force
        reference ``F_ref`` [N] the residual is measured against (at least 1e-300).
    """
    assemble_system(sys, wk.new, wk.lengths, v1, a_cmd, wts, jacobian, wk.out, wk.ws)
    fref = force_reference(sys.dyn, wk.out)
    if fref < 1e-300:
        fref = 1e-300
    res, con, qscale = hht_residual(sys.dyn, wk.new.q, wk.out, fn, coef, wk.rhs)
    return res, con, qscale, fref


@njit(cache=True, inline="always")
def newton_correction(sys, wk, coef, wts, v1, a_cmd, fac, stats, need, slow):
    """One Newton correction of the assembled iterate ``wk.new`` from its residual in
    ``wk.rhs``: the correction is solved with the kept factorisation ``fac`` or, when
    ``need`` (or when ``slow``: the kept Jacobian reduced the residual by less than
    :data:`JACOBIAN_RATE`), with a fresh one evaluated at the iterate; it is kept in
    ``wk.dlast`` and applied in full (:func:`apply_correction`).

    Returns
    -------
    (int, bool)
        -1 when the fresh Jacobian is singular (nothing applied), 1 when the correction
        was at rounding level (the iterate is re-assembled: converged), else 0; and
        whether the Jacobian used was fresh.
    """
    new, out, rhs, dlast, ws, lengths = wk
    ab, ipiv, jinfo = fac
    n = sys.dyn.shape[0]
    if not need and slow:
        # slow with the kept Jacobian: evaluate it at this iterate
        assemble_system(sys, new, lengths, v1, a_cmd, wts, True, out, ws)
        need = True
    if need and not _refactor(sys, wk, wts, v1, a_cmd, fac, stats):
        return -1, True
    if jinfo[3] != 0.0:
        band_solve(ab, n, KL, KU, ipiv, rhs)
    else:
        band_solve_nopivot(ab, n, KL, KU, rhs)
    for i in range(n):
        dlast[i] = rhs[i]
    dqmax, qmax = apply_correction(sys.dyn, new, rhs, 1.0, coef)
    if dqmax <= 1e-13 * (1.0 + qmax):
        assemble_system(sys, new, lengths, v1, a_cmd, wts, False, out, ws)
        return 1, need
    return 0, need


@njit(cache=True, inline="always")
def newton_solve(sys, fn, wk, coef, wts, ctl, fac, kref, v1, stats):
    """Newton iteration from the predicted iterate ``wk.new`` (physics.md §4).

    Converged when ``max |R_q| <= tol F_ref`` and ``max |Phi| k_ref <= tol F_ref`` (or
    ``|Phi|`` at rounding level), or when a correction is at rounding level.  The kept
    factorisation ``fac`` is used while every correction reduces the residual by
    :data:`JACOBIAN_RATE`, else re-evaluated at the iterate; a correction that raised
    the residual is halved up to :data:`MAX_BACKTRACKS` times; an iteration that has not
    halved its smallest residual in :data:`STALL_ITERATIONS` passes is given up.

    Parameters
    ----------
    sys : System
    fn : ndarray
        ``F_n`` of the last step.
    wk : StepWork
    coef, wts : StepCoefficients, Weights
    ctl : Controls
    fac : Factorisation
        Kept factorisation; ``jinfo[0]`` says whether it is valid.
    kref : float
        Stiffness a constraint violation acts on [N/m].
    v1 : float
        Pay-out velocity at the end of the step [m/s].
    stats : ndarray
        Jacobian counters, added to.

    Returns
    -------
    (bool, bool, int, float, float, bool)
        Converged, all finite, iterations, relative residual, ``max |Phi|`` [m] and
        whether a kept (stale) Jacobian was used.
    """
    dyn = sys.dyn
    new, dlast, jinfo = wk.new, wk.dlast, fac.jinfo
    a_cmd = ctl.a_cmd
    stale_used = False
    converged = False
    finite = True
    res_prev = np.inf
    res = 0.0
    con = 0.0
    iters = 0
    frac = 1.0          # part of the last correction dlast applied
    backtracks = 0
    last_fresh = False  # dlast was computed with a fresh Jacobian
    best = np.inf       # smallest residual of this attempt [N] and passes since
    since = 0
    for it in range(ctl.max_iterations + 1):
        need = jinfo[0] == 0.0 or ctl.max_age == 0
        res, con, qscale, fref = newton_residual(sys, fn, wk, coef, wts, v1, a_cmd, need)
        if not (math.isfinite(res) and math.isfinite(con)):
            finite = False
            break
        res /= fref
        if res <= ctl.tol and (con * kref <= ctl.tol * fref or con <= 1e-12 * (1.0 + qscale)):
            converged = True
            break
        if it == ctl.max_iterations:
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
            apply_correction(dyn, new, dlast, -back, coef)
            continue
        frac = 1.0
        backtracks = 0
        slow = it >= 1 and res > JACOBIAN_RATE * res_prev
        code, last_fresh = newton_correction(sys, wk, coef, wts, v1, a_cmd, fac, stats, need, slow)
        if code < 0:
            finite = False
            break
        stale_used = stale_used or not last_fresh
        iters += 1
        res_prev = res
        if code > 0:
            converged = True
            break
    return converged, finite, iters, res, con, stale_used


@njit(cache=True, inline="always")
def constraint_stiffness(tether, lengths, bh2):
    """Stiffness a constraint violation acts on: ``EA / l_min`` of the shortest element or,
    with the tether forces off, its inertia over one step ``rhoA l_min / (beta h^2)``
    [N/m]."""
    if tether.ti[TI_AXIAL] != 0:
        return tether.tp[TP_EA] / lengths.min()
    return tether.tp[TP_RHOA] * lengths.min() / bh2


@njit(cache=True, inline="always")
def solve_step(sys, st, wk, coef, wts, ctl, fac, v1, stats):
    """Predictor and Newton for one step from the state ``st``; a step that failed with a
    kept Jacobian is retried once with a fresh one.  Newton iterations are added to
    ``stats``.  Returns (converged and finite, iterations, relative residual, ``max
    |Phi|`` [m]) of the last attempt."""
    kref = constraint_stiffness(sys.tether, wk.lengths, coef.bh2)
    ok = False
    iters = 0
    res = 0.0
    con = 0.0
    for _ in range(2):
        kept = fac.jinfo[0] != 0.0    # this attempt starts from a Jacobian of earlier steps
        predict(sys.dyn, (st.q, st.qd, st.qdd), coef, wk.new)
        converged, finite, iters, res, con, stale_used = newton_solve(
            sys, st.fn, wk, coef, wts, ctl, fac, kref, v1, stats)
        stats[ST_ITERS] += iters
        ok = converged and finite
        if ok or not stale_used or not kept:
            break    # a retry from the same fresh start would repeat this attempt
        fac.jinfo[0] = 0.0    # retry the step once with a fresh Jacobian
    return ok, iters, res, con


@njit(cache=True, inline="always")
def slope_change(lay, q, qn):
    """Largest squared change ``|r'_{n+1} - r'_n|^2`` of a node slope over the step."""
    dslope = 0.0
    for k in range(lay.n_nodes):
        b = lay.node0 + 6 * k + 3
        d2 = 0.0
        for i in range(3):
            d2 += (qn[b + i] - q[b + i]) ** 2
        if d2 > dslope:
            dslope = d2
    return dslope


@njit(cache=True, inline="always")
def tension_jump(ngp, ngw, max_change):
    """Whether a Gauss-point axial force changed by more than ``max_change`` [N] plus
    :data:`TENSION_STEP_FRACTION` of the larger of its old and new values."""
    for k in range(ngw.shape[0]):
        for j in range(ngw.shape[1]):
            a_old = ngp[k, j]
            a_new = ngw[k, j]
            if abs(a_new - a_old) > max_change + TENSION_STEP_FRACTION * max(a_old, a_new):
                return True
    return False


@njit(cache=True, inline="always")
def accept_step(lay, q, qn, ngp, ngw, ctl, h):
    """The acceptance tests of a converged step.

    No tangent ``r'`` may turn or stretch by more than :data:`MAX_SLOPE_CHANGE` in one
    step (a slack tether snapping taut otherwise lets a large step jump to a folded
    solution of the nonsmooth equations), and no axial force may change by more than
    ``ctl.max_tension_change`` + 25 % in one step (a slack tether snapping taut is a
    stiff impact, which large HHT steps integrate with an energy gain; the limit makes
    the step resolve it, down to ``ctl.snap_floor``, below which the limp material's
    micro-impacts are accepted unresolved).
    """
    snap = False
    if ctl.max_tension_change > 0.0 and h > ctl.snap_floor * (1.0 + 1e-9):
        snap = tension_jump(ngp, ngw, ctl.max_tension_change)
    return not (snap or slope_change(lay, q, qn) > MAX_SLOPE_CHANGE * MAX_SLOPE_CHANGE)


@njit(cache=True, inline="always")
def commit_step(sys, st, new, out, winch_length, alpha):
    """Make the converged iterate the state: ``q, v, a`` (Newmark, already in ``new``),
    ``F_{n+1}``, the winch element length [m], the Gauss-point axial forces and the rigid
    bodies' integrator memory ``s_{n+1} = alpha p_ddot_{n+1}`` with the true
    accelerations ``p_ddot_{n+1} = (a_{n+1} + s_n) / (1 + alpha)`` (from ``a_{n+1} = (1 +
    alpha) p_ddot_{n+1} - alpha p_ddot_n``, Arnold & Bruls 2007)."""
    dyn = sys.dyn
    q, qd, qdd, fn, lengths, ngp = st
    qn, qdn, qddn = new
    fout = out.fout
    ngw = out.ngp
    for i in range(dyn.shape[0]):
        q[i] = qn[i]
        qd[i] = qdn[i]
        qdd[i] = qddn[i]
        fn[i] = fout[i] if dyn[i] else 0.0
    lengths[0] = winch_length
    update_memory(sys, qdd, alpha)
    for k in range(ngw.shape[0]):
        for j in range(ngw.shape[1]):
            ngp[k, j] = ngw[k, j]


@njit(cache=True, inline="always")
def update_memory(sys, qdd, alpha):
    """After a committed step: ``s_{n+1} = alpha p_ddot_{n+1}`` of every rigid body (see
    :func:`commit_step`)."""
    bpar = sys.bpar
    for body in range(2):
        ip = attitude_slot(sys, body)
        if ip < 0:
            continue
        for j in range(4):
            s = BP_MEMORY + j
            bpar[body, s] = alpha * (qdd[ip + j] + bpar[body, s]) / (1.0 + alpha)


@njit(cache=True, inline="always")
def remesh_signal(n_nodes, winch_length, v1, ctl):
    """``STATUS_MERGE`` when the winch element is shorter than the merge length during
    retrieval (and a neighbour exists), ``STATUS_INSERT`` when it is longer than the
    insertion length [m], else ``STATUS_DONE``."""
    if n_nodes >= 3 and winch_length < ctl.merge_length and v1 < 0.0:
        return STATUS_MERGE
    if winch_length > ctl.insert_length:
        return STATUS_INSERT
    return STATUS_DONE
