"""Banded LU with partial pivoting in Numba (the storage and algorithm of LAPACK gbtrf).

The system matrix of the ANCF model is banded when the unknowns are ordered body,
multipliers, node 0, ..., node N, multipliers, body (physics.md §4); with 6
coordinates per node the half bandwidths are ``KL = KU = 11``.  Storage: entry
``(i, j)`` lives at ``ab[KV + i - j, j]`` with ``KV = KL + KU``; rows ``0 .. KL-1``
hold the fill-in that row interchanges create.  The saddle-point structure (zero
diagonal in the multiplier rows) needs the pivoting.
"""

from __future__ import annotations

import numpy as np
from tss_dynamics.jit import njit

KL = 11
"""Lower half bandwidth of the system matrix."""
KU = 11
"""Upper half bandwidth of the system matrix."""
KV = KL + KU
LDAB = 2 * KL + KU + 1
"""Rows of the band storage."""


def band_storage(n: int) -> np.ndarray:
    """Zeroed band storage for an ``n`` x ``n`` matrix."""
    return np.zeros((LDAB, n))


@njit(cache=True)
def band_lu(ab, n, kl, ku, ipiv):
    """In-place LU factorisation with partial pivoting of a band matrix (LAPACK dgbtf2).

    Parameters
    ----------
    ab : ndarray, shape (2 kl + ku + 1, n)
        Band storage; overwritten with the factors.
    n, kl, ku : int
        Order and half bandwidths.
    ipiv : ndarray of int, shape (n,)
        Output: pivot row of each column.

    Returns
    -------
    int
        0 on success, ``j + 1`` if the pivot of column ``j`` is exactly zero.
    """
    kv = kl + ku
    # zero the fill-in rows of the columns the factorisation will reach
    for j in range(n):
        for i in range(kl):
            ab[i, j] = 0.0
    ju = 0
    info = 0
    for j in range(n):
        km = min(kl, n - 1 - j)
        jp = 0
        big = abs(ab[kv, j])
        for r in range(1, km + 1):
            val = abs(ab[kv + r, j])
            if val > big:
                big = val
                jp = r
        ipiv[j] = j + jp
        if ab[kv + jp, j] != 0.0:
            ju = max(ju, min(j + ku + jp, n - 1))
            if jp != 0:
                for c in range(j, ju + 1):
                    i1 = kv + j - c
                    i2 = kv + j + jp - c
                    tmp = ab[i1, c]
                    ab[i1, c] = ab[i2, c]
                    ab[i2, c] = tmp
            piv = ab[kv, j]
            if km > 0:
                inv = 1.0 / piv
                for r in range(1, km + 1):
                    ab[kv + r, j] *= inv
                for c in range(j + 1, ju + 1):
                    u = ab[kv + j - c, c]
                    if u != 0.0:
                        for r in range(1, km + 1):
                            ab[kv + j + r - c, c] -= ab[kv + r, j] * u
        elif info == 0:
            info = j + 1
    return info


@njit(cache=True)
def band_solve(ab, n, kl, ku, ipiv, b):
    """Solve ``A x = b`` in place with the factors of :func:`band_lu`."""
    kv = kl + ku
    for j in range(n):
        km = min(kl, n - 1 - j)
        p = ipiv[j]
        if p != j:
            tmp = b[j]
            b[j] = b[p]
            b[p] = tmp
        bj = b[j]
        if bj != 0.0:
            for r in range(1, km + 1):
                b[j + r] -= ab[kv + r, j] * bj
    for j in range(n - 1, -1, -1):
        b[j] /= ab[kv, j]
        bj = b[j]
        i0 = max(0, j - kv)
        for i in range(i0, j):
            b[i] -= ab[kv + i - j, j] * bj


def dense_to_band(a: np.ndarray, kl: int = KL, ku: int = KU) -> np.ndarray:
    """Band storage of a dense matrix (for tests); entries outside the band must be 0."""
    n = a.shape[0]
    ab = np.zeros((2 * kl + ku + 1, n))
    kv = kl + ku
    for i in range(n):
        for j in range(max(0, i - kl), min(n, i + ku + 1)):
            ab[kv + i - j, j] = a[i, j]
    return ab


def band_to_dense(ab: np.ndarray, n: int, kl: int = KL, ku: int = KU) -> np.ndarray:
    """Dense matrix of a band-stored one (for tests; the inverse of :func:`dense_to_band`)."""
    a = np.zeros((n, n))
    kv = kl + ku
    for j in range(n):
        for i in range(max(0, j - ku), min(n, j + kl + 1)):
            a[i, j] = ab[kv + i - j, j]
    return a


@njit(cache=True)
def band_lu_nopivot(ab, n, kl, ku, threshold):
    """In-place band LU without row interchanges (the band of U stays ``ku`` wide).

    Valid for the system matrices of this project when the unknowns are ordered body,
    multipliers, nodes, multipliers, body: every multiplier pivot becomes nonzero once
    the body or node before it is eliminated (its Schur complement is ``-(1+alpha)/m``).
    A pivot smaller than ``threshold`` times the largest entry of its column stops the
    factorisation; the caller then re-assembles and uses :func:`band_lu`.

    Returns
    -------
    int
        0 on success, ``j + 1`` at a too small pivot in column ``j``.
    """
    kv = kl + ku
    for j in range(n):
        km = min(kl, n - 1 - j)
        piv = ab[kv, j]
        big = abs(piv)
        for r in range(1, km + 1):
            val = abs(ab[kv + r, j])
            if val > big:
                big = val
        if abs(piv) <= threshold * big or piv == 0.0:
            return j + 1
        if km == 0:
            continue
        inv = 1.0 / piv
        for r in range(1, km + 1):
            ab[kv + r, j] *= inv
        cmax = min(j + ku, n - 1)
        for c in range(j + 1, cmax + 1):
            u = ab[kv + j - c, c]
            if u != 0.0:
                for r in range(1, km + 1):
                    ab[kv + j + r - c, c] -= ab[kv + r, j] * u
    return 0


@njit(cache=True)
def band_solve_nopivot(ab, n, kl, ku, b):
    """Solve ``A x = b`` in place with the factors of :func:`band_lu_nopivot`."""
    kv = kl + ku
    for j in range(n):
        km = min(kl, n - 1 - j)
        bj = b[j]
        if bj != 0.0:
            for r in range(1, km + 1):
                b[j + r] -= ab[kv + r, j] * bj
    for j in range(n - 1, -1, -1):
        b[j] /= ab[kv, j]
        bj = b[j]
        i0 = max(0, j - ku)
        for i in range(i0, j):
            b[i] -= ab[kv + i - j, j] * bj
