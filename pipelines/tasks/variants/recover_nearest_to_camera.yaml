# Task recover-step variant (from pipelines/sim/baseline_nearest_to_camera.yaml), planned for the Baxter
# (no judge: `crease task` executes the push in its world). The baseline: the misplaced point nearest the camera.
crease: 1
name: task_recover_nearest_to_camera
description: washing-machine recovery, the misplaced point nearest the camera, planned for the Baxter
robot:
  plugin: baxter
sensor:
  plugin: picoflexx
  params: {scene: drum, cloth: small_towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: drum_registration
    params: {model: sim_machine}
  - id: select
    plugin: nearest_to_camera
  - id: execute
    plugin: grasp_waypoints
    params: {task: recovery}
