cmake_minimum_required(VERSION 3.8)
project(swarm_interfaces)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/LedColour.msg"
  "msg/CameraScan.msg"
  "msg/Proximity.msg"
  "msg/WheelSpeeds.msg"
  "msg/ControllerStatus.msg"
  "msg/RobotState.msg"
  "msg/SwarmState.msg"
  "srv/ResetWorld.srv"
  DEPENDENCIES std_msgs geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
