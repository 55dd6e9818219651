# Task recover-step variant (from pipelines/bench/variants/recovery_highest_point.yaml), planned for the Baxter
# (no judge: `crease task` executes the push in its world). The region baseline `highest_point` on the misplaced points (its "floor" is the machine front), no wrinkle cues.
crease: 1
name: task_recover_highest_point
description: washing-machine recovery with the highest_point region baseline, planned for the Baxter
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
    plugin: highest_point
  - id: execute
    plugin: grasp_waypoints
    params: {task: recovery}
