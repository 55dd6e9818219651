# Task pick-step variant: crease's pick (pipelines/tasks/pick.yaml) pressing 5 N into the pile
# before the jaws close, not the default 2 N. On a pile top the tips sink a few mm further and
# take more of the layers under the crest between the pads (test
# GraspJudge.AHarderPressSinksTheTipsIntoThePile); on the last flat cloths they are on the floor
# either way. In the loop on seeds 311-320: 6.4 grasps against 7.0, not significant (docs/09;
# measured when crease's pick closed across the spline's tangent, before `sliding: ridge`).
crease: 1
name: task_pick_press5
description: crease's pick pressing 5 N before closing, planned for the Baxter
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
    params: {press_force: 5.0}
