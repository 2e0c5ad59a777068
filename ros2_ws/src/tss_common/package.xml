<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tss_common</name>
  <version>0.1.0</version>
  <description>What the dynamics, the planner and the bringup share: the scenario and settings tree with its shipped scenarios, the deployment profile format, the physics helpers computed from a scenario (orbit rate, planar dumbbell equations), and one ROS module (topic names, QoS profiles, node main, parameters, run guard).</description>
  <maintainer email="maintainers@tss-sim.org">TSS simulator maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Every key is what the package's modules import (tests/test_package_deps.py checks
       it). Only tss_common.ros imports ROS packages (ament_index_python: the scenario
       search path of tss_common.scenario, optional). -->
  <buildtool_depend>python3-setuptools</buildtool_depend>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>tss_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
