# Task pick-step variant, from pipelines/bench/variants/bin_paper.yaml, planned for the Baxter
# (no judge: `crease task` executes the grasp in its world).
# The paper's bin pipeline as published: the candidate farthest above the floor, with no check
# that the open jaws clear the bin walls (crease's default pipeline adds that check).
crease: 1
name: task_pick_paper
description: the paper's bin-picking pipeline without crease's wall check, planned for the Baxter
robot:
  plugin: baxter
sensor:
  plugin: picoflexx
  params: {scene: bin, cloth: towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: bin
  - include: ../../common/cues.yaml
    params:
      entropy: {threshold: 0.65}
  - include: ../../common/wrinkle_grasps.yaml
  - id: select
    plugin: highest_above_floor
    params: {avoid_walls: false}
  - id: execute
    plugin: grasp_waypoints
