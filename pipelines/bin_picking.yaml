# Bin picking (the paper, sections III-A/B): find the bin, compute the entropy map, grow wrinkle
# paths, fit splines, one frame per control node, pick the frame highest above the bin floor.
# Default input: the built-in procedural scene; `crease run ... --input FILE|DIR` reads clouds.
crease: 1
name: bin_picking
description: grasp the most prominent wrinkle of the clothes in a bin
source:
  plugin: synthetic_bin
  params: {seed: 7}
stages:
  - id: segment
    plugin: bin
  - include: common/cues.yaml
    params:
      entropy: {threshold: 0.65}
  - include: common/wrinkle_grasps.yaml
  - id: select
    plugin: highest_above_floor
  # A cloth with no wrinkle worth grasping (one thin cloth lying flat) is still grasped: at its
  # centroid (mid-cloth, clear of the walls), in place of the selector (its result says `fallback`).
  - id: fallback
    plugin: centroid
    fallback_for: select
