<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>emobot_ivs</name>
  <version>0.1.0</version>
  <description>The EMOBOT internal value system: drives and emotions.</description>
  <maintainer email="emobot@example.org">EMOBOT developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>emobot_interfaces</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>emobot_common</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
