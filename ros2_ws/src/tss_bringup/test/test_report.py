"""``./tss report`` end to end: bags written in the test (the smoke scenario simulated
in-process with the dumbbell and the tension-free analytic model, and a synthetic
ANCF-like bag with a known slack pattern), figures and report.md written, ``--json``
metrics checked against the bags' own arrays and against independent references."""

import json
import math
import struct
import subprocess
import sys

import numpy as np
import pytest

from geometry_msgs.msg import Point, Vector3
from rclpy.serialization import serialize_message
from tss_msgs.msg import SatelliteState, TetherState

from tss_bringup.analysis import metrics, report
from tss_bringup.bagio import BagWriter, read_messages
from tss_bringup.simulate import simulate
from tss_common import ros
from tss_common.scenario import load_scenario
from tss_dynamics import convert

FIGURES = ("distance.png", "in_plane_angle.png", "tension.png", "path_xz.png", "configuration.png",
           "deployment.png")


@pytest.fixture(scope="module")
def smoke_bags(tmp_path_factory):
    """The smoke scenario (10 m -> 100 m in 250 s, braking table profile, 300 s) flown by
    the dumbbell and by the tension-free analytic model."""
    root = tmp_path_factory.mktemp("bags")
    out = {}
    for model in ("dumbbell", "analytic"):
        summary = simulate(load_scenario("smoke", {"model": model}), root / f"smoke-{model}", model)
        assert not summary.get("failure"), summary.get("failure")
        out[model] = root / f"smoke-{model}"
    return out


def tether_arrays(bag):
    """The TetherState fields of a bag read here directly, independently of report.py."""
    rows = []
    for m in read_messages(bag, ["/tss/tether/state"]):
        s = m.msg
        rows.append((s.header.stamp.sec + 1e-9 * s.header.stamp.nanosec, s.deployed_length,
                     s.deployment_velocity, s.distance, s.in_plane_angle, s.tension_master,
                     s.tension_subsatellite, s.slack_elements))
    a = np.array(rows, dtype=float)
    return {k: a[:, i] for i, k in enumerate(("t", "length", "velocity", "distance", "theta", "tm", "ts",
                                              "slack"))}


def relative_x(bag):
    """Along-track offset of the subsatellite from the master [m], per stamp."""
    pos = {"/tss/master/state": {}, "/tss/subsatellite/state": {}}
    for m in read_messages(bag, list(pos)):
        st = m.msg.header.stamp
        pos[m.topic][(st.sec, st.nanosec)] = m.msg.pose.position.x
    keys = sorted(pos["/tss/master/state"])
    t = np.array([s + 1e-9 * n for s, n in keys])
    x = np.array([pos["/tss/subsatellite/state"][k] - pos["/tss/master/state"][k] for k in keys])
    return t, x


