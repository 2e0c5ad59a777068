"""Bending springs of the lumped-mass tether (:mod:`tss_dynamics.lumped`, physics.md §8).

A bead chain has no bending stiffness of its own; a slack one then buckles at the bead
spacing, however fine (physics.md §9).  Here each interior bead i (``1 <= i <= n - 1``,
beads i - 1, i, i + 1; the end beads are the satellites, moment-free like the ANCF
tether's free ends) is a hinge with the discrete curvature of MoorDyn v2 (Hall 2020,
"MoorDyn V2: new capabilities in mooring system components and load cases", OMAE2020;
its ``GetCurvature``), on the energy form of discrete elastic rods (Bergou et al. 2008,
"Discrete elastic rods", ACM TOG 27(3), 63: ``E = sum EJ kappa^2 lbar / 2``).

With ``a = x_i - x_{i-1}``, ``b = x_{i+1} - x_i``, unit vectors ``ah``, ``bh``, the
turning angle ``phi`` (``cos phi = ah . bh``) and the unstretched lengths of the two
segments, ``lbar_i = (l_{i-1} + l_i) / 2`` (the winch segment with its current length
``l_0(t)``):

    kappa_i = 2 sin(phi / 2) / lbar_i    [1/m]
    E_b = sum_i EJ kappa_i^2 lbar_i / 2 = sum_i (k_i / 2) |bh - ah|^2,   k_i = EJ / lbar_i  [J]

(``kappa ~ phi / lbar`` to third order in phi; ``|bh - ah|^2 = 2 (1 - cos phi)``).  The
forces are ``-grad E_b``; with ``A = (I - ah ah^T) / |a|`` and ``B = (I - bh bh^T) / |b|``
(the derivatives of the unit vectors):

    F_{i-1} = -k_i A bh,     F_{i+1} = k_i B ah,     F_i = -F_{i-1} - F_{i+1}  [N].

They are zero for a straight chain and sum to zero (no net force; the moment about
bead i also vanishes).  The stiffness is the Gauss-Newton Hessian
``k_i J^T J`` of ``r = bh - ah``, ``J = [A, -A - B, B]`` (exact at phi = 0 and positive
semi-definite); its blocks between beads i - 1 and i + 1 lie outside the block
tridiagonal Newton matrix and are left out of it (simplified Newton tolerates an
approximate Jacobian; they are smaller by ``|a| / |b|`` than the ones kept).
"""

from __future__ import annotations

import math

from tss_dynamics.jit import njit

KB_DIAG, KB_UPPER = 0, 1
"""Slots of the stiffness array ``K``: ``K[0, i]`` the block (i, i), ``K[1, i]`` the block
(i, i + 1) of ``d(-F)/dx`` [N/m] (the block (i + 1, i) is its transpose)."""


@njit(cache=True)
def _unit(X, j, u):
    """Unit vector of segment j into ``u``; returns its length |d| [m] (0 if degenerate)."""
    s = 0.0
    for k in range(3):
        u[k] = X[j + 1, k] - X[j, k]
        s += u[k] * u[k]
    dl = math.sqrt(s)
    if dl < 1e-12:
        return 0.0
    for k in range(3):
        u[k] /= dl
    return dl


@njit(cache=True)
def hinge_stiffness(ej, l_left, l_right):
    """``k_i = EJ / lbar_i`` [N m] of the hinge between segments of unstretched lengths
    ``l_left``, ``l_right`` [m]."""
    return 2.0 * ej / (l_left + l_right)


@njit(cache=True)
def bending_forces(X, lengths, l0, ej, F, jac, K, ua, ub):
    """Add the bending forces of every interior bead to ``F`` [N]; return ``E_b`` [J].

    Parameters
    ----------
    X : (n + 1, 3) bead positions [m]; ``lengths`` (n,) unstretched segment lengths [m]
        of which ``lengths[0]`` is replaced by ``l0``, the current winch segment [m].
    ej : bending stiffness EJ [N m^2] (0: nothing is added).
    F : (n + 1, 3) forces, added to [N].
    jac : with True, ``K`` (2, n + 1, 3, 3) is set to the stiffness of the module
        docstring (zero for a bead without a hinge) [N/m].
    ua, ub : (3,) work vectors.
    """
    nb = X.shape[0]
    if jac:
        for s in range(2):
            for i in range(nb):
                for k in range(3):
                    for q in range(3):
                        K[s, i, k, q] = 0.0
    if ej <= 0.0 or nb < 3:
        return 0.0
    energy = 0.0
    la = _unit(X, 0, ua)
    for i in range(1, nb - 1):
        lb = _unit(X, i, ub)
        if la > 0.0 and lb > 0.0:
            kh = hinge_stiffness(ej, l0 if i == 1 else lengths[i - 1], lengths[i])
            c = ua[0] * ub[0] + ua[1] * ub[1] + ua[2] * ub[2]
            energy += kh * (1.0 - c)
            for k in range(3):
                f_prev = -kh * (ub[k] - c * ua[k]) / la
                f_next = kh * (ua[k] - c * ub[k]) / lb
                F[i - 1, k] += f_prev
                F[i + 1, k] += f_next
                F[i, k] -= f_prev + f_next
            if jac:
                _add_stiffness(K, i, kh, ua, la, ub, lb)
        la = lb
        for k in range(3):
            ua[k] = ub[k]
    return energy


@njit(cache=True)
def _add_stiffness(K, i, kh, ua, la, ub, lb):
    """Gauss-Newton blocks ``kh J^T J`` of hinge i (module docstring), within the band:
    (i-1, i-1) ``AA``, (i-1, i) ``-A (A + B)``, (i, i) ``(A + B)^2``, (i, i+1)
    ``-(A + B) B``, (i+1, i+1) ``BB``, all times ``kh``; in closed form, since
    ``A A = (I - ah ah^T) / |a|^2`` and
    ``A B = (I - ah ah^T - bh bh^T + c ah bh^T) / (|a| |b|)`` (``c = ah . bh``)."""
    c = ua[0] * ub[0] + ua[1] * ub[1] + ua[2] * ub[2]
    raa, rbb, rab = kh / (la * la), kh / (lb * lb), kh / (la * lb)
    for k in range(3):
        for q in range(3):
            eye = 1.0 if k == q else 0.0
            pa = eye - ua[k] * ua[q]
            pb = eye - ub[k] * ub[q]
            cross = eye - ua[k] * ua[q] - ub[k] * ub[q]
            aa = raa * pa
            bb = rbb * pb
            ab = rab * (cross + c * ua[k] * ub[q])
            ba = rab * (cross + c * ub[k] * ua[q])
            K[KB_DIAG, i - 1, k, q] += aa
            K[KB_DIAG, i, k, q] += aa + ab + ba + bb
            K[KB_DIAG, i + 1, k, q] += bb
            K[KB_UPPER, i - 1, k, q] -= aa + ab
            K[KB_UPPER, i, k, q] -= ab + bb


@njit(cache=True)
def add_stiffness_product(K, EX, hd, R):
    """``R -= hd K EX`` with the band of ``K`` (error filter of the lumped kernels)."""
    nb = EX.shape[0]
    for i in range(nb):
        for k in range(3):
            s = 0.0
            for q in range(3):
                s += K[KB_DIAG, i, k, q] * EX[i, q]
                if i + 1 < nb:
                    s += K[KB_UPPER, i, k, q] * EX[i + 1, q]
                if i > 0:
                    s += K[KB_UPPER, i - 1, q, k] * EX[i - 1, q]
            R[i, k] -= hd * s
