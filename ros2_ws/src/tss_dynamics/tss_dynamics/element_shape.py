"""Hermite shape functions of the ANCF-ALE cable element and their material rates
(physics.md §3; the element itself is :mod:`tss_dynamics.element`)."""

from __future__ import annotations

import numpy as np
from tss_dynamics.jit import njit

from tss_dynamics.kernel_inputs import (W_G, W_GD, W_GDD, W_P, W_S, W_SD, W_SDD, W_SX, W_SXX,
                                        W_SXXX)


@njit(cache=True)
def shape_rows(xi, l, w4):
    """Hermite shape functions ``S_k`` and their ``xi`` derivatives (physics.md §3)
    into rows ``W_S``, ``W_SX``, ``W_SXX``, ``W_SXXX`` of ``w4``; ``l`` scales S2, S4 [m]."""
    x2 = xi * xi
    x3 = x2 * xi
    w4[W_S, 0] = 1.0 - 3.0 * x2 + 2.0 * x3
    w4[W_S, 1] = l * (xi - 2.0 * x2 + x3)
    w4[W_S, 2] = 3.0 * x2 - 2.0 * x3
    w4[W_S, 3] = l * (-x2 + x3)
    w4[W_SX, 0] = -6.0 * xi + 6.0 * x2
    w4[W_SX, 1] = l * (1.0 - 4.0 * xi + 3.0 * x2)
    w4[W_SX, 2] = 6.0 * xi - 6.0 * x2
    w4[W_SX, 3] = l * (-2.0 * xi + 3.0 * x2)
    w4[W_SXX, 0] = -6.0 + 12.0 * xi
    w4[W_SXX, 1] = l * (-4.0 + 6.0 * xi)
    w4[W_SXX, 2] = 6.0 - 12.0 * xi
    w4[W_SXX, 3] = l * (-2.0 + 6.0 * xi)
    w4[W_SXXX, 0] = 12.0
    w4[W_SXXX, 1] = 6.0 * l
    w4[W_SXXX, 2] = -12.0
    w4[W_SXXX, 3] = 6.0 * l


@njit(cache=True)
def rates_rows(xi, l, v, vd, w4):
    """Total time derivatives of the shape functions at a material point (physics.md §3).

    A material point (fixed ``x``) has ``xi_dot = (1 - xi) v / l``,
    ``xi_ddot = (1 - xi) (v_dot / l - 2 v^2 / l^2)`` and ``l_dot = v``
    (``v = -x1_dot`` [m/s], ``vd`` its rate [m/s^2]).  From rows ``W_S .. W_SXXX`` of
    ``w4`` it fills ``W_SD``, ``W_SDD`` (``r_dot = S e_dot + S_dot e``), ``W_G = dS/dx``
    (``r' = G e``), its material rates ``W_GD``, ``W_GDD`` and ``W_P = d2S/dx2``.
    """
    xid = (1.0 - xi) * v / l
    xidd = (1.0 - xi) * (vd / l - 2.0 * v * v / (l * l))
    il = 1.0 / l
    for k in range(4):
        s = w4[W_S, k]
        sx = w4[W_SX, k]
        sxx = w4[W_SXX, k]
        sxxx = w4[W_SXXX, k]
        if k % 2 == 1:
            # S_k = l h_k(xi): dS/dl = h_k, d(dS/dxi)/dl = h_k'; g_k = h_k'(xi)
            hk = s * il
            hkx = sx * il
            w4[W_SD, k] = sx * xid + hk * v
            w4[W_SDD, k] = sxx * xid * xid + 2.0 * hkx * v * xid + sx * xidd + hk * vd
            w4[W_G, k] = sx * il
            w4[W_GD, k] = sxx * il * xid
            w4[W_GDD, k] = sxxx * il * xid * xid + sxx * il * xidd
        else:
            w4[W_SD, k] = sx * xid
            w4[W_SDD, k] = sxx * xid * xid + sx * xidd
            w4[W_G, k] = sx * il
            w4[W_GD, k] = sxx * il * xid - sx * v * il * il
            w4[W_GDD, k] = (sxxx * il * xid * xid + sxx * (xidd * il - 2.0 * xid * v * il * il)
                           - sx * (vd * il * il - 2.0 * v * v * il * il * il))
        w4[W_P, k] = sxx * il * il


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
    shape_rows(float(xi), float(l), w4)
    rates_rows(float(xi), float(l), float(v), float(vd), w4)
    return {"S": w4[W_S].copy(), "S_xi": w4[W_SX].copy(), "S_xixi": w4[W_SXX].copy(),
            "S_dot": w4[W_SD].copy(), "S_ddot": w4[W_SDD].copy(), "g": w4[W_G].copy(),
            "g_dot": w4[W_GD].copy(), "g_ddot": w4[W_GDD].copy(), "p": w4[W_P].copy()}
