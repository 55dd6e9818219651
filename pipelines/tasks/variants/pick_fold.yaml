# Task pick-step variant: crease's pick with the fold check: of the candidates within 1 cm of the
# highest, the one whose cloth drops away most on both sides across the open jaws goes first
# (highest_above_floor `fold_within`; docs/09, "A fold between the pads").
crease: 1
name: task_pick_fold
description: bin picking, planned for the Baxter (a task's pick step)
robot:
  plugin: baxter
sensor:
  plugin: picoflexx
  params: {scene: bin, cloth: towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: bin
    params: {bin_length: 0.54, bin_width: 0.42, bin_depth: 0.10}
  - include: ../../common/cues.yaml
    params:
      entropy: {threshold: 0.65}
  - include: ../../common/wrinkle_grasps.yaml
    params:
      poses: {sliding: ridge}
  - id: select
    plugin: highest_above_floor
    params: {fold_within: 0.01}
  - id: fallback
    plugin: centroid
    fallback_for: select
  - id: execute
    plugin: grasp_waypoints
