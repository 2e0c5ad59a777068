"""The switch-resolving planner against an independent reference of the same problem:
Hermite–Simpson direct collocation on a fine uniform grid (tss_planner.reference),
a different transcription, solved to 1e-10 and verified by forward integration.

Its own discretisation error: 1000 cells against 2000 differ by 2e-5 in the cost
(docs/planner-convergence.md), well below the 0.05 % the planner is held to."""

import numpy as np
import pytest

from tss_planner import verify
from tss_planner.planner import plan
from tss_planner.reference import solve_reference

COST_TOL = 5e-4
"""Issue 17's target: the optimal objective within 0.05 % of the converged optimum."""
LENGTH_TOL_M = 1.0
"""... and L(t) within 1 m of it."""


@pytest.fixture(scope="module")
def reference(make_problem):
    ref = solve_reference(make_problem("optimal"), intervals=1000)
    assert ref.success and ref.status == "Solve_Succeeded", ref.status
    traj = verify.integrate(ref)
    assert traj.complete and traj.final_state_error_m < 0.1  # the reference is a real plan
    return ref


def test_switch_resolving_plan_matches_the_reference(default_plans, reference):
    result = default_plans["optimal"]
    assert result.success, result.message
    assert result.mesh.switches, "the optimal plan should carry free switch breaks"
    assert result.cost == pytest.approx(reference.cost, rel=COST_TOL)
    t = np.arange(0.0, 3000.0 + 0.5, 1.0)
    gap = np.max(np.abs(result.profile.length - reference.length(t)))
    assert gap < LENGTH_TOL_M, gap


def test_the_reference_would_catch_the_plan_without_switch_resolution(make_problem, reference):
    """The same comparison fails for the verified-error refinement alone (0.5 % above,
    L off by metres): the test above is not vacuous."""
    old = plan(make_problem("optimal").with_changes(mesh={"refinement": "error"}))
    assert old.success
    assert old.cost > reference.cost * (1.0 + 4 * COST_TOL)
    t = np.arange(0.0, 3000.0 + 0.5, 1.0)
    assert np.max(np.abs(old.profile.length - reference.length(t))) > 5.0 * LENGTH_TOL_M


def test_switch_resolved_plan_puts_breaks_at_the_reference_switches(default_plans, reference):
    """The end of the first Tmax arc (braking the initial pay-out) is one of the free
    breaks, within 5 s of where the reference's tension leaves Tmax."""
    result = default_plans["optimal"]
    p = result.problem
    t = np.linspace(0.0, p.duration_s, 30001)
    on_max = reference.control(t) >= p.tension_max_n * (1.0 - 2e-3)
    first = np.argmax(on_max)  # the grid's first control value is free: skip to the arc
    first_drop = t[first + np.argmax(~on_max[first:])]
    assert 200.0 < first_drop < 300.0  # about 250 s: 2.4 m/s braked at 0.4 N / 40 kg
    breaks = np.asarray(result.mesh.breaks)[list(result.mesh.switches)] * p.duration_s
    assert np.min(np.abs(breaks - first_drop)) < 5.0, (first_drop, breaks)
