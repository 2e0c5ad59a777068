"""The live view streams the mission's topics to a Foxglove WebSocket client.

``live_view`` runs in its own process on the test's ROS domain; this test publishes
tether and satellite states on the graph, connects with the ``websockets`` client on
loopback, subscribes per the Foxglove WebSocket protocol (serverInfo, advertise,
subscribe, binary message frames) and decodes what arrives: the JSON series, the
``foxglove.SceneUpdate`` (protobuf, decoded with the schema the server advertised) and
the view transform."""

import base64
import json
import math
import re
import struct
import time

import pytest
import rclpy
from geometry_msgs.msg import Point
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from rclpy.qos import QoSProfile, ReliabilityPolicy
from tss_msgs.msg import SatelliteState, TetherState
from websockets.sync.client import connect

from rosproc import wait_until

NODES = [(0.0, 0.0, 0.0), (1.5, -0.25, 40.0), (3.0, -0.5, 80.0)]
TILT = math.radians(30.0)  # master attitude: 30 deg about y
MASTER_Q = (0.0, math.sin(TILT / 2), 0.0, math.cos(TILT / 2))


def tether_msg(t: float) -> TetherState:
    m = TetherState()
    m.header.stamp.sec, m.header.stamp.nanosec = int(t), int(round((t % 1) * 1e9))
    m.header.frame_id = "orbital"
    m.node_positions = [Point(x=x, y=y, z=z) for x, y, z in NODES]
    m.deployed_length, m.distance = 80.1, 80.05
    m.tension_master, m.tension_subsatellite = 0.125, 0.0625
    m.in_plane_angle, m.out_of_plane_angle = math.radians(9.7), math.radians(-0.5)
    return m


def body_msg(name: str, z: float, q=(0.0, 0.0, 0.0, 1.0)) -> SatelliteState:
    m = SatelliteState()
    m.header.frame_id, m.name = "orbital", name
    m.pose.position.z = z
    o = m.pose.orientation
    o.x, o.y, o.z, o.w = q
    return m


def proto_class(channel: dict):
    """Message class of an advertised protobuf channel (its FileDescriptorSet schema)."""
    fds = descriptor_pb2.FileDescriptorSet.FromString(base64.b64decode(channel["schema"]))
    pool = descriptor_pool.DescriptorPool()
    for fd in fds.file:
        pool.Add(fd)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(channel["schemaName"]))


def scene_entities(channel: dict, payload: bytes) -> set:
    """Ids of the entities of a scene update of ``channel``."""
    return {e.id for e in proto_class(channel).FromString(payload).entities}


