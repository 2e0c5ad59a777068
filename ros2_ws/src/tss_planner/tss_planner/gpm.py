"""Gauss pseudospectral transcription of the deployment problem (physics.md §5).

On each mesh interval ``[tau_a, tau_b]`` (length ``h``, local abscissa
``s = 2 (tau - tau_a) / h - 1``) the scaled state ``X = (Lambda, Lambda', theta,
theta')`` is the Lagrange polynomial through the support points ``s_0 = -1`` and the N
Legendre–Gauss points ``s_1..s_N``; the control ``u`` (scaled tension) is the Lagrange
polynomial of degree N - 1 through its values at the LG points.  The NLP
(Benson, Huntington, Rao et al.):

* collocation at the LG points: ``D X = (h / 2) f(X_k, u_k)``, D of
  :func:`tss_planner.collocation.gpm_differentiation_matrix`;
* end state by Gauss quadrature: ``X_b = X_0 + (h / 2) sum_k w_k f(X_k, u_k)``, which is
  also the next interval's start (continuity);
* cost by Gauss quadrature: ``J = sum (h / 2) sum_k w_k g(X_k, u_k)``
  (:func:`tss_planner.problem.running_cost`);
* path constraints at the LG points: ``Tmin <= T <= Tmax``, monotone pay-out.

Besides the LG points the tension bound is also imposed, as linear constraints, on the
Bernstein coefficients of the control polynomial (default; or at the points of
:func:`check_points`), so that the interpolated tension that the verification
integrates, and the profile reports, stays within the bounds between collocation
points too.  Likewise a monotone request bounds the Bernstein coefficients of the
pay-out velocity polynomial ``Lambda'``, so the winch never reverses between points.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy.sparse import coo_matrix

from tss_planner.collocation import (bernstein_from_values, gpm_differentiation_matrix,
                                     interpolation_matrix, legendre_gauss, support_points)
from tss_planner.mesh import Mesh
from tss_planner.problem import CONTROL_BOUNDS, DeploymentProblem, running_cost, scaled_dynamics
from tss_planner.transcription import Program, Solution, Transcription


def check_points(nodes: np.ndarray, density: int) -> np.ndarray:
    """Where the ``dense`` option bounds the tension polynomial besides the LG points.

    Parameters
    ----------
    nodes : ndarray, shape (N,)
        LG points of the interval [-].
    density : int
        Subdivisions of every gap between consecutive abscissae ``-1, s_1..s_N, 1``
        (``nodes`` may already contain -1).

    Returns
    -------
    ndarray
        The interval ends and ``density - 1`` equally spaced points inside every gap [-].
    """
    knots = np.unique(np.concatenate(([-1.0], nodes, [1.0])))
    frac = np.arange(1, density) / density
    inner = (knots[:-1, None] + np.diff(knots)[:, None] * frac[None, :]).ravel()
    return np.sort(np.concatenate(([-1.0, 1.0], inner)))


MIN_PHASE = 1e-5
"""Shortest phase between free breaks, as a fraction of the horizon [-]."""

SWITCH_WINDOW = 0.1
"""Largest move of a free break from its guess, as a fraction of the horizon [-]."""

BERNSTEIN_MAX_POINTS = 17
"""Largest polynomial (number of values) whose bounds go on Bernstein coefficients."""



class _LinearRows:
    """Rows of the constant part ``A x + b`` of the constraints, collected as triplets."""

    def __init__(self):
        self.rows, self.cols, self.vals, self.constants = [], [], [], []

    @property
    def count(self) -> int:
        """Rows so far."""
        return len(self.constants)

    def add(self, terms, constant: float = 0.0) -> None:
        """Append one row: ``sum`` over ``(columns, coefficients)`` pairs, plus a constant."""
        r = self.count
        for cols, coef in terms:
            cols = np.asarray(cols, dtype=int).ravel()
            self.rows.append(np.full(cols.size, r))
            self.cols.append(cols)
            self.vals.append(np.asarray(coef, dtype=float).ravel())
        self.constants.append(constant)

    def add_at(self, row: int, cols, coef) -> None:
        """Add entries to a given row (rows counted by the caller)."""
        cols = np.asarray(cols, dtype=int).ravel()
        self.rows.append(np.full(cols.size, row))
        self.cols.append(cols)
        self.vals.append(np.asarray(coef, dtype=float).ravel())

    def sparse(self, rows: int, columns: int) -> ca.DM:
        """The collected entries as a CasADi DM of this shape (duplicates summed)."""
        cat = (lambda parts, t: np.concatenate(parts) if parts else np.zeros(0, dtype=t))
        A = coo_matrix((cat(self.vals, float), (cat(self.rows, int), cat(self.cols, int))),
                       shape=(rows, columns)).tocsc()
        A.sum_duplicates()
        sp = ca.Sparsity(rows, columns, A.indptr.tolist(), A.indices.tolist())
        return ca.DM(sp, A.data.tolist())

    def matrix(self, columns: int) -> tuple:
        """``(A, b)`` as CasADi DMs."""
        return (self.sparse(self.count, columns),
                ca.DM(np.asarray(self.constants, dtype=float)))


@dataclass
class _Interval:
    """One solved interval, scaled: support states X (4, N+1), controls U (N), end XF."""

    tau_a: float
    tau_b: float
    X: np.ndarray
    U: np.ndarray
    XF: np.ndarray

    @property
    def n(self) -> int:
        """Number of LG points N."""
        return self.U.size

    def local(self, tau: np.ndarray) -> np.ndarray:
        """Local abscissa ``s = 2 (tau - tau_a) / h - 1`` of scaled times [-]."""
        return 2.0 * (np.asarray(tau, dtype=float) - self.tau_a) / (self.tau_b - self.tau_a) - 1.0


class GPMSolution(Solution):
    """Solution of the Gauss pseudospectral NLP (scaled internally, SI outside)."""

    def __init__(self, problem: DeploymentProblem, mesh: Mesh, intervals: list, *,
                 status: str, success: bool, iterations: int, cost: float):
        self.problem = problem
        self.mesh = mesh
        self.pieces = intervals
        self.status = status
        self.success = success
        self.iterations = iterations
        self.cost = cost
        p = problem
        self._state_scale = np.array([p.final_length_m, p.velocity_scale_m_s, 1.0,
                                      p.orbit_rate_rad_s])
        self._legendre = []
        for piece in intervals:
            nodes, _ = legendre_gauss(piece.n)
            vander = np.polynomial.legendre.legvander(nodes, piece.n - 1)
            self._legendre.append(np.linalg.solve(vander, piece.U))

    @property
    def breaks_s(self) -> np.ndarray:
        """Interval boundaries [s]."""
        w = self.problem.orbit_rate_rad_s
        return np.array([pc.tau_a for pc in self.pieces] + [self.pieces[-1].tau_b]) / w

    def scaled_control(self, k: int, tau: np.ndarray) -> np.ndarray:
        """Scaled tension polynomial of interval ``k`` at scaled times ``tau`` [-]."""
        return np.polynomial.legendre.legval(self.pieces[k].local(tau), self._legendre[k])

    def tension(self, k: int, t: np.ndarray) -> np.ndarray:
        """Tension polynomial of interval ``k`` at times ``t`` [s] -> [N]."""
        tau = self.problem.orbit_rate_rad_s * np.asarray(t, dtype=float)
        return self.scaled_control(k, tau) * self.problem.tension_scale_n

    def interval_states(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Collocated start state and Gauss-quadrature end state of interval ``k``, SI."""
        pc = self.pieces[k]
        return pc.X[:, 0] * self._state_scale, pc.XF * self._state_scale

    def scaled_state(self, tau: np.ndarray) -> np.ndarray:
        """Collocation polynomial of the scaled state at scaled times, shape (m, 4)."""
        tau = np.atleast_1d(np.asarray(tau, dtype=float))
        out = np.empty((tau.size, 4))
        w = self.problem.orbit_rate_rad_s
        ks = self.interval_of(tau / w)
        for k in np.unique(ks):
            sel = ks == k
            pc = self.pieces[int(k)]
            E = interpolation_matrix(support_points(pc.n), pc.local(tau[sel]))
            out[sel] = E @ pc.X.T
        return out

    def state(self, t: np.ndarray) -> np.ndarray:
        """State polynomials at times ``t`` [s], SI ``(L, L', theta, theta')``, shape (m, 4)."""
        tau = self.problem.orbit_rate_rad_s * np.atleast_1d(np.asarray(t, dtype=float))
        return self.scaled_state(tau) * self._state_scale


