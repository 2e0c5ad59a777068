"""TR-BDF2 integrator of the lumped-mass tether (:mod:`tss_dynamics.lumped`).

The chain of :mod:`tss_dynamics.lumped_kernels` is integrated by TR-BDF2 (Bank et al.
1985; Hosea & Shampine 1996), an L-stable, stiffly accurate ESDIRK of order 2 with an
embedded order-3 solution for the error estimate, written in the second-order form of
the equations so that each stage solves one block-tridiagonal system of 3 x 3 blocks
(size 3 (n + 1); :mod:`tss_dynamics.lumped_matrix`), with the error estimate filtered
through the same matrix, and with event location of every segment's ``eps = 0``
crossing (see :func:`advance_chain`).

The Numba cache of these kernels is the one of :mod:`tss_dynamics.jit` (keyed on the
kernel sources, the lumped ones included).
"""

from __future__ import annotations

import math

import numpy as np

from tss_dynamics.jit import njit
from tss_dynamics.lumped_bending import add_stiffness_product
from tss_dynamics.lumped_kernels import (P_ATOLV, P_ATOLX, P_HMAX, P_HMIN, P_INSERT, P_MAXEV, P_MERGE,
                                         P_MINLEN, P_RTOL, P_STRAIN, P_TI, TL_L0, TL_P, TL_TCUR,
                                         bead_masses, chain_forces, flip_modes, payout,
                                         segment_strain)
from tss_dynamics.lumped_matrix import block_solve, factor_matrix, switch_segments

# statistics: accepted steps, rejected steps, slack/taut transitions, Newton iterations,
# Jacobian evaluations, steps whose Newton failed, event redos (steps redone up to a
# crossing), Jacobian refreshes within a stage, factorisations of the Newton matrix,
# semismooth updates of it (segments that crossed their kink within a Newton iteration)
(ST_STEPS, ST_REJECTED, ST_EVENTS, ST_NEWTON, ST_JACOBIANS, ST_NEWTON_FAILED, ST_REDO, ST_REFRESH,
 ST_FACTOR, ST_SWITCH) = range(10)
N_STATS = 10
# status of advance_chain
STATUS_DONE, STATUS_INSERT, STATUS_MERGE, STATUS_RETRIEVED, STATUS_UNDERFLOW, STATUS_EVENTS = range(6)

GAMMA = 2.0 - math.sqrt(2.0)
D_TR = GAMMA / 2.0
W_BDF = math.sqrt(2.0) / 4.0
EB1 = (4.0 * W_BDF - 1.0) / 3.0      # b - b_hat of the embedded order-3 solution
EB2 = -1.0 / 3.0
EB3 = 2.0 * D_TR / 3.0
NEWTON_KAPPA = 0.1
NEWTON_MAXIT = 10
NEWTON_SWITCHES = 4     # most semismooth updates of the matrix in one Newton solve
THETA_MIN = 1e-6
# work arrays: rows of W (bead vectors), blocks of B (3 x 3 per bead or segment)
(W_F, W_R, W_DV, W_XT, W_VT, W_X2, W_V2, W_A2, W_X3, W_V3, W_A3, W_A1, W_XS, W_EX, W_EV, W_FX,
 W_FV) = range(17)
N_SLOTS = 17
B_G, B_H, B_AR, B_AV, B_D, B_LO, B_UP, B_DINV, B_C, B_KB = range(10)
N_BLOCKS = 11       # B[B_KB:B_KB + 2]: the bending stiffness (lumped_bending.KB_DIAG, KB_UPPER)


