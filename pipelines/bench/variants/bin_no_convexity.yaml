# Ablation: the paper's bin pipeline without the convexity cue (its gate at -1 passes every point).
crease: 1
name: bin_no_convexity
description: the paper's bin pipeline without the convexity cue, judged in simulation
source:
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
  - id: judge
    plugin: grasp_judge
