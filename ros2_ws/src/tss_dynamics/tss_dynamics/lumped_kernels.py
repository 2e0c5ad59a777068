"""Compiled equations of the lumped-mass tether (:mod:`tss_dynamics.lumped`).

A chain of beads ``0..n`` (bead 0 the master, bead n the subsatellite) joined by n
straight tension-only Kelvin–Voigt segments (physics.md §8): the pay-out law, the bead
masses, each segment's strain and force law, and the forces on the beads with their
Jacobian blocks (:func:`chain_forces`).  The equations are those of
:mod:`tss_dynamics.lumped`; the bending springs at the interior beads are in
:mod:`tss_dynamics.lumped_bending`, the Newton matrix in :mod:`tss_dynamics.lumped_matrix`
and the TR-BDF2 integrator with event location in :mod:`tss_dynamics.lumped_trbdf2`.

The Numba cache of these kernels is the one of :mod:`tss_dynamics.jit` (keyed on the
kernel sources, the lumped ones included).
"""

from __future__ import annotations

import math

import numpy as np

from tss_dynamics.jit import njit
from tss_dynamics.lumped_bending import bending_forces
from tss_dynamics.orbit import field_rows

# parameter vector p
(P_EA, P_C, P_RHOA, P_M1, P_M2, P_TI, P_RTOL, P_ATOLX, P_ATOLV, P_STRAIN, P_HMAX, P_HMIN,
 P_INSERT, P_MERGE, P_UX, P_UY, P_UZ, P_MINLEN, P_MAXEV, P_FX, P_FY, P_FZ, P_EJ) = range(23)
N_PARAMS = 23       # P_FX..P_FZ: force on the subsatellite bead, orbital frame [N]; P_EJ [N m^2]
# pay-out law tl: v(t) = tl[1] + tl[2] (t - tl[0]); tl[3] = time of (l0, P) = (tl[4], tl[5])
TL_TREF, TL_VREF, TL_AREF, TL_TCUR, TL_L0, TL_P = range(6)


@njit(cache=True)
def payout(t, tl):
    """``(v(t), l_0(t), P(t))`` of the pay-out law ``tl`` [m/s, m, m]."""
    v = tl[TL_VREF] + tl[TL_AREF] * (t - tl[TL_TREF])
    a0 = t - tl[TL_TREF]
    a1 = tl[TL_TCUR] - tl[TL_TREF]
    s = tl[TL_VREF] * (t - tl[TL_TCUR]) + 0.5 * tl[TL_AREF] * (a0 * a0 - a1 * a1)
    return v, tl[TL_L0] + s, tl[TL_P] + s


@njit(cache=True)
def bead_masses(lengths, l0, paid, p, m):
    """Lumped masses of the module docstring [kg] into ``m``."""
    nb = m.size
    ra = p[P_RHOA]
    for i in range(nb):
        m[i] = 0.0
    m[0] = p[P_M1] - ra * paid
    m[1] += ra * l0
    for j in range(1, nb - 1):
        m[j] += 0.5 * ra * lengths[j]
        m[j + 1] += 0.5 * ra * lengths[j]
    m[nb - 1] += p[P_M2]


@njit(cache=True)
def segment_strain(X, V, j, l, ldot, e):
    """``(|d|, eps, eps_dot)`` of segment j and its unit vector into ``e``."""
    dx = X[j + 1, 0] - X[j, 0]
    dy = X[j + 1, 1] - X[j, 1]
    dz = X[j + 1, 2] - X[j, 2]
    dl = math.sqrt(dx * dx + dy * dy + dz * dz)
    if dl < 1e-12:
        e[0] = e[1] = e[2] = 0.0
        return dl, -1.0, 0.0
    e[0], e[1], e[2] = dx / dl, dy / dl, dz / dl
    rv = (e[0] * (V[j + 1, 0] - V[j, 0]) + e[1] * (V[j + 1, 1] - V[j, 1])
          + e[2] * (V[j + 1, 2] - V[j, 2]))
    return dl, (dl - l) / l, rv / l - dl * ldot / (l * l)


@njit(cache=True)
def axial_forces(X, V, lengths, l0, vpay, p, N):
    """The law of the module docstring for every segment (no mode) [N] into ``N``."""
    e = np.empty(3)
    for j in range(N.size):
        l = l0 if j == 0 else lengths[j]
        ld = vpay if j == 0 else 0.0
        _, eps, epsd = segment_strain(X, V, j, l, ld, e)
        s = p[P_EA] * eps + p[P_C] * epsd
        N[j] = s if (eps > 0.0 and s > 0.0 and p[P_TI] == 0.0) else 0.0


@njit(cache=True)
def segment_force(X, V, j, l, ld, taut, p, e):
    """``(|d|, N, on)`` of segment j in the frozen mode ``taut`` (:func:`chain_forces`),
    its unit vector into ``e``; ``on``: the segment pulls (``N > 0``)."""
    dl, eps, epsd = segment_strain(X, V, j, l, ld, e)
    s = p[P_EA] * eps + p[P_C] * epsd
    on = taut and s > 0.0 and p[P_TI] == 0.0 and dl > 1e-12
    return dl, (s if on else 0.0), on