@njit(cache=True)
def _newton(ti, hd, Xt, Vt, V, Xs, lengths, mode, m, p, fcode, fpar, tl, F, R, dV, B, act, eta, sx,
            sj, e, stats):
    """Solve the stage equation ``m (V - Vt) = hd F(Xt + hd V, V)`` for V (in place).

    Simplified Newton with the factored matrix of ``B``, made semismooth at the kinks of
    the force law: when a segment's ``max(0, EA eps + c eps_dot)`` is on the other side
    of its kink at the iterate than in the matrix (``act[1]`` against ``act[0]``), its
    blocks are replaced by those of the iterate
    (:func:`tss_dynamics.lumped_matrix.switch_segments`; at most NEWTON_SWITCHES times)
    and the rate estimate starts again.  Without it a segment that stops pulling within
    a step keeps its stiff blocks in the matrix, and Newton stalls or diverges there
    (on ``abrupt_stop_1000m`` 60 000 stage solves failed, 17 000 steps were rejected
    for it).  Converged when the
    scaled RMS correction (velocities, and strains of the position change ``hd dV``),
    times ``rate / (1 - rate)`` (Hairer & Wanner IV.8), is below NEWTON_KAPPA; at the
    first iteration with the rate of the previous solve (``eta``) and 0.1 NEWTON_KAPPA, so
    that a solve whose matrix contracts well ends after one iteration.
    """
    G, H, AR, AV, KB = B[B_G], B[B_H], B[B_AR], B[B_AV], B[B_KB:B_KB + 2]
    Dinv, C, Lo = B[B_DINV], B[B_C], B[B_LO]
    vpay, l0, paid = payout(ti, tl)
    bead_masses(lengths, l0, paid, p, m)
    nb = m.size
    prev = 1e300
    switches = 0
    it = -1
    for _ in range(NEWTON_MAXIT):
        it += 1
        for i in range(nb):
            for k in range(3):
                Xs[i, k] = Xt[i, k] + hd * V[i, k]
        wrong = chain_forces(Xs, V, lengths, l0, vpay, mode, m, p, fcode, fpar, F, False, G, H, AR,
                             AV, KB, sx, sj, act)
        if wrong > 0 and switches < NEWTON_SWITCHES:
            switches += 1
            stats[ST_SWITCH] += 1
            _, regular = switch_segments(Xs, V, lengths, l0, vpay, mode, p, act, G, H, hd, B[B_D],
                                         Lo, B[B_UP], Dinv, C, e)
            if not regular:
                return False
            prev, it = 1e300, 0
        for i in range(nb):
            for k in range(3):
                R[i, k] = hd * F[i, k] - m[i] * (V[i, k] - Vt[i, k])
        block_solve(Dinv, C, Lo, R, dV)
        norm = 0.0
        for i in range(nb):
            for k in range(3):
                V[i, k] += dV[i, k]
                q = dV[i, k] / (p[P_ATOLV] + p[P_RTOL] * abs(V[i, k]))
                norm += q * q
                if i + 1 < nb:
                    l = l0 if i == 0 else lengths[i]
                    q = hd * (dV[i + 1, k] - dV[i, k]) / (max(l, 1e-9) * p[P_STRAIN])
                    norm += q * q
        norm = math.sqrt(norm / (6 * nb - 3))
        stats[ST_NEWTON] += 1
        if not math.isfinite(norm):
            return False
        rate = norm / prev if it >= 1 else 0.5
        # at the first iteration the rate is not known yet: that of the last solve
        # (eta[0] = rate / (1 - rate)), damped by ^0.8 (Hairer & Wanner IV.8, (8.12)), and
        # ten times stricter than the later stop (with NEWTON_KAPPA itself the slack time of
        # abrupt_stop_1000m moved by 5 %, with 0.1 NEWTON_KAPPA by 3 %)
        first = it == 0 and (norm < 0.1 * NEWTON_KAPPA or (
            switches == 0 and max(eta[0], 1e-16) ** 0.8 * norm < 0.1 * NEWTON_KAPPA))
        if it >= 1 and rate < 1.0 and rate / (1.0 - rate) * norm < NEWTON_KAPPA:
            eta[0] = rate / (1.0 - rate)
            first = True
        if first:
            for i in range(nb):
                for k in range(3):
                    Xs[i, k] = Xt[i, k] + hd * V[i, k]
            return True
        if it >= 1 and norm > 0.9 * prev:
            eta[0] = 1.0
            return False
        prev = norm
    eta[0] = 1.0
    return False


