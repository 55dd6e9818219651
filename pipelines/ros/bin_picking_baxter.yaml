# Bin picking executed by a real (or any SDK-speaking) Baxter over ROS 1: frames from the live
# PicoFlexx, the grasp published, then pre-grasp, grasp and lift tracked by the task-priority
# controller, whose joint velocities go out as baxter_core_msgs/JointCommand (VELOCITY_MODE) at
# 100 Hz and the gripper's grip/release as EndEffectorCommand. The arm must be enabled and at
# the observation pose (robots/baxter/baxter_defaults.hpp) when the frame is taken.
crease: 1
name: ros_bin_picking_baxter
description: bin picking on a live PicoFlexx, executed by the Baxter over the Baxter SDK topics
robot:
  plugin: baxter_ros
sensor:
  plugin: ros_topic
  params: {topic: /pico_flexx/points, frames: 1, timeout: 20}
stages:
  - id: segment
    plugin: bin
  - include: ../common/cues.yaml
    params:
      entropy: {threshold: 0.65}
  - include: ../common/wrinkle_grasps.yaml
  - id: select
    plugin: highest_above_floor
  - id: fallback
    plugin: centroid
    fallback_for: select
  - id: publish
    plugin: ros_grasp_publisher
  - id: execute
    plugin: grasp_waypoints