class GaussPseudospectral(Transcription):
    """Legendre–Gauss pseudospectral transcription on a multi-interval mesh.

    Parameters
    ----------
    mesh : Mesh
        Intervals and LG points per interval.
    ipopt_options : dict, optional
        Overrides of :data:`tss_planner.transcription.DEFAULT_IPOPT_OPTIONS`.
    control_bounds : {"bernstein", "dense", "lg"}
        Where the tension bounds hold: ``lg`` at the LG points only (plain GPM);
        ``dense`` also at the points of :func:`check_points` (``density``
        subdivisions per gap); ``bernstein`` (default) on the Bernstein coefficients
        of the tension polynomial, which by the convex-hull property keeps the
        polynomial within the bounds everywhere on the interval (intervals of more than
        :data:`BERNSTEIN_MAX_POINTS` points fall back to ``dense``).  Except for
        ``lg`` the monotone pay-out is bounded the same way on the velocity
        polynomial.
    density : int
        Subdivisions per gap for ``dense``.
    cache : bool
        Reuse a solver built earlier for the same mesh and objective.
    """

    name = "gpm"

    def __init__(self, mesh: Mesh, ipopt_options: dict | None = None,
                 control_bounds: str = "bernstein", density: int = 4, cache: bool = True):
        super().__init__(mesh, ipopt_options, cache)
        if control_bounds not in CONTROL_BOUNDS:
            raise ValueError(f"control_bounds must be one of {', '.join(CONTROL_BOUNDS)}, "
                             f"got {control_bounds!r}")
        self.control_bounds = control_bounds
        self.density = int(density)

    def _bound_matrix(self, points: np.ndarray) -> np.ndarray | None:
        """Linear map from a polynomial's values at ``points`` to the bounded quantities.

        Bernstein coefficients up to :data:`BERNSTEIN_MAX_POINTS` points; beyond, the
        Bernstein basis is too ill-conditioned (the map grows like 2^m) and the
        values at the :func:`check_points` are bounded instead.
        """
        if points.size < 2 or self.control_bounds == "lg":
            return None
        if self.control_bounds == "dense" or points.size > BERNSTEIN_MAX_POINTS:
            return interpolation_matrix(points, check_points(points, self.density))
        return bernstein_from_values(points)

    def cache_key(self, problem: DeploymentProblem) -> tuple:
        """The NLP structure depends on the mesh, the objective and the bound option."""
        return (self.name, self.mesh, problem.objective, self.control_bounds, self.density)

    # ------------------------------------------------------------------ build
    def structure(self, objective: str):
        """Symbolic NLP on this mesh; parameters ``(tau_f, a, r, c)``.

        Nothing here depends on lengths, tensions or bounds, which enter through the
        variable and constraint bounds (:meth:`bounds`), so the solver is reused
        across requests on the same mesh and objective.

        The constraints are ``g = A x + b + M n(x)``: a constant sparse part (the
        differentiation matrices, continuity, end conditions, polynomial bounds) and
        the dynamics ``n = -(h / 2) f(X_k, u_k)``, local to each LG point, which enter
        the collocation rows and, through the Gauss weights in ``M``, the interval end
        states ``X_0 + (h / 2) sum_k w_k f``.  The Jacobian ``A + M dn/dx`` is handed
        to IPOPT (``layout["nlpsol_options"]``): CasADi's automatic one colours the
        dense differentiation blocks across the whole graph and takes longer to build
        than the solve, while ``dn/dx`` needs a handful of colours.  Likewise the
        Hessian of the Lagrangian, ``sigma J + (M^T lambda) . n``: the linear part has
        none.
        """
        mesh = self.mesh
        par = ca.SX.sym("par", 4)
        tau_f, weights = par[0], [par[1], par[2], par[3]]
        fractions, free, edges = self._fractions()
        rows = _LinearRows()
        xs, local, kinds = [], [], []
        mix = _LinearRows()  # M: constraint row <- local dynamics entries
        cost = 0
        layout = {"intervals": [], "g": []}
        offset = 0
        prev_end = None  # the previous interval's state columns and quadrature term
        for k, n in enumerate(mesh.points):
            h = fractions[k] * tau_f
            nodes, quad = legendre_gauss(n)
            D = gpm_differentiation_matrix(n)
            X = ca.SX.sym(f"X{k}", 4, n + 1)
            U = ca.SX.sym(f"U{k}", 1, n)
            xs += [ca.vec(X), ca.vec(U)]
            layout["intervals"].append({"X": offset, "U": offset + 4 * (n + 1), "n": n})
            col_x = offset + np.arange(4 * (n + 1)).reshape((n + 1, 4)).T  # col_x[i, m]
            col_u = offset + 4 * (n + 1) + np.arange(n)
            offset += 5 * n + 4
            states = [X[i, 1:] for i in range(4)]
            F = ca.vertcat(*scaled_dynamics(states, U, ca.sin, ca.cos))
            cost = cost + 0.5 * h * ca.mtimes(running_cost(states, U, objective, weights,
                                                           ca.sin, ca.cos), ca.DM(quad))
            # collocation at the LG points: D X - (h / 2) f = 0, row i + 4 j
            first = rows.count
            for j in range(n):
                for i in range(4):
                    rows.add([(col_x[i], D[j])])
            loc = sum(v.numel() for v in local)  # first entry of this interval in n
            local.append(ca.vec(-0.5 * h * F))
            for r in range(4 * n):
                mix.add_at(first + r, [loc + r], [1.0])
            kinds.append(("zero", 4 * n))
            if prev_end is not None:  # continuity with the previous interval's end state
                for i in range(4):
                    mix.add_at(rows.count, prev_end[1] + i, prev_end[2])
                    rows.add([(col_x[i, :1], [1.0]), (prev_end[0][i, :1], [-1.0])])
                kinds.append(("zero", 4))
            prev_end = (col_x, loc + 4 * np.arange(n), quad)  # X_b = X_0 - sum_k w_k n_k
            for kind, points, cols in (("tension", nodes, col_u),
                                       ("velocity", support_points(n), col_x[1])):
                E = self._bound_matrix(points)
                if E is not None:  # polynomial bounds between the points
                    for r in E:
                        rows.add([(cols, r)])
                    kinds.append((kind, E.shape[0]))
        for i in range(4):  # terminal conditions on the last interval's end state
            mix.add_at(rows.count, prev_end[1] + i, -prev_end[2])
            rows.add([(prev_end[0][i, :1], [1.0])])
        kinds.append(("final", 4))
        if free is not None:  # switch times: phases keep a non-negative duration
            xs.append(free)
            layout["S"] = offset
            cols = offset + np.arange(free.numel())
            offset += free.numel()
            for j in range(free.numel() + 1):
                terms = [(cols[j:j + 1], [1.0])] if j < free.numel() else []
                terms += [(cols[j - 1:j], [-1.0])] if j > 0 else []
                rows.add(terms, constant=1.0 if j == free.numel() else 0.0)
            kinds.append(("order", free.numel() + 1))
        x = ca.vertcat(*xs)
        A, b = rows.matrix(offset)
        local = ca.vertcat(*local)
        M = mix.sparse(rows.count, local.numel())
        g = ca.mtimes(A, x) + b + ca.mtimes(M, local)
        jac = A + ca.mtimes(M, ca.jacobian(local, x))
        layout["g"] = kinds
        layout["size"] = offset
        sigma = ca.SX.sym("lam_f")
        lam = ca.SX.sym("lam_g", rows.count)
        hess = ca.triu(ca.hessian(sigma * cost + ca.dot(ca.mtimes(M.T, lam), local), x)[0])
        layout["nlpsol_options"] = {
            "jac_g": ca.Function("nlp_jac_g", [x, par], [g, jac], ["x", "p"], ["g", "jac_g_x"]),
            "hess_lag": ca.Function("nlp_hess_l", [x, par, sigma, lam], [hess],
                                    ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])}
        return x, par, cost, g, layout

    def switch_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Window of each free break around its guess (fractions of the horizon).

        ``+- min(SWITCH_WINDOW, 0.45 x the shorter neighbouring phase)``: a switch may
        move to where the optimum puts it, but not swallow a phase (whose inner
        breaks, e.g. the clustering at the start, scale with it).
        """
        b = np.asarray(self.mesh.breaks, dtype=float)
        edges = b[[0, *self.mesh.switches, self.mesh.intervals]]
        guess = edges[1:-1]
        span = np.minimum(np.diff(edges)[:-1], np.diff(edges)[1:])
        half = np.minimum(SWITCH_WINDOW, 0.45 * span)
        return np.maximum(guess - half, 0.0), np.minimum(guess + half, 1.0)

    def _fractions(self):
        """Interval lengths as fractions of the horizon: numbers, or CasADi expressions
        of the free breaks ``S`` (:attr:`Mesh.switches`) with the phase edges."""
        mesh = self.mesh
        if not mesh.switches:
            return mesh.fractions(), None, None
        free = ca.SX.sym("S", len(mesh.switches))
        edges = ca.vertcat(0.0, free, 1.0)
        rel = mesh.relative_lengths()
        out = []
        for j, (first, last) in enumerate(mesh.phases()):
            out += [rel[k] * (edges[j + 1] - edges[j]) for k in range(first, last)]
        return out, free, edges

    def parameters(self, p: DeploymentProblem) -> np.ndarray:
        """``(tau_f [rad], angle, rate, acceleration weights)`` of ``p``."""
        w = p.weights
        return np.array([p.tau_final, w.angle, w.rate, w.acceleration], dtype=float)

    def bounds(self, p: DeploymentProblem, layout: dict):
        """Variable and constraint bounds of ``p`` (physics.md §5, DeploymentProblem)."""
        umin = p.tension_min_n / p.tension_scale_n
        umax = p.tension_max_n / p.tension_scale_n
        band = p.final_angle_band_rad
        inf = np.inf
        lbx, ubx = [], []
        for k, info in enumerate(layout["intervals"]):
            n = info["n"]
            lo = np.full((4, n + 1), -inf)
            hi = np.full((4, n + 1), inf)
            lo[0, :] = p.lambda_floor()  # keep away from the L = 0 singularity
            if p.monotone and p.direction > 0:  # monotone pay-out
                lo[1, :] = 0.0
            elif p.monotone and p.direction < 0:
                hi[1, :] = 0.0
            if k == 0:  # initial state
                lo[:, 0], hi[:, 0] = p.initial_state_bounds()
            lbx += [lo.ravel(order="F"), np.full(n, umin)]
            ubx += [hi.ravel(order="F"), np.full(n, umax)]
        if "S" in layout:
            lo_s, hi_s = self.switch_bounds()
            lbx.append(lo_s)
            ubx.append(hi_s)
        lbg, ubg = [], []
        for kind, size in layout["g"]:
            if kind == "zero":
                lbg.append(np.zeros(size))
                ubg.append(np.zeros(size))
            elif kind == "tension":
                lbg.append(np.full(size, umin))
                ubg.append(np.full(size, umax))
            elif kind == "velocity":  # free unless a monotone deployment or retrieval
                lbg.append(np.full(size, 0.0 if p.monotone and p.direction > 0 else -inf))
                ubg.append(np.full(size, 0.0 if p.monotone and p.direction < 0 else inf))
            elif kind == "order":  # phase durations >= MIN_PHASE of the horizon
                lbg.append(np.full(size, MIN_PHASE))
                ubg.append(np.full(size, inf))
            else:  # final: Lambda = 1, Lambda' = 0, |theta|, |theta'| <= band
                lbg.append(np.array([1.0, 0.0, -band, -band]))
                ubg.append(np.array([1.0, 0.0, band, band]))
        return (np.concatenate(lbx), np.concatenate(ubx), np.concatenate(lbg),
                np.concatenate(ubg))

    # ------------------------------------------------------------------ guesses
    def default_guess(self, p: DeploymentProblem, layout: dict, kind: str = "smooth") -> np.ndarray:
        """Initial point: length ramp, zero angle, tension balancing the ramp's acceleration.

        ``kind`` ``smooth``: ``Lambda = L0' + (1 - L0') (3 z^2 - 2 z^3)``, z = tau / tau_f
        (starts and ends at rest); ``linear``: a constant pay-out velocity.
        """
        if kind not in ("smooth", "linear"):
            raise ValueError(f"unknown initial guess {kind!r}; use 'smooth' or 'linear'")
        x0 = np.zeros(layout["size"])
        lam0 = p.lambda_initial
        tf = p.tau_final
        umin = p.tension_min_n / p.tension_scale_n
        umax = p.tension_max_n / p.tension_scale_n
        view = _LayoutView(layout, self.mesh, np.asarray(self.mesh.breaks) * tf)
        for k, info in enumerate(layout["intervals"]):
            n = info["n"]
            z = view.support_taus(k) / tf
            X = np.zeros((4, n + 1))
            if kind == "smooth":
                X[0] = lam0 + (1.0 - lam0) * (3 * z ** 2 - 2 * z ** 3)
                X[1] = (1.0 - lam0) * (6 * z - 6 * z ** 2) / tf
                ddlam = (1.0 - lam0) * (6 - 12 * z[1:]) / tf ** 2
            else:
                X[0] = lam0 + (1.0 - lam0) * z
                X[1] = (1.0 - lam0) / tf
                ddlam = np.zeros(n)
            X[2] = p.initial_angle_rad * (1.0 - z) ** 2  # the start angle dies out
            X[3] = -2.0 * p.initial_angle_rad * (1.0 - z) / tf
            x0[info["X"]:info["X"] + 4 * (n + 1)] = X.ravel(order="F")
            x0[info["U"]:info["U"] + n] = np.clip(3.0 * X[0, 1:] - ddlam, umin, umax)
        self._guess_switches(layout, x0)
        return x0

    def _guess_switches(self, layout: dict, x0: np.ndarray) -> None:
        if "S" in layout:
            x0[layout["S"]:layout["S"] + len(self.mesh.switches)] = [
                self.mesh.breaks[j] for j in self.mesh.switches]

    def guess_from(self, program: Program, solution: Solution) -> np.ndarray:
        """Interpolate any solution's state and tension onto this program's points."""
        p = program.problem
        view = _LayoutView(program.layout, self.mesh, np.asarray(self.mesh.breaks) * p.tau_final)
        x0 = np.zeros(program.layout["size"])
        scale = np.array([p.final_length_m, p.velocity_scale_m_s, 1.0, p.orbit_rate_rad_s])
        w = p.orbit_rate_rad_s
        for k, info in enumerate(program.layout["intervals"]):
            n = info["n"]
            tau = view.support_taus(k)
            X = (solution.state(tau / w) / scale).T
            U = solution.control(tau[1:] / w) / p.tension_scale_n
            x0[info["X"]:info["X"] + 4 * (n + 1)] = X.ravel(order="F")
            x0[info["U"]:info["U"] + n] = U
        self._guess_switches(program.layout, x0)
        return x0

    # ------------------------------------------------------------------ unpack
    def unpack(self, program: Program, x: np.ndarray, **info) -> GPMSolution:
        """Split the decision vector into intervals; end states by Gauss quadrature."""
        p = program.problem
        mesh = self.mesh
        if "S" in program.layout:
            b = np.array(mesh.breaks, dtype=float)
            b[list(mesh.switches)] = x[program.layout["S"]:program.layout["S"] + len(mesh.switches)]
            edges = b[[0, *mesh.switches, mesh.intervals]]
            rel = mesh.relative_lengths()
            for j, (first, last) in enumerate(mesh.phases()):
                b[first + 1:last + 1] = edges[j] + np.cumsum(rel[first:last]) * (edges[j + 1] - edges[j])
            b[-1] = 1.0
            mesh = mesh.with_breaks(np.maximum.accumulate(b))
        breaks = np.asarray(mesh.breaks) * p.tau_final
        pieces = []
        for k, lay in enumerate(program.layout["intervals"]):
            n = lay["n"]
            X = x[lay["X"]:lay["X"] + 4 * (n + 1)].reshape((4, n + 1), order="F")
            U = x[lay["U"]:lay["U"] + n].copy()
            h = breaks[k + 1] - breaks[k]
            _, weights = legendre_gauss(n)
            F = np.array(scaled_dynamics([X[i, 1:] for i in range(4)], U, np.sin, np.cos))
            XF = X[:, 0] + 0.5 * h * F @ weights
            pieces.append(_Interval(float(breaks[k]), float(breaks[k + 1]), X.copy(), U, XF))
        return GPMSolution(p, mesh, pieces, **info)


@dataclass
class _LayoutView:
    """Scaled support times of each interval of a layout."""

    layout: dict
    mesh: Mesh
    breaks_tau: np.ndarray

    def support_taus(self, k: int) -> np.ndarray:
        """Scaled times of the support points ``-1, s_1..s_N`` of interval ``k``."""
        n = self.layout["intervals"][k]["n"]
        a, b = self.breaks_tau[k], self.breaks_tau[k + 1]
        return a + 0.5 * (b - a) * (support_points(n) + 1.0)
