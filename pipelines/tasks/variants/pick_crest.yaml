# Task pick-step variant: crease's pick with the crest check: candidates whose cloth curves down across
# the jaws by less than 40/m rank after those that curve more (highest_above_floor
# `min_crest_curvature`; docs/09, "Flat targets").
crease: 1
name: task_pick_crest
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
    params: {min_crest_curvature: 40}
  - id: fallback
    plugin: centroid
    fallback_for: select
  - id: execute
    plugin: grasp_waypoints
