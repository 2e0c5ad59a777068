"""Tether torque on rigid satellites, checked from a bag alone (physics.md §4).

A 60 s run of the paper Sec. 5.1.2 geometry (600 m, theta0 = 9.7 deg, pre-tensioned to
the quasi-static ~0.09 N) with rigid satellites, the paper's Sec. 5.3 offsets
``[0, 0, 0.2]`` / ``[0, 0, -0.2]`` m and tilted initial attitudes, is simulated with
``tss_bringup.simulate.simulate`` into a bag at 20 Hz.  From the bag only:

* the tether force on each body is the recorded end tension along the recorded end
  chord of the tether (``tension_master`` along node 0 -> node 1 on the master,
  ``tension_subsatellite`` along node N -> node N-1 on the subsatellite), acting at
  the recorded end node;
* that node is the body's attachment point ``r + A(q) d`` (``A`` from the recorded
  quaternion; within 1e-9 m);
* Euler's equations for the absolute rate ``w' = A^T (w_rel + Omega)``
  (``Omega = -w j``, ``w_rel`` the recorded angular velocity), with ``dw'/dt`` from
  central differences of the recorded samples,
  ``J dw'/dt + w' x J w' = d x A^T F + 3 w^2 (u x J u)``, ``u = A^T k``, hold within 2 %
  of the largest tether torque at every sample (measured: 0.04 % master, 0.11 %
  subsatellite, the chord-for-tangent and Gauss-point-for-end approximations and the
  finite differences together).

The torques are not small: the subsatellite reaches ~0.06 rad/s.  ROS message packages
are imported inside the test (the module imports without ROS).
"""

import math

import numpy as np


def quat(axis, angle):
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    return [*(a * math.sin(angle / 2)), math.cos(angle / 2)]


def test_body_rates_follow_the_tether_torque_recorded_in_the_bag(tmp_path):
    from tss_bringup.bagio import read_messages
    from tss_bringup.simulate import simulate

    from tss_common.scenario import load_scenario
    from tss_dynamics.orbit import Orbit
    from tss_dynamics.satellite import rotation_matrix, xyzw_to_p

    sc = load_scenario("paper-5.1.2", {
        "end_time_s": 60.0, "output": {"rate_hz": 20.0},
        "initial": {"static_pretension": True},
        "master": {"rigid": True, "attachment_offset_m": [0.0, 0.0, 0.2],
                   "attitude_xyzw": quat([0.3, 1.0, 0.0], 0.4)},
        "subsatellite": {"rigid": True, "attachment_offset_m": [0.0, 0.0, -0.2],
                         "attitude_xyzw": quat([1.0, -0.5, 0.2], 0.5)}})
    bag = tmp_path / "rigid"
    summary = simulate(sc, bag, "ancf")
    assert not summary.get("failure"), summary.get("failure")

    tether = {}
    bodies = {"/tss/master/state": {}, "/tss/subsatellite/state": {}}
    for m in read_messages(bag, ["/tss/tether/state", *bodies]):
        st = m.msg.header.stamp
        key = st.sec * 1_000_000_000 + st.nanosec
        if m.topic == "/tss/tether/state":
            nodes = np.array([[p.x, p.y, p.z] for p in m.msg.node_positions])
            tether[key] = (nodes, m.msg.tension_master, m.msg.tension_subsatellite)
        else:
            o, w, p = m.msg.pose.orientation, m.msg.twist.angular, m.msg.pose.position
            bodies[m.topic][key] = (np.array([o.x, o.y, o.z, o.w]), np.array([w.x, w.y, w.z]),
                                    np.array([p.x, p.y, p.z]))
    keys = sorted(tether)
    assert len(keys) == 1201 and all(set(keys) == set(b) for b in bodies.values())
    t = np.array(keys) * 1e-9
    w = Orbit(sc.orbit).w
    Omega = np.array([0.0, -w, 0.0])
    for topic, settings, end in (("/tss/master/state", sc.master, 0),
                                 ("/tss/subsatellite/state", sc.subsatellite, -1)):
        J = np.array(settings.inertia_kg_m2)
        d = np.array(settings.attachment_offset_m)
        wa, torque = [], []
        for k in keys:
            q, w_rel, r = bodies[topic][k]
            assert abs(np.linalg.norm(q) - 1.0) < 1e-12
            A = rotation_matrix(xyzw_to_p(q))
            nodes, t_master, t_sub = tether[k]
            if end == 0:
                chord, tension, point = nodes[1] - nodes[0], t_master, nodes[0]
            else:
                chord, tension, point = nodes[-2] - nodes[-1], t_sub, nodes[-1]
            assert tension > 0.0
            assert np.linalg.norm(r + A @ d - point) < 1e-9
            force = tension * chord / np.linalg.norm(chord)
            u = A.T @ np.array([0.0, 0.0, 1.0])
            torque.append(np.cross(d, A.T @ force) + 3.0 * w * w * np.cross(u, J * u))
            wa.append(A.T @ (w_rel + Omega))
        wa, torque = np.array(wa), np.array(torque)
        wdot = (wa[2:] - wa[:-2]) / (t[2:] - t[:-2])[:, None]
        euler = J * wdot + np.cross(wa[1:-1], J * wa[1:-1])
        scale = np.linalg.norm(torque, axis=1).max()
        assert scale > 5e-3                                   # ~0.006 N m on each body
        assert np.linalg.norm(euler - torque[1:-1], axis=1).max() < 0.02 * scale
    # the subsatellite is really turned by it
    w_sub = np.array([bodies["/tss/subsatellite/state"][k][1] for k in keys])
    assert np.linalg.norm(w_sub, axis=1).max() > 0.03
