"""The Newton matrix of the lumped-mass tether (:mod:`tss_dynamics.lumped_trbdf2`).

``S = M - hd dF/dv - hd^2 dF/dx`` of the bead chain is block tridiagonal with 3 x 3
blocks (each segment couples its two beads; the bending stiffness of
:mod:`tss_dynamics.lumped_bending` is kept within the band), so it is factored by the
block Thomas algorithm in ``O(n)`` and solved in ``O(n)``.
"""

from __future__ import annotations

import math

import numpy as np

from tss_dynamics.jit import njit
from tss_dynamics.lumped_bending import KB_DIAG, KB_UPPER
from tss_dynamics.lumped_kernels import segment_blocks, segment_force


@njit(cache=True)
def _inv3(A, out):
    a, b, c = A[0, 0], A[0, 1], A[0, 2]
    d, e, f = A[1, 0], A[1, 1], A[1, 2]
    g, h, k = A[2, 0], A[2, 1], A[2, 2]
    c00 = e * k - f * h
    c01 = f * g - d * k
    c02 = d * h - e * g
    det = a * c00 + b * c01 + c * c02
    if det == 0.0 or not math.isfinite(det):
        return False
    r = 1.0 / det
    out[0, 0], out[0, 1], out[0, 2] = c00 * r, (c * h - b * k) * r, (b * f - c * e) * r
    out[1, 0], out[1, 1], out[1, 2] = c01 * r, (a * k - c * g) * r, (c * d - a * f) * r
    out[2, 0], out[2, 1], out[2, 2] = c02 * r, (b * g - a * h) * r, (a * e - b * d) * r
    return True


@njit(cache=True)
def factor_matrix(m, G, H, AR, AV, KB, hd, D, Lo, Up, Dinv, C):
    """Assemble ``S = M - hd dF/dv - hd^2 dF/dx`` (block tridiagonal) and factor it.

    Block Thomas algorithm without pivoting (``S`` is the mass matrix plus
    positive semi-definite damping and stiffness terms and the small field terms).
    Returns False if a pivot block is singular.
    """
    nb = m.size
    h2 = hd * hd
    for i in range(nb):
        for k in range(3):
            for q in range(3):
                D[i, k, q] = ((m[i] if k == q else 0.0) - m[i] * (hd * AV[i, k, q] + h2 * AR[i, k, q])
                              + h2 * KB[KB_DIAG, i, k, q])
                Up[i, k, q] = h2 * KB[KB_UPPER, i, k, q]
                Lo[i, k, q] = h2 * KB[KB_UPPER, i - 1, q, k] if i > 0 else 0.0
    for j in range(nb - 1):
        for k in range(3):
            for q in range(3):
                kk = hd * H[j, k, q] + h2 * G[j, k, q]
                D[j, k, q] += kk
                D[j + 1, k, q] += kk
                Up[j, k, q] -= kk
                Lo[j + 1, k, q] -= kk
    return eliminate(D, Lo, Up, Dinv, C, 0)


@njit(cache=True)
def eliminate(D, Lo, Up, Dinv, C, i0):
    """Block Thomas elimination of the assembled ``(D, Lo, Up)`` from block row ``i0`` on
    (the rows above are those of the factorisation already in ``Dinv``, ``C``).  Returns
    False if a pivot block is singular."""
    nb = D.shape[0]
    tmp = np.empty((3, 3))
    for i in range(i0, nb):
        for k in range(3):
            for q in range(3):
                tmp[k, q] = D[i, k, q]
                if i > 0:
                    for r in range(3):
                        tmp[k, q] -= Lo[i, k, r] * C[i - 1, r, q]
        if not _inv3(tmp, Dinv[i]):
            return False
        for k in range(3):
            for q in range(3):
                s = 0.0
                for r in range(3):
                    s += Dinv[i, k, r] * Up[i, r, q]
                C[i, k, q] = s
    return True


@njit(cache=True)
def block_solve(Dinv, C, Lo, r, out):
    """Solve the factored system of :func:`factor_matrix` for ``r`` into ``out``."""
    nb = r.shape[0]
    t = np.empty(3)
    for i in range(nb):
        for k in range(3):
            t[k] = r[i, k]
            if i > 0:
                for q in range(3):
                    t[k] -= Lo[i, k, q] * out[i - 1, q]
        for k in range(3):
            out[i, k] = Dinv[i, k, 0] * t[0] + Dinv[i, k, 1] * t[1] + Dinv[i, k, 2] * t[2]
    for i in range(nb - 2, -1, -1):
        for k in range(3):
            out[i, k] -= C[i, k, 0] * out[i + 1, 0] + C[i, k, 1] * out[i + 1, 1] + C[i, k, 2] * out[i + 1, 2]


@njit(cache=True)
def switch_segments(X, V, lengths, l0, vpay, mode, p, act, G, H, hd, D, Lo, Up, Dinv, C, e):
    """Semismooth update of the factored matrix at the iterate ``(X, V)``.

    Every segment that pulls in the Jacobian (``act[0, j]``) but not at ``(X, V)``
    (``act[1, j]``, set by :func:`tss_dynamics.lumped_kernels.chain_forces` there), or the
    other way round (its ``max(0, EA eps + c eps_dot)`` kink crossed), gets its blocks
    ``G[j]``, ``H[j]`` of that point (zero once it stops pulling); their change is added
    to the assembled matrix and the elimination redone from the first changed row.
    Returns ``(segments switched, factorisation regular)``.
    """
    h2 = hd * hd
    j0 = -1
    for j in range(act.shape[1]):
        if act[0, j] == act[1, j]:
            continue
        l = l0 if j == 0 else lengths[j]
        ld = vpay if j == 0 else 0.0
        dl, nf, on = segment_force(X, V, j, l, ld, mode[j] == 1, p, e)
        if j0 < 0:
            j0 = j
        for k in range(3):
            for q in range(3):
                D[j, k, q] -= hd * H[j, k, q] + h2 * G[j, k, q]
                D[j + 1, k, q] -= hd * H[j, k, q] + h2 * G[j, k, q]
                Up[j, k, q] += hd * H[j, k, q] + h2 * G[j, k, q]
                Lo[j + 1, k, q] += hd * H[j, k, q] + h2 * G[j, k, q]
        segment_blocks(X, V, j, l, ld, dl, nf, on, e, p, G, H)
        for k in range(3):
            for q in range(3):
                D[j, k, q] += hd * H[j, k, q] + h2 * G[j, k, q]
                D[j + 1, k, q] += hd * H[j, k, q] + h2 * G[j, k, q]
                Up[j, k, q] -= hd * H[j, k, q] + h2 * G[j, k, q]
                Lo[j + 1, k, q] -= hd * H[j, k, q] + h2 * G[j, k, q]
        act[0, j] = act[1, j] = 1 if on else 0
    if j0 < 0:
        return False, True
    return True, eliminate(D, Lo, Up, Dinv, C, j0)