def test_live_view_streams_tether_satellites_and_series(start_node, ros_context):
    proc = start_node("tss_bringup.live_view", "live", port=0, scene_rate_hz=50.0)
    found = {}

    def port_logged():
        hit = re.search(r"ws://127\.0\.0\.1:(\d+)", proc.log())
        if hit:
            found["port"] = int(hit.group(1))
        assert proc.proc.poll() is None, proc.log()
        return bool(hit)

    assert wait_until(port_logged, 60.0), proc.log()
    node = rclpy.create_node("live_source", context=ros_context)
    try:   # a failed assertion keeps the traceback, and the node with it: destroy it here,
        # or it publishes on the domain for the rest of the worker's tests (foreign traffic)
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        pubs = {t: node.create_publisher(TetherState if t.endswith("tether/state") else SatelliteState, t, qos)
                for t in ("/tss/tether/state", "/tss/master/state", "/tss/subsatellite/state")}
        assert wait_until(lambda: all(p.get_subscription_count() >= 1 for p in pubs.values()), 30.0)

        with connect(f"ws://127.0.0.1:{found['port']}", subprotocols=["foxglove.sdk.v1"],
                     open_timeout=10) as ws:
            assert ws.subprotocol == "foxglove.sdk.v1"
            assert json.loads(ws.recv(timeout=10))["op"] == "serverInfo"
            channels = {}
            while len(channels) < 3:
                msg = json.loads(ws.recv(timeout=10))
                if msg["op"] == "advertise":
                    channels.update({c["topic"]: c for c in msg["channels"]})
            scene, tf, series = (channels[t] for t in ("/tss/live/scene", "/tss/live/tf", "/tss/live/series"))
            assert (scene["schemaName"], scene["encoding"]) == ("foxglove.SceneUpdate", "protobuf")
            assert (tf["schemaName"], series["encoding"]) == ("foxglove.FrameTransform", "json")
            subs = {1: scene, 2: tf, 3: series}
            ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                {"id": i, "channelId": c["id"]} for i, c in subs.items()]}))

            got, t, end = {}, 12.0, time.monotonic() + 30.0
            while len(got) < 3 and time.monotonic() < end:
                pubs["/tss/master/state"].publish(body_msg("master", 0.0, MASTER_Q))
                pubs["/tss/subsatellite/state"].publish(body_msg("subsatellite", 80.0))
                time.sleep(0.05)  # the bodies before the tether: the scene draws the latest ones
                pubs["/tss/tether/state"].publish(tether_msg(t))
                try:
                    while True:
                        frame = ws.recv(timeout=0.2)
                        if isinstance(frame, bytes) and frame[0] == 0x01:  # message data
                            sub, log_time = struct.unpack_from("<IQ", frame, 1)
                            if sub == 1 and len(scene_entities(scene, frame[13:])) < 3:
                                continue    # drawn before both bodies arrived (topics race)
                            got[sub] = (log_time, frame[13:])
                except TimeoutError:
                    pass
            assert set(got) == {1, 2, 3}, f"received {sorted(got)}:\n{proc.log()}"

        # the series: every field of the tether state, angles in degrees, time from the stamp
        log_time, payload = got[3]
        rec = json.loads(payload)
        assert log_time == round(rec["t_s"] * 1e9) and rec["t_s"] >= 12.0
        assert rec["tension_master_n"] == 0.125 and rec["tension_subsatellite_n"] == 0.0625
        assert rec["in_plane_angle_deg"] == pytest.approx(9.7, abs=1e-12)
        assert rec["out_of_plane_angle_deg"] == pytest.approx(-0.5, abs=1e-12)
        assert (rec["deployed_length_m"], rec["distance_m"], rec["slack_elements"]) == (80.1, 80.05, 0)

        # the scene: the tether as a line strip through the nodes, the satellites with attitude
        update = proto_class(scene).FromString(got[1][1])
        ents = {e.id: e for e in update.entities}
        assert set(ents) == {"tether", "master", "subsatellite"}
        assert all(e.frame_id == "orbital" for e in ents.values())
        line = ents["tether"].lines[0]
        assert [(p.x, p.y, p.z) for p in line.points] == NODES
        q = ents["master"].cubes[0].pose.orientation
        assert (q.x, q.y, q.z, q.w) == pytest.approx(MASTER_Q, abs=1e-12)
        assert ents["subsatellite"].cubes[0].pose.position.z == 80.0

        # the z-up view frame: 180 deg about x, so nadir (+z orbital) is down in the viewer
        tfm = proto_class(tf).FromString(got[2][1])
        assert (tfm.parent_frame_id, tfm.child_frame_id) == ("orbital_zup", "orbital")
        r = tfm.rotation
        assert (r.x, r.y, r.z, r.w) == (1.0, 0.0, 0.0, 0.0)
    finally:
        node.destroy_node()
    assert proc.stop() == 0, proc.log()


def test_a_taken_port_is_one_clear_error(start_node, tmp_path):
    import foxglove

    taken = foxglove.start_server(port=0, context=foxglove.Context())
    try:
        proc = start_node("tss_bringup.live_view", "live", port=taken.port)
        assert proc.proc.wait(60) == 2
        assert f"cannot serve the live view on 127.0.0.1:{taken.port}" in proc.log()
        assert "Traceback" not in proc.log()
    finally:
        taken.stop()
