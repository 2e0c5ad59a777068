"""Stock-install launch of a mission: planner, dynamics, winch controller and recorder.

    ros2 launch tss_bringup mission.launch.py scenario:=smoke bag:=bags/smoke

The pip environment has no ros2 launch; ``./tss mission`` starts the same nodes with
the same parameters (tss_bringup.mission.mission_params).
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    scenario = LaunchConfiguration("scenario")
    bag = LaunchConfiguration("bag")
    objective = LaunchConfiguration("objective")
    dynamics = Node(package="tss_dynamics", executable="dynamics_node", name="dynamics",
                    parameters=[{"scenario": scenario, "lockstep": True, "min_subscribers": 1}])
    return LaunchDescription([
        DeclareLaunchArgument("scenario", default_value="default"),
        DeclareLaunchArgument("bag", default_value="bags/mission"),
        DeclareLaunchArgument("objective", default_value=""),
        Node(package="tss_bringup", executable="recorder_node", name="recorder",
             parameters=[{"bag": bag}]),
        Node(package="tss_planner", executable="planner_node", name="planner",
             parameters=[{"scenario": scenario}]),
        dynamics,
        Node(package="tss_dynamics", executable="winch_controller_node", name="winch_controller",
             parameters=[{"scenario": scenario, "source": "planner", "objective": objective,
                          "min_subscribers": 2}]),
        # the mission ends when the dynamics reaches the scenario's end time
        RegisterEventHandler(OnProcessExit(target_action=dynamics,
                                           on_exit=[EmitEvent(event=Shutdown(reason="end of mission"))])),
    ])
