"""``./tss report`` reads a mission bag (the ROS graph) and a ``./tss simulate`` bag of
the same scenario alike: the lockstep graph and the offline runner are the same
arithmetic, so the offline bag is the reference."""

from __future__ import annotations

import math

import pytest

from tss_bringup.analysis import metrics
from tss_bringup.analysis.bagdata import load_bag
from tss_bringup.analysis.report import report
from tss_bringup.simulate import simulate
from tss_common.scenario import load_scenario


@pytest.fixture(scope="module")
def smoke_bags(tmp_path_factory):
    """The same short scenario flown as a mission on the ROS graph and offline."""
    import domain_coordinator

    from tss_bringup.mission import run_mission

    root = tmp_path_factory.mktemp("smoke")
    with domain_coordinator.domain_id() as did:
        out = run_mission("smoke", root / "mission", domain_id=int(did), show_progress=False)
    assert not out["failure"], out
    summary = simulate(load_scenario("smoke"), root / "simulate")
    assert not summary["failure"]
    return root


def test_report_reads_mission_and_simulate_bags_alike(smoke_bags, tmp_path):
    """``./tss report`` on a mission bag and a simulate bag of the same scenario: both
    complete, and their metrics agree (the lockstep graph and the offline runner are
    the same arithmetic, so the offline bag is the reference).

    The report splits the phases at its default deployment end (the plan's, where a
    bag has one: the winch node publishes a table law sampled to its last row), which
    must agree with the end detected from the flown pay-out velocity of each bag."""
    bags = [smoke_bags / "mission", smoke_bags / "simulate"]
    ends = [metrics.detect_deployment_end(b.t, b.series["deployment_velocity"]) for b in map(load_bag, bags)]
    assert ends[0] == ends[1] == pytest.approx(250.0, abs=0.5)  # smoke: table to 0 m/s at 250 s
    result = report(bags, tmp_path / "report")
    for b, end in zip(bags, ends):
        assert result[str(b)]["deployment_end_s"] == pytest.approx(end, abs=0.5), result[str(b)]["deployment_end_source"]
    for name in ("report.md", "distance.png", "in_plane_angle.png", "tension.png", "path_xz.png",
                 "configuration.png", "deployment.png"):
        assert (tmp_path / "report" / name).stat().st_size > 0, name
    mission, offline = (result[str(b)] for b in bags)
    assert mission["samples"] == offline["samples"] > 0
    for key in ("final_length_m", "final_distance_m"):
        assert mission[key] == pytest.approx(offline[key], rel=1e-9), key
    for end in ("master", "subsatellite"):
        for phase in ("overall", "deployment", "station_keeping"):
            for k in ("min", "max"):
                assert mission["tension_n"][end][phase][k] == pytest.approx(
                    offline["tension_n"][end][phase][k], rel=1e-9, abs=1e-12), (end, phase, k)
    for k in ("deployment_max_m", "station_keeping_in_plane_amplitude_deg"):
        assert mission["swing"][k] == pytest.approx(offline["swing"][k], rel=1e-9, abs=1e-12), k
    assert mission["slack"] == offline["slack"]
    assert mission["rebound"]["amplitude_first_m"] == pytest.approx(offline["rebound"]["amplitude_first_m"],
                                                                    rel=1e-6, abs=1e-12)
    # the smoke profile brakes throughout the pay-out: taut until the stop, as its dumbbell
    # tension of ~0.1 N says (after the stop the 0.13 N braking tension exceeds twice the
    # 0.015 N rest tension at 100 m, so the tether may go slack: spring-mass picture above)
    assert not [iv for iv in offline["slack"]["intervals"] if iv[0] < ends[1]]
    assert offline["tension_n"]["master"]["deployment"]["min"] > 0.0
    text = (tmp_path / "report" / "report.md").read_text()
    assert "(mission)" in text and "(simulate)" in text
    assert math.isfinite(mission["swing"]["deployment_max_m"])
