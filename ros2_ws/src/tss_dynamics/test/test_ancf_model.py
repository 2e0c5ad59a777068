"""The ANCF model as a TetherModel: set-up, snapshot, Newton system, solver, errors.

References: the Clohessy–Wiltshire-free centre of mass (total momentum zero at the
start with ``origin: center_of_mass``), the constraint equations themselves (node 0 on
the master, node N on the subsatellite, also at acceleration level), central finite
differences of the HHT residual for the Newton Jacobian, ``numpy.linalg.solve`` for
the band solvers, full Newton for the kept-Jacobian iteration, and the ``hill`` field
for the ``two_body`` one on a short run.
"""

import io
import json
import math
from contextlib import redirect_stdout

import numpy as np
import pytest

from tss_common.scenario import IntegratorSettings, load_scenario
from tss_dynamics import bench
from tss_dynamics.ancf import AncfModel
from tss_dynamics.banded import (KL, KU, band_lu, band_lu_nopivot, band_solve, band_solve_nopivot,
                                 dense_to_band)
from tss_dynamics.integrator import HHTAlpha
from tss_dynamics.interface import TetherModel


def station(**over):
    doc = {"integrator": {"step_s": 0.05}}
    for k, v in over.items():
        doc.setdefault(k, {}).update(v)
    return load_scenario("paper-5.1.2", doc)


def test_initial_state_and_snapshot():
    sc = station()
    model = AncfModel(sc)
    assert isinstance(model, TetherModel) and model.name == "ancf" and model.t == 0.0
    s = model.snapshot()
    n = model.layout.n_nodes
    assert n == 21 and model.dof == 6 * n + 6
    assert s.node_positions.shape == (n, 3) and s.node_velocities.shape == (n, 3)
    assert s.axial_force.shape == (n - 1,)
    np.testing.assert_allclose(s.node_arc_length, np.linspace(0.0, 600.0, n))
    assert s.deployed_length == pytest.approx(600.0)
    assert s.distance == pytest.approx(600.0, rel=1e-12)
    assert s.in_plane_angle == pytest.approx(sc.initial.in_plane_angle_rad, abs=1e-12)
    assert s.out_of_plane_angle == 0.0
    np.testing.assert_allclose(s.node_positions[0], s.master.position, atol=1e-12)
    np.testing.assert_allclose(s.node_positions[-1], s.subsatellite.position, atol=1e-12)
    # the system's centre of mass at O and at rest
    np.testing.assert_allclose(model.integrals()["momentum"], 0.0, atol=1e-14)
    # unstretched start: only the smoothed kink's h/4 of tension, times the strain
    # gate's 1/2 at zero strain (tension_only_gated, the default law)
    assert sc.tether.material_law == "tension_only_gated"
    np.testing.assert_allclose(s.axial_force, model._tp[4] / 8, rtol=1e-6)
    assert s.constraint_residual < 1e-12


def test_consistent_initial_accelerations_satisfy_the_constraints():
    model = AncfModel(station(initial={"in_plane_rate_rad_s": 1e-4}))
    lay = model.layout
    nodes_a = lay.nodes(model.qdd)
    np.testing.assert_allclose(nodes_a[0, :3], model.qdd[lay.master:lay.master + 3], atol=1e-15)
    np.testing.assert_allclose(nodes_a[-1, :3], model.qdd[lay.sub:lay.sub + 3], atol=1e-15)


def test_newton_jacobian_matches_finite_differences_of_the_hht_residual(newton_jacobian_check):
    # the symmetric law (E = 100 GPa, c = 100 N s): paying out at 0.4 m/s this tether
    # is at the edge of slack at t = 3 s, every Gauss point within or below the
    # tension-only law's 1e-7 smoothing band, where the finite differences straddle the
    # gate (a slope of order EA / 1e-7) and which step sequence reached the instant
    # decides whether a point sits in it; with the symmetric law every point carries
    # its axial stiffness and the check does not depend on the step sequence
    sc = load_scenario("default", {"deployment": {"kind": "constant", "velocity_m_s": 0.4},
                                   "initial": {"length_m": 70.0, "in_plane_angle_rad": 0.2},
                                   "tether": {"youngs_modulus_pa": 1e11, "damping_n_s": 100.0,
                                              "material_law": "symmetric"}})
    model = AncfModel(sc, initial_velocity=0.4)
    model.advance(3.0, 0.4, 0.01)
    newton_jacobian_check(model, sc.integrator)


