"""Rigid satellites coupled to the ANCF tether: Newton Jacobian, zero offsets, initial
state, energy, bad input (physics.md §4, docs/attitude.md).

References:

* central finite differences of the HHT residual (all rows, rigid bodies at both ends,
  offsets, spin, quaternions pushed 0.1 % off the unit sphere, every orbit field) for
  the analytic Newton Jacobian (rtol 1e-5, atol 1e-7 of the largest entry, as for the
  point masses); the symmetric material law keeps the finite differences off the
  tension-only kink;
* the point-mass model for zero offsets: without spin the rigid bodies' rotation stays
  the identity and the run is the point-mass run to rounding (1e-12); spinning bodies
  with zero offsets still feel no torque from the tether, so distance and tension match
  to the Newton tolerance (distance 1e-9 relative, tension 1e-5 of its peak);
* the constraint equations at t = 0 (nodes at ``r + A(p) d`` moving with
  ``v + omega x A d``) and zero total momentum with ``origin: center_of_mass`` and a
  spinning master;
* the Jacobi integral (tether, translation, rotation with its centrifugal and
  gravity-gradient potential) of an undamped system with offset attachments, tilted
  and spinning bodies under the hill field, alpha = 0: drift below 1e-4 of the
  kinetic energy and below 1 % of the rotational energy exchanged, and at least
  twice smaller with a quarter of the nominal step (the step control holds halved
  steps after failed Newton solves, so the coarse run is partly at half its step).
"""

import math

import numpy as np
import pytest

from tss_common.scenario import load_scenario
from tss_dynamics.ancf import AncfModel
from tss_dynamics.satellite import rotation_matrix, xyzw_to_p


def quat(axis, angle):
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    return [*(a * math.sin(angle / 2)), math.cos(angle / 2)]


TILTED = {
    "master": {"rigid": True, "attachment_offset_m": [0.1, -0.2, 0.3],
               "inertia_kg_m2": [80.0, 90.0, 70.0], "attitude_xyzw": quat([1, 2, -1], 0.5),
               "angular_velocity_rad_s": [0.01, -0.02, 0.03]},
    "subsatellite": {"rigid": True, "attachment_offset_m": [0.05, 0.1, -0.2],
                     "inertia_kg_m2": [1.0, 1.2, 0.8], "attitude_xyzw": quat([-2, 1, 3], 0.8),
                     "angular_velocity_rad_s": [0.05, 0.02, -0.04]},
}


@pytest.mark.parametrize("field", ["hill", "two_body", "uniform"])
def test_rigid_newton_jacobian_matches_finite_differences(field, newton_jacobian_check):
    sc = load_scenario("default", {"deployment": {"kind": "constant", "velocity_m_s": 0.4},
                                   "orbit": {"field": field},
                                   "tether": {"material_law": "symmetric"},
                                   "initial": {"length_m": 70.0, "in_plane_angle_rad": 0.2},
                                   **TILTED})
    model = AncfModel(sc, initial_velocity=0.4)
    model.advance(3.0, 0.4, 0.01)
    q0 = model.q.copy()
    for off in (model.layout.master, model.layout.sub):
        q0[off + 3:off + 7] *= 1.001          # exact also off the unit sphere
    assert np.abs(model._bpar[:, 8:12]).max() > 0.0   # the Arnold-Bruls memory is in use
    newton_jacobian_check(model, sc.integrator, q0)


def smoke_run(rigid, spin):
    over = {"master": {"rigid": rigid}, "subsatellite": {"rigid": rigid}}
    if spin:
        over["master"]["angular_velocity_rad_s"] = [0.02, 0.05, -0.03]
        over["subsatellite"].update({"angular_velocity_rad_s": [0.1, -0.2, 0.3],
                                     "attitude_xyzw": quat([3, 1, 0], 0.6)})
    sc = load_scenario("smoke", over)
    v0, dv = 0.72, -0.72 / 250.0              # the smoke scenario's table law
    model = AncfModel(sc, initial_velocity=v0)
    out = []
    for k in range(1, 101):
        model.advance(1.0 * k, v0 + dv * (k - 1), dv)
        s = model.snapshot()
        out.append((s.distance, s.tension_master, s.tension_subsatellite))
    return np.array(out), model


