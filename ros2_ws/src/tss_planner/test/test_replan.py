"""Plans from any state (issue 17): a start off the vertical and the scenario's initial
section (the re-plan from a running simulation, which needs the dynamics:
tss_bringup/test/test_replan_running.py)."""

import math

import pytest

from tss_common.scenario import load_scenario
from tss_planner.planner import plan, plan_request
from tss_planner.problem import DeploymentProblem
from tss_planner.verify import dumbbell_rhs
from scipy.integrate import solve_ivp

TH0 = math.radians(5.0)


@pytest.fixture(scope="module")
def tilted(make_problem):
    return plan(make_problem("improved", initial_angle_rad=TH0))


def test_a_plan_from_five_degrees_reaches_its_end_state(tilted):
    r = tilted
    assert r.success, r.message
    assert r.profile.theta[0] == pytest.approx(TH0, abs=1e-9)
    assert r.profile.theta_dot[0] == pytest.approx(0.0, abs=1e-12)
    assert r.final_state_error_m <= r.problem.tolerance_m


def test_the_five_degree_plan_flown_by_an_independent_integration(tilted):
    """solve_ivp (LSODA, not the verifier's DOP853) of the SI dumbbell from the requested
    start under the plan's tension: final L, L', theta, theta' meet the end conditions."""
    r = tilted
    p = r.problem
    sol = r.solution
    y0 = [p.initial_length_m, r.profile.velocity[0], TH0, 0.0]

    def rhs(t, y):
        return dumbbell_rhs(y, float(sol.control(t)[0]), p.reduced_mass_kg, p.orbit_rate_rad_s)

    out = solve_ivp(rhs, (0.0, p.duration_s), y0, method="LSODA", rtol=1e-10,
                    atol=[1e-9, 1e-12, 1e-12, 1e-15], max_step=5.0)
    assert out.success
    length, velocity, theta, rate = out.y[:, -1]
    assert length == pytest.approx(p.final_length_m, abs=0.1)
    assert abs(velocity) < 0.1 * p.orbit_rate_rad_s  # 0.1 m per radian of orbit
    band = p.final_angle_band_rad
    assert abs(theta) <= band + 1e-4 and abs(rate) <= band * p.orbit_rate_rad_s + 1e-7


def test_the_scenario_initial_section_is_the_start_state():
    sc = load_scenario("default", {"initial": {"in_plane_angle_rad": 0.05,
                                               "in_plane_rate_rad_s": 1e-4,
                                               "separation_rate_m_s": 1.5}})
    p = DeploymentProblem.from_scenario(sc)
    assert (p.initial_angle_rad, p.initial_angle_rate_rad_s, p.initial_velocity_m_s) == (
        0.05, 1e-4, 1.5)
    lo, hi = p.initial_state_bounds()
    assert lo == hi  # every initial state component fixed
    assert lo[3] == pytest.approx(1e-4 / p.orbit_rate_rad_s)
    # null separation rate: the start velocity stays free in [0, v0max]
    free = DeploymentProblem.from_scenario(load_scenario("default"))
    assert free.initial_velocity_m_s is None and free.initial_velocity_bounds()[0] == 0.0


def test_a_wrong_direction_start_velocity_is_refused(make_problem):
    r = plan(make_problem("improved", initial_velocity_m_s=-1.0))
    assert not r.success and r.solver_status == "invalid_input"
    assert "cannot start with a pay-out velocity of -1.0 m/s" in r.message


def test_the_jacobi_bound_uses_the_start_state(make_problem):
    """A start velocity fixed at 0.1 m/s needs far longer than the free 10 m/s."""
    fixed = make_problem("improved", initial_velocity_m_s=0.1)
    free = make_problem("improved")
    assert fixed.minimum_deployment_time_s() > 2.0 * free.minimum_deployment_time_s()
    r = plan(fixed.with_changes(duration_s=0.9 * fixed.minimum_deployment_time_s()))
    assert not r.success and "0.1 m/s (fixed)" in r.message


def test_replan_request_validates_the_start_time(scenario):
    r = plan_request(scenario, start_time=-5.0)
    assert not r.success and "start time" in r.message
