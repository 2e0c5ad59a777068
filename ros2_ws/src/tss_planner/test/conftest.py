"""Shared problem factories and solved plans of the planner tests (rockit-like fixtures).

The default problem is physics.md §7's calibrated case, built from the shared
``Scenario()`` defaults (500 km, L0 = 10 m, Lf = 600 m, tf = 3000 s, m ~ 40 kg).
Solved plans are session-scoped so each expensive solve happens once.
"""

from __future__ import annotations

import pytest

from tss_common.scenario import Scenario
from tss_planner.planner import plan
from tss_planner.problem import DeploymentProblem, MeshOptions


@pytest.fixture(scope="session")
def scenario():
    """The shared scenario defaults (physics.md §7 calibration)."""
    return Scenario(name="test-defaults")


@pytest.fixture(scope="session")
def make_problem(scenario):
    """Factory: ``make_problem(objective=..., mesh=(K, N, ratio), **fields)``."""
    def factory(objective: str = "improved", mesh=None, refinements=None, **fields):
        problem = DeploymentProblem.from_scenario(scenario, objective=objective, **fields)
        if mesh is not None or refinements is not None:
            k, n, r = mesh or (problem.mesh.intervals, problem.mesh.points_per_interval,
                               problem.mesh.clustering_ratio)
            problem = problem.with_changes(mesh=MeshOptions(
                k, n, r, max_refinements=(MeshOptions.max_refinements if refinements is None
                                          else refinements)))
        return problem
    return factory


@pytest.fixture(scope="session")
def default_plans(make_problem):
    """Verified plans of the default problem for both objectives."""
    return {obj: plan(make_problem(obj)) for obj in ("optimal", "improved")}
