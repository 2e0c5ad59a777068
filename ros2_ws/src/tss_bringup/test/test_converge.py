"""The slack metrics on signals with known answers, and the convergence study's logic."""

import json
import math

import numpy as np
import pytest

from tss_bringup.analysis import converge
from tss_bringup.analysis.slack_metrics import LABELS, compare, slack_episodes, snap_metrics
from tss_common.scenario import load_scenario


def synthetic(dt=0.1):
    """Winch stops at 100 s; slack on [120, 150) and flickers of 0.3 s at 200 s; the
    snap after 150 s peaks at 5 N at 160 s; L - d = 3 m at 130 s."""
    t = np.arange(0.0, 400.0, dt)
    slack = ((t >= 120.0) & (t < 150.0)) | ((t >= 200.0) & (t < 200.3 - 1e-9))
    se = np.where(slack, 2, 0)
    tension = np.where(slack, 0.0, 0.1) + 4.9 * np.exp(-((t - 160.0) / 2.0) ** 2) * (t >= 150.0)
    length = np.full(t.size, 600.0)
    d = length - 3.0 * np.exp(-((t - 130.0) / 5.0) ** 2)
    theta = np.radians(2.0) * np.sin(0.02 * t)
    return t, length, d, theta, tension, tension, se


def test_snap_metrics_of_a_known_signal():
    t, length, d, theta, tm, ts, se = synthetic()
    m = snap_metrics(t, length, d, theta, tm, ts, se, t_stop=100.0)
    assert m["shortfall_first_m"] == pytest.approx(3.0, abs=1e-9)
    assert m["episodes"] == 1                              # the 0.3 s flicker is not one
    assert m["first_slack_s"] == pytest.approx(30.0, abs=0.11)
    assert m["slack_time_s"] == pytest.approx(30.3, abs=0.21)
    assert m["first_snap_peak_n"] == pytest.approx(5.0, abs=1e-6)
    assert m["swing_deg"] == pytest.approx(2.0, abs=1e-3)
    assert len(slack_episodes(t, se, min_duration_s=0.2)) == 2


def test_snap_metrics_refuse_mismatched_series():
    t, length, d, theta, tm, ts, se = synthetic()
    with pytest.raises(ValueError, match="samples"):
        snap_metrics(t, length[:-1], d, theta, tm, ts, se, t_stop=100.0)


def _result(**m):
    base = {k: 1.0 for k in LABELS}
    base.update(m)
    return {"metrics": base}


def test_compare_applies_the_tolerance_and_the_floors():
    res = {"a": _result(shortfall_first_m=10.4, slack_time_s=100.0, first_snap_peak_n=0.0005),
           "b": _result(), "c": _result(shortfall_first_m=10.0, slack_time_s=120.0,
                                        first_snap_peak_n=0.0001)}
    v = compare(res, "a", "c", converge.TOLERANCE)
    assert v["shortfall_first_m"]["converged"]            # 4 % off
    assert not v["slack_time_s"]["converged"]             # 17 % off and 20 s > 1 s floor
    assert v["first_snap_peak_n"]["converged"]            # 0.4 mN: below the 1 mN floor
    assert v["slack_time_s"]["spread"] == [1.0, 120.0]


def test_refinements_put_the_scenario_first_and_the_finest_last():
    sc = load_scenario("slack-abrupt-stop-1000m")
    runs = converge.refinements(sc)
    assert (runs[0].step_s, runs[0].element_length_m) == (0.05, 10.0)
    assert (runs[-1].step_s, runs[-1].element_length_m) == (0.0125, 5.0)
    assert len(runs) == 6
    doc = converge.overrides(sc, runs[-1], 100.0)
    assert doc["tether"]["insert_length_m"] == pytest.approx(7.5)
    with pytest.raises(ValueError, match="include 1"):
        converge.refinements(sc, (0.5, 0.25))


def test_study_of_the_dumbbell_is_converged_and_writes_its_report(tmp_path):
    # the dumbbell has no mesh and integrates adaptively, so every refinement must give
    # the same metrics: the study must find them converged
    res = converge.converge("smoke", tmp_path, model="dumbbell", end_time=300.0,
                            step_factors=(1.0, 0.5), element_factors=(1.0, 0.5), log=None)
    assert all(v["converged"] for v in res["verdict"].values())
    assert (tmp_path / "convergence.png").stat().st_size > 1000
    data = json.loads((tmp_path / "convergence.json").read_text())
    assert len(data["runs"]) == 4 and all(r["success"] for r in data["runs"])
    assert "| largest L - d" in (tmp_path / "convergence.md").read_text()
    assert math.isfinite(res["verdict"]["peak_tension_after_stop_n"]["finest"])


def test_a_planned_scenario_is_flown_with_its_plan():
    # deployment.kind: plan is solved by the planner before the run (tss_bringup.planning),
    # which the dynamics core no longer does itself
    rec, summary = converge.record_run("default", {"end_time_s": 50.0, "model": "dumbbell"}, None)
    assert summary.success, summary.message
    assert rec["deployed_length"][-1] > 10.0


def test_the_lumped_model_refines_its_tolerances_not_the_hht_step():
    # the lumped model's error control ignores integrator.step_s: a study that halved
    # it would repeat one run; the step factors must tighten its tolerances instead
    sc = load_scenario("slack-abrupt-stop-1000m", {"model": "lumped"})
    runs = converge.refinements(sc, (1.0, 0.5), (1.0,))
    assert [r.tolerance_factor for r in runs] == [1.0, 0.25]
    assert {r.step_s for r in runs} == {sc.integrator.step_s}
    assert [r.label for r in runs] == ["tol x1 l=10m", "tol x0.25 l=10m"]
    doc = converge.overrides(sc, runs[1], 50.0)
    assert doc["lumped"]["rtol"] == pytest.approx(0.25 * sc.lumped.rtol)
    assert doc["lumped"]["strain_tolerance"] == pytest.approx(0.25 * sc.lumped.strain_tolerance)
    assert "lumped" not in converge.overrides(sc, runs[0], 50.0)
    tight = load_scenario("slack-abrupt-stop-1000m", {**doc, "model": "lumped"})
    assert tight.lumped.atol_position_m == pytest.approx(0.25 * sc.lumped.atol_position_m)
