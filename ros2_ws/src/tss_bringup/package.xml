<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tss_bringup</name>
  <version>0.1.0</version>
  <description>Mission runner, MCAP bag recorder, replay and report of the tethered-satellite mission simulator; launch files and parameter files.</description>
  <maintainer email="maintainers@tss-sim.org">TSS simulator maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>tss_msgs</exec_depend>
  <exec_depend>tss_dynamics</exec_depend>
  <exec_depend>tss_planner</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <!-- numba, casadi, rosbags, mcap: pip packages (no rosdep keys); see README -->
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
