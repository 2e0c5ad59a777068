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

Every kernel returns the element's inertial force ``M e_ddot``, its remaining
generalised force ``f = -(Q_m + Q_e + Q_ext)`` and, when asked, the exact Jacobian
``cM M + cK df/de + cC df/de_dot`` that Newton needs in HHT-alpha.
"""

from __future__ import annotations

import math

import numpy as np
from tss_dynamics.jit import njit

from tss_dynamics.orbit import field_rows

LAW_SYMMETRIC = 0
LAW_TENSION_ONLY = 1
LAW_TENSION_ONLY_GATED = 2
LAW_CODES = {"symmetric": LAW_SYMMETRIC, "tension_only": LAW_TENSION_ONLY,
             "tension_only_gated": LAW_TENSION_ONLY_GATED}

# Tether parameter vector layout (float array ``tp``) used by all kernels.
TP_RHOA, TP_EA, TP_C, TP_EJ, TP_HW = 0, 1, 2, 3, 4
# Tether integer flags (int array ``ti``).
TI_LAW, TI_AXIAL, TI_BENDING = 0, 1, 2

# Rows of the scratch arrays (see element_workspace): 4-vectors per shape function,
_S, _SX, _SXX, _SXXX, _SD, _SDD, _G, _GD, _GDD, _P = range(10)
# 3-vectors,
_R, _RD, _ACC, _ACCM, _A1, _A1D, _B1, _FA, _T, _WV, _GBA, _GBB = range(12)
# 3 x 3 matrices.
_AR, _AV, _K1, _K2, _HAA, _HAB, _HBB = range(7)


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



def element_workspace(n_gauss: int = 10):
    """Scratch arrays of the element kernels ``(w4, v3, m3, h6, x6, fe, je, ng)``.

    Allocated once per assembly so that the hot loops allocate nothing and create no
    array views.
    """
    return (np.empty((10, 4)), np.empty((12, 3)), np.empty((7, 3, 3)), np.empty((6, 6)),
            np.empty((6, 12)), np.empty(12), np.empty((12, 12)), np.empty(max(n_gauss, 1)))


@njit(cache=True)
def _shape_rows(xi, l, w4):
    """Hermite shape functions ``S_k`` and their ``xi`` derivatives (physics.md §3)
    into rows ``_S``, ``_SX``, ``_SXX``, ``_SXXX`` of ``w4``; ``l`` scales S2, S4 [m]."""
    x2 = xi * xi
    x3 = x2 * xi
    w4[_S, 0] = 1.0 - 3.0 * x2 + 2.0 * x3
    w4[_S, 1] = l * (xi - 2.0 * x2 + x3)
    w4[_S, 2] = 3.0 * x2 - 2.0 * x3
    w4[_S, 3] = l * (-x2 + x3)
    w4[_SX, 0] = -6.0 * xi + 6.0 * x2
    w4[_SX, 1] = l * (1.0 - 4.0 * xi + 3.0 * x2)
    w4[_SX, 2] = 6.0 * xi - 6.0 * x2
    w4[_SX, 3] = l * (-2.0 * xi + 3.0 * x2)
    w4[_SXX, 0] = -6.0 + 12.0 * xi
    w4[_SXX, 1] = l * (-4.0 + 6.0 * xi)
    w4[_SXX, 2] = 6.0 - 12.0 * xi
    w4[_SXX, 3] = l * (-2.0 + 6.0 * xi)
    w4[_SXXX, 0] = 12.0
    w4[_SXXX, 1] = 6.0 * l
    w4[_SXXX, 2] = -12.0
    w4[_SXXX, 3] = 6.0 * l


@njit(cache=True)
def _rates_rows(xi, l, v, vd, w4):
    """Total time derivatives of the shape functions at a material point (physics.md §3).

    A material point (fixed ``x``) has ``xi_dot = (1 - xi) v / l``,
    ``xi_ddot = (1 - xi) (v_dot / l - 2 v^2 / l^2)`` and ``l_dot = v``
    (``v = -x1_dot`` [m/s], ``vd`` its rate [m/s^2]).  From rows ``_S .. _SXXX`` of
    ``w4`` it fills ``_SD``, ``_SDD`` (``r_dot = S e_dot + S_dot e``), ``_G = dS/dx``
    (``r' = G e``), its material rates ``_GD``, ``_GDD`` and ``_P = d2S/dx2``.
    """
    xid = (1.0 - xi) * v / l
    xidd = (1.0 - xi) * (vd / l - 2.0 * v * v / (l * l))
    il = 1.0 / l
    for k in range(4):
        s = w4[_S, k]
        sx = w4[_SX, k]
        sxx = w4[_SXX, k]
        sxxx = w4[_SXXX, k]
        if k % 2 == 1:
            # S_k = l h_k(xi): dS/dl = h_k, d(dS/dxi)/dl = h_k'; g_k = h_k'(xi)
            hk = s * il
            hkx = sx * il
            w4[_SD, k] = sx * xid + hk * v
            w4[_SDD, k] = sxx * xid * xid + 2.0 * hkx * v * xid + sx * xidd + hk * vd
            w4[_G, k] = sx * il
            w4[_GD, k] = sxx * il * xid
            w4[_GDD, k] = sxxx * il * xid * xid + sxx * il * xidd
        else:
            w4[_SD, k] = sx * xid
            w4[_SDD, k] = sxx * xid * xid + sx * xidd
            w4[_G, k] = sx * il
            w4[_GD, k] = sxx * il * xid - sx * v * il * il
            w4[_GDD, k] = (sxxx * il * xid * xid + sxx * (xidd * il - 2.0 * xid * v * il * il)
                           - sx * (vd * il * il - 2.0 * v * v * il * il * il))
        w4[_P, k] = sxx * il * il


def shape_functions(xi: float, l: float, v: float = 0.0, vd: float = 0.0) -> dict:
    """Shape functions of the element and their derivatives at ``xi`` (tests, plots).

    Parameters
    ----------
    xi : float
        Element coordinate in [0, 1].
    l : float
        Element length [m].
    v, vd : float
        Pay-out velocity [m/s] and its rate [m/s^2] for the material rates.

    Returns
    -------
    dict of ndarray (4,)
        ``S``, ``S_xi``, ``S_xixi``, ``S_dot``, ``S_ddot``, ``dS/dx`` (``g``),
        ``g_dot``, ``g_ddot`` and ``d2S/dx2`` (``p``).
    """
    w4 = np.zeros((10, 4))
    _shape_rows(float(xi), float(l), w4)
    _rates_rows(float(xi), float(l), float(v), float(vd), w4)
    return {"S": w4[_S].copy(), "S_xi": w4[_SX].copy(), "S_xixi": w4[_SXX].copy(),
            "S_dot": w4[_SD].copy(), "S_ddot": w4[_SDD].copy(), "g": w4[_G].copy(),
            "g_dot": w4[_GD].copy(), "g_ddot": w4[_GDD].copy(), "p": w4[_P].copy()}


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
def _bending_rows(v3, m3, want_hess):
    """Gradient and Hessian of the bending measure ``f = k^2 = A B - C^2`` w.r.t. ``a = r'``
    and ``b = r''`` (``A = a.a``, ``B = b.b``, ``C = a.b``; physics.md §3).

    Reads rows ``_A1``, ``_B1`` of ``v3``; writes ``df/da``, ``df/db`` to ``_GBA``,
    ``_GBB`` and, if ``want_hess``, ``d2f/da2``, ``d2f/da db``, ``d2f/db2`` to
    ``m3[_HAA]``, ``m3[_HAB]``, ``m3[_HBB]``.  Returns ``f`` [1/m^2].
    """
    A = 0.0
    B = 0.0
    C = 0.0
    for i in range(3):
        A += v3[_A1, i] * v3[_A1, i]
        B += v3[_B1, i] * v3[_B1, i]
        C += v3[_A1, i] * v3[_B1, i]
    f = A * B - C * C
    fA = B
    fB = A
    fC = -2.0 * C
    for i in range(3):
        v3[_GBA, i] = 2.0 * v3[_A1, i] * fA + v3[_B1, i] * fC
        v3[_GBB, i] = 2.0 * v3[_B1, i] * fB + v3[_A1, i] * fC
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
        ai = v3[_A1, i]
        bi = v3[_B1, i]
        for j in range(3):
            aj = v3[_A1, j]
            bj = v3[_B1, j]
            m3[_HAA, i, j] = 4.0 * fAA * ai * aj + 2.0 * fAC * (ai * bj + bi * aj) + fCC * bi * bj
            m3[_HAB, i, j] = 4.0 * fAB * ai * bj + 2.0 * fAC * ai * aj + fCC * bi * aj
            m3[_HBB, i, j] = fCC * ai * aj
        m3[_HAA, i, i] += 2.0 * fA
        m3[_HBB, i, i] += 2.0 * fB
        m3[_HAB, i, i] += fC
    return f


def bending_measure(a, b) -> tuple[float, np.ndarray, np.ndarray]:
    """The bending measure ``f = |a x b|^2`` of one point (physics.md §3) and its
    gradients ``df/da``, ``df/db``, computed by the kernels' own :func:`_bending_rows`.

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
    v3 = np.zeros((_GBB + 1, 3))
    m3 = np.zeros((7, 3, 3))
    v3[_A1] = np.asarray(a, dtype=float)
    v3[_B1] = np.asarray(b, dtype=float)
    f = _bending_rows(v3, m3, True)
    return float(f), v3[_GBA].copy(), v3[_GBB].copy()


@njit(cache=True, inline="always")
def _elastic_scalar(ax, ay, az, adx, ady, adz, bx, by, bz, EA, cd, EJ, law, hw, axial, bend):
    """Visco-elastic stress resultants of one point in scalar form (the residual's hot path).

    With ``a = r'``, ``a_dot = d(r')/dt``, ``b = r''`` returns
    ``(N, dN/du, Ne, |a|, fa (3), fb (3))`` where the generalised force of the point is
    ``g_k fa + p_k fb`` per unit length: ``fa = N t + (EJ/2) df/da``,
    ``fb = (EJ/2) df/db``, ``f = k^2 = A B - C^2`` (module docstring).
    """
    N = 0.0
    Np = 0.0
    an = math.sqrt(ax * ax + ay * ay + az * az)
    fax = 0.0
    fay = 0.0
    faz = 0.0
    fbx = 0.0
    fby = 0.0
    fbz = 0.0
    if axial and an > 0.0:
        ia = 1.0 / an
        tx = ax * ia
        ty = ay * ia
        tz = az * ia
        u = EA * (an - 1.0) + cd * (tx * adx + ty * ady + tz * adz)
        if law == LAW_TENSION_ONLY_GATED:
            M, Mp = axial_law(u, LAW_TENSION_ONLY, hw)
            G, Gp = strain_gate(an - 1.0, hw / EA if EA > 0.0 else 1e-300)
            N = G * M
            Np = G * Mp
            Ne = Gp * M
        else:
            N, Np = axial_law(u, law, hw)
        fax = N * tx
        fay = N * ty
        faz = N * tz
    if bend:
        A = ax * ax + ay * ay + az * az
        B = bx * bx + by * by + bz * bz
        C = ax * bx + ay * by + az * bz
        hb = 0.5 * EJ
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
def _elastic_point(w4, v3, m3, h6, x6, dx, tp, ti, cK, cC, want_jac, ale, fe, je):
    """Visco-elastic force (axial and bending) of one Gauss point and its Jacobian.

    Uses rows ``_G``, ``_GD``, ``_P`` of ``w4`` and ``_A1 = r'``, ``_A1D = d(r')/dt``,
    ``_B1 = r''`` of ``v3``; adds ``dx [N g_k t + (EJ/2)(g_k df/da + p_k df/db)]`` to
    ``fe`` and, if ``want_jac``, ``cK d/de + cC d/de_dot`` of it to ``je`` through the
    6 x 6 Hessian ``h6`` in ``(r', r'')`` (``je += dx G^T h6 G``, ``G = [g I; p I]``).
    ``ale`` adds the term of the ALE strain rate ``g_dot e`` (winch element only).
    Returns the axial force ``N`` [N].
    """
    EA = tp[1]
    cd = tp[2]
    EJ = tp[3]
    ax = v3[_A1, 0]
    ay = v3[_A1, 1]
    az = v3[_A1, 2]
    N, Np, Ne, an, fax, fay, faz, fbx, fby, fbz = _elastic_scalar(
        ax, ay, az, v3[_A1D, 0], v3[_A1D, 1], v3[_A1D, 2], v3[_B1, 0], v3[_B1, 1], v3[_B1, 2],
        EA, cd, EJ, ti[0], tp[4], ti[1] != 0, ti[2] != 0)
    for k in range(4):
        gk = dx * w4[_G, k]
        pk = dx * w4[_P, k]
        fe[3 * k] += gk * fax + pk * fbx
        fe[3 * k + 1] += gk * fay + pk * fby
        fe[3 * k + 2] += gk * faz + pk * fbz
    if not want_jac:
        return N
    axial = ti[1] != 0 and an > 0.0
    bend = ti[2] != 0
    if axial:
        for i in range(3):
            v3[_T, i] = v3[_A1, i] / an
    if bend:
        _bending_rows(v3, m3, True)
    if not want_jac or not (bend or (axial and (N != 0.0 or Np != 0.0 or Ne != 0.0))):
        return N
    for i in range(6):
        for j in range(6):
            h6[i, j] = 0.0
    if axial:
        td = v3[_T, 0] * v3[_A1D, 0] + v3[_T, 1] * v3[_A1D, 1] + v3[_T, 2] * v3[_A1D, 2]
        for i in range(3):
            v3[_WV, i] = (v3[_A1D, i] - td * v3[_T, i]) / an
        for i in range(3):
            ti_ = v3[_T, i]
            for j in range(3):
                pij = (1.0 if i == j else 0.0) - ti_ * v3[_T, j]
                k2 = Np * cd * ti_ * v3[_T, j]
                m3[_K2, i, j] = k2
                # cK (N P/|a| + (N' EA + Ne) t t + N' c t w^T) + cC N' c t t
                h6[i, j] = (cK * (N * pij / an + (Np * EA + Ne) * ti_ * v3[_T, j]
                                  + Np * cd * ti_ * v3[_WV, j]) + cC * k2)
    if bend:
        hb = 0.5 * EJ * cK
        for i in range(3):
            for j in range(3):
                h6[i, j] += hb * m3[_HAA, i, j]
                h6[i, 3 + j] = hb * m3[_HAB, i, j]
                h6[3 + i, j] = hb * m3[_HAB, j, i]
                h6[3 + i, 3 + j] = hb * m3[_HBB, i, j]
    # x6 = h6 G (6 x 12), then je += dx G^T x6
    for k in range(4):
        gk = w4[_G, k]
        pk = w4[_P, k]
        for j in range(3):
            col = 3 * k + j
            for r in range(6):
                x6[r, col] = h6[r, j] * gk + h6[r, 3 + j] * pk
    for k in range(4):
        gk = dx * w4[_G, k]
        pk = dx * w4[_P, k]
        for i in range(3):
            row = 3 * k + i
            for col in range(12):
                je[row, col] += gk * x6[i, col] + pk * x6[3 + i, col]
    if ale and axial:
        # d(eps_dot)/de also has g_dot_m t: je_km += dx cK g_k g_dot_m K2
        for k in range(4):
            for mm in range(4):
                c = dx * cK * w4[_G, k] * w4[_GD, mm]
                if c != 0.0:
                    for i in range(3):
                        for j in range(3):
                            je[3 * k + i, 3 * mm + j] += c * m3[_K2, i, j]
    return N


@njit(cache=True)
def element_kernel(q, qd, qdd, b, l, v, vd, tp, ti, gx, gw, fcode, fpar,
                   cM, cK, cC, want_jac, w4, v3, m3, h6, x6, fin, fout, jac, ngp):
    """Generalised forces and Jacobian of one ANCF-ALE element (physics.md §3).

    Parameters
    ----------
    q, qd, qdd : ndarray
        Vectors holding the element's nodal coordinates ``e = [r_a, r_a', r_b, r_b']``
        [m, -] from index ``b`` on, their rates and second rates.
    b : int
        Offset of the element in ``q``.
    l : float
        Current element length ``x2 - x1`` [m].
    v, vd : float
        ``-x1_dot`` [m/s] and ``-x1_ddot`` [m/s^2]; zero for constant-length elements.
    tp, ti : ndarray
        From :func:`tether_parameters`.
    gx, gw : ndarray
        Gauss points and weights on [0, 1].
    fcode, fpar :
        Orbit field code and parameters (:func:`tss_dynamics.orbit.field_rows`).
    cM, cK, cC : float
        Jacobian weights: ``jac = cM M + cK df/de + cC df/de_dot``.
    want_jac : bool
        Compute ``jac``.
    w4, v3, m3, h6, x6 : ndarray
        Scratch (:func:`element_workspace`).
    fin : ndarray, shape (12,)
        Output: inertial force ``M e_ddot`` [N].
    fout : ndarray, shape (12,)
        Output: ``f = -(Q_m + Q_e + Q_ext)`` [N].
    jac : ndarray, shape (12, 12)
        Output (if ``want_jac``).
    ngp : ndarray, shape (n_gauss,)
        Output: axial force ``N`` at the Gauss points [N].
    """
    rhoA = tp[0]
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
        _shape_rows(xi, l, w4)
        _rates_rows(xi, l, v, vd, w4)
        for r_ in (_R, _RD, _ACC, _ACCM, _A1, _A1D, _B1):
            for i in range(3):
                v3[r_, i] = 0.0
        for k in range(4):
            s = w4[_S, k]
            sd = w4[_SD, k]
            sdd = w4[_SDD, k]
            g = w4[_G, k]
            gd = w4[_GD, k]
            p = w4[_P, k]
            for i in range(3):
                ek = q[b + 3 * k + i]
                edk = qd[b + 3 * k + i]
                v3[_R, i] += s * ek
                v3[_RD, i] += s * edk + sd * ek
                v3[_ACC, i] += s * qdd[b + 3 * k + i]
                v3[_ACCM, i] += 2.0 * sd * edk + sdd * ek
                v3[_A1, i] += g * ek
                v3[_A1D, i] += g * edk + gd * ek
                v3[_B1, i] += p * ek
        field_rows(fcode, fpar, v3, _R, _RD, _FA, m3, _AR, _AV)
        m = rhoA * dx
        for k in range(4):
            ms = m * w4[_S, k]
            for i in range(3):
                fin[3 * k + i] += ms * v3[_ACC, i]
                fout[3 * k + i] += ms * (v3[_ACCM, i] - v3[_FA, i])
        ngp[gq] = _elastic_point(w4, v3, m3, h6, x6, dx, tp, ti, cK, cC, want_jac, ale,
                                 fout, jac)
        if not want_jac:
            continue
        # inertia (mass, mass flow) and field terms: rhoA S_k [ ... ] S_m
        for k in range(4):
            cm_s = m * w4[_S, k]
            for mm in range(4):
                sm = w4[_S, mm]
                sdm = w4[_SD, mm]
                sc = cm_s * (cM * sm + cK * w4[_SDD, mm] + cC * 2.0 * sdm)
                ck = cm_s * cK * sm
                ckd = cm_s * (cK * sdm + cC * sm)
                for i in range(3):
                    jac[3 * k + i, 3 * mm + i] += sc
                    for j in range(3):
                        jac[3 * k + i, 3 * mm + j] -= ck * m3[_AR, i, j] + ckd * m3[_AV, i, j]


@njit(cache=True)
def constant_tables(l, tp, gx, gw, fcode, fpar, cM, cK, cC, tab, m4, j0):
    """Precomputed data of the constant-length elements of length ``l`` (fast path).

    For the ``hill`` and ``uniform`` fields the orbital acceleration is affine,
    ``a = A_r r + A_v v + a_0`` with constant matrices, so mass and field terms of a
    constant-length element reduce to the 4 x 4 scalar matrix
    ``m4 = int rhoA s s^T dx`` (``M = m4 kron I``).

    Parameters
    ----------
    l : float
        Element length [m].
    tp, gx, gw, fcode, fpar :
        Tether, quadrature and orbit parameters.
    cM, cK, cC : float
        Jacobian weights.
    tab : ndarray, shape (n_gauss, 3, 4)
        Output: ``S``, ``g = dS/dx``, ``p = d2S/dx2`` at each Gauss point.
    m4 : ndarray, shape (5, 4)
        Output: rows 0-3 ``int rhoA s s^T dx`` [kg, kg m, kg m^2], row 4
        ``int rhoA s dx``.
    j0 : ndarray, shape (12, 12)
        Output: ``m4 kron (cM I - cK A_r - cC A_v)``.

    Returns
    -------
    bool
        False when the field is not affine (``two_body``): use :func:`element_kernel`.
    """
    if fcode == 1:
        return False
    w4 = np.zeros((10, 4))
    X = np.zeros((3, 3))
    J = np.zeros((2, 3, 3))
    field_rows(fcode, fpar, X, 0, 1, 2, J, 0, 1)
    for i in range(5):
        for j in range(4):
            m4[i, j] = 0.0
    for gq in range(gx.shape[0]):
        _shape_rows(gx[gq], l, w4)
        _rates_rows(gx[gq], l, 0.0, 0.0, w4)
        m = tp[0] * l * gw[gq]
        for k in range(4):
            tab[gq, 0, k] = w4[_S, k]
            tab[gq, 1, k] = w4[_G, k]
            tab[gq, 2, k] = w4[_P, k]
            m4[4, k] += m * w4[_S, k]
            for mm in range(4):
                m4[k, mm] += m * w4[_S, k] * w4[_S, mm]
    for k in range(4):
        for mm in range(4):
            for i in range(3):
                for j in range(3):
                    j0[3 * k + i, 3 * mm + j] = -m4[k, mm] * (cK * J[0, i, j] + cC * J[1, i, j])
                j0[3 * k + i, 3 * mm + i] += cM * m4[k, mm]
    return True


@njit(cache=True)
def constant_element_kernel(q, qd, qdd, b, tp, ti, gw, l, fcode, fpar, tab, m4, j0,
                            cK, cC, want_jac, w4, v3, m3, h6, x6, fin, fout, jac, ngp):
    """:func:`element_kernel` for a constant-length element in an affine field.

    Same outputs, from the tables of :func:`constant_tables` (``gw``: Gauss weights,
    ``l``: the element length [m]); the mass-flow terms vanish (``v = 0``).
    """
    X = v3  # rows _R (position), _RD (velocity), _FA (acceleration) reused per node
    for i in range(12):
        fin[i] = 0.0
        fout[i] = 0.0
    # inertia and field: fin_k = sum_m m4 e_ddot_m ; fout_k = -sum_m m4 (A_r e_m + A_v e_dot_m)
    # - (int rhoA s_k) a_0.  The field is affine: a(r, v) = a(0, 0) + A_r r + A_v v.
    for i in range(3):
        X[_R, i] = 0.0
        X[_RD, i] = 0.0
    field_rows(fcode, fpar, X, _R, _RD, _FA, m3, _AR, _AV)
    a0x = X[_FA, 0]
    a0y = X[_FA, 1]
    a0z = X[_FA, 2]
    for mm in range(4):
        for i in range(3):
            am = 0.0
            for j in range(3):
                am += m3[_AR, i, j] * q[b + 3 * mm + j] + m3[_AV, i, j] * qd[b + 3 * mm + j]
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
    EA = tp[1]
    cd = tp[2]
    EJ = tp[3]
    law = ti[0]
    hw = tp[4]
    axial = ti[1] != 0
    bend = ti[2] != 0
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
            N, Np, Ne, an, fax, fay, faz, fbx, fby, fbz = _elastic_scalar(
                ax, ay, az, adx, ady, adz, bx, by, bz, EA, cd, EJ, law, hw, axial, bend)
            for k in range(4):
                gk = dx * tab[gq, 1, k]
                pk = dx * tab[gq, 2, k]
                fout[3 * k] += gk * fax + pk * fbx
                fout[3 * k + 1] += gk * fay + pk * fby
                fout[3 * k + 2] += gk * faz + pk * fbz
            ngp[gq] = N
            continue
        for k in range(4):
            w4[_G, k] = tab[gq, 1, k]
            w4[_P, k] = tab[gq, 2, k]
            w4[_GD, k] = 0.0
        v3[_A1, 0] = ax
        v3[_A1, 1] = ay
        v3[_A1, 2] = az
        v3[_A1D, 0] = adx
        v3[_A1D, 1] = ady
        v3[_A1D, 2] = adz
        v3[_B1, 0] = bx
        v3[_B1, 1] = by
        v3[_B1, 2] = bz
        ngp[gq] = _elastic_point(w4, v3, m3, h6, x6, dx, tp, ti, cK, cC, want_jac, False,
                                 fout, jac)


@njit(cache=True)
def element_integrals(e, ed, l, v, tp, ti, gx, gw, fcode, fpar, out):
    """Mass, momentum and energies of one element (for checks and the Jacobi integral).

    Parameters
    ----------
    e, ed : ndarray, shape (12,)
        Nodal coordinates and rates.
    l, v : float
        Element length [m] and ``-x1_dot`` [m/s].
    tp, ti, gx, gw :
        As in :func:`element_kernel`.
    fcode, fpar :
        Orbit field; the potential is that of the ``hill`` field (physics.md §1),
        ``-(3/2) w^2 z^2 + (1/2) w^2 y^2`` per unit mass, and 0 for other fields.
    out : ndarray, shape (8,)
        Output ``[mass (kg), px, py, pz (kg m/s), kinetic (J), strain (J, c = 0),
        bending (J), hill potential (J)]``; momentum and kinetic energy use the
        material velocity ``S e_dot + S_dot e``.
    """
    w4 = np.zeros((10, 4))
    v3 = np.zeros((12, 3))
    m3 = np.zeros((7, 3, 3))
    for i in range(8):
        out[i] = 0.0
    w2 = fpar[0] * fpar[0]
    for gq in range(gx.shape[0]):
        dx = l * gw[gq]
        _shape_rows(gx[gq], l, w4)
        _rates_rows(gx[gq], l, v, 0.0, w4)
        for r_ in (_R, _RD, _A1, _B1):
            for i in range(3):
                v3[r_, i] = 0.0
        for k in range(4):
            for i in range(3):
                ek = e[3 * k + i]
                v3[_R, i] += w4[_S, k] * ek
                v3[_RD, i] += w4[_S, k] * ed[3 * k + i] + w4[_SD, k] * ek
                v3[_A1, i] += w4[_G, k] * ek
                v3[_B1, i] += w4[_P, k] * ek
        m = tp[0] * dx
        out[0] += m
        vv = 0.0
        for i in range(3):
            out[1 + i] += m * v3[_RD, i]
            vv += v3[_RD, i] * v3[_RD, i]
        out[4] += 0.5 * m * vv
        if fcode == 0:
            out[7] += m * (-1.5 * w2 * v3[_R, 2] ** 2 + 0.5 * w2 * v3[_R, 1] ** 2)
        if ti[1] != 0:
            an = math.sqrt(v3[_A1, 0] ** 2 + v3[_A1, 1] ** 2 + v3[_A1, 2] ** 2)
            out[5] += dx * axial_energy_density(tp[1] * (an - 1.0), ti[0], tp[4], tp[1])
        if ti[2] != 0:
            out[6] += 0.5 * tp[3] * dx * _bending_rows(v3, m3, False)


@njit(cache=True)
def interpolate_node(q, qd, qdd, b, l, v, vd, xi, out):
    """Position, slope and their material rates at ``xi`` of an element.

    Used to insert a node inside the winch element; the new node is material, so its
    rates are the material derivatives ``r_dot = S e_dot + S_dot e``,
    ``r_ddot = S e_ddot + 2 S_dot e_dot + S_ddot e`` and the same for ``r' = g e``
    (physics.md §3).

    Parameters
    ----------
    q, qd, qdd : ndarray
        Vectors holding the element's coordinates from index ``b`` on.
    b : int
    l, v, vd : float
        Element length [m], pay-out velocity [m/s] and its rate [m/s^2].
    xi : float
        Element coordinate of the new node.
    out : ndarray, shape (3, 6)
        Output rows: ``[r, r']``, their rates, their second rates.
    """
    w4 = np.zeros((10, 4))
    _shape_rows(xi, l, w4)
    _rates_rows(xi, l, v, vd, w4)
    for i in range(6):
        out[0, i] = 0.0
        out[1, i] = 0.0
        out[2, i] = 0.0
    for k in range(4):
        s = w4[_S, k]
        sd = w4[_SD, k]
        sdd = w4[_SDD, k]
        g = w4[_G, k]
        gd = w4[_GD, k]
        gdd = w4[_GDD, k]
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
    w4, v3, m3, h6, x6, _, _, _ = element_workspace(len(gx))
    if fast:
        if v != 0.0 or vd != 0.0:
            raise ValueError("the constant-element kernel needs v = vd = 0")
        tab = np.zeros((len(gx), 3, 4))
        m4 = np.zeros((5, 4))
        j0 = np.zeros((12, 12))
        if not constant_tables(float(l), tp, gx, gw, fcode, fpar, float(cM), float(cK),
                               float(cC), tab, m4, j0):
            raise ValueError("the constant-element kernel needs an affine field")
        constant_element_kernel(q, qd, qdd, 0, tp, ti, gw, float(l), fcode, fpar, tab, m4, j0,
                                float(cK), float(cC), bool(want_jac), w4, v3, m3, h6, x6,
                                fin, fout, jac, ngp)
    else:
        element_kernel(q, qd, qdd, 0, float(l), float(v), float(vd), tp, ti, gx, gw, fcode,
                       fpar, float(cM), float(cK), float(cC), bool(want_jac),
                       w4, v3, m3, h6, x6, fin, fout, jac, ngp)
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
        _shape_rows(float(xi), float(l), w4)
        m4 += rhoA * l * w * np.outer(w4[_S], w4[_S])
    return np.kron(m4, np.eye(3))
