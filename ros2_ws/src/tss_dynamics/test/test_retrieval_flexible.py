"""Retrieval through the winch on the flexible models: merges keep the balance, and a slow
retrieval on ANCF-ALE and lumped follows the dumbbell.

References:

* conservation across each merge of a retrieval under the Hill field (a merge is an
  instantaneous change of discretisation, so nothing physical may change): the total
  mass (satellites + tether) to 1e-13 relative, and the total linear momentum
  (satellites + tether material) to 1e-9 of the momentum scale ``m_tether * |v_winch|``
  (ANCF-ALE: the exit-slope-rate correction of ``tether.merge_winch_element``, rounding;
  lumped: the uniform velocity shift of ``LumpedModel._relump``, exact);
* the dumbbell (rigid massless rod, physics.md §2) on a slow taut retrieval,
  100 m -> 70 m at 0.05 m/s in 600 s, three merges of 10 m elements: the flexible models'
  distance within 0.01 m of the dumbbell's length (the stretch of the ~17 mN tension on
  EA = 2.4e4 N is 0.07 mm; measured: 0.1 mm) and the in-plane angle within 0.5 mrad of
  the dumbbell's, which the Coriolis term drives from 0 to -0.255 rad (the tether's 76 g
  against 43.5 kg shifts it by about 0.2 %; measured: 0.07 mrad).
"""

import numpy as np
import pytest

from tss_common.scenario import load_scenario
from tss_dynamics.models import make_model

V = -0.05
ELEMENT = 10.0


def slow_retrieval(model, length=100.0):
    return load_scenario("default", {
        "model": model, "end_time_s": 600.0,
        "deployment": {"kind": "constant", "velocity_m_s": V},
        "initial": {"length_m": length, "separation_rate_m_s": V, "static_pretension": True},
        "tether": {"element_length_m": ELEMENT, "insert_length_m": 1.5 * ELEMENT,
                   "merge_length_m": 1.0}})


def totals(model):
    """(total mass [kg], total momentum [kg m/s], elements) of satellites and tether."""
    n = len(model.lengths)
    if model.name == "lumped":
        m = model.masses()
        return float(m.sum()), m @ model.V, n
    it = model.integrals()
    return it["tether_mass"] + model.master.mass + model.subsatellite.mass, it["momentum"], n


@pytest.mark.parametrize("name,method", [("ancf", "_remesh"), ("lumped", "_merge")])
def test_each_merge_keeps_total_mass_and_momentum(name, method, monkeypatch):
    model = make_model(slow_retrieval(name), initial_velocity=V)
    cls = type(model)
    inner = getattr(cls, method)
    records = []

    def spy(self, *args):
        before = totals(self)
        inner(self, *args)
        records.append((before, totals(self)))

    monkeypatch.setattr(cls, method, spy)
    t = 0.0
    while t < 600.0:
        t += 10.0
        model.advance(t, V)
    assert model.merges >= 3 and len(records) == model.merges
    assert all(b[2] == a[2] - 1 for a, b in records)          # each record spans one merge
    scale = model.scenario.tether.density_kg_m3 * np.pi * 0.25e-6 * 100.0 * abs(V)
    worst_m = max(abs(a[0] - b[0]) / a[0] for a, b in records)
    worst_p = max(np.linalg.norm(a[1] - b[1]) for a, b in records) / scale
    print(f"{name}: {len(records)} merges, worst relative mass change {worst_m:.2e}, "
          f"worst momentum change {worst_p:.2e} of m_tether |v|")
    assert worst_m < 1e-13
    assert worst_p < 1e-9


def run(name):
    model = make_model(slow_retrieval(name), initial_velocity=V)
    rows = []
    for t in np.arange(50.0, 601.0, 50.0):
        model.advance(float(t), V)
        s = model.snapshot()
        rows.append((s.distance, s.in_plane_angle, s.tension_master, s.slack_elements))
    return model, np.array(rows)


@pytest.fixture(scope="module")
def dumbbell():
    return run("dumbbell")[1]


@pytest.mark.parametrize("name", ["ancf", "lumped"])
def test_slow_retrieval_follows_the_dumbbell(name, dumbbell):
    ref = dumbbell
    model, got = run(name)
    assert model.merges == 3 and model.deployed_length == pytest.approx(70.0, rel=1e-12)
    assert ref[:, 2].min() > 0.0 and got[:, 3].max() == 0        # taut throughout
    assert ref[-1, 1] < -0.2                                     # Coriolis-driven angle
    err_l = np.abs(got[:, 0] - ref[:, 0]).max()
    err_th = np.abs(got[:, 1] - ref[:, 1]).max()
    print(f"{name}: largest distance difference {err_l:.4f} m, angle {err_th:.2e} rad "
          f"(dumbbell angle at 600 s {ref[-1, 1]:.4f} rad)")
    assert err_l < 0.01
    assert err_th < 5e-4
