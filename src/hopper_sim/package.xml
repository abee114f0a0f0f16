<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hopper_sim</name>
  <version>0.1.0</version>
  <description>Simulated monopod hopper (Eq. 11-12), robot-interface node, offline closed loop, bags and analysis.</description>
  <maintainer email="hopper@example.org">hopper maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>hopper_msgs</exec_depend>
  <exec_depend>hopper_controller</exec_depend>
  <exec_depend>hopper_hardware</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>  <!-- the plant is a lifecycle node (rclpy.lifecycle) -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-sympy</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <!-- launch/hopper.launch.py -->
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <!-- rosbags (bag writing and reading) has no rosdep key: pip install rosbags==0.11.9 -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
