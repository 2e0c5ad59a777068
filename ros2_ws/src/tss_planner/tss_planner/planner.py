"""The planner facade: ``plan(...) -> PlanResult`` and the ROS service entry point.

``plan`` validates the request, transcribes it with the Gauss pseudospectral method
(:mod:`tss_planner.gpm`), solves it with IPOPT, verifies it by forward integration
(:mod:`tss_planner.verify`) and, while the verified final-state error exceeds the
tolerance, refines the mesh where the per-interval defect is largest and re-solves
warm-started.  A plan whose verified error exceeds ``tolerance_m`` is a failure
whatever IPOPT said.  Bad input never raises out of :func:`plan` or
:func:`plan_request`: the result says ``success=False`` and why, in a sentence.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tss_common.profile import Profile, profile_metrics, sample_times
from tss_common.scenario import Scenario, SettingsError, find_scenario, load_scenario
from tss_planner import switches, verify
from tss_planner.gpm import GaussPseudospectral
from tss_planner.mesh import Mesh, geometric_mesh, ph_refinement
from tss_planner.problem import OBJECTIVES, DeploymentProblem

INFEASIBLE_STATUSES = {"Infeasible_Problem_Detected", "Restoration_Failed",
                       "Error_In_Step_Computation", "Not_Enough_Degrees_Of_Freedom",
                       "Search_Direction_Becomes_Too_Small"}


@dataclass
class PlanResult:
    """Outcome of a planning request.

    Attributes
    ----------
    success : bool
        True only if IPOPT converged and the verified error is within tolerance.
    message : str
        A sentence for users.
    objective : str
        ``optimal`` or ``improved``.
    cost : float
        Objective value of the last solve, scaled time (dimensionless; NaN if none).
    final_state_error_m : float
        Verified final-state error [m] (:mod:`tss_planner.verify`; NaN if none).
    solve_time_s : float
        NLP build plus IPOPT time over every pass (probe included) [s].
    build_time_s : float
        The NLP build part of ``solve_time_s`` [s].
    iterations : int
        IPOPT iterations over every pass.
    collocation_points : int
        LG points of the last mesh.
    solver_status : str
        IPOPT's own return status of the last solve (``Solve_Succeeded``,
        ``Solved_To_Acceptable_Level``, ``Maximum_Iterations_Exceeded``,
        ``Restoration_Failed``, ...), or ``invalid_input``, ``infeasible`` (refused
        before solving) or ``exception``.
    profile : Profile or None
        The verified trajectory sampled at ``sample_rate_hz``.
    intervals : int
        Mesh intervals of the last solve.
    refinements : int
        Mesh refinements performed.
    verify_time_s : float
        Time spent in forward integration [s].
    metrics : dict
        :func:`tss_common.profile.profile_metrics` of the profile.
    problem : DeploymentProblem or None
    solution : tss_planner.transcription.Solution or None
    mesh : Mesh or None
    solver_statuses : list of str
        IPOPT's status of every solve, in order (first guess, second guess, passes).
    """

    success: bool
    message: str
    objective: str
    cost: float = math.nan
    final_state_error_m: float = math.nan
    solve_time_s: float = 0.0
    build_time_s: float = 0.0
    iterations: int = 0
    collocation_points: int = 0
    solver_status: str = ""
    profile: Profile | None = None
    intervals: int = 0
    refinements: int = 0
    verify_time_s: float = 0.0
    metrics: dict = field(default_factory=dict)
    problem: DeploymentProblem | None = None
    solution: Any = None
    mesh: Mesh | None = None
    solver_statuses: list = field(default_factory=list)

    @property
    def converged(self) -> bool:
        """Whether IPOPT's last solve met its tolerances (requested or acceptable)."""
        return self.solver_status in ("Solve_Succeeded", ACCEPTABLE)

    def summary(self) -> dict:
        """The JSON summary (non-finite numbers become ``None``)."""
        def num(v):
            return float(v) if v is not None and math.isfinite(v) else None
        return {
            "success": bool(self.success),
            "message": self.message,
            "objective": self.objective,
            "cost": num(self.cost),
            "final_state_error_m": num(self.final_state_error_m),
            "solve_time_s": num(self.solve_time_s),
            "build_time_s": num(self.build_time_s),
            "iterations": int(self.iterations),
            "collocation_points": int(self.collocation_points),
            "solver_status": self.solver_status,
            "solver_statuses": list(self.solver_statuses),
            "start_time_s": float(self.problem.start_time_s) if self.problem else 0.0,
        }

    def metadata(self) -> dict:
        """``key: value`` pairs for the profile CSV header."""
        meta = {"created_by": "tss_planner (Gauss pseudospectral, dumbbell)",
                "scenario": self.problem.scenario_name if self.problem else "",
                **{k: v for k, v in self.summary().items() if k != "solver_statuses"},
                "solver_statuses": " ".join(self.solver_statuses),
                "intervals": self.intervals, "refinements": self.refinements}
        if self.problem is not None:
            p = self.problem
            meta.update(initial_length_m=p.initial_length_m, final_length_m=p.final_length_m,
                        duration_s=p.duration_s, tension_min_n=p.tension_min_n,
                        tension_max_n=p.tension_max_n, reduced_mass_kg=p.reduced_mass_kg,
                        orbit_rate_rad_s=p.orbit_rate_rad_s, tolerance_m=p.tolerance_m,
                        sample_rate_hz=p.sample_rate_hz)
        return meta


