# Task pick-step variant, from pipelines/bench/variants/bin_no_convexity.yaml, planned for the Baxter
# (no judge: `crease task` executes the grasp in its world).
# Ablation: the paper's bin pipeline without the convexity cue (its gate at -1 passes every point).
crease: 1
name: task_pick_no_convexity
description: the paper's bin pipeline without the convexity cue, planned for the Baxter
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
      entropy: {threshold: 0.65, min_convexity: -1}
  - include: ../../common/wrinkle_grasps.yaml
  - id: select
    plugin: highest_above_floor
    params: {avoid_walls: false}
  - id: execute
    plugin: grasp_waypoints
