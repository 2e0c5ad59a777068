"""Stock-install launch of a mission: recorder, planner, dynamics and winch controller.

    ros2 launch tss_bringup mission.launch.py scenario:=smoke bag:=bags/smoke
    ros2 launch tss_bringup mission.launch.py scenario:=paper-5.2.2-improved model:=dumbbell objective:=optimal
    ros2 launch tss_bringup mission.launch.py scenario:=smoke bag:=bags/a namespace:=run_a   # /run_a/tss/...

The nodes and every parameter come from the function ``./tss mission`` uses
(:func:`tss_bringup.mission.mission_setup`), evaluated over the scenario when the
launch runs (an ``OpaqueFunction``): the same checks before anything starts, the same
winch source (the planner for ``deployment.kind: plan``, else the scenario's own law),
model, timeouts, node names ``<role>_run_<id>``, namespace (``namespace:=NS`` puts the
topics under ``/NS``; none by default: ``/tss/...`` and ``/clock``), the ``/clock:=clock``
remapping of sim time (:func:`tss_bringup.mission.node_identity`) and bag ``custom_data``.
Each node gets the runner's own parameter file, ``<bag>.stats/<node>.params.yaml``
(:func:`tss_bringup.mission.write_params_file`, strings double-quoted), not a dict:
launch_ros writes a dict with PyYAML, which leaves a string such as ``1e3`` unquoted, and
rcl reads that back as a number.

When the dynamics reaches the scenario's end time, the winch controller, the planner
and the recorder get SIGINT; the launch shuts down once the recorder has exited, i.e.
after it closed its bag (a recorder that dies ends the launch too).
"""

import signal

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown, matches_action
from launch.events.process import SignalProcess
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

ARGUMENTS = {
    "scenario": ("default", "shipped scenario name or YAML file"),
    "bag": ("bags/mission", "new bag directory"),
    "objective": ("", "planner objective: optimal or improved (default: the scenario's)"),
    "model": ("", "dynamics model: ancf, dumbbell or lumped (default: the scenario's)"),
    "namespace": ("", "ROS namespace of the mission's topics (default: none, /tss/... and /clock)"),
}


def mission_nodes(context):
    """The mission's nodes, from the launch arguments (``OpaqueFunction`` body)."""
    from tss_bringup.mission import check_namespace, mission_setup, node_identity, write_params_file
    from tss_bringup.mission_nodes import EXECUTABLES, START_ORDER
    from tss_common.ros import new_run_id

    args = {name: LaunchConfiguration(name).perform(context) for name in ARGUMENTS}
    run_id = new_run_id()
    namespace = check_namespace(args["namespace"])
    _, _, stats, params = mission_setup(args["scenario"], args["bag"], objective=args["objective"],
                                        model=args["model"], run_id=run_id)
    stats.mkdir(parents=True, exist_ok=True)
    files = {name: str(write_params_file(stats / f"{name}.params.yaml", params[name])) for name in START_ORDER}
    nodes = {name: Node(package=EXECUTABLES[name][0], executable=EXECUTABLES[name][1],
                        **node_identity(name, run_id, namespace), parameters=[files[name]], output="screen")
             for name in START_ORDER}
    stop = [EmitEvent(event=SignalProcess(signal_number=signal.SIGINT,
                                          process_matcher=matches_action(nodes[name])))
            for name in ("winch", "planner", "recorder")]
    return [*nodes.values(),
            # the end of the dynamics (its end time, or a failure) stops the others ...
            RegisterEventHandler(OnProcessExit(target_action=nodes["dynamics"], on_exit=stop)),
            # ... and the launch ends when the recorder has closed its bag
            RegisterEventHandler(OnProcessExit(target_action=nodes["recorder"],
                                               on_exit=[EmitEvent(event=Shutdown(reason="bag closed"))]))]


def generate_launch_description():
    return LaunchDescription(
        [DeclareLaunchArgument(name, default_value=default, description=doc)
         for name, (default, doc) in ARGUMENTS.items()]
        + [OpaqueFunction(function=mission_nodes)])
