# Ablation: the paper's bin pipeline with the Von Mises term switched off (kappa 0: every turn
# angle weighs the same, so paths grow by intensity alone).
crease: 1
name: bin_no_von_mises
description: the paper's bin pipeline without the Von Mises path term, judged in simulation
source:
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
  - id: judge
    plugin: grasp_judge
