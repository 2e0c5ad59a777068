"""Shared machinery of the direct transcriptions (rockit-like structure).

A :class:`Transcription` (e.g. :class:`tss_planner.gpm.GaussPseudospectral`) turns a
:class:`~tss_planner.problem.DeploymentProblem` into a :class:`Program`, a CasADi
nonlinear program with its bounds; :meth:`Program.solve` runs IPOPT and returns a
:class:`Solution`; a solution is sampled, verified (:mod:`tss_planner.verify`) and used
to warm-start the next program.  Build, solve and sample stay separate steps.
"""

from __future__ import annotations

import abc
import math
import time
from collections import OrderedDict
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from tss_planner.blas_threads import pin_openblas_threads
from tss_planner.problem import DeploymentProblem

DEFAULT_IPOPT_OPTIONS = {
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "ipopt.tol": 1e-9,
    "ipopt.acceptable_tol": 1e-6,
    "ipopt.max_iter": 1000,
    "ipopt.max_wall_time": 30.0,
    "ipopt.mu_strategy": "adaptive",
    "print_time": False,
    "calc_lam_p": False,
}
"""IPOPT settings of every transcription (exact Hessian, MUMPS).  ``calc_lam_p`` off:
nothing uses the multipliers of the parameters, and their derivatives would more than
double the build of a new solver.  The wall-time cap
keeps a service responsive: the ``optimal`` objective is linear in the tension, so on
very fine meshes its singular arcs chatter and IPOPT can crawl."""