def resolve_scenario(name_or_path: str = "default"):
    """Load a scenario; the name ``default`` falls back to ``Scenario()`` if no file exists.

    Parameters
    ----------
    name_or_path : str
        Shipped scenario name or YAML path.

    Returns
    -------
    tss_common.scenario.Scenario
    """
    if name_or_path in ("", "default"):
        try:
            find_scenario("default")
        except SettingsError:
            return Scenario(name="default")
        return load_scenario("default")
    return load_scenario(name_or_path)


def _refused(message: str, objective: Any, status: str = "invalid_input", **kw) -> PlanResult:
    obj = objective if isinstance(objective, str) else str(objective)
    return PlanResult(success=False, message=message, objective=obj, solver_status=status, **kw)


def _problem_from(source, objective, overrides) -> DeploymentProblem:
    if isinstance(source, DeploymentProblem):
        problem = source
    elif source is None or isinstance(source, str):
        problem = DeploymentProblem.from_scenario(resolve_scenario(source or "default"))
    else:
        problem = DeploymentProblem.from_scenario(source)
    changes = dict(overrides)
    if objective is not None:
        changes["objective"] = objective
    return problem.with_changes(**changes) if changes else problem


def _infeasible_sentence(p: DeploymentProblem, status: str, mesh: Mesh) -> str:
    kind = "retrieval" if p.direction < 0 else "deployment"
    return (f"No {kind} satisfies the constraints (IPOPT, from two initial guesses on a mesh "
            f"of {mesh.total_points} collocation points: {status}): the tether cannot go "
            f"from {p.initial_length_m:g} m to {p.final_length_m:g} m and come to rest on the "
            f"local vertical in {p.duration_s:g} s with the tension between "
            f"{p.tension_min_n:g} N and {p.tension_max_n:g} N and a start velocity of at most "
            f"{p.initial_velocity_max_m_s:g} m/s; widen the tension range, lengthen the "
            f"duration or relax the final angle band (or, on a very coarse mesh, add points).")


REFINE_SAFETY = 10.0
"""Local errors amplify on their way to tf; intervals aim at tolerance / (10 K)."""


