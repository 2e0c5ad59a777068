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
converge in ``max_newton_iterations`` (or stalls, :data:`~tss_dynamics.hht_step.STALL_ITERATIONS`)
is reported as failed and left undone; the caller halves the step
(:mod:`tss_dynamics.step_control`).

The step is made of the named parts of :mod:`tss_dynamics.hht_step` (predictor, Newton
iteration, acceptance, commit, remesh signal) on the assembly of
:mod:`tss_dynamics.assembly`; the kernels take the named structures of
:mod:`tss_dynamics.kernel_inputs`.
"""

from __future__ import annotations

import numpy as np
from tss_dynamics.jit import njit

from tss_dynamics.hht_step import (JACOBIAN_TURN_RAD, accept_step, commit_step, remesh_signal,
                                   solve_step, step_coefficients, turned)
from tss_dynamics.kernel_inputs import (ST_LASTIT, ST_PHI, ST_REJECTED, ST_RESID, ST_STEPS,
                                        STATUS_DONE, STATUS_FAILED, STATUS_RETRIEVED, Controls,
                                        StepWork, SystemOut, Vectors, Weights)
from tss_dynamics.tether import chain_workspace, prepare_tables

SNAP_FLOOR_FRACTION = 1.0 / 64.0
"""The axial-force change limit shrinks steps down to this fraction of ``step_s``."""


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


def controls(hht, insert_length, merge_length, min_length, t_cmd=0.0, v_cmd=0.0, a_cmd=0.0):
    """The :class:`~tss_dynamics.kernel_inputs.Controls` of :func:`hht_steps` for the
    method ``hht`` (:class:`HHTAlpha`), the mesh lengths [m] and the winch law
    ``v(t) = v_cmd + a_cmd (t - t_cmd)`` [s, m/s, m/s^2]."""
    return Controls(float(hht.alpha), float(hht.tolerance), int(hht.max_iterations),
                    int(hht.jacobian_reuse_steps), float(insert_length), float(merge_length),
                    float(min_length), float(t_cmd), float(v_cmd), float(a_cmd),
                    float(hht.max_tension_change), float(SNAP_FLOOR_FRACTION * hht.step))


@njit(cache=True, inline="always")
def step_workspace(sys, st, fac):
    """Scratch of the steps of one :func:`hht_steps` call
    (:class:`~tss_dynamics.kernel_inputs.StepWork`); the assembly shares the band
    storage of the kept factorisation ``fac``."""
    n = sys.lay.size
    return StepWork(Vectors(np.empty(n), np.empty(n), np.empty(n)),
                    SystemOut(np.empty(n), np.empty(n), np.empty(n), fac.ab,
                              np.empty_like(st.ngp)),
                    np.empty(n), np.zeros(n), chain_workspace(sys.tether.gx.shape[0]),
                    st.lengths.copy())


@njit(cache=True)
def hht_steps(sys, st, t0, h, nsteps, ctl, fac, stats):
    """Advance up to ``nsteps`` HHT-alpha steps of size ``h`` from ``t0``.

    The state ``st`` is updated in place after every converged step; a failed step
    leaves it at the last converged one.  The winch law is ``v(t) = v_cmd + a_cmd (t -
    t_cmd)`` (``ctl``), so the winch element length moves by ``h v_n + h^2 a_cmd / 2``
    per step (exact for that law).

    Jacobian reuse (``ctl.max_age`` = largest age in steps, 0 = full Newton with a
    fresh Jacobian at every iteration): the factorised exact Jacobian is kept across
    iterations and steps while every Newton correction reduces the residual at least by
    :data:`tss_dynamics.hht_step.JACOBIAN_RATE`; otherwise it is re-evaluated at the
    current iterate.  A step that fails with a reused Jacobian is retried once with a
    fresh one.  It is kept only for the same step size (to rounding: callers split
    control periods into equal steps, recomputed every call) and expires with its age
    or when a rigid body has turned by :data:`tss_dynamics.hht_step.JACOBIAN_TURN_RAD`.

    Parameters
    ----------
    sys : System
        Layout, slot codes (``DOF_*`` of :mod:`tss_dynamics.assembly`), tether and
        orbit parameters, body kinds and rows; the rigid bodies' integrator memory in
        ``bpar[:, 8:12]`` (``alpha p_ddot_n``) is updated with every committed step.
    st : State
        ``q, qd, qdd``, ``F_n``, element lengths [m] (``lengths[0]`` is advanced) and
        the Gauss-point axial forces of the state [N] (read for the tension-change
        limit, updated with every accepted step).
    t0, h : float
        Start time and step [s].
    nsteps : int
    ctl : Controls
        See :func:`controls`.
    fac : Factorisation
        Band storage, pivots and ``jinfo`` of the kept factorisation; owned by the
        caller, which sets ``jinfo[0] = 0`` when the mesh changes.
    stats : ndarray
        Statistics (slots ``ST_*`` of :mod:`tss_dynamics.kernel_inputs`).

    Returns
    -------
    int
        ``STATUS_DONE``, ``STATUS_INSERT`` / ``STATUS_MERGE`` (a mesh change is due
        after the last step), ``STATUS_RETRIEVED`` (the winch element would vanish) or
        ``STATUS_FAILED`` (Newton did not converge, or an acceptance test failed; the
        step was not taken).
    """
    coef = step_coefficients(ctl.alpha, h)
    lamc = 1.0 + ctl.alpha
    wts = Weights(1.0, lamc * coef.bh2, lamc * coef.gh, lamc)
    wk = step_workspace(sys, st, fac)
    prepare_tables(wk.ws, st.lengths[-1], sys.tether, sys.field, wts)
    jinfo = fac.jinfo
    if not (jinfo[0] != 0.0 and abs(jinfo[1] - h) <= 1e-9 * h and ctl.max_age > 0):
        jinfo[0] = 0.0
    stats[ST_STEPS] = 0.0
    status = STATUS_DONE
    lengths = st.lengths
    ln = wk.lengths
    for step in range(nsteps):
        tn = t0 + step * h
        t1 = t0 + (step + 1) * h
        vn = ctl.v_cmd + ctl.a_cmd * (tn - ctl.t_cmd)
        v1 = ctl.v_cmd + ctl.a_cmd * (t1 - ctl.t_cmd)
        l_new = lengths[0] + h * vn + 0.5 * h * h * ctl.a_cmd
        if l_new < ctl.min_length:
            status = STATUS_RETRIEVED
            break
        for k in range(lengths.shape[0]):
            ln[k] = lengths[k]
        ln[0] = l_new
        if jinfo[0] != 0.0 and (jinfo[2] >= ctl.max_age
                                or turned(sys, st.q, jinfo) > JACOBIAN_TURN_RAD):
            jinfo[0] = 0.0
        ok, iters, res, con = solve_step(sys, st, wk, coef, wts, ctl, fac, v1, stats)
        stats[ST_LASTIT] = iters
        stats[ST_RESID] = res
        if not ok:
            status = STATUS_FAILED
            break
        if not accept_step(sys.lay, st.q, wk.new.q, st.ngp, wk.out.ngp, ctl, h):
            stats[ST_REJECTED] += 1.0
            status = STATUS_FAILED
            break
        commit_step(sys, st, wk.new, wk.out, l_new, ctl.alpha)
        jinfo[2] += 1.0
        stats[ST_STEPS] += 1.0
        stats[ST_PHI] = con
        status = remesh_signal(sys.lay.n_nodes, lengths[0], v1, ctl)
        if status != STATUS_DONE:
            break
    jinfo[1] = h
    return status
