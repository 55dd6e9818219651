# Task recover-step variant (from pipelines/bench/variants/recovery_no_von_mises.yaml), planned for the Baxter
# (no judge: `crease task` executes the push in its world). Ablation: the Von Mises term off (kappa 0: paths grow by intensity alone).
crease: 1
name: task_recover_no_von_mises
description: the paper's recovery pipeline without the Von Mises path term, planned for the Baxter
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
    params:
      paths: {kappa: 0}
  - id: select
    plugin: farthest_from_drum_centre
  - id: execute
    plugin: grasp_waypoints
    params: {task: recovery}
