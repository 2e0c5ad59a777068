"""The disturbance force on the flexible models (ANCF-ALE, lumped) against the dumbbell.

Reference: the dumbbell (rigid massless rod, ``F / m2`` in its equations of motion,
physics.md §2) on a taut tether, where a flexible model must move as a rod.  Case: 200 m
held at constant length in station keeping, a constant force ``F = (2 mN ahead, 0,
10 mN nadir)`` on the subsatellite from t = 0, 600 s (a tenth of a libration period).
The force's effect on each model is its forced run minus its unforced run (so that the
models' own small differences at rest cancel); bounds, against the dumbbell's effect:
the in-plane angle within 1 % of the dumbbell's 0.036 rad at 600 s (the hand solution of
the along-track force alone, ``theta_eq (1 - cos(sqrt(3) w t))``, gives 0.037 rad; the
tether's own 0.15 kg against the 43.5 kg subsatellite and its stretch are < 1 %), and the
subsatellite-end tension's rise (7.5 mN) within 1 %.
An orbit-periodic force held over 10 s pieces (``disturbance_spans``) is checked by the
impulse rule against its exact integral.
"""

import math

import numpy as np
import pytest

from tss_common.dispersion_settings import DisturbanceSettings
from tss_common.physics import orbital_rate
from tss_common.scenario import load_scenario
from tss_dynamics.dispersion import disturbance_spans
from tss_dynamics.models import make_model

FORCE = [2e-3, 0.0, 1e-2]
T_END = 600.0


def held(model, force, element=50.0):
    over = {"model": model, "end_time_s": T_END,
            "initial": {"length_m": 200.0, "separation_rate_m_s": 0.0,
                        "static_pretension": True},
            "deployment": {"kind": "constant", "velocity_m_s": 0.0},
            "tether": {"element_length_m": element, "insert_length_m": 1.5 * element,
                       "merge_length_m": 1.0},
            "dispersion": {"disturbance": {"constant_force_n": force}}}
    sc = load_scenario("default", over)
    m = make_model(sc, initial_velocity=0.0)
    out = []
    for t in np.arange(60.0, T_END + 1.0, 60.0):
        m.advance(float(t), 0.0)
        s = m.snapshot()
        out.append((s.in_plane_angle, s.tension_subsatellite, s.distance))
    return np.array(out)


def effect(model):
    return held(model, FORCE) - held(model, [0.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def dumbbell():
    return effect("dumbbell")


@pytest.mark.parametrize("model", ["ancf", "lumped"])
def test_subsatellite_force_moves_a_taut_flexible_tether_as_the_dumbbell(model, dumbbell):
    ref = dumbbell
    got = effect(model)
    print(model, "angle effect at 600 s:", got[-1, 0], "dumbbell:", ref[-1, 0],
          "tension effect:", got[-1, 1], "dumbbell:", ref[-1, 1])
    assert ref[-1, 0] > 0.03                       # a force ahead tilts the tether ahead
    np.testing.assert_allclose(got[:, 0], ref[:, 0], rtol=0.01, atol=0.01 * ref[-1, 0])
    assert got[-1, 1] == pytest.approx(ref[-1, 1], rel=0.01)
    assert ref[-1, 1] > 0.005                      # the nadir force pulls the tether


def test_periodic_force_pieces_keep_the_impulse():
    """Midpoint pieces of <= 10 s: the impulse of A cos(w t + phase) over 3000 s within
    (w h)^2 / 24 of its exact value (the midpoint rule's error bound on a cosine)."""
    s = DisturbanceSettings(periodic_force_n=[1e-3, 0.0, 0.0], periodic_phase_rad=0.3)
    alt = 500e3
    spans = disturbance_spans(s, alt, 0.0, 3000.0)
    assert len(spans) == 300 and spans[-1][0] == 3000.0
    impulse = sum(10.0 * f[0] for _, f in spans)
    om = orbital_rate(alt)
    exact = 1e-3 * (math.sin(om * 3000.0 + 0.3) - math.sin(0.3)) / om
    assert abs(impulse - exact) <= (om * 10.0) ** 2 / 24 * 1e-3 * 3000.0
    assert disturbance_spans(DisturbanceSettings(constant_force_n=[1.0, 0, 0]), alt, 0.0,
                             3000.0)[0][0] == 3000.0      # a constant force: one piece
