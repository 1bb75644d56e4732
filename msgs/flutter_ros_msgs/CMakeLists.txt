cmake_minimum_required(VERSION 3.16)
project(flutter_ros_msgs NONE)

# Built from the PyPI wheels of ROS 2 Jazzy (docs/ROS.md, "The message package"): C is
# needed by the generated type support, C++ by rosidl's C++ generator.
enable_language(C CXX)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/FlutterMargin.msg"
  "msg/AirData.msg"
  DEPENDENCIES std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
