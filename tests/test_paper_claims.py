"""The paper's rebound claims (Zhang et al. 2022, Sec. 5.2; physics.md §6) on bags.

Bags come from ``tss_bringup.simulate.simulate`` (the offline pipeline of
``./tss simulate``); the metrics are those of ``tss_bringup.analysis.metrics`` as ``./tss report`` computes them.

Shortened runs: the paper's scenarios run to 10 000 s; here they end at ``END_S`` =
6500 s (the whole 3000 s deployment plus 3500 s of station keeping, more than one
in-plane libration period of 3272 s).  Sec. 5.3 (attitude) is in ``test_paper_attitude``,
the report of a mission bag in ``test_report_mission_bags``.

The optimal profile is planned as the paper plans it (``paper-5.2.1-optimal``: one
interval of 36 Legendre-Gauss points, tension bounds at those points only); the improved
one with the project's planner (bounds everywhere).  References, independent of the
ANCF-ALE code:

- the dumbbell model (rigid massless tether, physics.md §2) flown with the same profile:
  where its tension is negative the profile asks the tether to push, so a real tether
  must be slack there;
- the station-keeping tension of the dumbbell at rest on the local vertical,
  ``T_eq = 3 m w^2 Lf`` (physics.md §2);
- a lightly damped spring-mass picture of the winch stop: when the pay-out stops, the
  braking acceleration of the plan ends in a step, so the tether tension, quasi-static
  at the plan's final value ``T_f`` before, oscillates about ``T_eq`` with an amplitude of
  at most ``T_f - T_eq`` (damping only shrinks it).  Its minimum thus lies in
  ``[2 T_eq - T_f, T_eq]``; the tether, which cannot push, must go slack when
  ``T_f > 2 T_eq`` and must not when ``T_f < 2 T_eq``.  The height such an elastic
  bounce can reach, ``h = T_f (T_f - 2 T_eq) Lf / (2 EA T_eq)``, is millimetres for this
  tether (docs/calibration.md): a metre-scale rebound needs slack paid out before;
- the in-plane angular-momentum balance of two point masses joined by a central force
  (slack or taut), ``d/dt [d^2 (theta' - w)] = -3 w^2 d^2 sin(theta) cos(theta)``
  (physics.md §2 with the measured distance d in place of L).
"""

from __future__ import annotations

import numpy as np
import pytest

from tss_bringup.analysis import metrics
from tss_bringup.analysis.bagdata import bag_metrics, load_bag
from tss_bringup.analysis.libration import libration_balance
from tss_bringup.analysis.transients import no_tension_share, pushing_samples, rebound_height, slack_before
from tss_bringup.bagio import read_messages
from tss_bringup.simulate import simulate
from tss_common.physics import orbital_rate
from tss_common.scenario import load_scenario

pytestmark = pytest.mark.long_module

END_S = 6500.0
"""End of the shortened Sec. 5.2 runs [s] (scenarios: 10 000 s)."""


def run_pair(tmp_path_factory, name: str) -> dict:
    """ANCF-ALE and dumbbell bags of one scenario, with metrics, plan and run summaries."""
    out = {}
    scenario = load_scenario(name)
    for model in ("ancf", "dumbbell"):
        path = tmp_path_factory.mktemp(name) / model
        summary = simulate(scenario, path, model, END_S)
        assert not summary["failure"], summary["failure"]
        bag = load_bag(path)
        bag.metrics = bag_metrics(bag)
        out[model] = {"bag": bag, "summary": summary, "metrics": bag.metrics}
    plan = [m.msg for m in read_messages(out["ancf"]["bag"].path, ["/tss/plan"])]
    assert len(plan) == 1
    out["plan_final_tension_n"] = float(plan[0].tension[-1])
    out["tolerance_m"] = scenario.planner.tolerance_m  # the verified plan's final-state error bound
    m1, m2 = scenario.master.mass_kg, scenario.subsatellite.mass_kg
    w = orbital_rate(scenario.orbit.altitude_m)
    out["t_eq_n"] = 3.0 * (m1 * m2 / (m1 + m2)) * w ** 2 * scenario.planner.final_length_m
    return out


@pytest.fixture(scope="module")
def optimal(tmp_path_factory):
    return run_pair(tmp_path_factory, "paper-5.2.1-optimal")


@pytest.fixture(scope="module")
def improved(tmp_path_factory):
    return run_pair(tmp_path_factory, "paper-5.2.2-improved")


def station_keeping(run: dict, model: str) -> tuple[np.ndarray, dict]:
    bag = run[model]["bag"]
    return bag.t >= run[model]["metrics"]["deployment_end_s"], bag.series


def test_both_runs_deploy_to_600_m_by_3000_s(optimal, improved):
    """Deployment end at the plan's 3000 s, detected from the flown pay-out velocity."""
    for run in (optimal, improved):
        for model in ("ancf", "dumbbell"):
            bag, m = run[model]["bag"], run[model]["metrics"]
            t_d = metrics.detect_deployment_end(bag.t, bag.series["deployment_velocity"])
            assert t_d == pytest.approx(3000.0, abs=2.0)  # 1 Hz samples, 1 mm/s threshold
            assert m["final_length_m"] == pytest.approx(600.0, abs=run["tolerance_m"])


