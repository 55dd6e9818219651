# Task pick-step variant: crease's pick (pipelines/tasks/pick.yaml) with the jaws closed across the
# local ridge crest (spline_frames `sliding: ridge`) instead of across the spline's tangent.
# A low wave on the last cloths of a bin often runs askew to the path that the supervoxel graph
# grows over it, and jaws closing along a crest pinch the sheet edge-on and slip (docs/09).
crease: 1
name: task_pick_ridge
description: crease's pick with the sliding axis along the local ridge crest, planned for the Baxter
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
  - id: fallback
    plugin: centroid
    fallback_for: select
  - id: execute
    plugin: grasp_waypoints
