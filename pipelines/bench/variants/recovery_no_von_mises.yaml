# Ablation: the paper's recovery pipeline with the Von Mises term switched off (kappa 0: every turn
# angle weighs the same, so paths grow by intensity alone).
crease: 1
name: recovery_no_von_mises
description: the paper's recovery pipeline without the Von Mises path term, judged in simulation
source:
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
  - id: judge
    plugin: grasp_judge