def test_dumbbell_station_keeping_tension_is_3_m_w2_L(optimal, improved):
    """The dumbbell reference itself: mean station-keeping tension within 3 % of
    3 m w^2 Lf (the 1 deg libration changes it by less than ±4 % about the mean)."""
    for run in (optimal, improved):
        sk, s = station_keeping(run, "dumbbell")
        sk &= run["dumbbell"]["bag"].t >= 3010.0
        assert np.mean(s["tension_master"][sk]) == pytest.approx(run["t_eq_n"], rel=0.03)


def test_optimal_profile_asks_the_tether_to_push_between_collocation_points(optimal):
    """The paper's plan is improper: with the bounds at the LG points only, the flown
    profile's dumbbell tension (the rigid reference) rings below zero between them."""
    md = optimal["dumbbell"]["metrics"]
    assert md["tension_n"]["master"]["deployment"]["min"] < -0.05
    # ... and above the 0.4 N bound (by more than the solver's tolerance): the
    # polynomial overshoots both ways
    assert md["tension_n"]["master"]["deployment"]["max"] > 0.41


def test_ancf_tether_is_slack_where_the_dumbbell_would_push(optimal):
    """Where the dumbbell flown with the same profile needs a compressive force
    (T < -0.01 N), the ANCF-ALE tether, which cannot push, carries no tension: at >= 80 %
    of those samples (the rest lie at their edges, 1 Hz samples) its least loaded element
    pulls with less than 1 mN, 0.25 % of the 0.4 N bound.  That share is chaotic too:
    90-100 % (median 97 %) over 8 runs of ``tools/plan_perturbation.py`` (eps = 1e-12,
    17 Dec 2026), the unperturbed plan the lowest, so 80 % is asserted.  That element is either slack
    (zero force, counted in slack_elements) or the winch element, whose freshly paid-out
    material enters unstrained and so sits inside the smoothing band of the tension-only
    law (h / 8 = 0.3 mN at a Gauss point at zero strain).  And the tether goes slack in
    the last third of the deployment where the profile pushes, for at least 5 s between
    2000 s and the stop at 3000 s, and not before the dumbbell's first push after 2000 s
    (paper: slack from 2000 s to 2880 s).  How long it stays slack there is chaotic:
    flying the same plan with its columns changed by a relative 1e-12 (the plan moved that
    much with the number of OpenBLAS threads before the planner pinned it to one) gives
    11-71 s, first slack at 2839-2944 s, over 12 runs, and 12-47 s, 2841-2859 s over 8
    runs with the split relaxation of physics.md §9 (``tools/plan_perturbation.py``,
    docs/slack-models.md), so only what every run shares is asserted: the smallest 11 s
    against 5 s, the earliest 2839 s against the push at 2765 s."""
    a, d = optimal["ancf"]["bag"], optimal["dumbbell"]["bag"]
    assert np.array_equal(a.t, d.t)
    push = pushing_samples(d.t, d.series["tension_master"], optimal["ancf"]["metrics"]["deployment_end_s"])
    assert push.sum() >= 20
    assert no_tension_share(push, a.series["least_axial_force"]) >= 0.8
    m = optimal["ancf"]["metrics"]
    assert slack_before(m, 3000.0) - slack_before(m, 2000.0) >= 5.0
    late_push = d.t[push & (d.t >= 2000.0)]
    late_slack = [a for a, _ in m["slack"]["intervals"] if 2000.0 <= a < 3000.0]
    assert late_push.size and late_slack
    assert min(late_slack) >= late_push[0]


def test_optimal_profile_ancf_rebounds_dumbbell_never_slack(optimal):
    """Sec. 5.2.1: the ANCF-ALE tether goes slack in station keeping more than once
    (slack -> taut -> slack ...: rebound) with a metre-scale shortfall L - d (paper:
    28 m), far above the elastic bounce of the stop alone; the rigid dumbbell never
    goes slack in station keeping and keeps d = L there."""
    ma, md = optimal["ancf"]["metrics"], optimal["dumbbell"]["metrics"]
    t_d = ma["deployment_end_s"]
    sk_intervals = [iv for iv in ma["slack"]["intervals"] if iv[1] > t_d]
    assert len(sk_intervals) >= 2, ma["slack"]
    assert ma["slack"]["station_keeping_slack_to_taut"] >= 2
    sk, s = station_keeping(optimal, "ancf")
    shortfall = float(np.max((s["deployed_length"] - s["distance"])[sk]))
    ea = load_scenario("paper-5.2.1-optimal").tether.axial_stiffness_n
    h = rebound_height(optimal["plan_final_tension_n"], optimal["t_eq_n"], 600.0, ea)
    assert shortfall > 1.0 and shortfall > 100.0 * h, (shortfall, h)
    assert md["slack"]["station_keeping_slack_to_taut"] == 0
    assert not [iv for iv in md["slack"]["intervals"] if iv[1] > t_d]
    dsk, ds = station_keeping(optimal, "dumbbell")
    assert np.max(np.abs(ds["deployed_length"] - ds["distance"])[dsk]) < 1e-6
    # between the slack spells the tether is taut again, jerked far above the rest tension
    assert ma["tension_n"]["master"]["station_keeping"]["max"] > 2.0 * optimal["t_eq_n"]


