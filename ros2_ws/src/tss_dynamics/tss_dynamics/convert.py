"""Snapshot -> ROS 2 messages: the one place where core states become messages.

Used by the dynamics node (publishing) and by the offline simulator (serializing into a
bag), so both produce the same messages on the same topics.  All frames are
``orbital`` (x flight direction, z nadir, y = z × x).

Viewers draw +z up, which would put the Earth above the tether.  :data:`~tss_common.ros.VIEW_FRAME`
(``orbital_zup``: x flight direction, z zenith, y = z × x, the negative orbit normal) is
the orbital frame turned by 180 deg about its x axis; the static transform
``orbital_zup -> orbital`` (:func:`view_frame_transform`, quaternion x=1, w=0, no
translation) is published latched on :data:`~tss_common.ros.VIEW_FRAME_TOPIC`, recorded in every bag,
and on a stock install also on ``/tf_static`` (:func:`view_frame_tf`, for RViz).
"""

from __future__ import annotations

import numpy as np
from builtin_interfaces.msg import Duration
from geometry_msgs.msg import Point, Pose, PoseArray, Quaternion, Transform, TransformStamped, Vector3
from rosgraph_msgs.msg import Clock
from std_msgs.msg import ColorRGBA, Header
from tss_msgs.msg import SatelliteState, TetherState, WinchCommand
from visualization_msgs.msg import Marker, MarkerArray

from tss_common import ros
from tss_common.ros import FRAME, VIEW_FRAME, header, profile_message, to_time
from tss_dynamics.cdr import tangent_quaternions
from tss_dynamics.interface import BodyState, Snapshot, in_plane_angle_rate

#: Edge of the cube drawn for each satellite in the viewers [m] (not its physical size).
SATELLITE_MARKER_SIZE_M = {"master": 4.0, "subsatellite": 2.0}


def time_ns(t: float) -> int:
    """Simulation time [s] -> integer nanoseconds (bag log time)."""
    return int(round(max(0.0, t) * 1e9))


def clock(t: float) -> Clock:
    return Clock(clock=to_time(t))


def _point(p) -> Point:
    return Point(x=float(p[0]), y=float(p[1]), z=float(p[2]))


def _vec(v) -> Vector3:
    return Vector3(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def tether_state(s: Snapshot) -> TetherState:
    """TetherState of a snapshot (every field, orbital frame)."""
    m = TetherState()
    m.header = header(s.t)
    m.model = s.model
    m.deployed_length = float(s.deployed_length)
    m.deployment_velocity = float(s.deployment_velocity)
    m.distance = float(s.distance)
    m.in_plane_angle = float(s.in_plane_angle)
    m.in_plane_angle_rate = in_plane_angle_rate(s)
    m.out_of_plane_angle = float(s.out_of_plane_angle)
    m.node_positions = [_point(p) for p in s.node_positions]
    m.node_velocities = [_vec(v) for v in s.node_velocities]
    m.node_arc_length = [float(x) for x in s.node_arc_length]
    m.axial_force = [float(f) for f in s.axial_force]
    m.tension_master = float(s.tension_master)
    m.tension_subsatellite = float(s.tension_subsatellite)
    m.slack_elements = int(s.slack_elements)
    return m


def satellite_state(t: float, b: BodyState) -> SatelliteState:
    """SatelliteState of one body: pose and twist relative to the orbital frame."""
    m = SatelliteState()
    m.header = header(t)
    m.name = b.name
    m.pose.position = _point(b.position)
    q = b.orientation_xyzw
    m.pose.orientation = Quaternion(x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3]))
    m.twist.linear = _vec(b.velocity)
    m.twist.angular = _vec(b.angular_velocity)
    return m


def node_poses(s: Snapshot) -> PoseArray:
    """Tether nodes as poses; each orientation turns x onto the local tangent
    (:func:`tss_dynamics.cdr.tangent_quaternions`)."""

    m = PoseArray()
    m.header = header(s.t)
    p = np.asarray(s.node_positions, dtype=float)
    for pos, q in zip(p, tangent_quaternions(p)):
        m.poses.append(Pose(position=_point(pos), orientation=Quaternion(
            x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3]))))
    return m


