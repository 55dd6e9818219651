# Ablation: the paper's recovery pipeline without the convexity cue (its gate at -1 passes every point).
crease: 1
name: recovery_no_convexity
description: the paper's recovery pipeline without the convexity cue, judged in simulation
source:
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
  - id: judge
    plugin: grasp_judge
