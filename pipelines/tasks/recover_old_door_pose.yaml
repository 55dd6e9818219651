# The door step of a task: register the machine, find the cloth left hanging, select (the
# paper's rule; the misplaced point nearest the camera when the wrinkle pipeline finds no
# candidate) and plan the Baxter's push toward the perceived drum centre. No judge (see pick.yaml).
crease: 1
name: task_recover
description: washing-machine recovery, planned for the Baxter (a task's recover step)
robot:
  plugin: baxter
  params: {observe_door_joints: [-1.295, 0.482, 0.571, 2.427, -0.825, -0.692, -1.663]}   # the door pose before 2026-12-18
sensor:
  plugin: picoflexx
  params: {scene: drum, cloth: small_towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: drum_registration
    params: {model: sim_machine}
  - include: ../common/cues.yaml
    params:
      entropy: {threshold: 0.75}
  - include: ../common/wrinkle_grasps.yaml
  - id: select
    plugin: farthest_from_drum_centre
  - id: fallback
    plugin: nearest_to_camera
    fallback_for: select
  - id: execute
    plugin: grasp_waypoints
    params: {task: recovery}
