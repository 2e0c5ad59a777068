"""Visco-elastic stress resultants of the ANCF cable at one point (physics.md §3).

The material laws of the axial force ``N(u)``, ``u = EA eps + c eps_dot``
(``symmetric``, ``tension_only`` with its C1-smoothed kink, ``tension_only_gated``;
the choices are explained in :mod:`tss_dynamics.element`), the regular bending measure
``k^2 = |r' x r''|^2`` with its gradient and Hessian, and the force and exact
Jacobian of one Gauss point that the element kernels of :mod:`tss_dynamics.element`
and :mod:`tss_dynamics.element_constant` integrate.
"""

from __future__ import annotations

import math

import numpy as np
from tss_dynamics.jit import njit

from tss_dynamics.kernel_inputs import (M_HAA, M_HAB, M_HBB, M_K2, TI_AXIAL, TI_BENDING, TI_LAW,
                                        TP_C, TP_EA, TP_EJ, TP_HW, V_A1, V_A1D, V_B1, V_GBA,
                                        V_GBB, V_T, V_WV, W_G, W_GD, W_P, Material)

LAW_SYMMETRIC = 0
LAW_TENSION_ONLY = 1
LAW_TENSION_ONLY_GATED = 2
LAW_CODES = {"symmetric": LAW_SYMMETRIC, "tension_only": LAW_TENSION_ONLY,
             "tension_only_gated": LAW_TENSION_ONLY_GATED}


@njit(cache=True, inline="always")
def axial_law(u, law, hw):
    """Axial force ``N(u)`` and ``dN/du`` of the material law (physics.md §3).

    Parameters
    ----------
    u : float
        Unconstrained force ``EA eps + c eps_dot`` [N].
    law : int
        :data:`LAW_SYMMETRIC` or :data:`LAW_TENSION_ONLY`.
    hw : float
        Half-width of the smoothed kink [N]; 0 gives the sharp ``max(0, u)``.

    Returns
    -------
    (N, dN/du) : (float, float)
    """
    if law == LAW_SYMMETRIC:
        return u, 1.0
    if u >= hw:
        return u, 1.0
    if u <= -hw:
        return 0.0, 0.0
    return (u + hw) * (u + hw) / (4.0 * hw), (u + hw) / (2.0 * hw)


@njit(cache=True, inline="always")
def strain_gate(eps, delta):
    """C1 step ``G(eps)`` from 0 (``eps <= -delta``) to 1 (``eps >= delta``) and ``dG/deps``
    of the ``tension_only_gated`` law (``delta`` = slack smoothing strain, > 0)."""
    if eps >= delta:
        return 1.0, 0.0
    if eps <= -delta:
        return 0.0, 0.0
    s = 0.5 * (eps + delta) / delta
    return s * s * (3.0 - 2.0 * s), 3.0 * s * (1.0 - s) / delta


@njit(cache=True)
def axial_energy_density(u, law, hw, ea):
    """Strain energy per unit length ``int_0^eps N(EA e) de`` for ``c = 0`` [J/m]
    (``tension_only_gated`` is taken as ``tension_only``: they differ only inside the
    smoothing band, by less than ``h^2 / EA``).

    Parameters
    ----------
    u : float
        ``EA eps`` [N].
    law : int
    hw : float
        Smoothing half-width [N].
    ea : float
        Axial stiffness EA [N].
    """
    if ea <= 0.0:
        return 0.0
    if law == LAW_SYMMETRIC:
        return 0.5 * u * u / ea
    if u <= -hw:
        return 0.0
    if u < hw:
        return (u + hw) ** 3 / (12.0 * hw * ea)
    return (2.0 * hw * hw / 3.0 + 0.5 * (u * u - hw * hw)) / ea


@njit(cache=True, inline="always")
def bending_rows(v3, m3, want_hess):
    """Gradient and Hessian of the bending measure ``f = k^2 = A B - C^2`` w.r.t. ``a = r'``
    and ``b = r''`` (``A = a.a``, ``B = b.b``, ``C = a.b``; physics.md §3).

    Reads rows ``V_A1``, ``V_B1`` of ``v3``; writes ``df/da``, ``df/db`` to ``V_GBA``,
    ``V_GBB`` and, if ``want_hess``, ``d2f/da2``, ``d2f/da db``, ``d2f/db2`` to
    ``m3[M_HAA]``, ``m3[M_HAB]``, ``m3[M_HBB]``.  Returns ``f`` [1/m^2].
    """
    A = 0.0
    B = 0.0
    C = 0.0
    for i in range(3):
        A += v3[V_A1, i] * v3[V_A1, i]
        B += v3[V_B1, i] * v3[V_B1, i]
        C += v3[V_A1, i] * v3[V_B1, i]
    f = A * B - C * C
    fA = B
    fB = A
    fC = -2.0 * C
    for i in range(3):
        v3[V_GBA, i] = 2.0 * v3[V_A1, i] * fA + v3[V_B1, i] * fC
        v3[V_GBB, i] = 2.0 * v3[V_B1, i] * fB + v3[V_A1, i] * fC
    if not want_hess:
        return f
    fAA = 0.0
    fAB = 1.0
    fAC = 0.0
    fCC = -2.0
    # H = fA HA + fB HB + fC HC + sum fij dXi^T dXj with dA = [2a, 0], dB = [0, 2b],
    # dC = [b, a]; HA = diag(2I, 0), HB = diag(0, 2I), HC = [[0, I], [I, 0]]
    # (fBB = fBC = 0).
    for i in range(3):
        ai = v3[V_A1, i]
        bi = v3[V_B1, i]
        for j in range(3):
            aj = v3[V_A1, j]
            bj = v3[V_B1, j]
            m3[M_HAA, i, j] = 4.0 * fAA * ai * aj + 2.0 * fAC * (ai * bj + bi * aj) + fCC * bi * bj
            m3[M_HAB, i, j] = 4.0 * fAB * ai * bj + 2.0 * fAC * ai * aj + fCC * bi * aj
            m3[M_HBB, i, j] = fCC * ai * aj
        m3[M_HAA, i, i] += 2.0 * fA
        m3[M_HBB, i, i] += 2.0 * fB
        m3[M_HAB, i, i] += fC
    return f


