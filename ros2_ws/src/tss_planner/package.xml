<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tss_planner</name>
  <version>0.1.0</version>
  <description>Gauss pseudospectral optimal deployment planner (CasADi + IPOPT) on the dumbbell model, and the planner service node.</description>
  <maintainer email="maintainers@tss-sim.org">TSS simulator maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Every key is what the package's modules import (tests/test_package_deps.py checks
       it). casadi-pip installs CasADi (with IPOPT) from PyPI: with rosdep on Ubuntu 24.04
       set PIP_BREAK_SYSTEM_PACKAGES=1 (README, "Stock install"). -->
  <buildtool_depend>python3-setuptools</buildtool_depend>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>tss_msgs</exec_depend>
  <exec_depend>tss_common</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>casadi-pip</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
