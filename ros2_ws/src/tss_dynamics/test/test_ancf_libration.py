"""Paper Sec. 5.1.2 with the ANCF-ALE model: 600 m constant length, theta0 = 9.7 deg.

References (physics.md §2): the planar dumbbell at constant length integrated here
with ``solve_ivp`` (``theta'' = -3 w^2 sin(theta) cos(theta)``, tension
``T = m L [(theta' - w)^2 - w^2 + 3 w^2 cos^2(theta)]``, ``m`` the reduced mass) and
the small-amplitude libration period ``2 pi / (sqrt(3) w)``.  Tolerances: period within
1 % of both (the finite 9.7 deg amplitude alone lengthens it by ~0.7 %), mean tension
within 5 % of the dumbbell's.  The ANCF run starts unstretched, as in the paper, so
its tension oscillates hard at first; h = 0.1 s, two libration periods (~6600 s).
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tss_common.scenario import load_scenario
from tss_dynamics.ancf import AncfModel

END = 6900.0
DT = 5.0


def zero_crossings(t, y):
    out = []
    for i in range(len(y) - 1):
        if y[i] == 0.0 or y[i] * y[i + 1] < 0.0:
            out.append(t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i]))
    return np.array(out)


@pytest.fixture(scope="module")
def runs():
    sc = load_scenario("paper-5.1.2", {"integrator": {"step_s": 0.1}})
    model = AncfModel(sc)
    ts, theta, tension = [], [], []
    for k in range(1, int(END / DT) + 1):
        model.advance(k * DT, 0.0)
        s = model.snapshot()
        ts.append(s.t)
        theta.append(s.in_plane_angle)
        tension.append(s.axial_force.mean())
    w = model.orbit.w
    th0 = sc.initial.in_plane_angle_rad
    sol = solve_ivp(lambda t, y: [y[1], -3 * w * w * math.sin(y[0]) * math.cos(y[0])],
                    (0.0, END), [th0, 0.0], rtol=1e-11, atol=1e-13, dense_output=True)
    ts = np.array(ts)
    m1, m2 = sc.master.mass_kg, sc.subsatellite.mass_kg
    mred = m1 * m2 / (m1 + m2)
    thd, thd_dot = sol.sol(ts)
    t_dumbbell = mred * sc.initial.length_m * ((thd_dot - w) ** 2 - w * w + 3 * w * w * np.cos(thd) ** 2)
    return {"w": w, "t": ts, "theta": np.array(theta), "tension": np.array(tension),
            "theta_dumbbell": thd, "tension_dumbbell": t_dumbbell}


def test_libration_period(runs):
    t = runs["t"]
    zc = zero_crossings(t, runs["theta"])
    zd = zero_crossings(t, runs["theta_dumbbell"])
    assert len(zc) >= 4 and len(zd) == len(zc)
    period = 2 * np.mean(np.diff(zc))
    period_dumbbell = 2 * np.mean(np.diff(zd))
    assert period == pytest.approx(period_dumbbell, rel=0.01)
    assert period == pytest.approx(2 * math.pi / (math.sqrt(3) * runs["w"]), rel=0.01)
    # the flexible model and the dumbbell agree on the angle itself, too
    assert np.abs(runs["theta"] - runs["theta_dumbbell"]).max() < 1e-3


def test_mean_tension_matches_the_dumbbell(runs):
    assert runs["tension"].mean() == pytest.approx(runs["tension_dumbbell"].mean(), rel=0.05)
    # station keeping T = 3 m w^2 L at theta = 0 is the scale (physics.md §2)
    assert 0.07 < runs["tension"].mean() < 0.1
    # the unstretched start makes the tension oscillate hard at first (paper Fig. 8)
    early = runs["tension"][:20]
    assert early.max() > 1.5 * early.min()
