# Task recover-step variant (from pipelines/bench/variants/recovery_farthest_from_border.yaml), planned for the Baxter
# (no judge: `crease task` executes the push in its world). The region baseline `farthest_from_border` on the misplaced points (its "floor" is the machine front), no wrinkle cues.
crease: 1
name: task_recover_farthest_from_border
description: washing-machine recovery with the farthest_from_border region baseline, planned for the Baxter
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
    plugin: farthest_from_border
  - id: execute
    plugin: grasp_waypoints
    params: {task: recovery}
