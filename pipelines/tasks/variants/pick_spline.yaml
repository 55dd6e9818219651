# Task pick-step variant: crease's pick (pipelines/tasks/pick.yaml) as it was until session 16,
# the jaws closing across the spline's tangent (spline_frames `sliding: spline`, the paper's
# frame) instead of across the local ridge crest. For comparisons with the default (docs/09).
crease: 1
name: task_pick_spline
description: crease's pick with the sliding axis along the spline's tangent (the paper's frame), planned for the Baxter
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
      poses: {sliding: spline}
  - id: select
    plugin: highest_above_floor
  - id: fallback
    plugin: centroid
    fallback_for: select
  - id: execute
    plugin: grasp_waypoints