def test_improved_profile_stays_taut_throughout(improved):
    """Sec. 5.2.2: tension above zero throughout, no slack element at any output sample
    nor at any 0.1 s control step (RunSummary.slack_events), no rebound."""
    assert improved["plan_final_tension_n"] < 2.0 * improved["t_eq_n"]  # spring-mass: no slack
    s = improved["ancf"]["bag"].series
    assert np.min(s["tension_master"]) > 0.0 and np.min(s["tension_subsatellite"]) > 0.0
    assert np.all(s["slack_elements"] == 0)
    assert improved["ancf"]["summary"]["slack_events"] == 0
    m = improved["ancf"]["metrics"]
    assert m["slack"]["count"] == 0 and not m["rebound"]["detected"]


def test_winch_stop_tension_minimum_within_the_spring_mass_bounds(improved):
    """After the stop the ANCF-ALE tension dips no lower than 2 T_eq - T_f (undamped
    bound) and below T_eq (it must undershoot); the paper's ANCF-ALE dips to 0.05 N."""
    sk, s = station_keeping(improved, "ancf")
    t = improved["ancf"]["bag"].t
    dip = float(np.min(s["tension_master"][sk & (t <= t[sk][0] + 100.0)]))
    t_f, t_eq = improved["plan_final_tension_n"], improved["t_eq_n"]
    assert 2.0 * t_eq - t_f <= dip < t_eq


def test_station_keeping_tension_swings_less_under_the_improved_profile(optimal, improved):
    """Sec. 5.2.2: "the tension amplitude in this case is rather small" against the
    optimal profile's oscillation from peak to zero (Fig. 14 vs Fig. 20)."""
    def swing(run):
        sk, s = station_keeping(run, "ancf")
        return np.ptp(s["tension_master"][sk])

    assert swing(improved) < 0.5 * swing(optimal)


def test_ancf_angle_stays_with_the_dumbbell_under_the_improved_profile_only(optimal, improved):
    """Sec. 5.2.1/5.2.2: the rebound puts the ANCF-ALE in-plane angle out of phase with
    the dumbbell's ("the swing phase angles ... are apparently asynchronous"); without
    rebound it follows the dumbbell: the largest station-keeping difference is at least
    10x smaller under the improved profile, and below 0.1 deg (the tether's own mass)."""
    def deviation(run):
        sk, s = station_keeping(run, "ancf")
        ref = run["dumbbell"]["bag"].series["in_plane_angle"]
        return float(np.degrees(np.max(np.abs(s["in_plane_angle"] - ref)[sk])))

    assert deviation(improved) < 0.1
    assert deviation(improved) < 0.1 * deviation(optimal)


def test_station_keeping_swing_is_smaller_under_the_improved_profile(optimal, improved):
    """Sec. 5.2.2 (Figs. 13, 19): the station-keeping in-plane swing of the ANCF-ALE run
    (half peak-to-peak of theta after the stop) is smaller under the improved profile
    than under the optimal one, whose rebound enlarges it beyond its own dumbbell's
    (paper: 1.83 deg against 1.16 deg).  How much depends on the rebound's size and
    timing, i.e. on the classical plan's number of points (docs/calibration.md)."""
    def amplitude(run, model="ancf"):
        return run[model]["metrics"]["swing"]["station_keeping_in_plane_amplitude_deg"]

    assert amplitude(improved) < 0.9 * amplitude(optimal)
    assert amplitude(optimal) > 1.1 * amplitude(optimal, "dumbbell")


def test_rebound_changes_the_libration_through_angular_momentum(optimal):
    """Why the rebound changes the swing: the tether force is central, slack or taut, so
    the radial bounce acts on theta only through the angular-momentum balance.  Driven by
    the ANCF-ALE run's own distance d(t), the balance follows its station-keeping angle
    within 0.3 deg (tether mass, 1 Hz samples); driven by the deployed length L(t) - the
    same start without the bounce - it misses by more than 1 deg, i.e. the bounce, not
    the tether's flexibility elsewhere, moves the libration."""
    bal = libration_balance(optimal["ancf"]["bag"])
    measured, with_bounce, without = bal["measured"], bal["with_distance"], bal["with_length"]
    assert np.degrees(np.max(np.abs(with_bounce - measured))) < 0.3
    assert np.degrees(np.max(np.abs(without - measured))) > 1.0
