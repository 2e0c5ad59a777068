"""The plan() facade: the two objectives, bounds along the verified trajectory, the
calibrated figures of physics.md §7, retrieval, and clean refusals of bad requests."""

import math

import numpy as np
import pytest

from tss_planner import verify
from tss_planner.collocation import legendre_gauss
from tss_planner.planner import plan, plan_request
from tss_planner.problem import DeploymentProblem

TENSION_TOL_N = 1e-6
"""Tension bounds hold to IPOPT's constraint tolerance (1e-9 scaled, ~1e-9 N here);
1 uN leaves margin and is 2.5e-6 of Tmax."""


def test_improved_profile_has_smaller_peak_acceleration(default_plans):
    opt, imp = default_plans["optimal"], default_plans["improved"]
    assert opt.success and imp.success
    peak_opt = np.max(np.abs(opt.profile.acceleration))
    peak_imp = np.max(np.abs(imp.profile.acceleration))
    assert peak_imp < 0.5 * peak_opt


@pytest.mark.parametrize("objective", ["optimal", "improved"])
def test_tension_bounds_hold_along_the_dense_verified_trajectory(default_plans, objective):
    result = default_plans[objective]
    p = result.problem
    traj = verify.integrate(result.solution)
    dense = traj.sample(np.linspace(0.0, p.duration_s, 60001))  # 20 Hz
    assert dense["tension"].min() >= p.tension_min_n - TENSION_TOL_N
    assert dense["tension"].max() <= p.tension_max_n + TENSION_TOL_N
    # the verified trajectory is the one the profile reports, and it deploys monotonically
    assert np.min(dense["velocity"]) > -1e-6
    assert traj.final_state_error_m == pytest.approx(result.final_state_error_m, rel=1e-9)


@pytest.mark.parametrize("objective, swing, angle, v0", [
    ("optimal", 190.0, 36.0, 2.4),
    ("improved", 220.0, 42.0, 0.8),
])
def test_calibrated_figures_of_physics_md_section_7(default_plans, objective, swing, angle, v0):
    """A colleague's independent calibration (physics.md §7); 5 % on swing and angle,
    10 % on the start velocity (the table gives two significant figures)."""
    m = default_plans[objective].metrics
    assert m["peak_swing_m"] == pytest.approx(swing, rel=0.05)
    assert m["peak_angle_deg"] == pytest.approx(angle, rel=0.05)
    assert m["start_velocity_m_s"] == pytest.approx(v0, rel=0.10)


def test_improved_tension_range_matches_section_7(default_plans):
    m = default_plans["improved"].metrics
    assert m["tension_min_n"] == pytest.approx(0.0015, abs=0.0005)
    assert m["tension_max_n"] == pytest.approx(0.13, rel=0.05)
    assert m["final_tension_n"] == pytest.approx(m["tension_max_n"], rel=1e-6)


def test_result_and_profile_are_complete(default_plans):
    r = default_plans["improved"]
    assert r.success and r.solver_status == "Solve_Succeeded"
    assert r.final_state_error_m < r.problem.tolerance_m
    assert r.iterations > 0 and r.collocation_points == 96 and r.solve_time_s > 0
    prof = r.profile
    assert prof.t[0] == 0.0 and prof.t[-1] == 3000.0 and np.allclose(np.diff(prof.t), 1.0)
    assert prof.length[0] == pytest.approx(10.0, abs=1e-9)
    assert prof.length[-1] == pytest.approx(600.0, abs=r.final_state_error_m + 1e-9)
    assert prof.theta[0] == 0.0 and prof.theta_dot[0] == 0.0
    assert 0.0 <= prof.velocity[0] <= r.problem.initial_velocity_max_m_s
    assert set(r.summary()) == {"success", "message", "objective", "cost",
                                "final_state_error_m", "solve_time_s", "build_time_s",
                                "iterations",
                                "collocation_points", "solver_status", "solver_statuses",
                                "start_time_s"}
    assert r.summary()["solver_status"] == "Solve_Succeeded"


def test_retrieval(make_problem):
    result = plan(make_problem("improved", initial_length_m=600.0, final_length_m=300.0))
    assert result.success, result.message
    assert "retrieval" in result.message
    prof = result.profile
    assert np.max(prof.velocity) < 1e-6  # monotone reel-in
    assert prof.length[-1] == pytest.approx(300.0, abs=0.1)
    assert np.min(prof.tension) >= -TENSION_TOL_N


