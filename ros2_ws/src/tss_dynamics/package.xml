<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tss_dynamics</name>
  <version>0.1.0</version>
  <description>ANCF-ALE flexible tether dynamics of a tethered satellite system in the orbital frame (HHT-alpha index-3 DAE), dumbbell and analytic reference models, the dynamics and winch-controller nodes.</description>
  <maintainer email="maintainers@tss-sim.org">TSS simulator maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Every key is what the package's modules import (tests/test_package_deps.py checks
       it). The -pip keys install from PyPI: with rosdep on Ubuntu 24.04 set
       PIP_BREAK_SYSTEM_PACKAGES=1 (README, "Stock install"). -->
  <buildtool_depend>python3-setuptools</buildtool_depend>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <!-- /tf_static for RViz (convert.view_frame_tf; optional where the wheels lack it) -->
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>tss_msgs</exec_depend>
  <exec_depend>tss_common</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-numba</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
