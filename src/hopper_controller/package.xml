<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hopper_controller</name>
  <version>0.1.0</version>
  <description>Impedance controller with alpha modulation (Eq. 15-25) and toe reference (Eq. 26-27) for a monopod hopper.</description>
  <maintainer email="hopper@example.org">hopper maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>hopper_msgs</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