BAD_REQUESTS = [
    dict(tension_min_n=0.5, tension_max_n=0.1),
    dict(initial_length_m=-1.0),
    dict(initial_length_m=0.0),
    dict(final_length_m=0.0),
    dict(duration_s=0.0),
    dict(duration_s=-10.0),
    dict(final_length_m=math.nan),
    dict(duration_s=math.inf),
    dict(tension_max_n=math.nan),
    dict(tension_min_n=-0.1),
    dict(objective="fastest"),
    dict(initial_length_m="ten"),
]


@pytest.mark.parametrize("fields", BAD_REQUESTS, ids=[str(f) for f in BAD_REQUESTS])
def test_invalid_input_is_refused_before_solving(make_problem, fields):
    problem = make_problem("improved").with_changes(**fields)
    result = plan(problem)
    assert not result.success and result.solver_status == "invalid_input"
    assert result.iterations == 0 and result.profile is None
    assert result.message.startswith("The plan request was refused:") and len(result.message) > 50


def test_unreachable_length_is_refused_by_the_jacobi_bound(make_problem):
    result = plan(make_problem("improved", duration_s=30.0))
    assert not result.success and result.solver_status == "infeasible"
    assert "cannot be reached in 30 s" in result.message and result.iterations == 0


def test_tension_range_that_cannot_stop_the_tether_is_reported_infeasible(make_problem):
    """Tmax = 0.01 N is far below the 0.088 N that holds 600 m (3 m w^2 Lf)."""
    result = plan(make_problem("improved", tension_max_n=0.01))
    assert not result.success
    assert result.solver_status in ("Infeasible_Problem_Detected", "Restoration_Failed")
    assert "No deployment satisfies the constraints" in result.message
    assert result.profile is None


def test_a_converged_plan_beyond_tolerance_is_a_failure(make_problem):
    result = plan(make_problem("improved", mesh=(8, 12, 2.0), refinements=0, tolerance_m=1e-9))
    assert result.solver_status == "Solve_Succeeded" and not result.success
    assert result.final_state_error_m > 1e-9 and "exceeds the tolerance" in result.message


def test_plan_never_raises_for_a_bad_scenario_or_override():
    r = plan("no-such-scenario-name")
    assert not r.success and "no-such-scenario-name" in r.message
    r = plan(None, not_a_field=1.0)
    assert not r.success and "not_a_field" in r.message


def test_plan_request_uses_explicit_values_and_point_budget(scenario):
    r = plan_request(scenario, 10.0, 500.0, 2500.0, 0.0, 0.4, "improved", 40)
    assert r.success, r.message
    assert r.problem.final_length_m == 500.0 and r.problem.duration_s == 2500.0
    assert r.collocation_points >= 40
    assert r.profile.length[-1] == pytest.approx(500.0, abs=0.1)


@pytest.mark.parametrize("args", [
    dict(objective="quick"),
    dict(collocation_points=-3),
    dict(collocation_points=1),
    dict(collocation_points=True),
    dict(final_length="600"),
    dict(duration=math.nan),
    dict(tension_min=0.3, tension_max=0.2),
    dict(initial_length=0.0),
])
def test_plan_request_refuses_bad_arguments(scenario, args):
    base = dict(initial_length=10.0, final_length=600.0, duration=3000.0, tension_min=0.0,
                tension_max=0.4, objective="improved", collocation_points=0)
    base.update(args)
    r = plan_request(scenario, **base)
    assert not r.success and r.iterations == 0 and len(r.message) > 40
    assert math.isnan(r.cost)


def test_problem_validation_lists_every_issue():
    issues = DeploymentProblem(initial_length_m=-1.0, duration_s=0.0, tension_min_n=1.0,
                               tension_max_n=0.5).problems()
    assert len(issues) == 3
    with pytest.raises(ValueError, match="minimum tension 1.0 N exceeds"):
        DeploymentProblem(tension_min_n=1.0, tension_max_n=0.5).validate()


# ------------------------------------------------------------------ classical GPM (the paper's)
def classical(make_problem, objective: str, points: int = 30):
    """One interval of ``points`` LG points, bounds at the points only, no refinement."""
    return make_problem(objective, mesh=(1, points, 1.0), refinements=0, tolerance_m=1.0).with_changes(
        mesh={"control_bounds": "lg", "max_points_per_interval": points})


@pytest.fixture(scope="module")
def classical_plans(make_problem):
    return {obj: plan(classical(make_problem, obj)) for obj in ("optimal", "improved")}


