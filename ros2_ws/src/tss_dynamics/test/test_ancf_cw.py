"""Paper Sec. 5.1.1 with the ANCF-ALE model: tension ignored, deployment along z.

Reference: the analytic Clohessy–Wiltshire solution (physics.md §1) written here,
``z = v0/w sin(w t)``, ``x = 2 v0/w (1 - cos(w t))``, for the subsatellite relative to
the master (both move freely when the tether exerts no force; their difference obeys
the same linear equations).  Full orbit (~5668 s), L0 = 0, v0 = 0.2 m/s, h = 1 s (no
tether force, so a large step is enough).  Tolerance: 1 % of the largest distance
(~721 m) for the distance, and the in-plane angle within 0.01 rad wherever the
distance exceeds 10 % of its maximum (near t = 0 and t = T the angle of a vanishing
vector is ill-defined).
"""

import math

import numpy as np
import pytest

from tss_common.scenario import load_scenario
from tss_dynamics.ancf import AncfModel

V0 = 0.2


@pytest.fixture(scope="module")
def cw_run():
    sc = load_scenario("paper-5.1.1", {"integrator": {"step_s": 1.0}})
    assert sc.tether.tension_ignored and sc.initial.length_m == 0.0
    model = AncfModel(sc, initial_velocity=V0)
    w = model.orbit.w
    period = 2 * math.pi / w
    rows = []
    for t in np.linspace(50.0, period, 114):
        model.advance(float(t), V0)
        s = model.snapshot()
        rel = s.subsatellite.position - s.master.position
        ref = np.array([2 * V0 / w * (1 - math.cos(w * t)), 0.0, V0 / w * math.sin(w * t)])
        rows.append((t, rel, ref, s))
    return model, rows


def test_distance_follows_cw_over_one_orbit(cw_run):
    model, rows = cw_run
    dmax = max(np.linalg.norm(ref) for _, _, ref, _ in rows)
    assert dmax == pytest.approx(4 * V0 / model.orbit.w, rel=1e-3)   # 2 * (2 v0 / w)
    err = max(abs(s.distance - np.linalg.norm(ref)) for _, _, ref, s in rows)
    assert err < 0.01 * dmax
    # the tether pays out at v0 all along, with node insertions on the way
    assert rows[-1][3].deployed_length == pytest.approx(0.01 + V0 * rows[-1][0], rel=1e-9)
    assert model.insertions >= 30


def test_in_plane_angle_follows_cw(cw_run):
    _, rows = cw_run
    dmax = max(np.linalg.norm(ref) for _, _, ref, _ in rows)
    checked = 0
    for _, rel, ref, s in rows:
        if np.linalg.norm(ref) > 0.1 * dmax:
            assert s.in_plane_angle == pytest.approx(math.atan2(ref[0], ref[2]), abs=0.01)
            checked += 1
    assert checked > 80


def test_no_tether_force_and_no_out_of_plane_motion(cw_run):
    _, rows = cw_run
    for _, rel, _, s in rows:
        assert not s.axial_force.any()
        assert abs(rel[1]) < 1e-9
