"""Honest status (issue 17): IPOPT's own return status in the result, the JSON and the
profile header; acceptable-level stops reported (and refused when strict); iteration
limits and infeasibility are failures that say so."""

import pytest

from tss_common.profile import read_profile_csv, write_profile_csv
from tss_planner.planner import ACCEPTABLE, plan


#: IPOPT made to stop at its acceptable level whatever the platform's round-off: a
#: desired tolerance it cannot reach, and an acceptable one (1e-6) it reaches at once.
#: (Left to chance, the 8 x 12 optimal plan stops there with NumPy 2 and converges with
#: Noble's NumPy 1.26.)
ACCEPTABLE_OPTIONS = {"ipopt_options": {"ipopt.tol": 1e-16, "ipopt.acceptable_tol": 1e-6,
                                        "ipopt.acceptable_iter": 3}}


@pytest.fixture(scope="module")
def acceptable(make_problem):
    """The improved objective on the default mesh, without switch resolution."""
    return make_problem("improved").with_changes(mesh={"refinement": "error"})


def test_an_acceptable_level_stop_is_reported(acceptable):
    r = plan(acceptable, transcription_options=ACCEPTABLE_OPTIONS)
    assert r.solver_status == ACCEPTABLE and r.solver_statuses == [ACCEPTABLE]
    assert r.success and r.converged
    assert ACCEPTABLE in r.message and "strict" in r.message
    assert r.summary()["solver_status"] == ACCEPTABLE


def test_strict_makes_an_acceptable_level_stop_a_failure(acceptable):
    r = plan(acceptable.with_changes(strict=True), transcription_options=ACCEPTABLE_OPTIONS)
    assert not r.success and r.solver_status == ACCEPTABLE
    assert "strict" in r.message and r.final_state_error_m < r.problem.tolerance_m


def test_the_iteration_limit_is_a_failure_with_its_status(make_problem):
    r = plan(make_problem("improved"), transcription_options={"ipopt_options": {"ipopt.max_iter": 3}})
    assert not r.success and r.solver_status == "Maximum_Iterations_Exceeded"
    assert "Maximum_Iterations_Exceeded" in r.message and r.profile is None
    assert r.solver_statuses == ["Maximum_Iterations_Exceeded"] * 2  # both initial guesses


def test_the_status_reaches_the_profile_file(default_plans, tmp_path):
    r = default_plans["improved"]
    path = write_profile_csv(tmp_path / "p.csv", r)
    meta = read_profile_csv(path).metadata
    assert meta["solver_status"] == "Solve_Succeeded" and meta["success"] in (True, "True", 1.0)
