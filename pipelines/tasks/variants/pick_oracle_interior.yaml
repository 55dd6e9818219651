# Task pick-step variant, a measuring instrument (reads the simulator's truth; no robot could run
# it): crease's pick with sheet_interior_oracle after the selector, which passes over
# candidates whose target lies within 6 cm of its sheet's edge (at most 2 cm lower than the
# selector's choice). Picks there slip 30% of the time against 9%, and their loads hang out of
# the door 35% of the time against 13% (docs/09, "Where on the sheet the picks pinch"), and no
# cue in the view separates them: a loop run with it says what a perfect edge cue is worth.
crease: 1
name: task_pick_oracle_interior
description: crease's pick, candidates near a sheet's edge passed over by the simulator's truth (measurement only)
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
  - id: oracle
    plugin: sheet_interior_oracle
  - id: execute
    plugin: grasp_waypoints
