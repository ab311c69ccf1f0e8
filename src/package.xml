<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- Python dependencies that have no rosdep key come from PyPI (setup.py / pyproject.toml, pinned in
     constraints.txt); their rosdep "-pip" keys are used where rosdistro has one. -->
<package format="3">
  <name>marsupial</name>
  <version>0.1.0</version>
  <description>Marsupial UGV-UAV teams: the marsupial command, mission files, the launcher and supervisor, the mission executor, MCAP recording and its analysis, navigation, the paper experiment, the Foxglove live view.</description>
  <maintainer email="maintainers@marsupial.invalid">Marsupial maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>marsupial_core</exec_depend>
  <exec_depend>marsupial_ros</exec_depend>
  <exec_depend>tether_localizer</exec_depend>
  <exec_depend>ugv_carrier</exec_depend>
  <exec_depend>tether_planner</exec_depend>
  <exec_depend>marsupial_sim</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rmw_fastrtps_cpp</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>mcap-ros2-support</exec_depend>
  <!-- the live view: foxglove-sdk from PyPI (no rosdep key) -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-pytest-timeout</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-websockets</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
