# Bin picking, judged in simulation, with the grasp executed by the Baxter right arm: the
# grasp_waypoints planner tracks pre-grasp, grasp and the 1 m lift with the task-priority
# controller (robots/baxter/baxter.yaml, plugins/planners/grasp_waypoints/task_priority.yaml).
crease: 1
name: sim_bin_picking_execute
description: bin picking in simulation, judged, with the Baxter arm's joint trajectory
source:
  plugin: picoflexx
  params: {scene: bin, cloth: towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: bin
  - include: ../common/cues.yaml
    params:
      entropy: {threshold: 0.65}
  - include: ../common/wrinkle_grasps.yaml
  - id: select
    plugin: highest_above_floor
  - id: execute
    plugin: grasp_waypoints
  - id: judge
    plugin: grasp_judge