def _refine(mesh: Mesh, errors: np.ndarray, problem: DeploymentProblem) -> Mesh:
    """ph refinement aiming each interval's defect at ``tolerance / (10 K)``."""
    m = problem.mesh
    target = problem.tolerance_m / (REFINE_SAFETY * mesh.intervals)
    n_min = min(m.points_per_interval, m.max_points_per_interval)
    new = ph_refinement(mesh, errors, target, n_min, m.max_points_per_interval)
    if new is mesh:  # every interval meets its share yet the sum does not: refine the worst
        worst = int(np.argmax(np.where(np.isfinite(errors), errors, np.inf)))
        new = ph_refinement(mesh, np.where(np.arange(errors.size) == worst, np.inf, 0.0),
                            target, n_min, m.max_points_per_interval)
    return new


def plan(source=None, *, objective: str | None = None, initial_mesh: Mesh | None = None,
         transcription_options: dict | None = None, **overrides) -> PlanResult:
    """Plan a deployment (or retrieval) profile and verify it.

    Parameters
    ----------
    source : Scenario, DeploymentProblem, str or None
        A scenario object, a ready problem, a scenario name/path, or ``None`` for the
        default scenario.
    objective : {"optimal", "improved"}, optional
        Overrides the scenario's objective.
    initial_mesh : Mesh, optional
        First mesh; default the geometric mesh of the problem's ``mesh`` options.
    transcription_options : dict, optional
        Keyword arguments of :class:`~tss_planner.gpm.GaussPseudospectral`.
    **overrides
        Fields of :class:`~tss_planner.problem.DeploymentProblem` (SI units);
        ``mesh`` may be a :class:`~tss_planner.problem.MeshOptions` or a dict of its
        fields.

    Returns
    -------
    PlanResult
        Never raises for bad input; ``success`` is False with a message instead.
    """
    try:
        problem = _problem_from(source, objective, overrides)
    except Exception as exc:  # bad scenario, unknown override, wrong type
        return _refused(f"The plan request was refused: {exc}", objective or "")
    issues = problem.problems()
    if issues:
        return _refused("The plan request was refused: " + " ".join(issues),
                        problem.objective, problem=problem)
    issues = problem.feasibility_problems()
    if issues:
        return _refused("The plan request was refused: " + " ".join(issues),
                        problem.objective, status="infeasible", problem=problem)
    try:
        return _solve_verified(problem, initial_mesh, transcription_options or {})
    except Exception as exc:  # solver or integrator exceptions must not escape
        return _refused(f"The planner failed unexpectedly: {type(exc).__name__}: {exc}",
                        problem.objective, status="exception", problem=problem)


ACCEPTABLE = "Solved_To_Acceptable_Level"
"""IPOPT's status when it met only its acceptable tolerances (a failure if ``strict``)."""
SWITCH_PASSES = 3
"""Most solves on meshes built from the detected arcs (:mod:`tss_planner.switches`)."""
SWITCH_SETTLED = 0.005
"""Arcs count as settled when their labels repeat and no switch moved by more than this
fraction of the horizon [-]."""
RESIDUAL_PASSES = 1
"""ph refinements on the collocation residual after the switch passes."""
RESIDUAL_TOL_M = 1.0
"""Residual (:func:`tss_planner.switches.residual_errors`) that triggers a refinement [m]."""
WARM_IPOPT = {"ipopt.mumps_scaling": 0}
"""IPOPT options of the arc passes: MUMPS without its own scaling of the KKT matrix (its
automatic choice costs more than the factorisation on these arc meshes: the default
arc pass takes 120 iterations at about 18 ms instead of 97 at 6 ms, to the same
optimum).  A smaller ``mu_init`` would not matter: the adaptive barrier strategy
ignores it."""


def _settled(old: list, new: list) -> bool:
    if [a[0] for a in old] != [a[0] for a in new]:
        return False
    return all(abs(a[2] - b[2]) <= SWITCH_SETTLED for a, b in zip(old[:-1], new[:-1]))