def test_classical_gpm_optimal_plan_rings_outside_the_bounds_between_points(classical_plans):
    """The bang-bang optimum on one polynomial: bounds hold at the 30 LG points (to the
    solver's tolerance) but the interpolated, flown tension leaves them in between, and
    the plan's message says so.  The improved objective is smooth enough to stay within."""
    opt = classical_plans["optimal"]
    assert opt.success, opt.message
    nodes, _ = legendre_gauss(30)
    at_points = opt.solution.control((nodes + 1.0) / 2.0 * opt.problem.duration_s)
    assert at_points.min() >= -TENSION_TOL_N and at_points.max() <= 0.4 + TENSION_TOL_N
    assert opt.profile.tension.min() < -0.05 and opt.profile.tension.max() > 0.45
    assert "leaves [0, 0.4] N" in opt.message and "bernstein" in opt.message
    imp = classical_plans["improved"]
    assert imp.success and imp.profile.tension.min() > 0.0
    assert "leaves" not in imp.message


def test_bernstein_bounds_keep_the_same_objective_within_the_bounds(default_plans):
    """The project's default transcription for the same optimal objective: no warning,
    tension within the bounds at every sample."""
    opt = default_plans["optimal"]
    assert "leaves" not in opt.message
    assert opt.profile.tension.min() >= -TENSION_TOL_N


def test_the_plan_ends_at_rest(classical_plans, default_plans):
    """L'(tf) = 0 is a constraint: the profile's last command stops the winch, also
    where the verified trajectory keeps a residual velocity (classical plan, ~1e-4 m/s)."""
    for result in (*classical_plans.values(), *default_plans.values()):
        assert result.profile.t[-1] == result.problem.duration_s
        assert result.profile.velocity[-1] == 0.0
        # no jump: 1 s before, the velocity is what the braking brings to ~0 in that second
        dt = result.profile.t[-1] - result.profile.t[-2]
        assert abs(result.profile.velocity[-2]) <= np.max(np.abs(result.profile.acceleration)) * dt + 1e-3


def test_unknown_control_bounds_are_refused(make_problem):
    result = plan(make_problem("improved").with_changes(mesh={"control_bounds": "nowhere"}))
    assert not result.success and result.solver_status == "invalid_input"
    assert "control bounds must be one of bernstein, dense, lg" in result.message


@pytest.mark.parametrize("objective", ["optimal", "improved"])
def test_the_documented_cost_formula_gives_the_reported_cost(default_plans, objective):
    """physics.md §5, SI form: J = integral (a w theta^2 + (r / w) theta_dot^2
    [+ c / (Lf^2 w^3) L_ddot^2]) dt with a = r = 1, c = 0.1, recomputed by Simpson's rule
    from the verified trajectory sampled every 0.05 s (not from the collocation
    quadrature); 1e-4 relative covers the verified/collocated difference."""
    from scipy.integrate import simpson
    r = default_plans[objective]
    p = r.problem
    assert (p.weights.angle, p.weights.rate, p.weights.acceleration) == (1.0, 1.0, 0.1)
    t = np.linspace(0.0, p.duration_s, 60001)
    s = verify.integrate(r.solution).sample(t)
    w = p.orbit_rate_rad_s
    g = w * s["theta"] ** 2 + s["theta_dot"] ** 2 / w
    if objective == "improved":
        g = g + 0.1 * s["acceleration"] ** 2 / (p.final_length_m ** 2 * w ** 3)
    assert simpson(g, x=t) == pytest.approx(r.cost, rel=1e-4)


# ------------------------------------------------------------------ paper 5.2.1 unchanged
@pytest.mark.parametrize("name", ["paper-5.2.1-optimal", "paper-5.2.1-optimal-bounded"])
def test_the_paper_5_2_1_plans_skip_the_switch_refinement(name):
    """Issue 17: the switch-resolving refinement must not change the reproduction's
    plans.  ``lg`` skips it whatever ``refinement`` says; the bounded variant sets
    ``refinement: error``.  Either way the profile is bit for bit the one of the
    verified-error refinement (the algorithm of the reproduction)."""
    r = plan(name)
    assert r.success, r.message
    assert r.mesh.switches == () and len(r.solver_statuses) == r.refinements + 1
    again = plan(name, mesh={"refinement": "error"})
    np.testing.assert_array_equal(r.profile.columns(), again.profile.columns())


def test_the_paper_5_2_1_classical_plan_keeps_its_ringing():
    """The reproduction's known properties of this plan (README, scenario file): the
    single 36-point polynomial rings down to -0.14 N and misses the planned end
    state by 4.6 m when flown."""
    r = plan("paper-5.2.1-optimal")
    assert r.problem.mesh.control_bounds == "lg" and r.collocation_points == 36
    assert r.metrics["tension_min_n"] == pytest.approx(-0.14, abs=0.005)
    assert r.final_state_error_m == pytest.approx(4.6, abs=0.05)
