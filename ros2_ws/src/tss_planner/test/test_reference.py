"""The switch-resolving planner against an independent reference of the same problem:
Hermite–Simpson direct collocation on a fine uniform grid (tss_planner.reference),
a different transcription, solved to 1e-10 and verified by forward integration.

Its own discretisation error: 1000 cells against 2000 differ by 2e-5 in the cost
(docs/planner-convergence.md), well below the 0.05 % the planner is held to."""

import numpy as np
import pytest

from tss_planner import switches, verify
from tss_planner.gpm import GaussPseudospectral
from tss_planner.mesh import geometric_mesh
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


def _coasts(t, on):
    """(start, end) times of the runs where ``on`` holds."""
    edges = np.flatnonzero(np.diff(np.concatenate(([0], on.astype(int), [0]))))
    return [(t[a], t[b - 1]) for a, b in zip(edges[::2], edges[1::2])]


def test_the_lg_probe_shows_the_coast_arcs_the_bounded_plan_hides(make_problem, reference):
    """The switch-resolving planner reads its first arcs from a probe bounded at the LG
    points only.  Each coast (T = Tmin) of the reference longer than 100 s overlaps a
    T = Tmin arc of the probe's LG points; the plan bounded everywhere on the same mesh
    shows none (why the probe is needed)."""
    p = make_problem("optimal")
    mesh = geometric_mesh(8, 12, 2.0)
    t = np.linspace(0.0, p.duration_s, 30001)
    coast = reference.control(t) <= p.tension_min_n + switches.BOUND_TOL * p.tension_max_n
    coasts = [(a, b) for a, b in _coasts(t, coast) if b - a > 100.0]
    assert len(coasts) == 2, coasts  # about 1190-1390 s and 2740-2940 s
    found = {}
    for bounds in ("lg", "bernstein"):
        sol, _ = GaussPseudospectral(mesh, control_bounds=bounds).transcribe(p).solve()
        assert sol.success, sol.status
        found[bounds] = [(a * p.duration_s, b * p.duration_s)
                         for lab, a, b in switches.detect_arcs(sol, at_points=bounds == "lg")
                         if lab == -1]
    for a, b in coasts:
        assert any(min(b, d) - max(a, c) > 0.3 * (b - a) for c, d in found["lg"]), (a, b, found)
    assert found["bernstein"] == []
