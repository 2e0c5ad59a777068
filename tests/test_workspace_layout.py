"""The workspace installs the standard way: executables in lib/<pkg> (what ros2 run
starts), parameter files, scenarios and the launch file in share/<pkg>, format-3
manifests; an installed executable really serves on the graph."""

import xml.etree.ElementTree as ET
from pathlib import Path

import rclpy
from tss_msgs.srv import PlanDeployment

from rosproc import ROOT, NodeProcess, wait_for_service

INSTALL = ROOT / "ros2_ws" / "install"
EXECUTABLES = {"tss_dynamics": ["dynamics_node", "winch_controller_node"],
               "tss_planner": ["planner_node"], "tss_bringup": ["recorder_node"]}


def test_executables_and_share_files_are_installed():
    for pkg, exes in EXECUTABLES.items():
        for exe in exes:
            path = INSTALL / pkg / "lib" / pkg / exe
            assert path.is_file() and path.stat().st_mode & 0o111, path
    share = lambda pkg: INSTALL / pkg / "share" / pkg  # noqa: E731
    assert (share("tss_common") / "scenarios" / "default.yaml").is_file()
    assert (share("tss_dynamics") / "config" / "dynamics.yaml").is_file()
    assert (share("tss_dynamics") / "config" / "winch.yaml").is_file()
    assert (share("tss_planner") / "config" / "planner.yaml").is_file()
    assert (share("tss_bringup") / "config" / "recorder.yaml").is_file()
    assert (share("tss_bringup") / "launch" / "mission.launch.py").is_file()
    assert list((share("tss_msgs") / "msg").glob("*.msg"))


def test_manifests_are_format_3_with_the_right_build_type():
    build_types = {"tss_msgs": "ament_cmake", "tss_common": "ament_python", "tss_dynamics": "ament_python",
                   "tss_planner": "ament_python", "tss_bringup": "ament_python"}
    for pkg, build in build_types.items():
        root = ET.parse(ROOT / "ros2_ws" / "src" / pkg / "package.xml").getroot()
        assert root.get("format") == "3" and root.findtext("name") == pkg
        assert root.find("export").findtext("build_type") == build


def test_installed_planner_executable_serves(tmp_path, ros_domain, ros_context):
    exe = INSTALL / "tss_planner" / "lib" / "tss_planner" / "planner_node"
    proc = NodeProcess(str(exe), {"scenario": "smoke"}, ros_domain, tmp_path / "planner.log")
    try:
        node = rclpy.create_node("layout_client", context=ros_context)
        client = node.create_client(PlanDeployment, "/tss/plan_deployment")
        wait_for_service(client, proc)
        node.destroy_node()
    finally:
        assert proc.stop() == 0, proc.log()