@njit(cache=True)
def _jacobian(t, X, V, lengths, mode, m, p, fcode, fpar, tl, hd, F, G, H, AR, AV, KB, D, Lo, Up,
              Dinv, C, sx, sj, stats, evaluate, act):
    """The Newton matrix at ``(t, X, V)`` factored for ``hd``; with ``evaluate`` False the
    Jacobian blocks (and ``F``) already in the arrays are those of this point and only the
    masses are set again and the matrix refactored."""
    vpay, l0, paid = payout(t, tl)
    bead_masses(lengths, l0, paid, p, m)
    if evaluate:
        chain_forces(X, V, lengths, l0, vpay, mode, m, p, fcode, fpar, F, True, G, H, AR, AV, KB,
                     sx, sj, act)
        stats[ST_JACOBIANS] += 1
    stats[ST_FACTOR] += 1
    return factor_matrix(m, G, H, AR, AV, KB, hd, D, Lo, Up, Dinv, C)


@njit(cache=True)
def _error_norm(X, X3, V3, EX, EV, lengths, l0, p, m, G, AR, KB, Dinv, C, Lo, hd, R, FX, FV, e):
    """Filtered error estimate ``(I - hd J)^-1 est`` in the scaled RMS norm.

    Second-order form: ``S ev~ = M ev + hd dF/dx ex``, ``ex~ = ex + hd ev~``; scales:
    ``atol_x + rtol |x|`` for positions, ``atol_v + rtol |v|`` for velocities, and
    ``strain_tolerance`` for the strain change of each segment.
    """
    nb = m.size
    for i in range(nb):
        for k in range(3):
            s = 0.0
            for q in range(3):
                s += AR[i, k, q] * EX[i, q]
            R[i, k] = m[i] * (EV[i, k] + hd * s)
    for j in range(nb - 1):
        for k in range(3):
            s = 0.0
            for q in range(3):
                s += G[j, k, q] * (EX[j + 1, q] - EX[j, q])
            R[j, k] += hd * s
            R[j + 1, k] -= hd * s
    add_stiffness_product(KB, EX, hd, R)
    block_solve(Dinv, C, Lo, R, FV)
    err = 0.0
    for i in range(nb):
        for k in range(3):
            FX[i, k] = EX[i, k] + hd * FV[i, k]
            q = FX[i, k] / (p[P_ATOLX] + p[P_RTOL] * max(abs(X[i, k]), abs(X3[i, k])))
            err += q * q
            q = FV[i, k] / (p[P_ATOLV] + p[P_RTOL] * abs(V3[i, k]))
            err += q * q
    for j in range(nb - 1):
        l = l0 if j == 0 else lengths[j]
        segment_strain(X3, X3, j, max(l, 1e-9), 0.0, e)
        s = 0.0
        for k in range(3):
            s += e[k] * (FX[j + 1, k] - FX[j, k])
        q = s / (max(l, 1e-9) * p[P_STRAIN])
        err += q * q
    err = math.sqrt(err / (7 * nb - 1))
    return err


@njit(cache=True)
def _stage(ti, hd, Xt, Vt, V0, V, Xs, lengths, mode, m, p, fcode, fpar, tl, W, B, act, eta, sx, sj,
           e, stats):
    """Newton for one stage from the guess ``V``; if it fails, once more from ``V0`` with
    the Jacobian refreshed at the failed iterate."""
    G, H, AR, AV, KB = B[B_G], B[B_H], B[B_AR], B[B_AV], B[B_KB:B_KB + 2]
    Dinv, C, Lo = B[B_DINV], B[B_C], B[B_LO]
    if _newton(ti, hd, Xt, Vt, V, Xs, lengths, mode, m, p, fcode, fpar, tl, W[W_F], W[W_R],
               W[W_DV], B, act, eta, sx, sj, e, stats):
        return True
    for i in range(m.size):
        for k in range(3):
            Xs[i, k] = Xt[i, k] + hd * V[i, k]
            if not math.isfinite(Xs[i, k] + V[i, k]):
                return False
    stats[ST_REFRESH] += 1
    if not _jacobian(ti, Xs, V, lengths, mode, m, p, fcode, fpar, tl, hd, W[W_F], G, H, AR, AV,
                     KB, B[B_D], Lo, B[B_UP], Dinv, C, sx, sj, stats, True, act):
        return False
    V[:, :] = V0
    return _newton(ti, hd, Xt, Vt, V, Xs, lengths, mode, m, p, fcode, fpar, tl, W[W_F], W[W_R],
                   W[W_DV], B, act, eta, sx, sj, e, stats)


