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
    # The simulated bin (0.50 x 0.38 m inside, 2 cm walls, 0.10 m from rim to floor): a side
    # that cloth hides is placed from the opposite one, and a floor that cloth covers from the rim.
    params: {bin_length: 0.54, bin_width: 0.42, bin_depth: 0.10}
  - include: ../common/cues.yaml
    params:
      entropy: {threshold: 0.65}
  - include: ../common/wrinkle_grasps.yaml
  - id: select
    plugin: highest_above_floor
  # A cloth with no wrinkle worth grasping (one thin cloth lying flat) is still grasped: at its
  # centroid (mid-cloth, clear of the walls), in place of the selector (its result says `fallback`).
  - id: fallback
    plugin: centroid
    fallback_for: select
  - id: judge
    plugin: grasp_judge
