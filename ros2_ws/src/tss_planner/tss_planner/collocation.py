"""Legendre–Gauss nodes, quadrature weights and Lagrange operators (physics.md §5).

The Gauss pseudospectral method (Benson, Huntington, Rao et al.) approximates the
state on one mesh interval, mapped to ``s`` in [-1, 1], by the Lagrange polynomial
through the *support points* ``s_0 = -1`` and the N Legendre–Gauss (LG) points
``s_1 .. s_N`` (the roots of the Legendre polynomial P_N).  This module provides the
nodes, the Gauss weights, the N x (N + 1) differentiation matrix that gives the
polynomial's derivative at the LG points, and interpolation matrices that evaluate a
Lagrange polynomial anywhere.  Everything is plain NumPy and exact to rounding.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np


def _check_order(n: int) -> int:
    if isinstance(n, bool) or int(n) != n or n < 1:
        raise ValueError(f"the number of Legendre-Gauss points must be a positive integer, got {n!r}")
    return int(n)


@lru_cache(maxsize=64)
def _lg(n: int) -> tuple[np.ndarray, np.ndarray]:
    nodes, weights = np.polynomial.legendre.leggauss(n)
    nodes.setflags(write=False)
    weights.setflags(write=False)
    return nodes, weights


def legendre_gauss(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Legendre–Gauss points and weights on [-1, 1].

    The N-point rule integrates every polynomial of degree up to 2N - 1 exactly
    (physics.md §5: the GPM end state and cost are Gauss quadratures).

    Parameters
    ----------
    n : int
        Number of points N >= 1.

    Returns
    -------
    nodes : ndarray, shape (n,)
        The roots of P_N, increasing, all strictly inside (-1, 1) [-].
    weights : ndarray, shape (n,)
        Positive quadrature weights summing to 2 [-].
    """
    n = _check_order(n)
    nodes, weights = _lg(n)
    return nodes.copy(), weights.copy()


def support_points(n: int) -> np.ndarray:
    """Support points of the GPM state polynomial: ``[-1, s_1, ..., s_N]``.

    Parameters
    ----------
    n : int
        Number of LG points N.

    Returns
    -------
    ndarray, shape (n + 1,)
    """
    nodes, _ = legendre_gauss(n)
    return np.concatenate(([-1.0], nodes))


def barycentric_weights(points: np.ndarray) -> np.ndarray:
    """Barycentric weights ``b_j = 1 / prod_{k != j} (x_j - x_k)`` of distinct points.

    Parameters
    ----------
    points : array_like, shape (m,)
        Distinct interpolation points [-].

    Returns
    -------
    ndarray, shape (m,)
    """
    x = np.asarray(points, dtype=float)
    if x.ndim != 1 or x.size == 0:
        raise ValueError("interpolation points must be a non-empty 1-D array")
    diff = x[:, None] - x[None, :]
    np.fill_diagonal(diff, 1.0)
    if np.any(diff == 0.0):
        raise ValueError("interpolation points must be distinct")
    return 1.0 / np.prod(diff, axis=1)


def interpolation_matrix(points: np.ndarray, at: np.ndarray) -> np.ndarray:
    """Matrix ``E`` with ``E[i, j] = l_j(at_i)``, the Lagrange basis through ``points``.

    ``E @ values`` evaluates the interpolating polynomial of ``values`` (given at
    ``points``) at the abscissae ``at``; evaluated with the barycentric formula, exact
    where ``at`` coincides with a point.

    Parameters
    ----------
    points : array_like, shape (m,)
        Distinct interpolation points [-].
    at : array_like, shape (k,)
        Where to evaluate [-].

    Returns
    -------
    ndarray, shape (k, m)
    """
    x = np.asarray(points, dtype=float)
    s = np.atleast_1d(np.asarray(at, dtype=float))
    b = barycentric_weights(x)
    diff = s[:, None] - x[None, :]
    exact = diff == 0.0
    diff[exact] = 1.0
    terms = b[None, :] / diff
    out = terms / terms.sum(axis=1, keepdims=True)
    rows = np.any(exact, axis=1)
    out[rows] = exact[rows].astype(float)
    return out


def differentiation_matrix(points: np.ndarray, at: np.ndarray | None = None) -> np.ndarray:
    """Matrix ``D`` with ``D[i, j] = l_j'(at_i)``, derivative of the Lagrange basis.

    Parameters
    ----------
    points : array_like, shape (m,)
        Distinct interpolation points [-].
    at : array_like, shape (k,), optional
        Where to evaluate the derivative; default ``points`` (square matrix).

    Returns
    -------
    ndarray, shape (k, m)
        ``D @ values`` is the derivative of the interpolant with respect to the
        abscissa [1/-].
    """
    x = np.asarray(points, dtype=float)
    b = barycentric_weights(x)
    m = x.size
    # Square matrix on the points themselves (Berrut & Trefethen 2004, Eq. 9.4).
    diff = x[:, None] - x[None, :]
    np.fill_diagonal(diff, 1.0)
    dsq = (b[None, :] / b[:, None]) / diff
    np.fill_diagonal(dsq, 0.0)
    np.fill_diagonal(dsq, -dsq.sum(axis=1))
    if at is None:
        return dsq
    s = np.atleast_1d(np.asarray(at, dtype=float))
    # Off the points: derivative of the interpolant = E(at) @ D_square, exact for the
    # polynomial of degree m - 1 since the derivative has degree m - 2.
    return interpolation_matrix(x, s) @ dsq if m > 1 else np.zeros((s.size, 1))


def gpm_differentiation_matrix(n: int) -> np.ndarray:
    """The GPM differentiation matrix, shape (N, N + 1) (physics.md §5).

    Row ``k`` gives the derivative at LG point ``s_k`` of the Lagrange polynomial
    through the support points ``[-1, s_1, ..., s_N]``; the collocation equations are
    ``D @ X = (h / 2) f(X_k, U_k)``.

    Parameters
    ----------
    n : int
        Number of LG points N.

    Returns
    -------
    ndarray, shape (n, n + 1)
    """
    sp = support_points(n)
    return differentiation_matrix(sp)[1:, :]


def bernstein_from_values(points: np.ndarray) -> np.ndarray:
    """Map from values at ``points`` to the Bernstein coefficients on [-1, 1].

    The polynomial of degree m - 1 through the m values is
    ``p(s) = sum_j c_j C(m-1, j) z^j (1 - z)^(m-1-j)`` with ``z = (1 + s) / 2``; the
    returned matrix ``M`` gives ``c = M @ values``.  Since the Bernstein basis is a
    partition of unity with non-negative terms, ``min c <= p(s) <= max c`` on the whole
    interval (convex-hull property), so bounding ``c`` bounds the polynomial everywhere.

    Parameters
    ----------
    points : array_like, shape (m,)
        Distinct points in [-1, 1] [-].

    Returns
    -------
    ndarray, shape (m, m)
    """
    x = np.asarray(points, dtype=float)
    deg = x.size - 1
    z = 0.5 * (1.0 + x)
    j = np.arange(deg + 1)
    binom = np.array([math.comb(deg, int(i)) for i in j], dtype=float)
    basis = binom[None, :] * z[:, None] ** j[None, :] * (1.0 - z[:, None]) ** (deg - j)[None, :]
    return np.linalg.inv(basis)