@njit(cache=True)
def _step(t, h, X, V, lengths, mode, m, p, fcode, fpar, tl, W, B, act, eta, sx, sj, e, stats,
          fresh):
    """One TR-BDF2 step of size h from (X, V); the result in W[W_X3], W[W_V3].

    ``fresh``: ``B`` and ``W[W_A1]`` already hold the Jacobian blocks and the
    accelerations at ``(t, X, V)`` (a step retried or redone from the same state), so they
    are not evaluated again; the matrix is refactored for this h.

    Returns ``(converged, scaled error, stale)``; ``stale`` when a stage refreshed or
    updated the Jacobian, so that ``B`` no longer holds the one at ``(t, X, V)``.
    """
    nb = m.size
    hd = D_TR * h
    G, H, AR, AV, KB = B[B_G], B[B_H], B[B_AR], B[B_AV], B[B_KB:B_KB + 2]
    Dinv, C, Lo = B[B_DINV], B[B_C], B[B_LO]
    F, A1 = W[W_F], W[W_A1]
    changes = stats[ST_REFRESH] + stats[ST_SWITCH]
    if not _jacobian(t, X, V, lengths, mode, m, p, fcode, fpar, tl, hd, F, G, H, AR, AV, KB, B[B_D],
                     Lo, B[B_UP], Dinv, C, sx, sj, stats, not fresh, act):
        return False, 1e300, False      # the blocks are this state's; only the factor failed
    if not fresh:
        for i in range(nb):
            for k in range(3):
                A1[i, k] = F[i, k] / m[i]
    Xt, Vt = W[W_XT], W[W_VT]
    X2, V2, A2 = W[W_X2], W[W_V2], W[W_A2]
    X3, V3, A3 = W[W_X3], W[W_V3], W[W_A3]
    # stage 2 (trapezoidal rule to t + gamma h)
    for i in range(nb):
        for k in range(3):
            Xt[i, k] = X[i, k] + hd * V[i, k]
            Vt[i, k] = V[i, k] + hd * A1[i, k]
            V2[i, k] = V[i, k]
    if not _stage(t + GAMMA * h, hd, Xt, Vt, V, V2, X2, lengths, mode, m, p, fcode, fpar, tl,
                  W, B, act, eta, sx, sj, e, stats):
        return False, 1e300, stats[ST_REFRESH] + stats[ST_SWITCH] != changes
    for i in range(nb):
        for k in range(3):
            A2[i, k] = (V2[i, k] - Vt[i, k]) / hd
    # stage 3 (BDF2 to t + h)
    for i in range(nb):
        for k in range(3):
            Xt[i, k] = X[i, k] + h * W_BDF * (V[i, k] + V2[i, k])
            Vt[i, k] = V[i, k] + h * W_BDF * (A1[i, k] + A2[i, k])
            V3[i, k] = V2[i, k]
    if not _stage(t + h, hd, Xt, Vt, V2, V3, X3, lengths, mode, m, p, fcode, fpar, tl,
                  W, B, act, eta, sx, sj, e, stats):
        return False, 1e300, stats[ST_REFRESH] + stats[ST_SWITCH] != changes
    EX, EV = W[W_EX], W[W_EV]
    for i in range(nb):
        for k in range(3):
            A3[i, k] = (V3[i, k] - Vt[i, k]) / hd
            EX[i, k] = h * (EB1 * V[i, k] + EB2 * V2[i, k] + EB3 * V3[i, k])
            EV[i, k] = h * (EB1 * A1[i, k] + EB2 * A2[i, k] + EB3 * A3[i, k])
    _, l0, _ = payout(t + h, tl)
    err = _error_norm(X, X3, V3, EX, EV, lengths, l0, p, m, G, AR, KB, Dinv, C, Lo, hd, W[W_R],
                      W[W_FX], W[W_FV], e)
    return True, err, stats[ST_REFRESH] + stats[ST_SWITCH] != changes


