# Task recover-step variant (from pipelines/bench/variants/recovery_no_convexity.yaml), planned for the Baxter
# (no judge: `crease task` executes the push in its world). Ablation: the convexity cue off (its gate at -1 passes every point).
crease: 1
name: task_recover_no_convexity
description: the paper's recovery pipeline without the convexity cue, planned for the Baxter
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
      entropy: {threshold: 0.75, min_convexity: -1}
  - include: ../../common/wrinkle_grasps.yaml
  - id: select
    plugin: farthest_from_drum_centre
  - id: execute
    plugin: grasp_waypoints
    params: {task: recovery}
