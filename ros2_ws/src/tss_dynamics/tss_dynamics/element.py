"""The 3-D ANCF-ALE cable element of variable length (physics.md §3, paper Sec. 2).

Gradient-deficient ANCF cable with two nodes; per node the position ``r_i`` and the
slope ``r_i' = dr/dx`` (``x`` the unstretched arc length), element vector
``e = [r_a, r_a', r_b, r_b']`` (12).  The left node ``a`` may be Eulerian (the winch
exit, ``x1(t)`` moves with ``x1_dot = -v``); the right node is material.  With
``xi = (x - x1) / l`` and ``l = x2 - x1``:

    S1 = 1 - 3 xi^2 + 2 xi^3      S2 = l (xi - 2 xi^2 + xi^3)
    S3 = 3 xi^2 - 2 xi^3          S4 = l (-xi^2 + xi^3)

A material point has ``xi_dot = (1 - xi) v / l``, ``l_dot = v``, so
``r_dot = S e_dot + S_dot e`` and ``r_ddot = S e_ddot + 2 S_dot e_dot + S_ddot e``.
D'Alembert over the current domain gives ``M e_ddot = Q_m + Q_e + Q_ext`` with

    M     = int rhoA S^T S dx
    Q_m   = -int rhoA S^T (2 S_dot e_dot + S_ddot e) dx
    Q_e   = -int [ N (d eps/de)^T + (EJ/2) d(kappa^2)/de ] dx
    Q_ext = int rhoA S^T a_orb(r, r_dot) dx

Choices made here (physics.md asks to state them):

* strain: engineering strain ``eps = |r'| - 1``, so ``N = EA eps + c eps_dot`` is the
  axial force of the material law directly; ``eps_dot`` is the material strain rate
  ``t . d(r')/dt`` at fixed ``x`` (includes the ALE term through ``xi(t), l(t)``);
* bending: energy ``(EJ/2) int k^2 dx`` with the regular bending measure
  ``k^2 = |r' x r''|^2 = A B - C^2`` (``A = r'.r'``, ``B = r''.r''``, ``C = r'.r''``),
  which is the geometric ``kappa^2 = |r' x r''|^2 / |r'|^6`` of physics.md times
  ``|r'|^6 = (1 + eps)^6``: the two agree to ``6 eps`` relative (below 1e-3 at the
  largest taut strains here), but ``kappa`` is singular where a slack element is
  compressed towards ``|r'| = 0`` (the slack excess of an element shows as axial
  compression; with ``1 / A^3`` Newton failed there), while ``k^2`` is a polynomial
  in ``e``, smooth everywhere (physics.md "Slack");
* material law ``N(u)``, ``u = EA eps + c eps_dot``: ``symmetric`` ``N = u``;
  ``tension_only`` ``N = max(0, u)`` with the kink replaced by the C1 quadratic
  ``(u + h)^2 / (4 h)`` on ``|u| < h``, ``h = EA * slack_smoothing_strain``;
  ``N = 0`` exactly for ``u <= -h`` (that is slack); ``tension_only_gated``
  ``N = G(eps) max(0, u)`` with ``G`` a C1 step from 0 to 1 over
  ``|eps| < slack_smoothing_strain``: a tether whose elastic strain is negative is
  slack whatever its strain rate (with plain ``tension_only`` a slack tether being
  straightened carries ``c eps_dot``, which matters for a strongly damped tether);
* Gauss–Legendre quadrature on ``xi`` in [0, 1]; 4 points integrate the mass matrix
  and the ``hill`` forces exactly (degree 6 integrands), the default is 5.

The material law and the elastic force of one point are in
:mod:`tss_dynamics.element_elastic`, the fast path of the constant-length elements in
:mod:`tss_dynamics.element_constant`.  Every kernel returns the element's inertial force ``M e_ddot``, its remaining
generalised force ``f = -(Q_m + Q_e + Q_ext)`` and, when asked, the exact Jacobian
``cM M + cK df/de + cC df/de_dot`` that Newton needs in HHT-alpha.
"""

from __future__ import annotations