@njit(cache=True)
def _taut_at(theta, j, X, X2, X3, lengths, t, h, tl):
    """Whether eps > 0 for segment j on the quadratic through the stage positions
    (0, gamma, 1) of the step."""
    c0 = (theta - GAMMA) * (theta - 1.0) / GAMMA
    c1 = theta * (theta - 1.0) / (GAMMA * (GAMMA - 1.0))
    c2 = theta * (theta - GAMMA) / (1.0 - GAMMA)
    d2 = 0.0
    for k in range(3):
        dd = (c0 * (X[j + 1, k] - X[j, k]) + c1 * (X2[j + 1, k] - X2[j, k])
              + c2 * (X3[j + 1, k] - X3[j, k]))
        d2 += dd * dd
    if j == 0:
        _, l, _ = payout(t + theta * h, tl)
    else:
        l = lengths[j]
    return math.sqrt(d2) > l


@njit(cache=True)
def locate_event(X, X2, X3, lengths, mode, t, h, tl):
    """Earliest eps = 0 crossing in the step: ``(theta_b, j)``, ``(2, -1)`` if none.

    Crossings (slack <-> taut) are detected at the stage times (gamma h and h) and
    located by bisection on the quadratic dense output; ``theta_b`` is the bracket end
    past the crossing.
    """
    best, jbest = 2.0, -1
    for j in range(mode.size):
        lo, hi = 0.0, 0.0
        on = mode[j] == 1
        if _taut_at(GAMMA, j, X, X2, X3, lengths, t, h, tl) != on:
            hi = GAMMA
        elif _taut_at(1.0, j, X, X2, X3, lengths, t, h, tl) != on:
            lo, hi = GAMMA, 1.0
        else:
            continue
        if lo >= best:
            continue
        for _ in range(50):
            mid = 0.5 * (lo + hi)
            if _taut_at(mid, j, X, X2, X3, lengths, t, h, tl) != on:
                hi = mid
            else:
                lo = mid
            if hi - lo < 1e-12:
                break
        if hi < best:
            best, jbest = hi, j
    return best, jbest


def workspace(nb):
    """Work arrays ``(W, B, act, eta)`` of :func:`advance_chain` for a chain of ``nb`` beads."""
    return (np.zeros((N_SLOTS, nb, 3)), np.zeros((N_BLOCKS, nb, 3, 3)),
            np.zeros((2, nb - 1), np.int64), np.ones(1))


