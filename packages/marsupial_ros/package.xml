<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- Python dependencies that have no rosdep key come from PyPI (setup.py / pyproject.toml, pinned in
     constraints.txt); their rosdep "-pip" keys are used where rosdistro has one. -->
<package format="3">
  <name>marsupial_ros</name>
  <version>0.1.0</version>
  <description>The thin ROS 2 layer every marsupial node shares: the Jazzy init/spin/shutdown pattern, diagnostics, message adapters for the core's types.</description>
  <maintainer email="maintainers@marsupial.invalid">Marsupial maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>marsupial_core</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rmw_fastrtps_cpp</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