import math

import numpy as np
from tss_dynamics.jit import njit

from tss_dynamics.element_constant import constant_element_kernel, constant_tables
from tss_dynamics.element_elastic import (LAW_CODES, axial_energy_density, bending_rows,
                                         elastic_point, material)
from tss_dynamics.element_shape import rates_rows, shape_rows
from tss_dynamics.kernel_inputs import (M_AR, M_AV, TI_AXIAL, TI_BENDING, TI_LAW, TP_EA, TP_EJ,
                                        TP_HW, TP_RHOA, V_A1, V_A1D, V_ACC, V_ACCM, V_B1, V_FA,
                                        V_R, V_RD, W_G, W_GD, W_GDD, W_P, W_S, W_SD, W_SDD,
                                        ConstantTables, ElementOut, ElementScratch, Field,
                                        TetherParams, Vectors, Weights)
from tss_dynamics.orbit import field_rows


def gauss_legendre_01(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Legendre points and weights on [0, 1].

    Parameters
    ----------
    n : int
        Number of points (2..10); exact for polynomials of degree ``2 n - 1``.

    Returns
    -------
    (xi, w) : ndarray, ndarray
        Points in (0, 1) and weights summing to 1.
    """
    if not 1 <= int(n) <= 20:
        raise ValueError(f"gauss_points must be between 1 and 20, got {n}")
    x, w = np.polynomial.legendre.leggauss(int(n))
    return 0.5 * (x + 1.0), 0.5 * w


def tether_parameters(settings) -> tuple[np.ndarray, np.ndarray]:
    """Kernel parameter vectors of a tether from its settings.

    Parameters
    ----------
    settings : tss_common.scenario.TetherSettings
        Diameter d [m], density rho [kg/m^3], Young's modulus E [Pa], damping c [N s],
        ``bending``, ``material_law``, ``slack_smoothing_strain`` and ``tension_ignored``.

    Returns
    -------
    tp : ndarray
        ``[rhoA (kg/m), EA (N), c (N s), EJ (N m^2), h (N)]`` with ``A = pi d^2 / 4``,
        ``J = pi d^4 / 64`` (solid circular section) and ``h = EA * smoothing strain``
        the half-width of the smoothed tension-only kink.
    ti : ndarray of int
        ``[law, axial on, bending on]``.  ``tension_ignored`` switches every tether
        force off, axial (elastic and damping) and bending (paper Sec. 5.1.1: the
        tether is then passive mass); otherwise bending follows ``bending``.
    """
    if settings.material_law not in LAW_CODES:
        raise ValueError(f"unknown material law {settings.material_law!r}; "
                         f"choose one of {sorted(LAW_CODES)}")
    d = float(settings.diameter_m)
    area = settings.area_m2
    inertia = math.pi * d ** 4 / 64.0
    ea = float(settings.youngs_modulus_pa) * area
    ej = float(settings.youngs_modulus_pa) * inertia if settings.bending else 0.0
    tp = np.array([float(settings.density_kg_m3) * area, ea, float(settings.damping_n_s), ej,
                   ea * float(settings.slack_smoothing_strain)])
    forces_on = not settings.tension_ignored
    ti = np.array([LAW_CODES[settings.material_law], 1 if forces_on else 0,
                   1 if (forces_on and settings.bending and ej > 0.0) else 0], dtype=np.int64)
    return tp, ti



@njit(cache=True)
def element_workspace():
    """Scratch rows of the element kernels (:class:`~tss_dynamics.kernel_inputs.ElementScratch`).

    Allocated once per assembly so that the hot loops allocate nothing and create no
    array views.
    """
    return ElementScratch(np.empty((10, 4)), np.empty((12, 3)), np.empty((7, 3, 3)),
                          np.empty((6, 6)), np.empty((6, 12)))


@njit(cache=True)
def element_kernel(vec, b, l, v, vd, tether, field, wts, want_jac, scr, out):
    """Generalised forces and Jacobian of one ANCF-ALE element (physics.md §3).

    Parameters
    ----------
    vec : Vectors
        ``(q, qd, qdd)``, holding the element's nodal coordinates ``e = [r_a, r_a', r_b, r_b']``
        [m, -] from index ``b`` on, their rates and second rates.
    b : int
        Offset of the element in ``q``.
    l : float
        Current element length ``x2 - x1`` [m].
    v, vd : float
        ``-x1_dot`` [m/s] and ``-x1_ddot`` [m/s^2]; zero for constant-length elements.
    tether : TetherParams
        ``tp, ti`` from :func:`tether_parameters`, Gauss points and weights on [0, 1].
    field : Field
        Orbit field code and parameters (:func:`tss_dynamics.orbit.field_rows`).
    wts : Weights
        Jacobian weights: ``jac = cM M + cK df/de + cC df/de_dot``.
    want_jac : bool
        Compute ``jac``.
    scr : ElementScratch
        Scratch (:func:`element_workspace`).
    out : ElementOut
        Outputs: inertial force ``M e_ddot`` (12) [N], ``f = -(Q_m + Q_e + Q_ext)``
        (12) [N], ``jac`` (12 x 12, if ``want_jac``) and the axial force ``N`` at the
        Gauss points [N].
    """
    q, qd, qdd = vec
    tp, ti, gx, gw = tether
    fcode, fpar = field
    cM, cK, cC, _ = wts
    w4, v3, m3, h6, x6 = scr
    fin, fout, jac, ngp = out
    rhoA = tp[TP_RHOA]
    mat = material(tp, ti)
    ale = v != 0.0 or vd != 0.0
    for i in range(12):
        fin[i] = 0.0
        fout[i] = 0.0
    if want_jac:
        for i in range(12):
            for j in range(12):
                jac[i, j] = 0.0
    for gq in range(gx.shape[0]):
        xi = gx[gq]
        dx = l * gw[gq]
        shape_rows(xi, l, w4)
        rates_rows(xi, l, v, vd, w4)
        for r_ in (V_R, V_RD, V_ACC, V_ACCM, V_A1, V_A1D, V_B1):
            for i in range(3):
                v3[r_, i] = 0.0
        for k in range(4):
            s = w4[W_S, k]
            sd = w4[W_SD, k]
            sdd = w4[W_SDD, k]
            g = w4[W_G, k]
            gd = w4[W_GD, k]
            p = w4[W_P, k]
            for i in range(3):
                ek = q[b + 3 * k + i]
                edk = qd[b + 3 * k + i]
                v3[V_R, i] += s * ek
                v3[V_RD, i] += s * edk + sd * ek
                v3[V_ACC, i] += s * qdd[b + 3 * k + i]
                v3[V_ACCM, i] += 2.0 * sd * edk + sdd * ek
                v3[V_A1, i] += g * ek
                v3[V_A1D, i] += g * edk + gd * ek
                v3[V_B1, i] += p * ek
        field_rows(fcode, fpar, v3, V_R, V_RD, V_FA, m3, M_AR, M_AV)
        m = rhoA * dx
        for k in range(4):
            ms = m * w4[W_S, k]
            for i in range(3):
                fin[3 * k + i] += ms * v3[V_ACC, i]
                fout[3 * k + i] += ms * (v3[V_ACCM, i] - v3[V_FA, i])
        ngp[gq] = elastic_point(w4, v3, m3, h6, x6, dx, mat, cK, cC, want_jac, ale, fout,
                                jac)
        if not want_jac:
            continue
        # inertia (mass, mass flow) and field terms: rhoA S_k [ ... ] S_m
        for k in range(4):
            cm_s = m * w4[W_S, k]
            for mm in range(4):
                sm = w4[W_S, mm]
                sdm = w4[W_SD, mm]
                sc = cm_s * (cM * sm + cK * w4[W_SDD, mm] + cC * 2.0 * sdm)
                ck = cm_s * cK * sm
                ckd = cm_s * (cK * sdm + cC * sm)
                for i in range(3):
                    jac[3 * k + i, 3 * mm + i] += sc
                    for j in range(3):
                        jac[3 * k + i, 3 * mm + j] -= ck * m3[M_AR, i, j] + ckd * m3[M_AV, i, j]


@njit(cache=True)
def element_integrals(e, ed, l, v, tether, field, out):
    """Mass, momentum and energies of one element (for checks and the Jacobi integral).

    Parameters
    ----------
    e, ed : ndarray, shape (12,)
        Nodal coordinates and rates.
    l, v : float
        Element length [m] and ``-x1_dot`` [m/s].
    tether : TetherParams
        As in :func:`element_kernel`.
    field : Field
        Orbit field; the potential is that of the ``hill`` field (physics.md §1),
        ``-(3/2) w^2 z^2 + (1/2) w^2 y^2`` per unit mass, and 0 for other fields.
    out : ndarray, shape (8,)
        Output ``[mass (kg), px, py, pz (kg m/s), kinetic (J), strain (J, c = 0),
        bending (J), hill potential (J)]``; momentum and kinetic energy use the
        material velocity ``S e_dot + S_dot e``.
    """
    tp, ti, gx, gw = tether
    fcode, fpar = field
    w4 = np.zeros((10, 4))
    v3 = np.zeros((12, 3))
    m3 = np.zeros((7, 3, 3))
    for i in range(8):
        out[i] = 0.0
    w2 = fpar[0] * fpar[0]
    for gq in range(gx.shape[0]):
        dx = l * gw[gq]
        shape_rows(gx[gq], l, w4)
        rates_rows(gx[gq], l, v, 0.0, w4)
        for r_ in (V_R, V_RD, V_A1, V_B1):
            for i in range(3):
                v3[r_, i] = 0.0
        for k in range(4):
            for i in range(3):
                ek = e[3 * k + i]
                v3[V_R, i] += w4[W_S, k] * ek
                v3[V_RD, i] += w4[W_S, k] * ed[3 * k + i] + w4[W_SD, k] * ek
                v3[V_A1, i] += w4[W_G, k] * ek
                v3[V_B1, i] += w4[W_P, k] * ek
        m = tp[TP_RHOA] * dx
        out[0] += m
        vv = 0.0
        for i in range(3):
            out[1 + i] += m * v3[V_RD, i]
            vv += v3[V_RD, i] * v3[V_RD, i]
        out[4] += 0.5 * m * vv
        if fcode == 0:
            out[7] += m * (-1.5 * w2 * v3[V_R, 2] ** 2 + 0.5 * w2 * v3[V_R, 1] ** 2)
        if ti[TI_AXIAL] != 0:
            an = math.sqrt(v3[V_A1, 0] ** 2 + v3[V_A1, 1] ** 2 + v3[V_A1, 2] ** 2)
            out[5] += dx * axial_energy_density(tp[TP_EA] * (an - 1.0), ti[TI_LAW], tp[TP_HW],
                                                tp[TP_EA])
        if ti[TI_BENDING] != 0:
            out[6] += 0.5 * tp[TP_EJ] * dx * bending_rows(v3, m3, False)


@njit(cache=True)
def interpolate_node(vec, b, l, v, vd, xi, out):
    """Position, slope and their material rates at ``xi`` of an element.

    Used to insert a node inside the winch element; the new node is material, so its
    rates are the material derivatives ``r_dot = S e_dot + S_dot e``,
    ``r_ddot = S e_ddot + 2 S_dot e_dot + S_ddot e`` and the same for ``r' = g e``
    (physics.md §3).

    Parameters
    ----------
    vec : Vectors
        ``(q, qd, qdd)`` holding the element's coordinates from index ``b`` on.
    b : int
    l, v, vd : float
        Element length [m], pay-out velocity [m/s] and its rate [m/s^2].
    xi : float
        Element coordinate of the new node.
    out : ndarray, shape (3, 6)
        Output rows: ``[r, r']``, their rates, their second rates.
    """
    q, qd, qdd = vec
    w4 = np.zeros((10, 4))
    shape_rows(xi, l, w4)
    rates_rows(xi, l, v, vd, w4)
    for i in range(6):
        out[0, i] = 0.0
        out[1, i] = 0.0
        out[2, i] = 0.0
    for k in range(4):
        s = w4[W_S, k]
        sd = w4[W_SD, k]
        sdd = w4[W_SDD, k]
        g = w4[W_G, k]
        gd = w4[W_GD, k]
        gdd = w4[W_GDD, k]
        for i in range(3):
            x0 = q[b + 3 * k + i]
            x1 = qd[b + 3 * k + i]
            x2 = qdd[b + 3 * k + i]
            out[0, i] += s * x0
            out[0, 3 + i] += g * x0
            out[1, i] += s * x1 + sd * x0
            out[1, 3 + i] += g * x1 + gd * x0
            out[2, i] += s * x2 + 2.0 * sd * x1 + sdd * x0
            out[2, 3 + i] += g * x2 + 2.0 * gd * x1 + gdd * x0


def element_forces(e, ed, edd, l, v, vd, tp, ti, gx, gw, fcode, fpar,
                   cM=1.0, cK=0.0, cC=0.0, want_jac=True, fast=False):
    """Python access to the element kernels (tests, diagnostics).

    Parameters
    ----------
    e, ed, edd : array_like, shape (12,)
        Nodal coordinates [m, -], rates and second rates.
    l, v, vd : float
        Length [m], pay-out velocity [m/s] and its rate [m/s^2].
    tp, ti, gx, gw, fcode, fpar :
        See :func:`element_kernel`.
    cM, cK, cC : float
        Jacobian weights.
    want_jac : bool
    fast : bool
        Use :func:`constant_element_kernel` (requires ``v = vd = 0`` and an affine field).

    Returns
    -------
    dict
        ``inertia`` = M e_ddot, ``force`` = -(Q_m + Q_e + Q_ext) [N], ``jacobian``
        (12 x 12) and ``axial_force`` at the Gauss points [N].
    """
    q = np.asarray(e, float).copy()
    qd = np.asarray(ed, float).copy()
    qdd = np.asarray(edd, float).copy()
    fin = np.zeros(12)
    fout = np.zeros(12)
    jac = np.zeros((12, 12))
    ngp = np.zeros(len(gx))
    scr = element_workspace()
    tether = TetherParams(tp, ti, gx, gw)
    field = Field(int(fcode), fpar)
    wts = Weights(float(cM), float(cK), float(cC), 1.0)
    out = ElementOut(fin, fout, jac, ngp)
    if fast:
        if v != 0.0 or vd != 0.0:
            raise ValueError("the constant-element kernel needs v = vd = 0")
        tables = ConstantTables(np.zeros((len(gx), 3, 4)), np.zeros((5, 4)), np.zeros((12, 12)))
        if not constant_tables(float(l), tether, field, wts, tables):
            raise ValueError("the constant-element kernel needs an affine field")
        constant_element_kernel(Vectors(q, qd, qdd), 0, float(l), tether, field, tables, wts,
                                bool(want_jac), scr, out)
    else:
        element_kernel(Vectors(q, qd, qdd), 0, float(l), float(v), float(vd), tether, field,
                       wts, bool(want_jac), scr, out)
    return {"inertia": fin, "force": fout, "jacobian": jac, "axial_force": ngp}


def mass_matrix(l, rhoA, gauss_points=5):
    """Consistent mass matrix ``M = int rhoA S^T S dx`` of an element (12 x 12) [kg, kg m].

    Parameters
    ----------
    l : float
        Element length [m] (> 0).
    rhoA : float
        Mass per unit length [kg/m].
    gauss_points : int
        Quadrature points (4 or more integrate it exactly).
    """
    if not l > 0.0:
        raise ValueError(f"element length must be positive, got {l} m")
    gx, gw = gauss_legendre_01(gauss_points)
    m4 = np.zeros((4, 4))
    w4 = np.zeros((10, 4))
    for xi, w in zip(gx, gw):
        shape_rows(float(xi), float(l), w4)
        m4 += rhoA * l * w * np.outer(w4[W_S], w4[W_S])
    return np.kron(m4, np.eye(3))
