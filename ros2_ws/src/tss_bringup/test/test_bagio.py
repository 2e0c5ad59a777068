"""Bag I/O round trips: rclpy-serialized messages written by BagWriter must read back
field for field through rosbags and, independently, through the mcap reader with CRC
validation; damaged bags must be reported clearly and be recoverable."""

import math
import shutil
import signal
import subprocess
import sys
import time

import pytest

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, PoseArray, Pose, Vector3
from rosgraph_msgs.msg import Clock
from rclpy.serialization import serialize_message
from tss_msgs.msg import DeploymentProfile, SatelliteState, TetherState

from tss_bringup.bag_process import BATCH, BagWriterProcess
from tss_common import topics as ros_topics
from tss_bringup.bagio import (BagError, BagWriter, bag_topics, custom_data, iter_raw_messages,
                               read_messages, read_messages_mcap, recover_bag)

serialize = serialize_message


def tether_state(i):
    m = TetherState()
    m.header.stamp = Time(sec=i // 10, nanosec=(i % 10) * 100_000_000)
    m.header.frame_id = "orbital"
    m.model = "ancf"
    m.deployed_length = 10.0 + 0.5 * i
    m.deployment_velocity = 0.25 * math.sin(i)
    m.distance = 9.5 + 0.5 * i
    m.in_plane_angle = 0.01 * i
    m.out_of_plane_angle = -0.001 * i
    m.node_positions = [Point(x=0.1 * j, y=0.2 * i, z=3.0 * j) for j in range(6)]
    m.node_velocities = [Vector3(x=1.0, y=-1.0 * j, z=0.5 * i) for j in range(6)]
    m.node_arc_length = [2.0 * j for j in range(6)]
    m.axial_force = [0.01 * (i + j) for j in range(5)]
    m.tension_master = 0.1 + i
    m.tension_subsatellite = 0.2 + i
    m.slack_elements = i % 3
    return m


def satellite_state(i):
    m = SatelliteState()
    m.header.frame_id = "orbital"
    m.name = "subsatellite"
    m.pose.position = Point(x=float(i), y=2.0, z=3.0)
    m.pose.orientation.x = 0.6
    m.pose.orientation.w = 0.8
    m.twist.angular.z = 1e-3 * i
    return m


def profile():
    m = DeploymentProfile()
    m.objective = "improved"
    m.time = [0.0, 1.0, 2.0]
    m.length = [10.0, 11.0, 13.0]
    m.velocity = [1.0, 1.5, 2.0]
    m.acceleration = [0.5, 0.5, 0.5]
    m.tension = [0.01, 0.02, 0.03]
    m.in_plane_angle = [0.0, 0.1, 0.2]
    m.in_plane_rate = [0.0, 1e-3, 2e-3]
    m.cost = 1.25
    m.final_state_error = 1e-4
    return m


N = 300


def roundtrip_records() -> list:
    """(topic, log time [ns], CDR bytes) of the round-trip bag: every type the missions
    record, N instants. Serialised once per call: rclpy's buffers carry uninitialised
    padding, so two serialisations of one message may differ in those bytes."""
    records = [("/tss/plan", 0, serialize(profile()))]
    for i in range(N):
        t = i * 100_000_000
        pa = PoseArray()
        pa.header.frame_id = "orbital"
        pa.poses = [Pose() for _ in range(3)]
        records += [("/clock", t, serialize(Clock(clock=Time(sec=i // 10, nanosec=(i % 10) * 100_000_000)))),
                    ("/tss/tether/state", t, serialize(tether_state(i))),
                    ("/tss/subsatellite/state", t, serialize(satellite_state(i))),
                    ("/tss/tether/nodes", t, serialize(pa))]
    return records


def write_roundtrip(path, writer=BagWriter, records=None):
    """The round-trip bag written by ``writer`` (``records``: default :func:`roundtrip_records`)."""
    w = writer(path, chunk_size=4096)
    try:
        w.add_topic("/tss/tether/state", "tss_msgs/msg/TetherState")
        w.add_topic("/tss/subsatellite/state", "tss_msgs/msg/SatelliteState")
        w.add_topic("/tss/plan", "tss_msgs/msg/DeploymentProfile", latched=True)
        w.add_topic("/clock", "rosgraph_msgs/msg/Clock")
        w.add_topic("/tss/tether/nodes", "geometry_msgs/msg/PoseArray")
        for topic, t, data in (roundtrip_records() if records is None else records):
            w.write(topic, t, data)
    finally:
        w.close()
    return path


@pytest.fixture(params=[BagWriter, BagWriterProcess], ids=["in-process", "child-process"])
def bag(tmp_path, request):
    return write_roundtrip(tmp_path / "roundtrip", request.param)


def _check_tether(got, i):
    want = tether_state(i)
    assert got.header.frame_id == "orbital"
    assert (got.header.stamp.sec, got.header.stamp.nanosec) == (want.header.stamp.sec, want.header.stamp.nanosec)
    for name in ("model", "deployed_length", "deployment_velocity", "distance", "in_plane_angle",
                 "out_of_plane_angle", "tension_master", "tension_subsatellite", "slack_elements"):
        assert getattr(got, name) == getattr(want, name), name
    assert list(got.node_arc_length) == list(want.node_arc_length)
    assert list(got.axial_force) == list(want.axial_force)
    assert [(p.x, p.y, p.z) for p in got.node_positions] == [(p.x, p.y, p.z) for p in want.node_positions]
    assert [(p.x, p.y, p.z) for p in got.node_velocities] == [(p.x, p.y, p.z) for p in want.node_velocities]


@pytest.mark.parametrize("reader", [read_messages, read_messages_mcap], ids=["rosbags", "mcap-crc"])
def test_round_trip_every_field(bag, reader):
    msgs = list(reader(bag))
    by_topic = {}
    for m in msgs:
        by_topic.setdefault(m.topic, []).append(m)
    assert {k: len(v) for k, v in by_topic.items()} == {
        "/tss/plan": 1, "/clock": N, "/tss/tether/state": N, "/tss/subsatellite/state": N, "/tss/tether/nodes": N}
    for i, m in enumerate(by_topic["/tss/tether/state"]):
        assert m.msgtype == "tss_msgs/msg/TetherState"
        assert m.log_time_ns == i * 100_000_000
        _check_tether(m.msg, i)
    for i, m in enumerate(by_topic["/tss/subsatellite/state"]):
        want = satellite_state(i)
        assert m.msg.name == want.name
        assert m.msg.pose.position.x == want.pose.position.x
        assert (m.msg.pose.orientation.x, m.msg.pose.orientation.w) == (0.6, 0.8)
        assert m.msg.twist.angular.z == want.twist.angular.z
    p = by_topic["/tss/plan"][0].msg
    want = profile()
    for name in ("time", "length", "velocity", "acceleration", "tension", "in_plane_angle", "in_plane_rate"):
        assert list(getattr(p, name)) == list(getattr(want, name)), name
    assert (p.objective, p.cost, p.final_state_error) == (want.objective, want.cost, want.final_state_error)


def test_metadata_counts_and_latched_qos(bag):
    topics = bag_topics(bag)
    assert topics["/tss/tether/state"].count == N
    assert topics["/tss/plan"].latched and not topics["/clock"].latched
    assert topics["/tss/tether/state"].msgtype == "tss_msgs/msg/TetherState"


def test_truncated_mcap_is_reported_clearly_and_recovered(bag, tmp_path):
    damaged = tmp_path / "damaged"
    shutil.copytree(bag, damaged)
    mcap = next(damaged.glob("*.mcap"))
    data = mcap.read_bytes()
    mcap.write_bytes(data[: len(data) // 2])
    with pytest.raises(BagError, match="truncated"):
        list(read_messages_mcap(damaged))
    (damaged / "metadata.yaml").unlink()  # as a killed recorder leaves it
    with pytest.raises(BagError, match="metadata.yaml"):
        list(read_messages(damaged))
    counts = recover_bag(damaged, tmp_path / "recovered")
    assert 0 < counts["/tss/tether/state"] < N
    msgs = [m for m in read_messages(tmp_path / "recovered", ["/tss/tether/state"])]
    assert len(msgs) == counts["/tss/tether/state"]
    for i, m in enumerate(msgs):  # what survived is intact and in order
        _check_tether(m.msg, i)


def test_writer_refuses_existing_bag_and_undeclared_topic(bag, tmp_path):
    with pytest.raises(BagError, match="not empty"):
        BagWriter(bag)
    w = BagWriter(tmp_path / "x")
    with pytest.raises(BagError, match="add_topic"):
        w.write("/nope", 0, b"")
    with pytest.raises(BagError, match="unknown message type"):
        w.add_topic("/bad", "tss_msgs/msg/Nope")
    w.close()


def test_missing_bag_is_reported(tmp_path):
    with pytest.raises(BagError, match="no bag"):
        list(read_messages_mcap(tmp_path / "absent"))


# -- rosbag2 conventions --------------------------------------------------------------

def nested_types(msgtype: str, store) -> set[str]:
    """Every message type ``msgtype`` contains, at any depth, as rosbags' own parser of
    the definitions finds them (independent of the schema writer)."""
    out: set[str] = set()

    def walk(t):
        for _, (kind, args) in store.fielddefs[t][1]:
            if kind.name in ("ARRAY", "SEQUENCE"):
                kind, args = args[0]
            if kind.name == "NAME" and args not in out:
                out.add(args)
                walk(args)

    walk(msgtype)
    return out


def installed_msg(msgtype: str) -> str:
    from ament_index_python.packages import get_package_share_directory

    pkg, kind, name = msgtype.split("/")
    with open(f"{get_package_share_directory(pkg)}/{kind}/{name}.msg") as f:
        return f.read()


def check_rosbag2_schema(name: str, text: str, store) -> None:
    """The schema is the installed .msg text verbatim, then each contained type once,
    after rosbag2's separator naming it pkg/msg/Type, with its installed text."""
    sep = "\n" + "=" * 80 + "\nMSG: "
    first, *rest = text.split(sep)
    assert first == installed_msg(name)
    deps = {}
    for section in rest:
        dep, body = section.split("\n", 1)
        assert dep.count("/") == 2 and "/msg/" in dep, dep
        assert dep not in deps, f"{dep} twice in the schema of {name}"
        deps[dep] = body
        assert body == installed_msg(dep), dep
    assert set(deps) == nested_types(name, store)


def test_schemas_channels_and_metadata_follow_rosbag2(bag):
    import yaml
    from mcap.reader import make_reader
    from tss_bringup.bagio import typestore

    store = typestore()
    with open(next(bag.glob("*.mcap")), "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        records = {m.name: m.metadata for m in reader.iter_metadata()}
    assert records["rosbag2"]["ROS_DISTRO"] == "jazzy"
    schemas = {s.id: s for s in summary.schemas.values()}
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    listed = {e["topic_metadata"]["name"]: e["topic_metadata"] for e in meta["topics_with_message_count"]}
    assert len(summary.channels) == len(listed) == 5
    for ch in summary.channels.values():
        sc = schemas[ch.schema_id]
        assert sc.encoding == "ros2msg" and ch.message_encoding == "cdr"
        check_rosbag2_schema(sc.name, sc.data.decode(), store)
        # RIHS01 as rosbags computes it from the definitions: the hash rclpy reports
        assert ch.metadata["topic_type_hash"] == store.hash_rihs01(sc.name)
        assert listed[ch.topic]["type_description_hash"] == ch.metadata["topic_type_hash"]
        qos = yaml.safe_load(ch.metadata["offered_qos_profiles"])
        assert qos == listed[ch.topic]["offered_qos_profiles"] and len(qos) == 1
        assert qos[0]["reliability"] == "reliable"
        assert qos[0]["durability"] == ("transient_local" if ch.topic == "/tss/plan" else "volatile")
    # a schema with nested packages: TetherState -> std_msgs Header -> builtin_interfaces Time
    assert {"std_msgs/msg/Header", "builtin_interfaces/msg/Time", "geometry_msgs/msg/Point"} <= \
        nested_types("tss_msgs/msg/TetherState", store)


def test_recovered_bag_keeps_schemas_qos_and_hashes(bag, tmp_path):
    from mcap.reader import make_reader

    recover_bag(bag, tmp_path / "again")

    def channels(path):
        with open(next(path.glob("*.mcap")), "rb") as f:
            s = make_reader(f).get_summary()
        return {c.topic: (s.schemas[c.schema_id].data, c.metadata) for c in s.channels.values()}

    assert channels(tmp_path / "again") == channels(bag)


def test_bag_info_prints_the_ros2_bag_info_layout(tmp_path, capsys):
    import time

    from tss_bringup.bag import main

    start = 1_700_000_000_250_000_000  # [ns]
    with BagWriter(tmp_path / "b") as w:
        w.add_topic("/clock", "rosgraph_msgs/msg/Clock")
        w.add_topic("/tss/plan", "tss_msgs/msg/DeploymentProfile", latched=True)
        for k in range(11):
            w.write("/clock", start + k * 300_000_000, serialize(Clock()))
    assert main(["info", str(tmp_path / "b")]) == 0
    lines = capsys.readouterr().out.splitlines()
    values = {ln[:19].strip(): ln[19:] for ln in lines if ln[:1].strip()}
    size = (tmp_path / "b" / "b_0.mcap").stat().st_size
    assert values["Files:"] == "b_0.mcap"
    assert values["Bag size:"] == f"{size / 1024:.1f} KiB"
    assert (values["Storage id:"], values["ROS Distro:"]) == ("mcap", "jazzy")
    assert values["Duration:"] == "3.000s"
    local = time.localtime(1_700_000_000)
    assert values["Start:"] == time.strftime("%b %e %Y %H:%M:%S", local) + ".250 (1700000000.250)"
    assert values["End:"].endswith("(1700000003.250)")
    assert values["Messages:"] == "11"
    i = lines.index(next(ln for ln in lines if ln.startswith("Topic information: ")))
    assert lines[i][19:] == "Topic: /clock | Type: rosgraph_msgs/msg/Clock | Count: 11 | Serialization Format: cdr"
    assert lines[i + 1] == " " * 19 + ("Topic: /tss/plan | Type: tss_msgs/msg/DeploymentProfile | Count: 0 | "
                                       "Serialization Format: cdr")


def test_the_file_order_reader_returns_what_the_mcap_reader_does(bag, tmp_path):
    """iter_raw_messages(log_time_order=False) walks the file itself (bagscan): the same
    messages, bytes and log times in the same order as the mcap reader's file order, for
    all topics and for a selection; a damaged file is refused as clearly."""
    from mcap.reader import make_reader

    mcap = next(bag.glob("*.mcap"))
    for topics in (None, ["/tss/tether/state", "/clock"], ["/tss/plan"], ["/nope"]):
        with open(mcap, "rb") as f:
            want = [(c.topic, m.log_time, m.data) for _, c, m in make_reader(f, validate_crcs=True)
                    .iter_messages(topics=topics, log_time_order=False)]
        got = list(iter_raw_messages(bag, topics, log_time_order=False))
        assert got == want and (topics == ["/nope"]) == (not got)
    assert len(list(iter_raw_messages(bag, ["/clock"], log_time_order=False))) == N
    damaged = tmp_path / "damaged"
    shutil.copytree(bag, damaged)
    data = next(damaged.glob("*.mcap")).read_bytes()
    pos = 8                                   # the first chunk record: one byte of its data flipped
    while data[pos] != 0x06:
        pos += 9 + int.from_bytes(data[pos + 1:pos + 9], "little")
    flip = pos + 9 + int.from_bytes(data[pos + 1:pos + 9], "little") - 3
    for cut in (data[: len(data) // 2], data[:flip] + bytes([data[flip] ^ 0xFF]) + data[flip + 1:]):
        next(damaged.glob("*.mcap")).write_bytes(cut)
        with pytest.raises(BagError, match="cannot be read"):
            list(iter_raw_messages(damaged, log_time_order=False))


def test_the_child_process_writes_the_in_process_bag_byte_for_byte(tmp_path):
    """BagWriterProcess makes the same calls on a BagWriter of its own: the same file."""
    records = roundtrip_records()
    a = write_roundtrip(tmp_path / "in" / "b", BagWriter, records)
    b = write_roundtrip(tmp_path / "child" / "b", BagWriterProcess, records)
    assert (b / "b_0.mcap").read_bytes() == (a / "b_0.mcap").read_bytes()
    assert (b / "metadata.yaml").read_text() == (a / "metadata.yaml").read_text()


def test_snapshots_written_by_the_child_are_the_dynamics_node_bytes(tmp_path):
    """write_snapshot: the child encodes the packed snapshots into the messages
    cdr.snapshot_messages gives in process (what the dynamics node publishes): the same file."""
    from tss_dynamics import cdr, convert
    from tss_dynamics.models import make_model
    from tss_common.scenario import load_scenario

    model = make_model(load_scenario("smoke"), "ancf", initial_velocity=0.72)
    snaps = []
    for t in (1.0, 2.0, 3.0):
        model.advance(t, 0.72, 0.0)
        snaps.append(model.snapshot())
    sizes = convert.SATELLITE_MARKER_SIZE_M
    for name, writer in (("by-hand", BagWriter), ("in", BagWriter), ("child", BagWriterProcess)):
        w = writer(tmp_path / name / "s")
        for topic in cdr.SNAPSHOT_TOPICS:
            w.add_topic(topic, ros_topics.TOPICS[topic])
        for snap in snaps:
            ns = int(snap.t * 1e9)
            if name == "by-hand":
                for topic, data in cdr.snapshot_messages(snap, sizes):
                    w.write(topic, ns, data)
            else:
                w.write_snapshot(ns, snap, sizes)
        w.close()
        assert w.counts == {t: 3 for t in cdr.SNAPSHOT_TOPICS}
    files = {name: (tmp_path / name / "s" / "s_0.mcap").read_bytes() for name in ("by-hand", "in", "child")}
    assert files["child"] == files["in"] == files["by-hand"]


def test_the_child_process_reports_its_errors_and_keeps_the_bag(bag, tmp_path):
    with pytest.raises(BagError, match="not empty"):
        BagWriterProcess(bag)                  # refused at once, as in process
    w = BagWriterProcess(tmp_path / "x", custom_data={"scenario": "s"})
    w.add_topic("/clock", "rosgraph_msgs/msg/Clock")
    with pytest.raises(BagError, match="add_topic"):
        w.write("/nope", 0, b"")
    for i in range(3):
        w.write("/clock", i, serialize(Clock(clock=Time(sec=i))))
    w.add_topic("/bad", "tss_msgs/msg/Nope")   # the child's BagWriter refuses it
    w.custom_data["model"] = "m"
    with pytest.raises(BagError, match="unknown message type"):
        w.close()
    assert [m.log_time_ns for m in read_messages(tmp_path / "x")] == [0, 1, 2]
    assert custom_data(tmp_path / "x") == {"scenario": "s"}   # as it stood before the error


def test_a_killed_parent_leaves_a_readable_bag(tmp_path):
    """The child finishes the bag with everything it received when its parent dies."""
    script = f"""
import os, signal, time
from rosgraph_msgs.msg import Clock
from rclpy.serialization import serialize_message
from tss_bringup.bag_process import BATCH, BagWriterProcess
w = BagWriterProcess({str(tmp_path / 'k')!r}, custom_data={{"scenario": "killed"}})
w.add_topic("/clock", "rosgraph_msgs/msg/Clock")
for i in range(3 * BATCH + 5):
    w.write("/clock", i, serialize_message(Clock()))
while not w._batches.empty():   # the full batches are in the pipe, not the last calls
    time.sleep(0.01)
time.sleep(0.2)
os.kill(os.getpid(), signal.SIGKILL)
"""
    proc = subprocess.run([sys.executable, "-c", script], timeout=60)
    assert proc.returncode == -signal.SIGKILL
    deadline = time.monotonic() + 30
    while not (tmp_path / "k" / "metadata.yaml").exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    got = [m.log_time_ns for m in read_messages_mcap(tmp_path / "k")]
    assert got == list(range(len(got))) and 3 * BATCH - 2 <= len(got) < 3 * BATCH + 5   # the queued tail is lost
    assert custom_data(tmp_path / "k") == {"scenario": "killed"}