class Solution(abc.ABC):
    """A solved transcription: piecewise states and control on the mesh intervals.

    Subclasses give, per interval ``k``, the start and end times, the collocated start
    and end states and the control as a function of time; :mod:`tss_planner.verify`
    needs nothing else.  States are SI ``(L [m], L' [m/s], theta [rad], theta' [rad/s])``.
    """

    problem: DeploymentProblem
    status: str
    success: bool
    iterations: int
    cost: float

    @property
    @abc.abstractmethod
    def breaks_s(self) -> np.ndarray:
        """Interval boundaries ``0 = t_0 < ... < t_K = tf`` [s]."""

    @abc.abstractmethod
    def tension(self, k: int, t: np.ndarray) -> np.ndarray:
        """Tension of interval ``k`` at times ``t`` inside it [s] -> [N]."""

    @abc.abstractmethod
    def interval_states(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Collocated (start, end) states of interval ``k``, SI, shape (4,) each."""

    @abc.abstractmethod
    def state(self, t: np.ndarray) -> np.ndarray:
        """Collocated (polynomial) state at times ``t`` [s], SI, shape (len(t), 4)."""

    def interval_of(self, t: np.ndarray) -> np.ndarray:
        """Index of the interval containing each time (the last one includes tf)."""
        b = self.breaks_s
        k = np.searchsorted(b, np.asarray(t, dtype=float), side="right") - 1
        return np.clip(k, 0, len(b) - 2)

    def control(self, t: np.ndarray) -> np.ndarray:
        """Tension at arbitrary times in ``[0, tf]`` [s] -> [N]."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.empty_like(t)
        ks = self.interval_of(t)
        for k in np.unique(ks):
            sel = ks == k
            out[sel] = self.tension(int(k), t[sel])
        return out

    @property
    def initial_state(self) -> np.ndarray:
        """Collocated state at t = 0, SI, shape (4,)."""
        return self.interval_states(0)[0]


@dataclass
class Program:
    """A transcribed NLP ready for IPOPT: solver, parameters, bounds and layout.

    Attributes
    ----------
    solver : casadi.Function
        The ``nlpsol`` object (possibly shared with other programs, see
        :meth:`Transcription.transcribe`).
    par : ndarray
        Numeric values of the NLP parameters.
    lbx, ubx, lbg, ubg : ndarray
        Variable and constraint bounds.
    build_time_s : float
        Time spent building the NLP and the solver, or fetching it from the cache [s].
    cached : bool
        Whether the solver came from the cache.
    transcription : Transcription
    problem : DeploymentProblem
    layout : dict
        Where each interval's variables sit in the decision vector.
    """

    solver: ca.Function
    par: np.ndarray
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    build_time_s: float
    cached: bool
    transcription: "Transcription"
    problem: DeploymentProblem
    layout: dict = field(default_factory=dict)

    def initial_point(self, guess: "Solution | str | None" = None) -> np.ndarray:
        """Decision vector from a named default guess or from a previous solution."""
        if guess is None or isinstance(guess, str):
            x0 = self.transcription.default_guess(self.problem, self.layout, guess or "smooth")
        else:
            x0 = self.transcription.guess_from(self, guess)
        return np.clip(x0, self.lbx, self.ubx)

    def solve(self, guess: "Solution | str | None" = None) -> tuple["Solution", float]:
        """Run IPOPT.

        Parameters
        ----------
        guess : Solution, str or None
            A solution (on any mesh) whose polynomials give the initial point, or the
            name of a default guess (``smooth``, the default, or ``linear``).

        Returns
        -------
        (Solution, float)
            The solution and the IPOPT wall time [s].
        """
        x0 = self.initial_point(guess)
        pin_openblas_threads(1)     # the plan must not depend on the core count
        start = time.perf_counter()
        res = self.solver(x0=x0, p=self.par, lbx=self.lbx, ubx=self.ubx, lbg=self.lbg,
                          ubg=self.ubg)
        elapsed = time.perf_counter() - start
        stats = self.solver.stats()
        status = str(stats.get("return_status", "unknown"))
        x = np.asarray(res["x"], dtype=float).ravel()
        cost = float(res["f"])
        ok = bool(stats.get("success", False)) and np.all(np.isfinite(x)) and math.isfinite(cost)
        sol = self.transcription.unpack(self, x, status=status, success=ok,
                                        iterations=int(stats.get("iter_count", 0)), cost=cost)
        return sol, elapsed


_SOLVER_CACHE: "OrderedDict[tuple, tuple]" = OrderedDict()
SOLVER_CACHE_SIZE = 32
"""Solvers kept for reuse (keyed by method, mesh, objective and IPOPT options)."""


def clear_solver_cache() -> None:
    """Forget every cached solver (the next transcription builds from scratch)."""
    _SOLVER_CACHE.clear()


class Transcription(abc.ABC):
    """A direct transcription method over a mesh (base of :class:`GaussPseudospectral`).

    Subclasses provide the symbolic NLP (:meth:`structure`), which may depend on the
    mesh and the objective only, and the request-specific numbers
    (:meth:`parameters`, :meth:`bounds`); the built solver is cached and shared by
    every request with the same :meth:`cache_key`.

    Parameters
    ----------
    mesh : Mesh
    ipopt_options : dict, optional
        Overrides of :data:`DEFAULT_IPOPT_OPTIONS`.
    cache : bool
        Reuse solvers built earlier for the same structure.
    """

    name = "abstract"

    def __init__(self, mesh, ipopt_options: dict | None = None, cache: bool = True):
        self.mesh = mesh
        self.options = dict(DEFAULT_IPOPT_OPTIONS)
        if ipopt_options:
            self.options.update(ipopt_options)
        self.cache = cache

    def transcribe(self, problem: DeploymentProblem) -> Program:
        """Build (or fetch) the NLP of ``problem`` on this mesh (timed).

        Parameters
        ----------
        problem : DeploymentProblem
            A validated problem.

        Returns
        -------
        Program
        """
        start = time.perf_counter()
        key = (self.cache_key(problem), tuple(sorted((k, repr(v)) for k, v in self.options.items())))
        hit = self.cache and key in _SOLVER_CACHE
        if hit:
            solver, layout = _SOLVER_CACHE[key]
            _SOLVER_CACHE.move_to_end(key)
        else:
            x, par, f, g, layout = self.structure(problem.objective)
            solver = ca.nlpsol(f"{self.name}_deployment", "ipopt",
                               {"x": x, "p": par, "f": f, "g": g},
                               {**self.options, **layout.get("nlpsol_options", {})})
            if self.cache:
                _SOLVER_CACHE[key] = (solver, layout)
                while len(_SOLVER_CACHE) > SOLVER_CACHE_SIZE:
                    _SOLVER_CACHE.popitem(last=False)
        lbx, ubx, lbg, ubg = self.bounds(problem, layout)
        par = self.parameters(problem)
        build = time.perf_counter() - start
        return Program(solver, par, lbx, ubx, lbg, ubg, build, hit, self, problem, layout)

    @abc.abstractmethod
    def cache_key(self, problem: DeploymentProblem) -> tuple:
        """Hashable description of everything :meth:`structure` depends on."""

    @abc.abstractmethod
    def structure(self, objective: str):
        """Symbolic NLP: ``(x, par, f, g, layout)``."""

    @abc.abstractmethod
    def parameters(self, problem: DeploymentProblem) -> np.ndarray:
        """Numeric values of ``par`` for ``problem``."""

    @abc.abstractmethod
    def bounds(self, problem: DeploymentProblem, layout: dict):
        """``(lbx, ubx, lbg, ubg)`` of ``problem``."""

    @abc.abstractmethod
    def default_guess(self, problem: DeploymentProblem, layout: dict, kind: str) -> np.ndarray:
        """A named initial point."""

    @abc.abstractmethod
    def unpack(self, program: Program, x: np.ndarray, **info) -> Solution:
        """Solution object from the optimal decision vector."""

    @abc.abstractmethod
    def guess_from(self, program: Program, solution: Solution) -> np.ndarray:
        """Decision vector of ``program`` interpolated from another solution."""