@njit(cache=True)
def advance_chain(X, V, lengths, mode, t, t_end, h, p, fcode, fpar, tl, stats, W, B, act, eta):
    """Integrate the chain from t to t_end (or to the first remeshing need).

    Error control: a step is accepted when the filtered error of :func:`_step` is at
    most 1 (max norm), the next step is ``0.9 err^(-1/3)`` times this one (within
    0.2 ... 4).  Events: an accepted step in which some segment's strain crosses 0
    (:func:`locate_event`) is redone from its start up to the located crossing (at
    least THETA_MIN of the step, ten times more after each redo that did not reach it), the modes are set from the new state's strains
    (:func:`flip_modes`) and the integration restarts there with the force law of the
    new modes.  ``X``, ``V``, ``lengths[0]``, ``mode``, ``tl`` hold the state reached.
    A retried or redone step starts from the same state, so it reuses that state's
    Jacobian (only the matrix is refactored for the new h).  ``W``, ``B``, ``act``,
    ``eta``: the work arrays of :func:`workspace`.

    Returns
    -------
    (status, t, h_next)
        ``STATUS_DONE`` at t_end; ``STATUS_INSERT`` / ``STATUS_MERGE`` when the winch
        segment passes ``insert_length`` / ``merge_length``; ``STATUS_RETRIEVED``;
        ``STATUS_UNDERFLOW`` when the step fell below ``min_step``; ``STATUS_EVENTS``
        after more than ``max_events`` slack/taut transitions in one call.
    """
    nb = X.shape[0]
    m = np.empty(nb)
    sx = np.empty((3, 3))
    sj = np.empty((2, 3, 3))
    e = np.empty(3)
    events = 0
    thmin = THETA_MIN
    fresh = False           # B, W[W_A1] hold the Jacobian and accelerations at (t, X, V)
    tiny = 1e-12 * max(1.0, abs(t_end))
    while t_end - t > tiny:
        hh = min(h, p[P_HMAX])
        trunc = hh >= t_end - t - tiny
        if trunc:
            hh = t_end - t
        ok, err, stale = _step(t, hh, X, V, lengths, mode, m, p, fcode, fpar, tl, W, B, act, eta,
                               sx, sj, e, stats, fresh)
        fresh = not stale
        if not ok or err > 1.0:
            stats[ST_REJECTED] += 1
            if not ok:
                stats[ST_NEWTON_FAILED] += 1
            h = hh * (0.25 if not ok else max(0.2, 0.9 * err ** (-1.0 / 3.0)))
            if h < p[P_HMIN]:
                return STATUS_UNDERFLOW, t, h
            continue
        fac = 4.0 if err == 0.0 else min(4.0, max(0.2, 0.9 * err ** (-1.0 / 3.0)))
        h_next = max(hh * fac, h) if trunc else hh * fac
        t_new = t_end if trunc else t + hh
        redo = False
        if p[P_TI] == 0.0:
            theta, jev = locate_event(X, W[W_X2], W[W_X3], lengths, mode, t, hh, tl)
            if jev >= 0 and theta < 1.0 - 1e-12:
                hr = max(theta, thmin) * hh
                stats[ST_REDO] += 1
                ok, err, stale = _step(t, hr, X, V, lengths, mode, m, p, fcode, fpar, tl, W, B, act,
                                       eta, sx, sj, e, stats, fresh)
                fresh = not stale
                if not ok or err > 1.0:
                    stats[ST_REJECTED] += 1
                    h = 0.5 * hr
                    if h < p[P_HMIN]:
                        return STATUS_UNDERFLOW, t, h
                    continue
                t_new, h_next, redo = t + hr, hh, True
        X[:, :] = W[W_X3]
        V[:, :] = W[W_V3]
        fresh = False
        vpay, l0, paid = payout(t_new, tl)
        t = t_new
        tl[TL_TCUR], tl[TL_L0], tl[TL_P] = t, l0, paid
        lengths[0] = l0
        h = h_next
        stats[ST_STEPS] += 1
        if p[P_TI] == 0.0:
            n_flip = flip_modes(X, V, lengths, l0, vpay, mode, p, e)
            # a redone step that did not reach its crossing (round-off at a crossing
            # at the very start): the next one covers ten times more of its step
            thmin = min(1.0, 10.0 * thmin) if (redo and n_flip == 0) else THETA_MIN
            events += n_flip
            stats[ST_EVENTS] += n_flip
            if events > p[P_MAXEV]:
                return STATUS_EVENTS, t, h
        if l0 > p[P_INSERT]:
            return STATUS_INSERT, t, h
        if nb > 2 and l0 < p[P_MERGE]:
            return STATUS_MERGE, t, h
        if nb == 2 and l0 < p[P_MINLEN]:
            return STATUS_RETRIEVED, t, h
    return STATUS_DONE, t, h