def png_ok(path):
    """A real, non-blank PNG of a sensible size."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path.name} is not a PNG"
    width, height = struct.unpack(">II", data[16:24])
    assert width >= 400 and height >= 300, f"{path.name} is {width} x {height}"
    assert len(data) > 15_000, f"{path.name} is only {len(data)} bytes"
    import matplotlib.image as mpimg

    img = mpimg.imread(path)
    assert float(np.std(img[..., :3])) > 0.02, f"{path.name} is blank"


def test_two_bags_overlaid_figures_markdown_and_json(smoke_bags, tmp_path, capsys):
    out = tmp_path / "report"
    rc = report.main([str(smoke_bags["dumbbell"]), str(smoke_bags["analytic"]), "--out", str(out), "--json"])
    captured = capsys.readouterr()
    assert rc == 0, captured.err
    result = json.loads(captured.out)  # stdout is exactly one JSON object
    assert set(result) == {str(smoke_bags["dumbbell"]), str(smoke_bags["analytic"])}
    for name in FIGURES:
        png_ok(out / name)
    # Point-mass satellites: identity attitude, so no attitude figure (and the report says so).
    assert not (out / "attitude.png").exists()
    md = (out / "report.md").read_text()
    for name in FIGURES:
        assert f"]({name})" in md
    assert "| metric | dumbbell | analytic |" in md
    assert "No attitude figure" in md
    assert "max in-plane swing in deployment" in md


def test_json_metrics_match_the_bag_arrays(smoke_bags, tmp_path, capsys):
    bag = smoke_bags["dumbbell"]
    assert report.main([str(bag), "--out", str(tmp_path / "r"), "--json"]) == 0
    got = json.loads(capsys.readouterr().out)[str(bag)]
    a = tether_arrays(bag)
    want = metrics.compute_metrics(a["t"], a["length"], a["velocity"], a["distance"], a["theta"], a["tm"],
                                   a["ts"], a["slack"].astype(int))
    assert got["model"] == "dumbbell" and got["scenario"] == "smoke"
    for key in ("samples", "deployment_end_s", "deployment_end_source", "final_length_m", "slack", "tension_n",
                "swing", "rebound"):
        assert_same(got[key], want[key], key)


def assert_same(got, want, where):
    """Equal structure and values; floats to 1e-12 (stamps converted to seconds two ways)."""
    if isinstance(want, dict):
        assert set(got) == set(want), where
        for k in want:
            assert_same(got[k], want[k], f"{where}.{k}")
    elif isinstance(want, (list, tuple)):
        assert len(got) == len(want), where
        for i, (g, w) in enumerate(zip(got, want)):
            assert_same(g, w, f"{where}[{i}]")
    elif isinstance(want, float) and not isinstance(want, bool):
        assert got == pytest.approx(want, rel=1e-12, abs=1e-12), where
    else:
        assert got == want, where


def test_dumbbell_smoke_run_is_taut_throughout(smoke_bags, tmp_path, capsys):
    bag = smoke_bags["dumbbell"]
    assert report.main([str(bag), "--out", str(tmp_path / "r"), "--json"]) == 0
    m = json.loads(capsys.readouterr().out)[str(bag)]
    a = tether_arrays(bag)
    # A braking deployment keeps the rigid dumbbell taut: tension > 0 at every sample,
    # hence no slack interval and no rebound.
    assert np.all(a["tm"] > 0) and np.all(a["ts"] > 0) and np.all(a["slack"] == 0)
    assert m["slack"]["count"] == 0 and m["slack"]["intervals"] == [] and m["rebound"]["detected"] is False
    assert m["tension_n"]["master"]["overall"]["min"] == pytest.approx(a["tm"].min())
    # The deployment ends where the scenario's table profile reaches zero velocity.
    table_end = load_scenario("smoke").deployment.table[-1][0]
    assert m["deployment_end_s"] == pytest.approx(table_end, abs=0.5)  # 2 Hz output
    assert m["final_length_m"] == pytest.approx(100.0, abs=1e-6)     # 10 m + 0.5 * 0.72 * 250 m
    # The swing max |d sin(theta)| is the along-track offset of the subsatellite from
    # the master, read here from the satellite states (another topic).
    t, x = relative_x(bag)
    assert m["swing"]["deployment_max_m"] == pytest.approx(np.max(np.abs(x[t <= table_end])), rel=1e-9)


def test_tension_free_model_is_slack_throughout(smoke_bags, tmp_path, capsys):
    bag = smoke_bags["analytic"]
    assert report.main([str(bag), "--out", str(tmp_path / "r"), "--json", "--deployment-end", "200"]) == 0
    m = json.loads(capsys.readouterr().out)[str(bag)]
    a = tether_arrays(bag)
    # The analytic CW solution has no tether force at all: one slack interval over the record.
    assert m["slack"]["intervals"] == [[a["t"][0], a["t"][-1]]]
    assert m["slack"]["slack_to_taut"] == 0
    assert m["tension_n"]["subsatellite"]["overall"] == {"min": 0.0, "max": 0.0}
    assert (m["deployment_end_s"], m["deployment_end_source"]) == (200.0, "option")


def write_synthetic_bag(path):
    """An ANCF-like bag: growing node count, slack for 10 s every 40 s, rotating subsatellite.

    Deployment at 0.5 m/s from 10 m until t = 100 s, then station keeping to 200 s; while
    slack the distance is 5 m short of the deployed length and the tension is zero.
    """
    w = BagWriter(path, custom_data={"scenario": "synthetic", "model": "ancf"})
    for topic in ("/tss/tether/state", "/tss/master/state", "/tss/subsatellite/state"):
        w.add_topic(topic, ros.TOPICS[topic])
    for k in range(201):
        t = float(k)
        v = 0.5 if t < 100 else 0.0
        length = 10.0 + 0.5 * min(t, 100.0)
        slack = 10 <= t % 40 < 20
        d = length - (5.0 if slack else 0.0)
        theta = 0.05 * math.sin(t / 30.0)
        n = 2 + k // 50
        m = TetherState()
        m.header = ros.header(t)
        m.model = "ancf"
        m.deployed_length, m.deployment_velocity, m.distance = length, v, d
        m.in_plane_angle = theta
        s = np.linspace(0.0, 1.0, n)
        m.node_positions = [Point(x=d * math.sin(theta) * u + (0.5 if slack else 0.0) * math.sin(math.pi * u),
                                  y=0.0, z=d * math.cos(theta) * u) for u in s]
        m.node_velocities = [Vector3() for _ in s]
        m.node_arc_length = [float(length * u) for u in s]
        m.axial_force = [0.0 if slack else 0.1] * (n - 1)
        m.tension_master = m.tension_subsatellite = 0.0 if slack else 0.1
        m.slack_elements = (n - 1) if slack else 0
        w.write("/tss/tether/state", convert.time_ns(t), serialize_message(m))
        for name, pos, angle in (("master", (0.0, 0.0, 0.0), 0.0),
                                 ("subsatellite", (d * math.sin(theta), 0.0, d * math.cos(theta)), 0.01 * t)):
            b = SatelliteState()
            b.header = ros.header(t)
            b.name = name
            b.pose.position = Point(x=pos[0], y=pos[1], z=pos[2])
            b.pose.orientation.y, b.pose.orientation.w = math.sin(angle / 2), math.cos(angle / 2)
            b.twist.angular.y = 0.01 if name == "subsatellite" else 0.0
            w.write(f"/tss/{name}/state", convert.time_ns(t), serialize_message(b))
    w.close()


def test_synthetic_ancf_bag_slack_rebound_and_attitude(tmp_path, capsys):
    bag = tmp_path / "synthetic"
    write_synthetic_bag(bag)
    out = tmp_path / "r"
    assert report.main([str(bag), "--out", str(out), "--json"]) == 0
    m = json.loads(capsys.readouterr().out)[str(bag)]
    # The constructed slack pattern, sampled on its edges.
    assert m["slack"]["intervals"] == [[10.0, 20.0], [50.0, 60.0], [90.0, 100.0], [130.0, 140.0], [170.0, 180.0]]
    assert m["slack"]["total_duration_s"] == 50.0
    assert (m["deployment_end_s"], m["deployment_end_source"]) == (100.0, "velocity")
    assert m["slack"]["station_keeping_slack_to_taut"] == 2
    # Distance 5 m short while slack: half peak-to-peak 2.5 m in the one (100 s) window.
    assert m["rebound"]["detected"] is True
    assert m["rebound"]["amplitude_first_m"] == pytest.approx(2.5, abs=1e-12)
    assert m["final_length_m"] == 60.0
    png_ok(out / "attitude.png")  # a rotating subsatellite: the attitude figure is drawn
    png_ok(out / "configuration.png")
    assert "![Attitude quaternions and angular velocities](attitude.png)" in (out / "report.md").read_text()


def test_missing_and_damaged_bags_exit_1_with_a_sentence(smoke_bags, tmp_path, capsys):
    assert report.main([str(tmp_path / "nope"), "--out", str(tmp_path / "r")]) == 1
    err = capsys.readouterr().err
    assert "tss report:" in err and "no bag at" in err
    # A truncated MCAP file (a killed recorder) is reported, not raised.
    damaged = tmp_path / "damaged"
    damaged.mkdir()
    src = smoke_bags["dumbbell"]
    (damaged / "metadata.yaml").write_text((src / "metadata.yaml").read_text())
    data = next(src.glob("*.mcap")).read_bytes()
    (damaged / f"{src.name}_0.mcap").write_bytes(data[: len(data) // 3])
    assert report.main([str(damaged), "--out", str(tmp_path / "r")]) == 1
    err = capsys.readouterr().err
    assert "tss report:" in err and "cannot be read" in err


def test_command_line_missing_bag_has_no_traceback(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "tss_bringup.analysis.report", str(tmp_path / "nope"), "--out",
                           str(tmp_path / "r")], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1
    assert "no bag at" in proc.stderr and "Traceback" not in proc.stderr
