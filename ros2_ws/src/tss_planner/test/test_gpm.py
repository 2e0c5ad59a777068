"""The Gauss pseudospectral transcription: convergence, an analytic solution, mesh
refinement, warm starts, solver reuse and the between-point tension bound."""

import numpy as np
import pytest

from tss_planner import verify
from tss_planner.gpm import GaussPseudospectral
from tss_planner.mesh import Mesh, geometric_mesh, ph_refinement
from tss_planner.planner import plan
from tss_planner.transcription import clear_solver_cache


def solve(problem, mesh, **options):
    program = GaussPseudospectral(mesh, **options).transcribe(problem)
    sol, _ = program.solve()
    assert sol.success, sol.status
    return program, sol


def test_verified_error_falls_spectrally_with_the_number_of_points(make_problem):
    """4 clustered intervals, N = 4..12 LG points each, no refinement."""
    problem = make_problem("improved")
    errors = []
    for n in (4, 6, 8, 10, 12):
        _, sol = solve(problem, geometric_mesh(4, n, 2.5))
        errors.append(verify.integrate(sol).final_state_error_m)
    assert all(b < a for a, b in zip(errors, errors[1:])), errors
    # exponential, not algebraic: three decades over 8 more points per interval
    assert errors[-1] < 1e-3 * errors[0], errors


def test_cost_agrees_with_a_much_finer_mesh(make_problem, default_plans):
    """Improved objective: default 8 x 12 against 16 x 16 (2.7 x the points), 1e-3 relative."""
    fine = make_problem("improved", mesh=(16, 16, 1.35), refinements=0)
    fine_result = plan(fine)
    assert fine_result.success, fine_result.message
    assert default_plans["improved"].cost == pytest.approx(fine_result.cost, rel=1e-3)


def test_without_switch_resolution_the_optimal_cost_sits_above_a_finer_mesh(make_problem):
    """The optimal objective is linear in the tension (bang and singular arcs); with the
    verified-error refinement only (``refinement: error``) the Bernstein bound smooths
    the switches: the 8 x 12 mesh is above a 16 x 12 one, by less than 0.5 %."""
    coarse = plan(make_problem("optimal").with_changes(mesh={"refinement": "error"}))
    fine = plan(make_problem("optimal", mesh=(16, 12, 1.35), refinements=0))
    assert coarse.success and fine.success, (coarse.message, fine.message)
    assert fine.cost <= coarse.cost <= fine.cost * 1.005
    assert coarse.mesh.switches == ()


def test_station_keeping_is_solved_exactly(make_problem):
    """L0 = Lf, theta = 0: T = 3 m w^2 L, zero cost (physics.md §2)."""
    problem = make_problem("improved", initial_length_m=600.0)
    result = plan(problem)
    assert result.success, result.message
    # IPOPT stops at a 1e-9 scaled tolerance: theta ~ 1e-6 rad, a quadratic cost ~ 1e-12
    assert 0.0 <= result.cost < 1e-9
    expected = 3 * problem.reduced_mass_kg * problem.orbit_rate_rad_s ** 2 * 600.0
    prof = result.profile
    # the tension barely moves the state over the 12 s first interval, so IPOPT's
    # tolerance leaves it determined to ~1e-5 there (1e-7 on the long intervals)
    assert np.allclose(prof.tension, expected, rtol=1e-4, atol=0)
    assert np.max(np.abs(prof.length - 600.0)) < 1e-3
    assert np.max(np.abs(prof.theta)) < 1e-5
    assert result.final_state_error_m < 1e-5


def test_refinement_brings_a_coarse_mesh_within_tolerance(make_problem):
    coarse = make_problem("improved", mesh=(4, 4, 2.0), refinements=0)
    first = plan(coarse)
    assert not first.success and first.solver_status == "Solve_Succeeded"
    assert first.final_state_error_m > coarse.tolerance_m
    assert "exceeds the tolerance" in first.message
    refined = plan(coarse.with_changes(mesh={"max_refinements": 5}))
    assert refined.success, refined.message
    assert refined.refinements > 0 and refined.collocation_points > first.collocation_points
    assert refined.final_state_error_m <= coarse.tolerance_m


def test_ph_refinement_rule():
    mesh = Mesh((0.0, 0.5, 1.0), (10, 18))
    new = ph_refinement(mesh, np.array([1e-3, 1.0]), 1e-2, n_min=6, n_max=20)
    # interval 0 meets the target; interval 1 would need 18 + 3 > 20 points: split in 4 x 6
    assert new.points == (10, 6, 6, 6, 6)
    assert np.allclose(new.breaks, [0, 0.5, 0.625, 0.75, 0.875, 1.0])
    grown = ph_refinement(Mesh((0.0, 1.0), (8,)), np.array([1e3]), 1e-3, 4, 30)
    assert grown.points == (8 + int(np.ceil(np.log(1e6) / np.log(8))),)
    assert ph_refinement(mesh, np.zeros(2), 1e-3, 4, 20) is mesh


def test_warm_start_from_the_solution_needs_fewer_iterations(make_problem):
    """Primal warm start only (no multipliers): IPOPT still re-centres, but faster."""
    problem = make_problem("improved")
    program, sol = solve(problem, geometric_mesh(8, 12, 2.0))
    again, _ = program.solve(sol)
    assert again.success and again.iterations < sol.iterations
    assert again.cost == pytest.approx(sol.cost, rel=1e-8)


def test_solver_is_reused_across_requests_on_the_same_mesh(make_problem):
    clear_solver_cache()
    mesh = geometric_mesh(6, 8, 2.0)
    a = GaussPseudospectral(mesh).transcribe(make_problem("improved"))
    b = GaussPseudospectral(mesh).transcribe(make_problem("improved", final_length_m=500.0))
    assert not a.cached and b.cached and a.solver is b.solver
    sol_b, _ = b.solve()
    direct, _ = GaussPseudospectral(mesh, cache=False).transcribe(
        make_problem("improved", final_length_m=500.0)).solve()
    assert sol_b.cost == pytest.approx(direct.cost, rel=1e-9)


def test_bernstein_bound_keeps_the_tension_within_bounds_between_points(make_problem):
    """Plain GPM bounds the tension at the LG points only; its polynomial overshoots."""
    problem = make_problem("optimal")
    t = np.linspace(0.0, problem.duration_s, 30001)
    mesh = geometric_mesh(8, 12, 2.0)
    _, plain = solve(problem, mesh, control_bounds="lg")
    _, bern = solve(problem, mesh, control_bounds="bernstein")
    lo, hi = problem.tension_min_n, problem.tension_max_n
    over = max(np.max(plain.control(t)) - hi, lo - np.min(plain.control(t)))
    assert over > 1e-3  # the plain interpolant leaves [Tmin, Tmax] by more than 1 mN
    tb = bern.control(t)
    assert lo - 1e-8 <= tb.min() and tb.max() <= hi + 1e-8