@njit(cache=True)
def segment_blocks(X, V, j, l, ld, dl, nf, on, e, p, G, H):
    """``G[j] = d(N e)/d d`` [N/m] and ``H[j] = d(N e)/d(dv)`` [N s/m] of segment j, from
    :func:`segment_force`'s ``|d|``, ``N``, ``on`` and ``e`` (zero unless it pulls)."""
    if not on:
        for k in range(3):
            for q in range(3):
                G[j, k, q] = 0.0
                H[j, k, q] = 0.0
        return
    # dN/dd = EA e / l + c [(I - e e^T) dv / (|d| l) - e l_dot / l^2]
    dv0 = V[j + 1, 0] - V[j, 0]
    dv1 = V[j + 1, 1] - V[j, 1]
    dv2 = V[j + 1, 2] - V[j, 2]
    ev = e[0] * dv0 + e[1] * dv1 + e[2] * dv2
    pv = (dv0 - ev * e[0], dv1 - ev * e[1], dv2 - ev * e[2])
    for q in range(3):
        dn = p[P_EA] * e[q] / l + p[P_C] * (pv[q] / (dl * l) - e[q] * ld / (l * l))
        for k in range(3):
            proj = (1.0 if k == q else 0.0) - e[k] * e[q]
            G[j, k, q] = e[k] * dn + nf * proj / dl
            H[j, k, q] = p[P_C] / l * e[k] * e[q]


@njit(cache=True)
def chain_forces(X, V, lengths, l0, vpay, mode, m, p, fcode, fpar, F, jac, G, H, AR, AV, KB, sx,
                 sj, act):
    """Forces on the beads [N] into ``F``; with ``jac`` also their Jacobian blocks.

    Segment j uses the frozen ``mode[j]`` (1, taut: ``N = max(0, EA eps + c eps_dot)``
    whatever the sign of eps; 0, slack: ``N = 0``), so the right-hand side has no jump
    within a step; :func:`locate_event` ends a step where eps crosses 0.  The kink of
    ``max(0, .)`` is left to Newton (a crossing of ``EA eps + c eps_dot = 0`` at
    ``eps > 0`` is continuous in N, and a segment relaxing faster than ``EA / c``
    slides along it).  ``G[j] = d(N e)/d d`` [N/m], ``H[j] = d(N e)/d(dv)`` [N s/m];
    ``AR[i]``, ``AV[i]`` the field's ``da/dr`` [1/s^2] and ``da/dv`` [1/s] of bead i;
    ``KB`` the bending stiffness of :func:`tss_dynamics.lumped_bending.bending_forces`.
    ``act[0, j]``: whether segment j pulls in the Jacobian (set with ``jac``);
    ``act[1, j]``: whether it pulls at ``(X, V)`` (set always).

    Returns the number of segments where the two differ (0 with ``jac``): the kinks that
    the Jacobian is on the wrong side of.
    """
    nb = X.shape[0]
    e = np.empty(3)
    wrong = 0
    for i in range(nb):
        for k in range(3):
            sx[0, k] = X[i, k]
            sx[1, k] = V[i, k]
        field_rows(fcode, fpar, sx, 0, 1, 2, sj, 0, 1)
        for k in range(3):
            F[i, k] = m[i] * sx[2, k]
            if jac:
                for q in range(3):
                    AR[i, k, q] = sj[0, k, q]
                    AV[i, k, q] = sj[1, k, q]
    for j in range(nb - 1):
        l = l0 if j == 0 else lengths[j]
        ld = vpay if j == 0 else 0.0
        dl, nf, on = segment_force(X, V, j, l, ld, mode[j] == 1, p, e)
        for k in range(3):
            F[j, k] += nf * e[k]
            F[j + 1, k] -= nf * e[k]
        act[1, j] = 1 if on else 0
        if jac:
            segment_blocks(X, V, j, l, ld, dl, nf, on, e, p, G, H)
            act[0, j] = act[1, j]
        elif act[0, j] != act[1, j]:
            wrong += 1
    for k in range(3):
        F[nb - 1, k] += p[P_FX + k]
    bending_forces(X, lengths, l0, p[P_EJ] if p[P_TI] == 0.0 else 0.0, F, jac, KB, e, sx[0])
    # momentum of the paid-out material
    mdot = p[P_RHOA] * vpay
    if mdot != 0.0:
        dl, _, _ = segment_strain(X, V, 0, max(l0, 1e-12), 0.0, e)
        if dl < 1e-9:
            e[0], e[1], e[2] = p[P_UX], p[P_UY], p[P_UZ]
        for k in range(3):
            F[0, k] -= mdot * vpay * e[k]
            F[1, k] += mdot * (V[0, k] + vpay * e[k] - V[1, k])
    return wrong


@njit(cache=True)
def flip_modes(X, V, lengths, l0, vpay, mode, p, e):
    """Set every segment's mode from its strain at the state (taut, 1: eps > 0); count the
    switches."""
    flips = 0
    for j in range(mode.size):
        l = l0 if j == 0 else lengths[j]
        ld = vpay if j == 0 else 0.0
        _, eps, _ = segment_strain(X, V, j, l, ld, e)
        on = 1 if eps > 0.0 else 0
        if on != mode[j]:
            mode[j] = on
            flips += 1
    return flips
