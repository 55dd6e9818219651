# Bin picking, judged in simulation, with the grasp executed by the Baxter right arm: the
# grasp_waypoints planner tracks pre-grasp, grasp and the lift (the robot's: 0.6 m, what Baxter's
# reach allows) with the task-priority controller (robots/baxter/baxter.yaml,
# plugins/planners/grasp_waypoints/task_priority.yaml).
crease: 1
name: sim_bin_picking_execute
description: bin picking in simulation, judged, with the Baxter arm's joint trajectory
# The arm (kinematics, gripper, observation pose, hand-eye) and the camera, as plugins.
robot:
  plugin: baxter
sensor:
  plugin: picoflexx
  params: {scene: bin, cloth: towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: bin
    # The simulated bin (0.50 x 0.38 m inside, 2 cm walls, 0.10 m from rim to floor): a side
    # that cloth hides is placed from the opposite one, and a floor that cloth covers from the rim.
    params: {bin_length: 0.54, bin_width: 0.42, bin_depth: 0.10}
  - include: ../common/cues.yaml
    params:
      entropy: {threshold: 0.65}
  - include: ../common/wrinkle_grasps.yaml
  - id: select
    plugin: highest_above_floor
  # A cloth with no wrinkle worth grasping (one thin cloth lying flat) is still grasped: at its
  # centroid (mid-cloth, clear of the walls), in place of the selector (its result says `fallback`).
  - id: fallback
    plugin: centroid
    fallback_for: select
  - id: execute
    plugin: grasp_waypoints
  - id: judge
    plugin: grasp_judge
