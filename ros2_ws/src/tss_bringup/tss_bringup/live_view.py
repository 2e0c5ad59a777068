"""Live view: the running mission streamed to Foxglove over its WebSocket protocol.

``./tss node live`` (``ros2 run tss_bringup live_view`` on a stock install) or
``./tss mission --live`` starts it; open Foxglove, *Open connection* -> *Foxglove
WebSocket* -> ``ws://127.0.0.1:8765``, and load ``share/tss_bringup/viewers/
tss-foxglove-live.json``.  The server is the ``foxglove-sdk`` package's (the protocol
``foxglove.sdk.v1``, the successor of ``foxglove.websocket.v1``), bound to loopback by
default.

Channels (positions in the ``orbital`` frame [m], SI units):

``/tss/live/scene`` (``foxglove.SceneUpdate``)
    entity ``tether``: a line strip through the tether nodes (orange while taut, red
    while an element is slack); entities ``master`` and ``subsatellite``: cubes at the
    bodies' positions with their attitude quaternions (edges as the RViz markers,
    :data:`tss_dynamics.convert.SATELLITE_MARKER_SIZE_M`).
``/tss/live/tf`` (``foxglove.FrameTransform``)
    the static ``orbital_zup -> orbital`` view transform
    (:func:`tss_dynamics.convert.view_frame_transform`), repeated with each scene so a
    viewer that joins late has it.
``/tss/live/series`` (JSON, :data:`SERIES_SCHEMA`)
    every tether state: time, length, distance, both end tensions, both angles.

Scene updates are limited to ``scene_rate_hz`` of wall time (a lockstep mission runs
far faster than real time); the series carries every sample.  The log time of every
message is the simulation time.
"""

from __future__ import annotations

import math
import time

from rclpy.node import Node
from tss_msgs.msg import SatelliteState, TetherState

from tss_common import ros
from tss_common.ros import declare, run_node
from tss_dynamics import convert

SCENE_TOPIC = "/tss/live/scene"
TF_TOPIC = "/tss/live/tf"
SERIES_TOPIC = "/tss/live/series"
TAUT_RGBA = (1.0, 0.8, 0.1, 1.0)
SLACK_RGBA = (1.0, 0.3, 0.1, 1.0)
SATELLITE_RGBA = (0.6, 0.7, 1.0, 1.0)
TETHER_THICKNESS_PX = 3.0

#: JSON schema of the ``/tss/live/series`` records.
SERIES_SCHEMA = {
    "title": "tss.TetherSeries",
    "type": "object",
    "properties": {
        "t_s": {"type": "number", "description": "simulation time [s]"},
        "deployed_length_m": {"type": "number", "description": "deployed tether length [m]"},
        "distance_m": {"type": "number", "description": "master-subsatellite distance [m]"},
        "tension_master_n": {"type": "number", "description": "tension at the master end [N]"},
        "tension_subsatellite_n": {"type": "number", "description": "tension at the subsatellite end [N]"},
        "in_plane_angle_deg": {"type": "number", "description": "in-plane libration angle [deg]"},
        "out_of_plane_angle_deg": {"type": "number", "description": "out-of-plane angle [deg]"},
        "slack_elements": {"type": "integer", "description": "elements with zero axial force"},
    },
}


