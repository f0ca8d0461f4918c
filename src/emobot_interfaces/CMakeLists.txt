cmake_minimum_required(VERSION 3.16)
project(emobot_interfaces NONE)

# Only messages: the C and C++ type supports compile their generated sources.
enable_language(C CXX)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/SensorFrame.msg"
  "msg/VirtualSensors.msg"
  "msg/InternalValues.msg"
  "msg/Selection.msg"
  "msg/Contacts.msg"
  DEPENDENCIES std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
