"""An independent reference solve: Hermite–Simpson direct collocation on a uniform grid.

A different transcription of the same :class:`~tss_planner.problem.DeploymentProblem`
(same scaling, objective, bounds and end conditions; physics.md §5), used to check the
Gauss pseudospectral planner (tests, ``docs/planner-convergence.md``).  On M equal
intervals of length ``h`` in scaled time the state ``X`` is the cubic Hermite spline
through the grid values ``X_k``, the tension ``u`` is quadratic through ``u_k``,
``u_{k+1/2}``, ``u_{k+1}``, and (separated Hermite–Simpson, Betts 2010, Sec. 4.6)

    X_{k+1/2} = (X_k + X_{k+1}) / 2 + h (f_k - f_{k+1}) / 8
    X_{k+1}   = X_k + h (f_k + 4 f_{k+1/2} + f_{k+1}) / 6

with the cost by Simpson's rule and every bound (tension, monotone pay-out) imposed at
the grid points and midpoints.  No pseudospectral machinery, mesh refinement or
Bernstein bound is shared with :mod:`tss_planner.gpm`.
"""

from __future__ import annotations

import math
import time

import casadi as ca
import numpy as np

from tss_planner.blas_threads import pin_openblas_threads
from tss_planner.problem import DeploymentProblem, running_cost, scaled_dynamics
from tss_planner.transcription import DEFAULT_IPOPT_OPTIONS, Solution


