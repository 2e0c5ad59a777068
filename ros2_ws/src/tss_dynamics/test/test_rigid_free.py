"""Rigid satellites on their own: torque-free rotation and gravity-gradient libration.

Harness: the ANCF model with ``tether.tension_ignored`` (the tether is passive mass)
and zero attachment offsets, so the tether's pull passes through each centre of mass
and exerts no torque; every check reads the public snapshot (quaternion relative to the
orbital frame, angular velocity relative to it in orbital axes).

References (physics.md §4, docs/attitude.md):

* torque-free body (``orbit.field: uniform`` with zero acceleration, no frame rotation):
  angular momentum ``A J w'`` and rotational energy ``(1/2) w'.J w'`` are conserved, and
  Euler's equations with the quaternion kinematics integrated by ``solve_ivp``
  (rtol 1e-12) give the attitude.  Hard case: the subsatellite spins about its
  intermediate axis (J = 1, 2, 3 kg m^2) with a 0.4 % perturbation and tumbles (the
  body-y rate reverses) within the 60 s run.  Tolerances (h = 0.01 s, alpha = -0.1,
  Newton 1e-10): momentum and energy within 2e-5 (relative), attitude within 3e-4 rad
  of the reference, quaternion norm within 1e-10 of 1, and second order: halving the
  step cuts the attitude error at least 3-fold (4 for second order);
* pitch libration (hill field, z nadir, pitch = rotation about the orbital y axis,
  ``theta = atan2(A13, A33)``): ``J_y theta'' = -3 w^2 (J_x - J_z) sin theta cos theta``,
  so small oscillations at ``w sqrt(3 (J_x - J_z) / J_y)``; period within 1 %, the
  amplitude within 1 % of ``theta0 cos(W t)``, no roll or yaw.  The ``two_body`` field's
  exact torque gives the same period at the centre of mass.  With ``J_x < J_z`` the
  same start diverges as ``theta0 cosh(W t)`` (within 1 % while below 0.05 rad): the
  axis convention, the nadir-pointing axis must have the smaller moment.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tss_common.scenario import load_scenario
from tss_dynamics.ancf import AncfModel
from tss_dynamics.satellite import rotation_matrix, xyzw_to_p

J_MASTER = [100.0, 200.0, 300.0]
J_SUB = [1.0, 2.0, 3.0]
W_MASTER = [0.001, 0.3, 0.002]          # rad/s, orbital axes (= inertial: no rotation)
W_SUB = [0.002, 0.5, 0.001]             # about the intermediate axis: tumbles
Q_SUB = [0.1, 0.0, 0.0, math.sqrt(0.99)]


def free_model(step, alpha=-0.1):
    sc = load_scenario("default", {
        "orbit": {"field": "uniform", "uniform_acceleration_m_s2": [0.0, 0.0, 0.0]},
        "tether": {"tension_ignored": True},
        "deployment": {"kind": "constant", "velocity_m_s": 0.0},
        "initial": {"length_m": 10.0, "separation_rate_m_s": 0.0},
        "integrator": {"step_s": step, "alpha": alpha, "newton_tolerance": 1e-10},
        "master": {"rigid": True, "inertia_kg_m2": J_MASTER, "angular_velocity_rad_s": W_MASTER},
        "subsatellite": {"rigid": True, "inertia_kg_m2": J_SUB, "angular_velocity_rad_s": W_SUB,
                         "attitude_xyzw": Q_SUB}})
    return AncfModel(sc)


def momentum_energy(body, J):
    A = rotation_matrix(xyzw_to_p(body.orientation_xyzw))
    wb = A.T @ body.angular_velocity
    return A @ (np.asarray(J) * wb), 0.5 * float(wb @ (np.asarray(J) * wb)), A, wb


def euler_reference(J, w0, q0, t_end, t_eval):
    """Euler's equations in body axes and ``p_dot = G^T w' / 2`` (solve_ivp)."""
    J = np.asarray(J)

    def rhs(t, y):
        w, p = y[:3], y[3:]
        e0, e = p[0], p[1:]
        ex = np.array([[0, -e[2], e[1]], [e[2], 0, -e[0]], [-e[1], e[0], 0]])
        G = np.column_stack([-e, e0 * np.eye(3) - ex])
        return np.concatenate([np.cross(J * w, w) / J, 0.5 * G.T @ w])

    p0 = xyzw_to_p(q0)
    y0 = np.concatenate([rotation_matrix(p0).T @ np.asarray(w0), p0])
    return solve_ivp(rhs, (0.0, t_end), y0, rtol=1e-12, atol=1e-14, t_eval=t_eval)


def run_free(step, t_end=60.0):
    model = free_model(step)
    s = model.snapshot()
    H0 = {"m": momentum_energy(s.master, J_MASTER), "s": momentum_energy(s.subsatellite, J_SUB)}
    times = np.arange(1.0, t_end + 1e-9, 1.0)
    out = {"dH": 0.0, "dE": 0.0, "norm": 0.0, "A_sub": [], "wy_sub": []}
    lay = model.layout
    for t in times:
        model.advance(float(t), 0.0)
        s = model.snapshot()
        for key, body, J in (("m", s.master, J_MASTER), ("s", s.subsatellite, J_SUB)):
            H, E, A, wb = momentum_energy(body, J)
            out["dH"] = max(out["dH"], np.linalg.norm(H - H0[key][0]) / np.linalg.norm(H0[key][0]))
            out["dE"] = max(out["dE"], abs(E - H0[key][1]) / H0[key][1])
            if key == "s":
                out["A_sub"].append(A)
                out["wy_sub"].append(wb[1])
        for off in (lay.master, lay.sub):
            out["norm"] = max(out["norm"], abs(np.linalg.norm(model.q[off + 3:off + 7]) - 1.0))
    ref = euler_reference(J_SUB, W_SUB, Q_SUB, t_end, times)
    out["attitude_error"] = max(
        np.linalg.norm(A - rotation_matrix(ref.y[3:, k])) / math.sqrt(2.0)
        for k, A in enumerate(out["A_sub"]))
    out["wy_ref"] = ref.y[1]
    out["wy_sub"] = np.array(out["wy_sub"])
    return out


@pytest.fixture(scope="module")
def free_runs():
    return run_free(0.01), run_free(0.005)


def test_torque_free_body_conserves_momentum_and_energy(free_runs):
    coarse, fine = free_runs
    # the subsatellite really tumbles: its body-y rate reverses (reference and model)
    assert coarse["wy_ref"].min() < -0.3 and coarse["wy_sub"].min() < -0.3
    for run in (coarse, fine):
        assert run["dH"] < 2e-5
        assert run["dE"] < 2e-5
        assert run["norm"] < 1e-10            # unit norm to the integrator's tolerance
        assert run["attitude_error"] < 3e-4
    # second order (4x per halving) also with alpha = -0.1
    assert fine["attitude_error"] < coarse["attitude_error"] / 3.0
    assert fine["dE"] < coarse["dE"] / 3.0


def libration(field, J, theta0=0.02, periods=2.2, step=2.0):
    sc = load_scenario("default", {
        "orbit": {"field": field},
        "tether": {"tension_ignored": True},
        "deployment": {"kind": "constant", "velocity_m_s": 0.0},
        "initial": {"length_m": 0.0, "separation_rate_m_s": 0.0},
        "integrator": {"step_s": step},
        "master": {"rigid": True},
        "subsatellite": {"rigid": True, "inertia_kg_m2": J,
                         "attitude_xyzw": [0.0, math.sin(theta0 / 2), 0.0, math.cos(theta0 / 2)]}})
    model = AncfModel(sc)
    w = model.orbit.w
    W = w * math.sqrt(3.0 * abs(J[0] - J[2]) / J[1])
    ts, pitch, off_axis = [], [], []
    for t in np.arange(20.0, periods * 2 * math.pi / W, 20.0):
        model.advance(float(t), 0.0)
        A = rotation_matrix(xyzw_to_p(model.snapshot().subsatellite.orientation_xyzw))
        ts.append(t)
        pitch.append(math.atan2(A[0, 2], A[2, 2]))
        off_axis.append(max(abs(A[1, 2]), abs(A[1, 0])))    # roll, yaw
    return W, np.array(ts), np.array(pitch), np.array(off_axis)


def zero_crossings(t, y):
    return np.array([t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])
                     for i in range(len(y) - 1) if y[i] * y[i + 1] < 0.0])


@pytest.mark.parametrize("field", ["hill", "two_body"])
def test_gravity_gradient_pitch_libration_frequency(field):
    theta0 = 0.02
    W, t, pitch, off_axis = libration(field, [4.0, 5.0, 2.0], theta0)
    zc = zero_crossings(t, pitch)
    assert len(zc) >= 4
    period = 2.0 * np.mean(np.diff(zc))
    assert period == pytest.approx(2 * math.pi / W, rel=0.01)
    assert np.abs(pitch - theta0 * np.cos(W * t)).max() < 0.01 * theta0
    assert off_axis.max() < 1e-12


def test_pitch_is_unstable_when_the_nadir_axis_has_the_largest_moment():
    theta0 = 0.02
    W, t, pitch, _ = libration("hill", [2.0, 5.0, 4.0], theta0, periods=0.8)
    # linear regime: theta0 cosh(W t), W = w sqrt(3 (Jz - Jx) / Jy)
    small = theta0 * np.cosh(W * t) < 0.05
    assert small.sum() > 20
    np.testing.assert_allclose(pitch[small], theta0 * np.cosh(W * t[small]), rtol=0.01)
    assert np.abs(pitch).max() > 0.5