def _next_mesh(state: dict, sol, base: Mesh, problem: DeploymentProblem):
    """The switch-resolving step: meshes of the detected arcs, then residual ph refinement.

    Returns ``None`` when this step has nothing left to do (one smooth arc, or the
    arcs settled and the residual within :data:`RESIDUAL_TOL_M`).
    """
    if state["switch"] < SWITCH_PASSES:
        state["switch"] += 1
        arcs = switches.detect_arcs(sol)
        if len(arcs) > 1 and not _settled(state["arcs"], arcs):
            state["arcs"] = arcs
            return switches.arc_mesh(arcs, base)
        if len(arcs) <= 1 and not state["arcs"]:
            return None  # one smooth arc: nothing to resolve
        state["switch"] = SWITCH_PASSES
    if not sol.mesh.switches or state["residual"] >= RESIDUAL_PASSES:
        return None
    state["residual"] += 1
    errors = switches.residual_errors(sol)
    n_max = problem.mesh.max_points_per_interval
    new = ph_refinement(sol.mesh, errors, RESIDUAL_TOL_M, min(switches.POINTS, n_max), n_max)
    return None if new is sol.mesh else new


def _probe(problem: DeploymentProblem, mesh: Mesh, options: dict, state: dict):
    """The first switch-resolving pass: arcs of a probe bounded at the LG points only.

    The probe solves the first mesh with ``control_bounds: lg``: with no bound between
    the points its tension reaches the bounds where the optimum does, and its values
    at the LG points show the arcs (:func:`tss_planner.switches.detect_arcs`
    ``at_points``) that the conservatively bounded plan hides.  The probe's plan is
    never the result (its polynomial rings outside the bounds), only the arcs and
    the initial guess of the first arc mesh.

    Returns
    -------
    (Mesh or None, Solution or None, float, int, str)
        The arc mesh and the probe (None, None if it failed or found one arc),
        build + solve time [s], IPOPT iterations and status.
    """
    program = GaussPseudospectral(mesh, **{**options, "control_bounds": "lg"}).transcribe(problem)
    sol, elapsed = program.solve()
    info = (program.build_time_s + elapsed, sol.iterations, sol.status)
    state["build"] += program.build_time_s
    if not sol.success:
        return (None, None, *info)
    arcs = switches.detect_arcs(sol, at_points=True)
    if len(arcs) <= 1:
        return (None, None, *info)
    state.update(switch=1, arcs=arcs, probe=True)
    return (switches.arc_mesh(arcs, mesh), sol, *info)


def _resolved(sol, err: float, problem: DeploymentProblem) -> bool:
    """Whether a verified plan on an arc mesh needs no further pass: within tolerance and
    its collocation residual (:func:`tss_planner.switches.residual_errors`) below
    :data:`RESIDUAL_TOL_M` on every interval."""
    return (bool(sol.mesh.switches) and err <= problem.tolerance_m
            and float(np.max(switches.residual_errors(sol))) <= RESIDUAL_TOL_M)


def _solve_verified(problem: DeploymentProblem, mesh: Mesh | None, options: dict) -> PlanResult:
    """:func:`_solve_passes`, with the build time of every NLP it built."""
    state = {"switch": 0, "residual": 0, "arcs": [], "build": 0.0}
    result = _solve_passes(problem, mesh, options, state)
    result.build_time_s = state["build"]
    return result


