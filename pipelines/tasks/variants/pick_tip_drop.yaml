# Task pick-step variant: crease's pick (pipelines/tasks/pick.yaml) with highest_above_floor's
# finger check (min_tip_drop, beyond the paper): of the candidates within 2 cm of the highest, those
# whose two open fingers can each go 1 cm below the target before they touch the cloth seen under
# their pads go first. Fingers that land on the pile stop at the press force above the planned
# depth and the pads close over the crest's top alone: over 410 recorded bin picks, 60 of 142 whose
# view put a finger on the cloth within 1 cm slipped or closed on nothing, 15 of 268 of the others
# (docs/09, "Where the fingers land").
crease: 1
name: task_pick_tip_drop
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
    params: {min_tip_drop: 0.01, tip_drop_within: 0.02}
  - id: fallback
    plugin: centroid
    fallback_for: select
  - id: execute
    plugin: grasp_waypoints
