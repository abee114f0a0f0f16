<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hopper_hardware</name>
  <version>0.1.0</version>
  <description>Hardware driver of the monopod hopper: the robot interface over a serial or UDP link (docs/protocol.md), and the state estimator from leg encoder, load cell and IMU.</description>
  <maintainer email="hopper@example.org">hopper maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>hopper_msgs</exec_depend>
  <exec_depend>python3-serial</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
