# Bin picking on PicoFlexx frames replayed from a ROS 1 bag (pico_flexx_driver's
# /pico_flexx/points), the chosen grasp published as geometry_msgs/PoseStamped on /crease/grasp
# and the candidates as a PoseArray. Reads the bag as a file: no master needed but for the
# publisher. `crease run pipelines/ros/bin_picking_rosbag.yaml --input recording.bag`
crease: 1
name: ros_bin_picking_rosbag
description: bin picking on a bag of PicoFlexx PointCloud2 frames, grasps published on ROS 1
sensor:
  plugin: rosbag
  params: {path: recording.bag}   # --input replaces it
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
