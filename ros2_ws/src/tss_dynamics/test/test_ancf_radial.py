"""A radial tether at rest in the orbital frame (physics.md §1, §3).

Massive master (1e9 kg) at O, subsatellite (43.5 kg) 600 m below on the nadir line,
Hill field, no rotation of the line (theta = theta' = 0).  At rest the axial force at
arc length s from the master balances the gravity-gradient pull ``3 w^2 z`` of
everything below:

    N(s) = 3 w^2 [ m2 L + rhoA (L^2 - s^2) / 2 ]

(the stretch of ~1e-6 is neglected).  The run starts unstretched; the damping is
raised to 9e4 N s (about critical for the axial mode of the subsatellite on 600 m of
tether, EA/L = 131 N/m) so that it settles within 60 s.  Tolerance: 1 % at every Gauss
point.
"""

import numpy as np

from tss_common.scenario import load_scenario
from tss_dynamics.ancf import AncfModel
from tss_dynamics.element import gauss_legendre_01


def test_axial_force_profile_of_a_hanging_tether():
    sc = load_scenario("paper-5.1.2", {
        "initial": {"in_plane_angle_rad": 0.0, "origin": "master"},
        "master": {"mass_kg": 1e9}, "tether": {"damping_n_s": 9e4}})
    model = AncfModel(sc)
    model.advance(60.0, 0.0)
    n = model.gauss_axial_forces()
    gx, _ = gauss_legendre_01(sc.tether.gauss_points)
    arc = np.concatenate([[0.0], np.cumsum(model.lengths)])
    s = arc[:-1, None] + gx[None, :] * model.lengths[:, None]
    w = model.orbit.w
    rhoA = 970.0 * np.pi * 1e-6 / 4
    L = 600.0
    ref = 3 * w * w * (sc.subsatellite.mass_kg * L + rhoA * (L * L - s * s) / 2)
    np.testing.assert_allclose(n, ref, rtol=0.01)
    snap = model.snapshot()
    assert snap.tension_master > snap.tension_subsatellite > 0
    assert snap.slack_elements == 0
    assert np.linalg.norm(snap.subsatellite.velocity) < 1e-4
