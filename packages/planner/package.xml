<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- Python dependencies that have no rosdep key come from PyPI (setup.py / pyproject.toml, pinned in
     constraints.txt); their rosdep "-pip" keys are used where rosdistro has one. -->
<package format="3">
  <name>tether_planner</name>
  <version>0.1.0</version>
  <description>Tether-aware OMPL planning for a UAV and a UGV-UAV marsupial team, with benchmarking.</description>
  <maintainer email="maintainers@marsupial.invalid">Marsupial maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>marsupial_core</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rmw_fastrtps_cpp</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <!-- the OMPL 2.x Python bindings: the PyPI wheel `ompl>=2,<3` (rosdep's `ompl` is the C++ library, without them) -->
  <exec_depend>ompl</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
