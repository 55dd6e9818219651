# Bin picking on a live PicoFlexx (pico_flexx_driver publishing /pico_flexx/points), the grasp
# published on /crease/grasp (PoseStamped) and /crease/grasp_candidates (PoseArray), frame after
# frame until the topic goes quiet. With a master running:
#   roslaunch pico_flexx_driver pico_flexx_driver.launch   (or: rosbag play recording.bag)
#   crease run pipelines/ros/bin_picking_live.yaml --output out/live
crease: 1
name: ros_bin_picking_live
description: bin picking on a live PointCloud2 topic, grasps published on ROS 1
sensor:
  plugin: ros_topic
  params: {topic: /pico_flexx/points, timeout: 10}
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
