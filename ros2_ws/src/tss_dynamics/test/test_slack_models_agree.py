"""ANCF-ALE against the lumped-mass model on a slack-and-snap case (issue 12, item 4).

L0 = 100 m along the local vertical, the subsatellite separating at 0.2 m/s while the
winch pays out 0.5 m/s for 20 s (6 m of slack), then stops; the tether snaps taut when
the free CW distance reaches the deployed length (t* ~ 48 s) and rebounds.  The two
models share no code beyond the orbit field: beads and tension-only springs against
ANCF-ALE cable elements.  At two meshes each (25 m and 12.5 m elements / segments):

* the first snap (both end tensions above 1 N: the tether pulls end to end) within
  0.3 s of each other.  Not the subsatellite end alone: before the chain straightens,
  single segments near the end pull for a moment at the level of the integrator's
  tolerances (strains of 1e-5 in a 25 m segment, 0.25 mm), so that time moved between
  46.9 and 48.0 s under tolerance factors 2 ... 1/4 and round-off-level changes of the
  lumped Newton, while both ends above 1 N stayed at 48.0 s (25 m) and 47.9 s (12.5 m);
  ANCF-ALE: 47.9 s for either definition;
* its peak tension within 5 % (about 33 N; the snap is a stiff impact, resolved by
  each model's own step control);
* the largest distance (how far the subsatellite overshoots before the rebound) within
  1 cm of 110 m.
"""

import numpy as np
import pytest

from tss_common.scenario import load_scenario
from tss_dynamics.models import make_model

PAYOUT, T_STOP, T_END = 0.5, 20.0, 80.0


def snap_case(model: str, element_length: float) -> dict:
    sc = load_scenario("default", {
        "deployment": {"kind": "constant", "velocity_m_s": 0.0},
        "initial": {"length_m": 100.0, "separation_rate_m_s": 0.2},
        "tether": {"youngs_modulus_pa": 1e11, "damping_n_s": 100.0,
                   "element_length_m": element_length, "insert_length_m": 1.5 * element_length}})
    m = make_model(sc, model, initial_velocity=PAYOUT)
    rows = []
    for k in range(1, int(round(T_END / 0.1)) + 1):
        t = 0.1 * k
        m.advance(t, PAYOUT if t <= T_STOP + 1e-9 else 0.0)
        s = m.snapshot()
        rows.append((t, s.tension_master, s.tension_subsatellite, s.distance))
    r = np.array(rows)
    after = r[:, 0] > T_STOP + 2.0
    return {"first_snap": float(r[after & (np.minimum(r[:, 1], r[:, 2]) > 1.0), 0][0]),
            "peak": float(max(r[:, 1].max(), r[:, 2].max())),
            "dmax": float(r[:, 3].max())}


@pytest.fixture(scope="module")
def runs():
    return {(model, el): snap_case(model, el) for model in ("ancf", "lumped") for el in (25.0, 12.5)}


@pytest.mark.parametrize("el", [25.0, 12.5])
def test_first_snap_agrees(runs, el):
    a, b = runs[("ancf", el)], runs[("lumped", el)]
    assert a["first_snap"] == pytest.approx(b["first_snap"], abs=0.3)
    assert a["peak"] == pytest.approx(b["peak"], rel=0.05)
    assert a["dmax"] == pytest.approx(b["dmax"], abs=0.01)


def test_snap_is_mesh_converged_in_both_models(runs):
    for model in ("ancf", "lumped"):
        coarse, fine = runs[(model, 25.0)], runs[(model, 12.5)]
        assert coarse["peak"] == pytest.approx(fine["peak"], rel=0.05), model
        assert coarse["dmax"] == pytest.approx(fine["dmax"], abs=0.01), model
