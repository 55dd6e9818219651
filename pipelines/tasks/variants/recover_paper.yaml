# Task recover-step variant (from pipelines/bench/variants/recovery_paper.yaml), planned for the Baxter
# (no judge: `crease task` executes the push in its world). As published: wrinkle paths, the pose farthest from the drum centre, no fallback.
crease: 1
name: task_recover_paper
description: the paper's recovery pipeline, planned for the Baxter
robot:
  plugin: baxter
sensor:
  plugin: picoflexx
  params: {scene: drum, cloth: small_towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: drum_registration
    params: {model: sim_machine}
  - include: ../../common/cues.yaml
    params:
      entropy: {threshold: 0.75}
  - include: ../../common/wrinkle_grasps.yaml
  - id: select
    plugin: farthest_from_drum_centre
    params: {avoid_ring: false}   # as published: no door ring check
  - id: execute
    plugin: grasp_waypoints
    params: {task: recovery}