def markers(s: Snapshot) -> MarkerArray:
    """RViz / Foxglove view: the tether as a line strip and the two satellites as cubes."""
    st = header(s.t)
    line = Marker(header=st, ns="tss", id=0, type=Marker.LINE_STRIP, action=Marker.ADD)
    line.pose.orientation.w = 1.0
    line.scale.x = 0.5
    slack = s.slack_elements > 0
    line.color = ColorRGBA(r=1.0, g=0.3 if slack else 0.8, b=0.1, a=1.0)
    line.points = [_point(p) for p in s.node_positions]
    line.lifetime = Duration(sec=0)
    out = MarkerArray(markers=[line])
    for i, b in enumerate((s.master, s.subsatellite), start=1):
        size = SATELLITE_MARKER_SIZE_M[b.name]
        q = b.orientation_xyzw
        cube = Marker(header=st, ns="tss", id=i, type=Marker.CUBE, action=Marker.ADD)
        cube.pose = Pose(position=_point(b.position),
                         orientation=Quaternion(x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3])))
        cube.scale = Vector3(x=size, y=size, z=size)
        cube.color = ColorRGBA(r=0.6, g=0.7, b=1.0, a=1.0)
        out.markers.append(cube)
    return out


def view_frame_transform(t: float = 0.0) -> TransformStamped:
    """Static transform ``orbital_zup -> orbital``: 180 deg about x (module docstring).

    A point ``p`` of the orbital frame is ``(p_x, -p_y, -p_z)`` in ``orbital_zup`` [m].
    """
    m = TransformStamped()
    m.header = Header(stamp=to_time(t), frame_id=VIEW_FRAME)
    m.child_frame_id = FRAME
    m.transform = Transform(translation=Vector3(), rotation=Quaternion(x=1.0, y=0.0, z=0.0, w=0.0))
    return m


def view_frame_tf(t: float = 0.0):
    """:func:`view_frame_transform` as the ``tf2_msgs/TFMessage`` of ``/tf_static``.

    Raises
    ------
    ImportError
        Where ``tf2_msgs`` is not installed (the pip set-up; a stock install has it).
    """
    from tf2_msgs.msg import TFMessage

    return TFMessage(transforms=[view_frame_transform(t)])


def winch_command(t: float, velocity: float, acceleration: float, period: float = 0.0,
                  velocities=(), accelerations=()) -> WinchCommand:
    """A single command (no ``velocities``) or a horizon of ``len(velocities)`` control
    periods of ``period`` [s] starting at ``t`` [s] (``tss_msgs/msg/WinchCommand.msg``)."""
    m = WinchCommand()
    m.header = header(t)
    m.velocity = float(velocity)
    m.acceleration = float(acceleration)
    m.control_period = float(period)
    m.velocities = [float(v) for v in velocities]
    m.accelerations = [float(a) for a in accelerations]
    return m


def snapshot_messages(s: Snapshot) -> list[tuple[str, object]]:
    """(topic, message) pairs published for one snapshot, in publication order."""
    return [
        (ros.TETHER_STATE, tether_state(s)),
        (ros.TETHER_NODES, node_poses(s)),
        (ros.TETHER_MARKERS, markers(s)),
        (ros.MASTER_STATE, satellite_state(s.t, s.master)),
        (ros.SUBSATELLITE_STATE, satellite_state(s.t, s.subsatellite)),
    ]


def law_profile_message(law, initial_length: float, stamp: float = 0.0):
    """DeploymentProfile of a profile law (``ProfileLaw``, read from a CSV or made from a
    plan): its rows, the ``length_m`` column or, where the law has none,
    ``initial_length`` [m] plus the law's displacement; tension and angles only where it
    has them; stamped at ``stamp`` [s] (a re-plan: its start in mission time).  The one
    conversion of a profile law, for the winch node and ``simulate`` alike."""
    c, meta = law.columns, law.metadata
    t = np.asarray(law.times, dtype=float)
    length = c.get("length_m")
    if length is None:
        length = initial_length + np.asarray(law.displacement(t), dtype=float)

    def num(key):
        v = meta.get(key)
        return float("nan") if v is None else float(v)

    return profile_message(stamp, str(meta.get("objective", "")), t, length, law.velocities,
                           law.accelerations, c.get("tension_n", []), c.get("theta_rad", []),
                           c.get("theta_dot_rad_s", []), num("cost"), num("final_state_error_m"))
