# Task pick-step variant: crease's pick (pipelines/tasks/pick.yaml) pressing 10 N, not 2 N, before
# the jaws close where the view shows the open fingers landing on cloth (grasp_waypoints
# landing_press_force, beyond the paper: the cloud under either finger's pad lies less than 1 cm
# below the target). At 2 N such fingers stop on the pile and the pads close over the crest's top
# alone; at 10 N the tips sink in and the pads take the layers under it. The target is the one the
# paper's rule chose: only the press changes. Re-judged on recorded picks whose fingers landed
# (docs/09, "Press where the fingers land"): 9 of 16 that slipped hold, none of 53 that held slips.
crease: 1
name: task_pick_press_landing
description: crease's pick pressing 10 N where the open fingers land on cloth, planned for the Baxter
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
    params: {landing_press_force: 10.0}
