<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>emobot_selector</name>
  <version>0.1.0</version>
  <description>The EMOBOT action-selection matrix, its reinforcement learning and the human trainer reward.</description>
  <maintainer email="emobot@example.org">EMOBOT developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>emobot_interfaces</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>emobot_common</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
