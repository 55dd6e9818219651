# Bin picking in the simulated world, judged: a Bullet cloth dropped in a bin, seen by the
# PicoFlexx model, the paper's perception, then the grasp replayed by the judge (success = the
# cloth leaves the bin with the gripper). To run on recordings instead, set `replay:` (and drop
# the judge, which needs a simulated scene).
crease: 1
name: sim_bin_picking
description: the bin-picking pipeline on simulated scenes, each grasp judged in simulation
source:
  plugin: picoflexx
  params: {scene: bin, cloth: towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: bin
  - include: ../common/cues.yaml
    params:
      entropy: {threshold: 0.65}
  - include: ../common/wrinkle_grasps.yaml
  - id: select
    plugin: highest_above_floor
  - id: judge
    plugin: grasp_judge
