"""The fast path of the constant-length ANCF cable elements (physics.md §3).

Every element but the winch element keeps its unstretched length, and the ``hill`` and
``uniform`` orbit fields are affine, so mass and field terms of such an element come
from tables computed once per length (:func:`constant_tables`); only the elastic terms
are integrated point by point (:func:`tss_dynamics.element_elastic.elastic_scalar`).
Same outputs as :func:`tss_dynamics.element.element_kernel` for ``v = 0``.
"""

from __future__ import annotations

import numpy as np
from tss_dynamics.jit import njit

from tss_dynamics.element_elastic import elastic_point, elastic_scalar, material
from tss_dynamics.element_shape import rates_rows, shape_rows
from tss_dynamics.kernel_inputs import (M_AR, M_AV, TP_RHOA, V_A1, V_A1D, V_B1, V_FA, V_R, V_RD,
                                        W_G, W_GD, W_P, W_S)
from tss_dynamics.orbit import field_rows


@njit(cache=True)
def constant_tables(l, tether, field, wts, tables):
    """Precomputed data of the constant-length elements of length ``l`` (fast path).

    For the ``hill`` and ``uniform`` fields the orbital acceleration is affine,
    ``a = A_r r + A_v v + a_0`` with constant matrices, so mass and field terms of a
    constant-length element reduce to the 4 x 4 scalar matrix
    ``m4 = int rhoA s s^T dx`` (``M = m4 kron I``).

    Parameters
    ----------
    l : float
        Element length [m].
    tether : TetherParams
        Tether and quadrature parameters.
    field : Field
        Orbit field.
    wts : Weights
        Jacobian weights (``cM, cK, cC``).
    tables : ConstantTables
        Outputs ``(tab, m4, j0)``:
    tab : ndarray, shape (n_gauss, 3, 4)
        ``S``, ``g = dS/dx``, ``p = d2S/dx2`` at each Gauss point.
    m4 : ndarray, shape (5, 4)
        Rows 0-3 ``int rhoA s s^T dx`` [kg, kg m, kg m^2], row 4
        ``int rhoA s dx``.
    j0 : ndarray, shape (12, 12)
        ``m4 kron (cM I - cK A_r - cC A_v)``.

    Returns
    -------
    bool
        False when the field is not affine (``two_body``): use :func:`element_kernel`.
    """
    if field.code == 1:
        return False
    tp, _, gx, gw = tether
    cM, cK, cC, _ = wts
    tab, m4, j0 = tables
    w4 = np.zeros((10, 4))
    X = np.zeros((3, 3))
    J = np.zeros((2, 3, 3))
    field_rows(field.code, field.par, X, 0, 1, 2, J, 0, 1)
    for i in range(5):
        for j in range(4):
            m4[i, j] = 0.0
    for gq in range(gx.shape[0]):
        shape_rows(gx[gq], l, w4)
        rates_rows(gx[gq], l, 0.0, 0.0, w4)
        m = tp[TP_RHOA] * l * gw[gq]
        for k in range(4):
            tab[gq, 0, k] = w4[W_S, k]
            tab[gq, 1, k] = w4[W_G, k]
            tab[gq, 2, k] = w4[W_P, k]
            m4[4, k] += m * w4[W_S, k]
            for mm in range(4):
                m4[k, mm] += m * w4[W_S, k] * w4[W_S, mm]
    for k in range(4):
        for mm in range(4):
            for i in range(3):
                for j in range(3):
                    j0[3 * k + i, 3 * mm + j] = -m4[k, mm] * (cK * J[0, i, j] + cC * J[1, i, j])
                j0[3 * k + i, 3 * mm + i] += cM * m4[k, mm]
    return True


