"""Legendre–Gauss nodes, weights and Lagrange operators against exact calculus."""

import math

import numpy as np
import pytest

from tss_planner.collocation import (bernstein_from_values, differentiation_matrix,
                                     gpm_differentiation_matrix, interpolation_matrix,
                                     legendre_gauss, support_points)


@pytest.mark.parametrize("n", [1, 2, 3, 5, 8, 12, 16, 20, 30])
def test_quadrature_is_exact_up_to_degree_2n_minus_1(n):
    x, w = legendre_gauss(n)
    for k in range(2 * n):
        exact = (1.0 - (-1.0) ** (k + 1)) / (k + 1)  # integral of s^k over [-1, 1]
        assert w @ x ** k == pytest.approx(exact, abs=1e-13)
    # and not beyond: s^(2n) is integrated with an error (the rule is sharp)
    if n <= 10:
        assert abs(w @ x ** (2 * n) - 2.0 / (2 * n + 1)) > 1e-8


@pytest.mark.parametrize("n", [2, 7, 12, 25])
def test_nodes_are_legendre_roots_with_the_classical_weights(n):
    x, w = legendre_gauss(n)
    pn = np.polynomial.legendre.Legendre.basis(n)
    assert np.max(np.abs(pn(x))) < 1e-12
    assert np.all(np.diff(x) > 0) and -1 < x[0] and x[-1] < 1
    # w_k = 2 / ((1 - x_k^2) P_N'(x_k)^2), an independent formula
    assert np.allclose(w, 2.0 / ((1.0 - x ** 2) * pn.deriv()(x) ** 2), rtol=1e-12, atol=0)


@pytest.mark.parametrize("n", [1, 3, 6, 12, 20])
def test_gpm_differentiation_matrix_is_exact_on_degree_n_polynomials(n):
    rng = np.random.default_rng(n)
    sp = support_points(n)
    x, _ = legendre_gauss(n)
    D = gpm_differentiation_matrix(n)
    assert D.shape == (n, n + 1)
    for _ in range(5):
        coef = rng.normal(size=n + 1)  # degree n: interpolated exactly by n + 1 points
        p = np.polynomial.Polynomial(coef)
        err = np.max(np.abs(D @ p(sp) - p.deriv()(x)))
        assert err < 1e-11 * max(1.0, np.max(np.abs(p.deriv()(x))))
    # constants have zero derivative: rows sum to zero
    assert np.max(np.abs(D.sum(axis=1))) < 1e-11


def test_interpolation_and_derivative_off_the_points_are_exact():
    rng = np.random.default_rng(0)
    pts = support_points(9)
    at = np.linspace(-1, 1, 41)
    p = np.polynomial.Polynomial(rng.normal(size=10))
    assert np.allclose(interpolation_matrix(pts, at) @ p(pts), p(at), atol=1e-12)
    assert np.allclose(differentiation_matrix(pts, at) @ p(pts), p.deriv()(at), atol=1e-10)
    # at a node the interpolation row is a unit vector
    assert np.array_equal(interpolation_matrix(pts, pts[3:4])[0], np.eye(10)[3])


@pytest.mark.parametrize("n", [3, 8, 12, 20])
def test_bernstein_coefficients_bound_the_polynomial_everywhere(n):
    rng = np.random.default_rng(100 + n)
    x, _ = legendre_gauss(n)
    M = bernstein_from_values(x)
    s = np.linspace(-1, 1, 2001)
    z = 0.5 * (1 + s)
    deg = n - 1
    basis = np.array([math.comb(deg, j) * z ** j * (1 - z) ** (deg - j) for j in range(n)]).T
    for _ in range(3):
        values = rng.normal(size=n)
        c = M @ values
        dense = interpolation_matrix(x, s) @ values
        assert np.allclose(basis @ c, dense, atol=1e-8 * max(1, np.max(np.abs(c))))
        assert c.min() - 1e-9 <= dense.min() and dense.max() <= c.max() + 1e-9


def test_bad_orders_and_points_are_refused():
    with pytest.raises(ValueError, match="positive integer"):
        legendre_gauss(0)
    with pytest.raises(ValueError, match="distinct"):
        interpolation_matrix([0.0, 0.0, 1.0], [0.5])