def _solve_passes(problem: DeploymentProblem, mesh: Mesh | None, options: dict,
                  state: dict) -> PlanResult:
    m = problem.mesh
    mesh = mesh or geometric_mesh(m.intervals, m.points_per_interval, m.clustering_ratio)
    base = mesh
    solve_time = verify_time = 0.0
    iterations = 0
    guess = None
    statuses = []
    options = {"control_bounds": m.control_bounds, **options}
    # Switches exist only where the running cost leaves the tension out (``optimal``;
    # ``improved`` penalises Lambda''^2, strictly convex in u, so its tension is
    # continuous); the classical GPM (``lg``) keeps the paper's refinement.
    resolve = (m.refinement == "switches" and m.control_bounds != "lg"
               and problem.objective == "optimal")
    if resolve and m.max_refinements > 0:
        found, probe, secs, its, status = _probe(problem, mesh, options, state)
        solve_time += secs
        iterations += its
        statuses.append(status)
        if found is not None:
            mesh, guess = found, probe
    best = None
    for refinement in range(m.max_refinements + 1):
        extra = {}
        if mesh.switches and "ipopt_options" not in options:
            extra["ipopt_options"] = WARM_IPOPT
        program = GaussPseudospectral(mesh, **options, **extra).transcribe(problem)
        sol, elapsed = program.solve(guess)
        solve_time += program.build_time_s + elapsed
        state["build"] += program.build_time_s
        iterations += sol.iterations
        if not sol.success and guess is None:  # a second opinion before calling it infeasible
            statuses.append(sol.status)
            sol, elapsed = program.solve("linear")
            solve_time += elapsed
            iterations += sol.iterations
        statuses.append(sol.status)
        common = dict(objective=problem.objective, cost=sol.cost, solve_time_s=solve_time,
                      iterations=iterations, collocation_points=sol.mesh.total_points,
                      solver_status=sol.status, intervals=sol.mesh.intervals,
                      refinements=refinement, problem=problem, solution=sol, mesh=sol.mesh,
                      solver_statuses=list(statuses))
        if not sol.success:
            if state.pop("probe", False) and best is None:  # the probe's arcs: start plainly
                mesh, guess = base, None
                state.update(switch=0, arcs=[])
                continue
            if best is not None:  # a refinement pass failed: keep the last verified plan
                sol, traj, mesh = best
                note = (f" A refinement pass stopped with IPOPT status {statuses[-1]}; the "
                        f"plan of the previous pass is kept.")
                return _finish(problem, sol, traj, solve_time, verify_time, iterations,
                               refinement, statuses, note)
            if sol.status in INFEASIBLE_STATUSES or guess is None:
                text = (_infeasible_sentence(problem, sol.status, mesh)
                        if sol.status in INFEASIBLE_STATUSES else
                        f"IPOPT stopped without a plan ({sol.status}) from two initial "
                        f"guesses; the request may be infeasible or badly scaled.")
            else:
                text = f"IPOPT failed ({sol.status}) on the refined mesh of pass {refinement + 1}."
            return PlanResult(False, text, verify_time_s=verify_time, **common)
        start = time.perf_counter()
        traj = verify.integrate(sol)
        verify_time += time.perf_counter() - start
        err = traj.final_state_error_m
        if traj.complete and (best is None or not resolve or _better(sol, traj, best, problem)):
            best = (sol, traj, sol.mesh)
        if refinement == m.max_refinements or not traj.complete:
            break
        if resolve and _resolved(sol, err, problem):
            break
        nxt = _next_mesh(state, sol, base, problem) if resolve else None
        if nxt is None:
            if err <= problem.tolerance_m:
                break
            start = time.perf_counter()
            errors = verify.local_errors(sol)
            verify_time += time.perf_counter() - start
            nxt = _refine(sol.mesh, errors, problem)
        mesh = nxt
        guess = sol
    note = ""
    if resolve and best is not None and best[0] is not sol and traj.complete:
        note = (f" The last refinement pass found a higher cost ({sol.cost:.6g}, another local "
                f"optimum); the verified plan of lower cost is kept.")
        sol, traj = best[0], best[1]
    return _finish(problem, sol, traj, solve_time, verify_time, iterations, refinement,
                   statuses, note)


def _better(sol, traj, best, problem: DeploymentProblem) -> bool:
    """Whether a verified pass beats the best so far: within tolerance and of lower cost
    (passes that only refine cannot raise the optimum beyond the discretisation error;
    a rise means IPOPT settled in another local optimum)."""
    ok = traj.final_state_error_m <= problem.tolerance_m
    ok_best = best[1].final_state_error_m <= problem.tolerance_m
    if ok != ok_best:
        return ok
    return sol.cost <= best[0].cost