@njit(cache=True)
def constant_element_kernel(vec, b, l, tether, field, tables, wts, want_jac, scr, out):
    """:func:`tss_dynamics.element.element_kernel` for a constant-length element in an
    affine field.

    Same arguments (``l``: the element length [m]) and outputs, from the ``tables`` of
    :func:`constant_tables` for the same ``l`` and weights; the mass-flow terms vanish
    (``v = 0``).
    """
    q, qd, qdd = vec
    _, m4, j0 = tables
    _, v3, m3, _, x6 = scr
    fin, fout, jac, _ = out
    X = v3  # rows V_R (position), V_RD (velocity), V_FA (acceleration) reused per node
    for i in range(12):
        fin[i] = 0.0
        fout[i] = 0.0
    # inertia and field: fin_k = sum_m m4 e_ddot_m ; fout_k = -sum_m m4 (A_r e_m + A_v e_dot_m)
    # - (int rhoA s_k) a_0.  The field is affine: a(r, v) = a(0, 0) + A_r r + A_v v.
    for i in range(3):
        X[V_R, i] = 0.0
        X[V_RD, i] = 0.0
    field_rows(field.code, field.par, X, V_R, V_RD, V_FA, m3, M_AR, M_AV)
    a0x = X[V_FA, 0]
    a0y = X[V_FA, 1]
    a0z = X[V_FA, 2]
    for mm in range(4):
        for i in range(3):
            am = 0.0
            for j in range(3):
                am += m3[M_AR, i, j] * q[b + 3 * mm + j] + m3[M_AV, i, j] * qd[b + 3 * mm + j]
            x6[i, mm] = am          # A_r e_m + A_v e_dot_m
    for k in range(4):
        fout[3 * k] -= m4[4, k] * a0x
        fout[3 * k + 1] -= m4[4, k] * a0y
        fout[3 * k + 2] -= m4[4, k] * a0z
        for mm in range(4):
            c = m4[k, mm]
            for i in range(3):
                fin[3 * k + i] += c * qdd[b + 3 * mm + i]
                fout[3 * k + i] -= c * x6[i, mm]
    if want_jac:
        for i in range(12):
            for j in range(12):
                jac[i, j] = j0[i, j]
    tp, ti, _, gw = tether
    _elastic_terms(q, qd, b, l, material(tp, ti), gw, tables.tab, wts.cK, wts.cC, want_jac,
                   scr, out)


@njit(cache=True, inline="always")
def _elastic_terms(q, qd, b, l, mat, gw, tab, cK, cC, want_jac, scr, out):
    """The visco-elastic part of :func:`constant_element_kernel`, added to ``out`` (the
    arrays passed one by one: unpacked once by the caller; ``mat``: the tether constants
    of :func:`tss_dynamics.element_elastic.material`)."""
    w4, v3, m3, h6, x6 = scr
    _, fout, jac, ngp = out
    for gq in range(gw.shape[0]):
        dx = l * gw[gq]
        ax = 0.0
        ay = 0.0
        az = 0.0
        adx = 0.0
        ady = 0.0
        adz = 0.0
        bx = 0.0
        by = 0.0
        bz = 0.0
        for k in range(4):
            g = tab[gq, 1, k]
            p = tab[gq, 2, k]
            i0 = b + 3 * k
            ax += g * q[i0]
            ay += g * q[i0 + 1]
            az += g * q[i0 + 2]
            adx += g * qd[i0]
            ady += g * qd[i0 + 1]
            adz += g * qd[i0 + 2]
            bx += p * q[i0]
            by += p * q[i0 + 1]
            bz += p * q[i0 + 2]
        if not want_jac:
            N, Np, Ne, an, fax, fay, faz, fbx, fby, fbz = elastic_scalar(
                (ax, ay, az), (adx, ady, adz), (bx, by, bz), mat)
            for k in range(4):
                gk = dx * tab[gq, 1, k]
                pk = dx * tab[gq, 2, k]
                fout[3 * k] += gk * fax + pk * fbx
                fout[3 * k + 1] += gk * fay + pk * fby
                fout[3 * k + 2] += gk * faz + pk * fbz
            ngp[gq] = N
            continue
        for k in range(4):
            w4[W_G, k] = tab[gq, 1, k]
            w4[W_P, k] = tab[gq, 2, k]
            w4[W_GD, k] = 0.0
        v3[V_A1, 0] = ax
        v3[V_A1, 1] = ay
        v3[V_A1, 2] = az
        v3[V_A1D, 0] = adx
        v3[V_A1D, 1] = ady
        v3[V_A1D, 2] = adz
        v3[V_B1, 0] = bx
        v3[V_B1, 1] = by
        v3[V_B1, 2] = bz
        ngp[gq] = elastic_point(w4, v3, m3, h6, x6, dx, mat, cK, cC, want_jac, False, fout,
                                jac)

