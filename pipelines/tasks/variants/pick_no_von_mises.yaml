# Task pick-step variant, from pipelines/bench/variants/bin_no_von_mises.yaml, planned for the Baxter
# (no judge: `crease task` executes the grasp in its world).
# Ablation: the paper's bin pipeline with the Von Mises term switched off (kappa 0: every turn
# angle weighs the same, so paths grow by intensity alone).
crease: 1
name: task_pick_no_von_mises
description: the paper's bin pipeline without the Von Mises path term, planned for the Baxter
robot:
  plugin: baxter
sensor:
  plugin: picoflexx
  params: {scene: bin, cloth: towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: bin
  - include: ../../common/cues.yaml
    params:
      entropy: {threshold: 0.65}
  - include: ../../common/wrinkle_grasps.yaml
    params:
      paths: {kappa: 0}
  - id: select
    plugin: highest_above_floor
    params: {avoid_walls: false}
  - id: execute
    plugin: grasp_waypoints
