<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tss_bringup</name>
  <version>0.1.0</version>
  <description>Mission runner, MCAP bag recorder, replay and report of the tethered-satellite mission simulator; launch files and parameter files.</description>
  <maintainer email="maintainers@tss-sim.org">TSS simulator maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Every key is what the package's modules import (tests/test_package_deps.py checks
       it). The -pip keys and mcap-ros2-support (which brings mcap and zstandard) install
       from PyPI: with rosdep on Ubuntu 24.04 set PIP_BREAK_SYSTEM_PACKAGES=1 (README,
       "Stock install"). The live view's foxglove-sdk has no rosdep key: pip install it
       (README, "Viewers"). -->
  <buildtool_depend>python3-setuptools</buildtool_depend>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>domain_coordinator</exec_depend>
  <!-- imported by name by the recorder and replay (the types of tss_common.ros.TOPICS) -->
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>tss_msgs</exec_depend>
  <exec_depend>tss_common</exec_depend>
  <exec_depend>tss_dynamics</exec_depend>
  <exec_depend>tss_planner</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>mcap-ros2-support</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <!-- ./tss sweep also needs dask[distributed] and pyarrow, which have no rosdep key:
       pip install them on a stock install (README, "Sweeps"). -->

  <test_depend>ament_index_python</test_depend>
  <test_depend>builtin_interfaces</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