class HermiteSimpsonSolution(Solution):
    """Solution on the uniform grid; one "interval" per grid cell (for verification)."""

    def __init__(self, problem: DeploymentProblem, X, Xm, U, Um, *, status, success,
                 iterations, cost, solve_time_s):
        self.problem = problem
        self.X, self.Xm, self.U, self.Um = X, Xm, U, Um
        self.status, self.success, self.iterations, self.cost = status, success, iterations, cost
        self.solve_time_s = solve_time_s
        p = problem
        self._scale = np.array([p.final_length_m, p.velocity_scale_m_s, 1.0, p.orbit_rate_rad_s])
        self._breaks = np.linspace(0.0, p.duration_s, X.shape[1])
        w = p.orbit_rate_rad_s
        self._F = np.array(scaled_dynamics([X[i] for i in range(4)], U, np.sin, np.cos)) * w

    @property
    def breaks_s(self) -> np.ndarray:
        """Grid times [s]."""
        return self._breaks

    def tension(self, k: int, t: np.ndarray) -> np.ndarray:
        """Quadratic tension of cell ``k`` [s] -> [N]."""
        a, b = self._breaks[k], self._breaks[k + 1]
        s = (np.asarray(t, dtype=float) - a) / (b - a)
        u0, um, u1 = self.U[k], self.Um[k], self.U[k + 1]
        u = u0 * (1 - s) * (1 - 2 * s) + 4 * um * s * (1 - s) + u1 * s * (2 * s - 1)
        return u * self.problem.tension_scale_n

    def interval_states(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Grid states at both ends of cell ``k``, SI."""
        return self.X[:, k] * self._scale, self.X[:, k + 1] * self._scale

    def state(self, t: np.ndarray) -> np.ndarray:
        """Cubic Hermite state at times ``t`` [s], SI, shape (m, 4)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        k = self.interval_of(t)
        h = self._breaks[1] - self._breaks[0]
        s = ((t - self._breaks[k]) / h)[None, :]
        x0, x1 = self.X[:, k], self.X[:, k + 1]
        f0, f1 = self._F[:, k] * h, self._F[:, k + 1] * h  # d X / d s (scaled, per cell)
        h00, h10 = 2 * s ** 3 - 3 * s ** 2 + 1, s ** 3 - 2 * s ** 2 + s
        h01, h11 = -2 * s ** 3 + 3 * s ** 2, s ** 3 - s ** 2
        return ((h00 * x0 + h10 * f0 + h01 * x1 + h11 * f1).T) * self._scale

    def length(self, t: np.ndarray) -> np.ndarray:
        """Tether length L(t) of the reference [s] -> [m]."""
        return self.state(t)[:, 0]


def solve_reference(problem: DeploymentProblem, intervals: int = 1500, *,
                    tol: float = 1e-10, max_iter: int = 3000,
                    max_wall_time_s: float = 120.0) -> HermiteSimpsonSolution:
    """Solve ``problem`` by Hermite–Simpson collocation on ``intervals`` equal cells.

    Parameters
    ----------
    problem : DeploymentProblem
        A validated problem (its mesh options are ignored).
    intervals : int
        Number of grid cells M [-].
    tol : float
        IPOPT tolerance [-].
    max_iter : int
        IPOPT iteration limit [-].
    max_wall_time_s : float
        IPOPT wall-time limit [s].

    Returns
    -------
    HermiteSimpsonSolution
        ``success`` is IPOPT's; verify it with :func:`tss_planner.verify.integrate`.
    """
    p = problem.validate()
    m = int(intervals)
    tf = p.tau_final
    h = tf / m
    a, r, c = p.weights.angle, p.weights.rate, p.weights.acceleration
    X = ca.SX.sym("X", 4, m + 1)
    Xm = ca.SX.sym("Xm", 4, m)
    U = ca.SX.sym("U", 1, m + 1)
    Um = ca.SX.sym("Um", 1, m)

    def f(Z, V):
        return ca.vertcat(*scaled_dynamics([Z[i, :] for i in range(4)], V, ca.sin, ca.cos))

    def g(Z, V):
        return running_cost([Z[i, :] for i in range(4)], V, p.objective, (a, r, c), ca.sin, ca.cos)

    F, Fm = f(X, U), f(Xm, Um)
    G, Gm = g(X, U), g(Xm, Um)
    mid = Xm - 0.5 * (X[:, :-1] + X[:, 1:]) - h / 8.0 * (F[:, :-1] - F[:, 1:])
    step = X[:, 1:] - X[:, :-1] - h / 6.0 * (F[:, :-1] + 4.0 * Fm + F[:, 1:])
    cost = h / 6.0 * ca.sum2(G[:, :-1] + 4.0 * Gm + G[:, 1:])
    x = ca.vertcat(ca.vec(X), ca.vec(Xm), ca.vec(U.T), ca.vec(Um.T))
    nlp = {"x": x, "f": cost, "g": ca.vertcat(ca.vec(mid), ca.vec(step))}
    opts = dict(DEFAULT_IPOPT_OPTIONS)
    opts.update({"ipopt.tol": tol, "ipopt.acceptable_tol": tol, "ipopt.max_iter": max_iter,
                 "ipopt.max_wall_time": max_wall_time_s})
    start = time.perf_counter()
    solver = ca.nlpsol("hermite_simpson_reference", "ipopt", nlp, opts)
    lbx, ubx, x0 = _bounds_and_guess(p, m)
    ng = 8 * m
    pin_openblas_threads(1)
    res = solver(x0=x0, lbx=lbx, ubx=ubx, lbg=np.zeros(ng), ubg=np.zeros(ng))
    elapsed = time.perf_counter() - start
    stats = solver.stats()
    v = np.asarray(res["x"], dtype=float).ravel()
    n1, n2 = 4 * (m + 1), 4 * m
    Xv = v[:n1].reshape((4, m + 1), order="F")
    Xmv = v[n1:n1 + n2].reshape((4, m), order="F")
    Uv = v[n1 + n2:n1 + n2 + m + 1]
    Umv = v[n1 + n2 + m + 1:]
    return HermiteSimpsonSolution(p, Xv, Xmv, Uv, Umv, status=str(stats.get("return_status")),
                                  success=bool(stats.get("success", False)),
                                  iterations=int(stats.get("iter_count", 0)),
                                  cost=float(res["f"]), solve_time_s=elapsed)


def _bounds_and_guess(p: DeploymentProblem, m: int):
    """Bounds (physics.md §5) and a smooth-ramp initial point of the grid variables."""
    inf = math.inf
    umin, umax = p.tension_min_n / p.tension_scale_n, p.tension_max_n / p.tension_scale_n
    band = p.final_angle_band_rad

    def state_bounds(count):
        lo = np.full((4, count), -inf)
        hi = np.full((4, count), inf)
        lo[0] = p.lambda_floor()
        if p.monotone and p.direction > 0:
            lo[1] = 0.0
        elif p.monotone and p.direction < 0:
            hi[1] = 0.0
        return lo, hi

    lo, hi = state_bounds(m + 1)
    lo[:, 0], hi[:, 0] = p.initial_state_bounds()
    lo[:, -1] = [1.0, 0.0, -band, -band]
    hi[:, -1] = [1.0, 0.0, band, band]
    lom, him = state_bounds(m)
    lbx = np.concatenate([lo.ravel(order="F"), lom.ravel(order="F"), np.full(2 * m + 1, umin)])
    ubx = np.concatenate([hi.ravel(order="F"), him.ravel(order="F"), np.full(2 * m + 1, umax)])
    tf = p.tau_final
    lam0 = p.lambda_initial

    def ramp(z):
        Z = np.zeros((4, z.size))
        Z[0] = lam0 + (1.0 - lam0) * (3 * z ** 2 - 2 * z ** 3)
        Z[1] = (1.0 - lam0) * (6 * z - 6 * z ** 2) / tf
        Z[2] = p.initial_angle_rad * (1.0 - z) ** 2
        return Z

    z = np.linspace(0.0, 1.0, m + 1)
    zm = 0.5 * (z[:-1] + z[1:])
    Z, Zm = ramp(z), ramp(zm)
    u = np.clip(3.0 * np.concatenate([Z[0], Zm[0]]), umin, umax)
    x0 = np.concatenate([Z.ravel(order="F"), Zm.ravel(order="F"), u])
    return lbx, ubx, np.clip(x0, lbx, ubx)
