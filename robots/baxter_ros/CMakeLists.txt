# The `baxter_ros` robot plugin: the Baxter of robots/baxter, driven over the Baxter SDK's ROS 1
# topics. Only with the ROS 1 plugins (plugins/ros1).
if(NOT CREASE_HAVE_ROS1)
  return()
endif()
crease_add_plugin(NAME baxter_ros KIND robot SOURCES baxter_ros_robot.cpp baxter_ros_driver.cpp LIBRARIES crease::ros1)
target_include_directories(crease_robot_baxter_ros PRIVATE ${PROJECT_SOURCE_DIR}/robots/baxter)
