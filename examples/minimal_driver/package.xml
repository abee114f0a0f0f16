<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hopper_example_driver</name>
  <version>0.1.0</version>
  <description>Minimal example robot-interface backend for the hopper plant node.</description>
  <maintainer email="hopper@example.org">hopper maintainers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>hopper_msgs</exec_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