def stamp_ns(stamp) -> int:
    """builtin_interfaces/Time -> integer nanoseconds."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def series_record(msg) -> dict:
    """``/tss/live/series`` record of a TetherState (SI units, angles in degrees)."""
    return {
        "t_s": stamp_ns(msg.header.stamp) * 1e-9,
        "deployed_length_m": msg.deployed_length,
        "distance_m": msg.distance,
        "tension_master_n": msg.tension_master,
        "tension_subsatellite_n": msg.tension_subsatellite,
        "in_plane_angle_deg": math.degrees(msg.in_plane_angle),
        "out_of_plane_angle_deg": math.degrees(msg.out_of_plane_angle),
        "slack_elements": int(msg.slack_elements),
    }


def _timestamp(ns: int):
    from foxglove.messages import Timestamp

    return Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def _color(rgba):
    from foxglove.messages import Color

    return Color(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])


def scene_update(tether, bodies: dict):
    """``foxglove.SceneUpdate`` of a TetherState and the latest SatelliteState per body.

    Parameters
    ----------
    tether : tss_msgs/TetherState
    bodies : dict
        Body name (``master``, ``subsatellite``) -> its latest tss_msgs/SatelliteState.
    """
    from foxglove.messages import (CubePrimitive, LinePrimitive, LinePrimitiveLineType, Point3,
                                   Pose, Quaternion, SceneEntity, SceneUpdate, Vector3)

    ts = _timestamp(stamp_ns(tether.header.stamp))
    line = LinePrimitive(type=LinePrimitiveLineType.LineStrip, thickness=TETHER_THICKNESS_PX,
                         scale_invariant=True, pose=Pose(orientation=Quaternion(w=1.0)),
                         points=[Point3(x=p.x, y=p.y, z=p.z) for p in tether.node_positions],
                         color=_color(SLACK_RGBA if tether.slack_elements > 0 else TAUT_RGBA))
    entities = [SceneEntity(timestamp=ts, frame_id=ros.FRAME, id="tether", lines=[line])]
    for name, body in sorted(bodies.items()):
        p, q = body.pose.position, body.pose.orientation
        edge = convert.SATELLITE_MARKER_SIZE_M.get(name, 1.0)
        cube = CubePrimitive(pose=Pose(position=Vector3(x=p.x, y=p.y, z=p.z),
                                       orientation=Quaternion(x=q.x, y=q.y, z=q.z, w=q.w)),
                             size=Vector3(x=edge, y=edge, z=edge), color=_color(SATELLITE_RGBA))
        entities.append(SceneEntity(timestamp=ts, frame_id=ros.FRAME, id=name, cubes=[cube]))
    return SceneUpdate(entities=entities)


def view_transform(ns: int):
    """``foxglove.FrameTransform`` of :func:`tss_dynamics.convert.view_frame_transform`."""
    from foxglove.messages import FrameTransform, Quaternion, Vector3

    tf = convert.view_frame_transform()
    r, d = tf.transform.rotation, tf.transform.translation
    return FrameTransform(timestamp=_timestamp(ns), parent_frame_id=tf.header.frame_id,
                          child_frame_id=tf.child_frame_id, translation=Vector3(x=d.x, y=d.y, z=d.z),
                          rotation=Quaternion(x=r.x, y=r.y, z=r.z, w=r.w))


class FoxgloveStream:
    """The WebSocket server and its three channels (no ROS: fed by :class:`LiveViewNode`)."""

    def __init__(self, host: str = "127.0.0.1", port: int = 8765, scene_rate_hz: float = 30.0):
        try:
            import foxglove
            from foxglove.channels import FrameTransformChannel, SceneUpdateChannel
        except ImportError as exc:
            raise ValueError(f"the live view needs the foxglove-sdk package (pip install "
                             f"foxglove-sdk==0.30.3): {exc}") from None
        if not scene_rate_hz > 0.0:
            raise ValueError(f"scene_rate_hz must be > 0, got {scene_rate_hz!r}")
        self.context = foxglove.Context()
        try:
            self.server = foxglove.start_server(name="tss mission", host=host, port=port, context=self.context)
        except RuntimeError as exc:  # FoxgloveError: the port is taken, the host is not ours
            raise ValueError(f"cannot serve the live view on {host}:{port}: {exc}") from None
        self.scene = SceneUpdateChannel(SCENE_TOPIC, context=self.context)
        self.tf = FrameTransformChannel(TF_TOPIC, context=self.context)
        self.series = foxglove.Channel(SERIES_TOPIC, schema=SERIES_SCHEMA, context=self.context)
        self.min_interval = 1.0 / scene_rate_hz
        self.last_scene = -math.inf
        self.bodies: dict = {}

    @property
    def port(self) -> int:
        return int(self.server.port)

    def on_body(self, msg) -> None:
        self.bodies[msg.name] = msg

    def on_tether(self, msg) -> None:
        ns = stamp_ns(msg.header.stamp)
        self.series.log(series_record(msg), log_time=ns)
        now = time.monotonic()
        if now - self.last_scene >= self.min_interval:
            self.last_scene = now
            self.tf.log(view_transform(ns), log_time=ns)
            self.scene.log(scene_update(msg, self.bodies), log_time=ns)

    def close(self) -> None:
        self.server.stop()


class LiveViewNode(Node):
    """Subscribes to the mission's state topics and feeds a :class:`FoxgloveStream`."""

    def __init__(self):
        super().__init__("live_view")
        host = declare(self, "host", "127.0.0.1", "address the Foxglove WebSocket server listens on")
        port = declare(self, "port", 8765, "TCP port of the Foxglove WebSocket server; 0 = any free port",
                       low=0, high=65535)
        rate = declare(self, "scene_rate_hz", 30.0, "most 3-D scene updates sent per wall second",
                       unit="Hz", low=0.0)
        self.stream = FoxgloveStream(host, int(port), float(rate))
        qos = ros.qos(1000)
        # relative names: the mission of the node's namespace (/tss/... in the root one)
        self.create_subscription(TetherState, ros.relative(ros.TETHER_STATE), self.stream.on_tether, qos)
        for topic in (ros.relative(ros.MASTER_STATE), ros.relative(ros.SUBSATELLITE_STATE)):
            self.create_subscription(SatelliteState, topic, self.stream.on_body, qos)
        self.get_logger().info(f"Foxglove live view on ws://{host}:{self.stream.port}")

    def on_shutdown(self) -> None:
        self.stream.close()


def main(args=None) -> int:
    return run_node(LiveViewNode, args, name="live_view")


if __name__ == "__main__":
    ros.exit_process(main())   # no interpreter teardown (tss_common.ros.exit_process)
