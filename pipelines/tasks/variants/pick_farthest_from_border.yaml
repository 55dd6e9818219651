# Task pick-step variant (from pipelines/bench/variants/bin_farthest_from_border.yaml): the bin segmenter and the region baseline `farthest_from_border`, no wrinkle cues.
crease: 1
name: task_pick_farthest_from_border
description: bin picking with the farthest_from_border region baseline, planned for the Baxter
robot:
  plugin: baxter
sensor:
  plugin: picoflexx
  params: {scene: bin, cloth: towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: bin
  - id: select
    plugin: farthest_from_border
  - id: execute
    plugin: grasp_waypoints