def _finish(problem, sol, traj, solve_time, verify_time, iterations, refinement, statuses,
            note) -> PlanResult:
    """Sample the verified trajectory, judge the plan and say so (issue: honest status)."""
    err = traj.final_state_error_m
    profile = None
    metrics = {}
    p = problem
    if traj.complete:
        profile = Profile(**traj.sample(sample_times(p.duration_s, p.sample_rate_hz)))
        # The plan ends at rest (L'(tf) = 0 is one of its constraints): the winch stops
        # there.  The verified trajectory's residual end velocity belongs to the
        # final-state error; held as a command it would creep the tether after tf.
        profile.velocity[-1] = 0.0
        metrics = profile_metrics(profile)
        profile.t = profile.t + p.start_time_s  # mission time of a re-plan
    acceptable = sol.status == ACCEPTABLE
    ok = traj.complete and err <= p.tolerance_m and not (acceptable and p.strict)
    if not traj.complete:
        text = f"The plan did not survive forward integration ({traj.message})."
    elif err > p.tolerance_m:
        text = (f"IPOPT stopped ({sol.status}) but the verified final-state error {err:.3g} m "
                f"exceeds the tolerance {p.tolerance_m:g} m after {refinement} mesh "
                f"refinements; raise the mesh size or the tolerance.")
    elif acceptable and p.strict:
        text = (f"IPOPT stopped at {ACCEPTABLE} (it met only its acceptable tolerances, not "
                f"the requested ones) and the request is strict; the verified final-state "
                f"error was {err:.2g} m.")
    else:
        kind = {1: "deployment", -1: "retrieval", 0: "station keeping"}[p.direction]
        text = (f"Planned an {p.objective} {kind} "
                f"from {p.initial_length_m:g} m to {p.final_length_m:g} m in {p.duration_s:g} s; "
                f"the verified final-state error is {err:.2g} m (tolerance {p.tolerance_m:g} m).")
        if acceptable:
            text += (f" IPOPT stopped at {ACCEPTABLE}: converged to its acceptable "
                     f"tolerances only (the plan is verified; strict requests refuse it).")
        text += _bound_warning(profile, p)
    text += note
    result = PlanResult(ok, text, objective=p.objective, cost=sol.cost, solve_time_s=solve_time,
                        iterations=iterations, collocation_points=sol.mesh.total_points,
                        solver_status=sol.status, intervals=sol.mesh.intervals,
                        refinements=refinement, problem=p, solution=sol, mesh=sol.mesh,
                        final_state_error_m=err, profile=profile, metrics=metrics,
                        verify_time_s=verify_time, solver_statuses=list(statuses))
    if profile is not None:
        profile.metadata.update(result.metadata())
    return result


def _bound_warning(profile: Profile, p: DeploymentProblem) -> str:
    """A sentence when the flown tension leaves ``[Tmin, Tmax]`` between collocation points.

    With ``control_bounds: lg`` (the classical GPM) the bounds hold at the LG points
    only; the interpolated tension that the winch profile implies can ring outside
    them, and a negative one means the winch pays out faster than the tether can be
    kept straight: the flexible tether goes slack (docs/calibration.md).
    """
    tol = 1e-6 * max(1.0, abs(p.tension_max_n))  # IPOPT's constraint tolerance, with margin [N]
    low, high = float(np.min(profile.tension)), float(np.max(profile.tension))
    if low >= p.tension_min_n - tol and high <= p.tension_max_n + tol:
        return ""
    return (f" Between collocation points the flown tension leaves [{p.tension_min_n:g}, "
            f"{p.tension_max_n:g}] N (min {low:.3g} N, max {high:.3g} N): the flexible "
            f"tether can go slack where it is negative; control_bounds 'bernstein' keeps "
            f"the tension within the bounds everywhere.")