def test_band_solvers_match_dense_solve():
    rng = np.random.default_rng(2)
    n = 40
    a = np.zeros((n, n))
    for i in range(n):
        for j in range(max(0, i - KL), min(n, i + KU + 1)):
            a[i, j] = rng.normal()
        a[i, i] += 8.0
    a[0, 0] = 0.0                     # a zero first pivot: only the pivoting solver copes
    b = rng.normal(size=n)
    ref = np.linalg.solve(a, b)
    ab = dense_to_band(a)
    ipiv = np.zeros(n, dtype=np.int64)
    assert band_lu(ab, n, KL, KU, ipiv) == 0
    x = b.copy()
    band_solve(ab, n, KL, KU, ipiv, x)
    np.testing.assert_allclose(x, ref, rtol=1e-10, atol=1e-12)
    assert band_lu_nopivot(dense_to_band(a), n, KL, KU, 1e-10) == 1
    a[0, 0] = 9.0
    ab = dense_to_band(a)
    assert band_lu_nopivot(ab, n, KL, KU, 1e-10) == 0
    x = b.copy()
    band_solve_nopivot(ab, n, KL, KU, x)
    np.testing.assert_allclose(x, np.linalg.solve(a, b), rtol=1e-10, atol=1e-12)


def test_kept_jacobian_agrees_with_full_newton():
    runs = []
    for reuse in (0, 50):
        model = AncfModel(station(integrator={"jacobian_reuse_steps": reuse}))
        model.advance(10.0, 0.0)
        runs.append(model)
    full, kept = runs
    assert full.jacobian_evaluations == full.newton_iterations      # fresh every iteration
    assert kept.jacobian_evaluations < full.jacobian_evaluations / 5
    lay = full.layout
    np.testing.assert_allclose(kept.q[lay.sub:lay.sub + 3], full.q[lay.sub:lay.sub + 3],
                               rtol=0, atol=1e-9)
    assert kept.snapshot().tension_subsatellite == pytest.approx(
        full.snapshot().tension_subsatellite, rel=1e-4)


def test_two_body_field_agrees_with_hill_on_a_short_run():
    hill = AncfModel(station(initial={"static_pretension": True}))
    exact = AncfModel(station(initial={"static_pretension": True}, orbit={"field": "two_body"}))
    for m in (hill, exact):
        m.advance(20.0, 0.0)
    lay = hill.layout
    # second-order terms of ~600 m / 6871 km: sub-millimetre over 20 s
    np.testing.assert_allclose(exact.q[lay.sub:lay.sub + 3], hill.q[lay.sub:lay.sub + 3], atol=1e-3)


def test_bad_input_is_refused():
    model = AncfModel(station())
    model.advance(1.0, 0.0)
    with pytest.raises(ValueError, match="before the model time"):
        model.advance(0.5, 0.0)
    with pytest.raises(ValueError, match="finite"):
        model.advance(2.0, math.nan)
    with pytest.raises(ValueError, match="inertia"):   # rigid bodies: test_rigid_*.py
        AncfModel(station(subsatellite={"rigid": True, "inertia_kg_m2": [1.0, 1.0, 3.0]}))
    with pytest.raises(ValueError, match="min_step_s"):
        HHTAlpha(IntegratorSettings(step_s=1e-3, min_step_s=1e-2))
    with pytest.raises(ValueError, match="finite"):
        AncfModel(station(), initial_velocity=math.inf)


def test_model_factory_and_bench_cli():
    from tss_dynamics.models import make_model
    m = make_model(station(), initial_velocity=0.0)
    assert isinstance(m, AncfModel)
    buf = io.StringIO()
    with redirect_stdout(buf):
        bench.main(["--json", "--case", "station_keeping_600m", "--sim-seconds", "2"])
    res = json.loads(buf.getvalue().strip().splitlines()[-1])
    for key in ("name", "elements", "dt", "sim_seconds", "wall_seconds", "real_time_factor",
                "steps", "newton_iterations", "tolerance", "dof"):
        assert key in res
    assert res["elements"] == 20 and res["dt"] == 0.05 and res["steps"] == 40
    with pytest.raises(ValueError, match="unknown benchmark case"):
        bench.case_setup("nope")


def test_a_newton_failure_from_a_slack_tether_says_so_and_names_the_lumped_model():
    """slack_clause, the end of ANCF-ALE's Newton-failure message: nothing for a taut
    tether; the slack count, the distance against the length and the model to use."""
    from tss_dynamics.interface import Probe, slack_clause

    assert slack_clause(Probe(10.0, 36.0, 35.99, 0.02, 0)) == ""
    clause = slack_clause(Probe(241.9, 36.0, 20.27, 0.0, 2))
    assert clause.startswith("; the tether was slack (2 element(s) at zero force")
    assert "20.27 m apart for 36 m paid out" in clause and "--model lumped" in clause