def bending_measure(a, b) -> tuple[float, np.ndarray, np.ndarray]:
    """The bending measure ``f = |a x b|^2`` of one point (physics.md §3) and its
    gradients ``df/da``, ``df/db``, computed by the kernels' own :func:`bending_rows`.

    Parameters
    ----------
    a : array_like, shape (3,)
        Slope ``r'`` [-].
    b : array_like, shape (3,)
        ``r''`` [1/m].

    Returns
    -------
    (float, ndarray, ndarray)
        ``f`` [1/m^2], ``df/da`` [1/m^2], ``df/db`` [1/m].
    """
    v3 = np.zeros((V_GBB + 1, 3))
    m3 = np.zeros((7, 3, 3))
    v3[V_A1] = np.asarray(a, dtype=float)
    v3[V_B1] = np.asarray(b, dtype=float)
    f = bending_rows(v3, m3, True)
    return float(f), v3[V_GBA].copy(), v3[V_GBB].copy()


@njit(cache=True, inline="always")
def material(tp, ti):
    """The tether constants of :func:`elastic_scalar` (scalars only), read once
    per element from the parameters ``tp`` and flags ``ti`` (read at every Gauss point
    instead, the loads could not leave the loop, as the force rows written there might
    alias ``tp``: +17 % on the constant element's residual), a
    :class:`~tss_dynamics.kernel_inputs.Material`."""
    return Material(tp[TP_EA], tp[TP_C], tp[TP_EJ], ti[TI_LAW], tp[TP_HW], ti[TI_AXIAL] != 0,
                    ti[TI_BENDING] != 0)


@njit(cache=True, inline="always")
def elastic_scalar(a, ad, b, mat):
    """Visco-elastic stress resultants of one point in scalar form (the residual's hot path).

    With the 3-tuples ``a = r'``, ``ad = d(r')/dt``, ``b = r''`` and the tether
    constants ``mat`` (:class:`~tss_dynamics.kernel_inputs.Material`) returns
    ``(N, dN/du, Ne, |a|, fa (3), fb (3))`` where the generalised force of the point is
    ``g_k fa + p_k fb`` per unit length: ``fa = N t + (EJ/2) df/da``,
    ``fb = (EJ/2) df/db``, ``f = k^2 = A B - C^2`` (module docstring).
    """
    ax, ay, az = a
    adx, ady, adz = ad
    bx, by, bz = b
    EA = mat.ea
    hw = mat.hw
    N = 0.0
    Np = 0.0
    an = math.sqrt(ax * ax + ay * ay + az * az)
    fax = 0.0
    fay = 0.0
    faz = 0.0
    fbx = 0.0
    fby = 0.0
    fbz = 0.0
    if mat.axial and an > 0.0:
        ia = 1.0 / an
        tx = ax * ia
        ty = ay * ia
        tz = az * ia
        u = EA * (an - 1.0) + mat.c * (tx * adx + ty * ady + tz * adz)
        if mat.law == LAW_TENSION_ONLY_GATED:
            M, Mp = axial_law(u, LAW_TENSION_ONLY, hw)
            G, Gp = strain_gate(an - 1.0, hw / EA if EA > 0.0 else 1e-300)
            N = G * M
            Np = G * Mp
            Ne = Gp * M
        else:
            N, Np = axial_law(u, mat.law, hw)
        fax = N * tx
        fay = N * ty
        faz = N * tz
    if mat.bending:
        A = ax * ax + ay * ay + az * az
        B = bx * bx + by * by + bz * bz
        C = ax * bx + ay * by + az * bz
        hb = 0.5 * mat.ej
        fA = hb * B
        fB = hb * A
        fC = hb * (-2.0 * C)
        fax += 2.0 * ax * fA + bx * fC
        fay += 2.0 * ay * fA + by * fC
        faz += 2.0 * az * fA + bz * fC
        fbx = 2.0 * bx * fB + ax * fC
        fby = 2.0 * by * fB + ay * fC
        fbz = 2.0 * bz * fB + az * fC
    return N, Np, Ne, an, fax, fay, faz, fbx, fby, fbz