def _mesh_for_points(problem: DeploymentProblem, points: int) -> dict:
    """Mesh settings giving at least ``points`` LG points (intervals kept if possible)."""
    k = max(1, min(problem.mesh.intervals, points // 2))
    return {"intervals": k, "points_per_interval": max(2, math.ceil(points / k))}


def plan_request(scenario=None, initial_length=None, final_length=None, duration=None,
                 tension_min=None, tension_max=None, objective=None,
                 collocation_points: int = 0, *, initial_velocity=None, initial_angle=None,
                 initial_angle_rate=None, start_time=None, strict=None) -> PlanResult:
    """Entry point of the ROS planning service: a scenario plus explicit overrides.

    Parameters
    ----------
    scenario : Scenario, str or None
        Scenario object, name or path; ``None`` or ``""`` for the default.
    initial_length, final_length : float, optional
        L0 and Lf [m]; ``None`` keeps the scenario's.
    duration : float, optional
        tf [s], counted from ``start_time``; ``None`` keeps the scenario's.
    tension_min, tension_max : float, optional
        Tension bounds [N]; ``None`` keeps the scenario's.
    objective : {"optimal", "improved"}, optional
        ``None`` or ``""`` keeps the scenario's.
    collocation_points : int
        Total LG points of the first mesh; 0 is the planner default.
    initial_velocity : float, optional
        L'(0) [m/s], a constraint; ``None`` keeps the scenario's (free if its
        ``initial.separation_rate_m_s`` is null).
    initial_angle, initial_angle_rate : float, optional
        theta(0) [rad] and theta'(0) [rad/s]; ``None`` keeps the scenario's.
    start_time : float, optional
        Mission time of the start state [s] (the profile's first time).
    strict : bool, optional
        IPOPT's ``Solved_To_Acceptable_Level`` is then a failure.

    Returns
    -------
    PlanResult
        Never raises; a refused request has ``success=False`` and a message.
    """
    objective = objective or None
    if objective is not None and objective not in OBJECTIVES:
        return _refused(f"The plan request was refused: the objective must be one of "
                        f"{', '.join(OBJECTIVES)}, got {objective!r}.", objective)
    if (isinstance(collocation_points, bool) or not isinstance(collocation_points, (int, np.integer))
            or collocation_points < 0):
        return _refused(f"The plan request was refused: collocation_points must be an integer "
                        f">= 0 (0 = planner default), got {collocation_points!r}.",
                        objective or "")
    if 0 < collocation_points < 2:
        return _refused("The plan request was refused: at least 2 collocation points are "
                        "needed (0 = planner default).", objective or "")
    values = {"initial_length_m": initial_length, "final_length_m": final_length,
              "duration_s": duration, "tension_min_n": tension_min, "tension_max_n": tension_max,
              "initial_velocity_m_s": initial_velocity, "initial_angle_rad": initial_angle,
              "initial_angle_rate_rad_s": initial_angle_rate, "start_time_s": start_time}
    overrides = {}
    for key, value in values.items():
        if value is None:
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
            return _refused(f"The plan request was refused: {key} must be a number, got "
                            f"{value!r}.", objective or "")
        overrides[key] = float(value)
    if start_time is not None and not (math.isfinite(float(start_time)) and start_time >= 0.0):
        return _refused(f"The plan request was refused: the start time must be a finite "
                        f"number >= 0 s, got {start_time!r}.", objective or "")
    if strict is not None:
        overrides["strict"] = bool(strict)
    try:
        problem = _problem_from(scenario if scenario != "" else None, objective, overrides)
    except Exception as exc:
        return _refused(f"The plan request was refused: {exc}", objective or "")
    if collocation_points:
        problem = problem.with_changes(mesh=_mesh_for_points(problem, int(collocation_points)))
    return plan(problem)
