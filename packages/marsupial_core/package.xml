<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- Python dependencies that have no rosdep key come from PyPI (setup.py / pyproject.toml, pinned in
     constraints.txt); their rosdep "-pip" keys are used where rosdistro has one. -->
<package format="3">
  <name>marsupial_core</name>
  <version>0.1.0</version>
  <description>The ground floor of marsupial: rigid transforms, frame and point conventions, the world format, the tether reading and its /tether/state codec, field-named validators. No ROS, no pybullet.</description>
  <maintainer email="maintainers@marsupial.invalid">Marsupial maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