@njit(cache=True, inline="always")
def elastic_point(w4, v3, m3, h6, x6, dx, mat, cK, cC, want_jac, ale, fe, je):
    """Visco-elastic force (axial and bending) of one Gauss point and its Jacobian.

    Uses rows ``W_G``, ``W_GD``, ``W_P`` of ``w4`` and ``V_A1 = r'``, ``V_A1D = d(r')/dt``,
    ``V_B1 = r''`` of ``v3``; adds ``dx [N g_k t + (EJ/2)(g_k df/da + p_k df/db)]`` to
    ``fe`` and, if ``want_jac``, ``cK d/de + cC d/de_dot`` of it to ``je`` through the
    6 x 6 Hessian ``h6`` in ``(r', r'')`` (``je += dx G^T h6 G``, ``G = [g I; p I]``).
    ``ale`` adds the term of the ALE strain rate ``g_dot e`` (winch element only).
    ``w4 .. x6``: the rows of :class:`~tss_dynamics.kernel_inputs.ElementScratch`,
    ``mat``: the tether constants (:func:`material`), ``cK, cC``: Jacobian weights
    (arrays and scalars rather than the named tuples: this runs at every Gauss point,
    where each extraction of an array from a tuple would be reference-counted).  Returns the axial force
    ``N`` [N].
    """
    EA = mat.ea
    cd = mat.c
    EJ = mat.ej
    bend = mat.bending
    N, Np, Ne, an, fax, fay, faz, fbx, fby, fbz = elastic_scalar(
        (v3[V_A1, 0], v3[V_A1, 1], v3[V_A1, 2]), (v3[V_A1D, 0], v3[V_A1D, 1], v3[V_A1D, 2]),
        (v3[V_B1, 0], v3[V_B1, 1], v3[V_B1, 2]), mat)
    for k in range(4):
        gk = dx * w4[W_G, k]
        pk = dx * w4[W_P, k]
        fe[3 * k] += gk * fax + pk * fbx
        fe[3 * k + 1] += gk * fay + pk * fby
        fe[3 * k + 2] += gk * faz + pk * fbz
    if not want_jac:
        return N
    axial = mat.axial and an > 0.0
    if axial:
        for i in range(3):
            v3[V_T, i] = v3[V_A1, i] / an
    if bend:
        bending_rows(v3, m3, True)
    if not want_jac or not (bend or (axial and (N != 0.0 or Np != 0.0 or Ne != 0.0))):
        return N
    for i in range(6):
        for j in range(6):
            h6[i, j] = 0.0
    if axial:
        td = v3[V_T, 0] * v3[V_A1D, 0] + v3[V_T, 1] * v3[V_A1D, 1] + v3[V_T, 2] * v3[V_A1D, 2]
        for i in range(3):
            v3[V_WV, i] = (v3[V_A1D, i] - td * v3[V_T, i]) / an
        for i in range(3):
            ti_ = v3[V_T, i]
            for j in range(3):
                pij = (1.0 if i == j else 0.0) - ti_ * v3[V_T, j]
                k2 = Np * cd * ti_ * v3[V_T, j]
                m3[M_K2, i, j] = k2
                # cK (N P/|a| + (N' EA + Ne) t t + N' c t w^T) + cC N' c t t
                h6[i, j] = (cK * (N * pij / an + (Np * EA + Ne) * ti_ * v3[V_T, j]
                                  + Np * cd * ti_ * v3[V_WV, j]) + cC * k2)
    if bend:
        hb = 0.5 * EJ * cK
        for i in range(3):
            for j in range(3):
                h6[i, j] += hb * m3[M_HAA, i, j]
                h6[i, 3 + j] = hb * m3[M_HAB, i, j]
                h6[3 + i, j] = hb * m3[M_HAB, j, i]
                h6[3 + i, 3 + j] = hb * m3[M_HBB, i, j]
    # x6 = h6 G (6 x 12), then je += dx G^T x6
    for k in range(4):
        gk = w4[W_G, k]
        pk = w4[W_P, k]
        for j in range(3):
            col = 3 * k + j
            for r in range(6):
                x6[r, col] = h6[r, j] * gk + h6[r, 3 + j] * pk
    for k in range(4):
        gk = dx * w4[W_G, k]
        pk = dx * w4[W_P, k]
        for i in range(3):
            row = 3 * k + i
            for col in range(12):
                je[row, col] += gk * x6[i, col] + pk * x6[3 + i, col]
    if ale and axial:
        # d(eps_dot)/de also has g_dot_m t: je_km += dx cK g_k g_dot_m K2
        for k in range(4):
            for mm in range(4):
                c = dx * cK * w4[W_G, k] * w4[W_GD, mm]
                if c != 0.0:
                    for i in range(3):
                        for j in range(3):
                            je[3 * k + i, 3 * mm + j] += c * m3[M_K2, i, j]
    return N
