"""The names every part of the project shares, free of ROS: the frames and the topics.

One definition each.  The nodes (through :mod:`tss_common.ros`, which re-exports these
names) give a topic :func:`relative`, so that it resolves in the node's namespace; the
offline simulator, the bag readers and the analysis use the absolute names, the ones
bags keep.
"""

from __future__ import annotations

FRAME = "orbital"
"""The frame of every message: orbital, x flight direction, z nadir, y = z x x."""
VIEW_FRAME = "orbital_zup"
"""The viewers' frame: the orbital frame turned by 180 deg about x (z zenith;
:func:`tss_dynamics.convert.view_frame_transform`)."""
VIEW_FRAME_TOPIC = "/tss/view_frame"

#: The project's topic names, absolute (nodes use :func:`relative`): one definition each.
CLOCK = "/clock"
TETHER_STATE = "/tss/tether/state"
TETHER_NODES = "/tss/tether/nodes"
TETHER_MARKERS = "/tss/tether/markers"
MASTER_STATE = "/tss/master/state"
SUBSATELLITE_STATE = "/tss/subsatellite/state"
WINCH_COMMAND = "/tss/winch/command"
PLAN = "/tss/plan"
PLAN_SERVICE = "/tss/plan_deployment"
"""The planner's service (``tss_msgs/srv/PlanDeployment``)."""

#: Topic names and types shared by the dynamics node, the simulator and the recorder.
TOPICS = {
    CLOCK: "rosgraph_msgs/msg/Clock",
    TETHER_STATE: "tss_msgs/msg/TetherState",
    TETHER_NODES: "geometry_msgs/msg/PoseArray",
    TETHER_MARKERS: "visualization_msgs/msg/MarkerArray",
    MASTER_STATE: "tss_msgs/msg/SatelliteState",
    SUBSATELLITE_STATE: "tss_msgs/msg/SatelliteState",
    WINCH_COMMAND: "tss_msgs/msg/WinchCommand",
    PLAN: "tss_msgs/msg/DeploymentProfile",
    VIEW_FRAME_TOPIC: "geometry_msgs/msg/TransformStamped",
}
LATCHED_TOPICS = (PLAN, VIEW_FRAME_TOPIC)


def relative(topic: str) -> str:
    """The name a node gives the topic :data:`TOPICS` names ``topic``: relative
    (``tss/tether/state``, ``clock``), so that it resolves in the node's namespace:
    ``/tss/tether/state`` and ``/clock`` in the root namespace (the names bags keep),
    ``/<ns>/tss/tether/state`` and ``/<ns>/clock`` in ``/<ns>`` (README, "Topics")."""
    return topic.lstrip("/")