def test_zero_offsets_reproduce_the_point_mass_model():
    point, pm = smoke_run(False, False)
    assert point[:, 1:].max() > 0.05                      # a taut, deploying tether
    rigid, rm = smoke_run(True, False)
    np.testing.assert_allclose(rigid, point, rtol=1e-12, atol=1e-15)
    assert rm.snapshot().subsatellite.orientation_xyzw.tolist() == [0.0, 0.0, 0.0, 1.0]
    spun, sm = smoke_run(True, True)
    np.testing.assert_allclose(spun[:, 0], point[:, 0], rtol=1e-9)
    np.testing.assert_allclose(spun[:, 1:], point[:, 1:], atol=1e-5 * point[:, 1:].max())
    assert np.linalg.norm(sm.snapshot().subsatellite.angular_velocity) > 0.1   # still spinning


def test_initial_state_satisfies_the_attachments_and_momentum():
    sc = load_scenario("paper-5.1.2", TILTED)
    model = AncfModel(sc)
    s = model.snapshot()
    for body, sets, node, nvel in ((s.master, sc.master, s.node_positions[0], s.node_velocities[0]),
                                   (s.subsatellite, sc.subsatellite, s.node_positions[-1],
                                    s.node_velocities[-1])):
        A = rotation_matrix(xyzw_to_p(body.orientation_xyzw))
        arm = A @ np.asarray(sets.attachment_offset_m)
        np.testing.assert_allclose(node, body.position + arm, atol=1e-12)
        np.testing.assert_allclose(nvel, body.velocity + np.cross(body.angular_velocity, arm),
                                   atol=1e-14)
        np.testing.assert_allclose(body.angular_velocity, sets.angular_velocity_rad_s, atol=1e-15)
        np.testing.assert_allclose(body.orientation_xyzw, sets.attitude_xyzw, atol=1e-15)
    np.testing.assert_allclose(model.integrals()["momentum"], 0.0, atol=1e-13)
    assert s.constraint_residual < 1e-12
    model.advance(5.0, 0.0)
    assert model.snapshot().constraint_residual < 1e-9


def jacobi_drift(step):
    sc = load_scenario("paper-5.1.2", {
        "integrator": {"step_s": step, "alpha": 0.0, "newton_tolerance": 1e-10},
        "initial": {"static_pretension": True, "length_m": 200.0},
        "tether": {"damping_n_s": 0.0, "element_length_m": 50.0, "insert_length_m": 90.0},
        "master": {"rigid": True, "attachment_offset_m": [0.0, 0.0, 0.2],
                   "attitude_xyzw": quat([0.3, 1, 0], 0.4)},
        "subsatellite": {"rigid": True, "attachment_offset_m": [0.0, 0.0, -0.2],
                         "attitude_xyzw": quat([1, -0.5, 0.2], 0.5),
                         "angular_velocity_rad_s": [0.01, 0.0, -0.02]}})
    model = AncfModel(sc)
    j0 = model.integrals()["jacobi"]
    drift, kin, rot = 0.0, 0.0, []
    for t in np.linspace(10.0, 300.0, 30):
        model.advance(float(t), 0.0)
        it = model.integrals()
        drift = max(drift, abs(it["jacobi"] - j0))
        kin = max(kin, it["kinetic"])
        rot.append(sum(b.rotational_integrals(model.q[o:o + 8], model.qd[o:o + 8], model.orbit.w,
                                              "hill")[0]
                       for b, o in ((model.master, model.layout.master),
                                    (model.subsatellite, model.layout.sub))))
    return drift, kin, max(rot) - min(rot)


def test_jacobi_integral_with_rigid_bodies_is_conserved_and_converges():
    d_coarse, kin, rot_range = jacobi_drift(0.1)
    # at step_s = 0.1 s some Newton solves at this tolerance fail and the step control
    # holds the halved step for a while (tss_dynamics.step_control), so much of the
    # coarse run flies at 0.05 s: the finer run is four times finer in the nominal step
    d_fine, _, _ = jacobi_drift(0.025)
    assert rot_range > 5e-4                   # the tether torques move ~1.2 mJ in and out
    assert d_coarse < 1e-4 * kin and d_coarse < 0.01 * rot_range
    assert d_fine < 0.5 * d_coarse


def test_bad_rigid_body_input_is_refused():
    with pytest.raises(ValueError, match="positive principal moments"):
        AncfModel(load_scenario("smoke", {"master": {"rigid": True, "inertia_kg_m2": [0.0, 1.0, 1.0]}}))
    with pytest.raises(ValueError, match="not a physical inertia"):
        AncfModel(load_scenario("smoke", {"subsatellite": {"rigid": True,
                                                           "inertia_kg_m2": [1.0, 1.0, 3.0]}}))
