"""The nodes of a mission, by role: the module each runs, its ROS node name, its
``ros2 run`` executable and the order they start in (the tables of
:mod:`tss_bringup.mission`, the launch file and ``./tss node``, which imports only
these: a node started by hand loads no more than its own module)."""

NODES = {
    "planner": "tss_planner.planner_node",
    "dynamics": "tss_dynamics.dynamics_node",
    "winch": "tss_dynamics.winch_node",
    "recorder": "tss_bringup.recorder_node",
    "live": "tss_bringup.live_view",  # only with --live (tss_bringup.live_view)
}
NODE_NAMES = {"planner": "planner", "dynamics": "dynamics", "winch": "winch_controller",
              "recorder": "recorder", "live": "live_view"}
"""The ROS node name of each of :data:`NODES` (a run's node adds ``_run_<id>``)."""
EXECUTABLES = {
    "planner": ("tss_planner", "planner_node"),
    "dynamics": ("tss_dynamics", "dynamics_node"),
    "winch": ("tss_dynamics", "winch_controller_node"),
    "recorder": ("tss_bringup", "recorder_node"),
    "live": ("tss_bringup", "live_view"),
}
"""The installed ``(package, executable)`` of each of :data:`NODES` (``ros2 run`` names)."""
START_ORDER = ("recorder", "planner", "dynamics", "winch")
"""The order the nodes of a mission start in (the recorder first, to miss nothing)."""
