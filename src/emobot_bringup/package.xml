<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>emobot_bringup</name>
  <version>0.1.0</version>
  <description>Starts the EMOBOT node graph as separate processes, supervises it and shows it live.</description>
  <maintainer email="emobot@example.org">EMOBOT developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>emobot_common</exec_depend>
  <exec_depend>emobot_sim</exec_depend>
  <exec_depend>emobot_sensors</exec_depend>
  <exec_depend>emobot_ivs</exec_depend>
  <exec_depend>emobot_selector</exec_depend>
  <exec_depend>emobot_behaviours</exec_depend>
  <exec_depend>emobot_driver</exec_depend>
  <exec_depend>emobot_bag</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>emobot_interfaces</exec_depend>
  <!-- the live Foxglove view (foxglove_node.py) -->
  <exec_depend>python3-foxglove-sdk-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
