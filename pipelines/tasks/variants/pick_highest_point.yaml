# Task pick-step variant (from pipelines/bench/variants/bin_highest_point.yaml): the bin segmenter and the region baseline `highest_point`, no wrinkle cues.
crease: 1
name: task_pick_highest_point
description: bin picking with the highest_point region baseline, planned for the Baxter
robot:
  plugin: baxter
sensor:
  plugin: picoflexx
  params: {scene: bin, cloth: towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: bin
  - id: select
    plugin: highest_point
  - id: execute
    plugin: grasp_waypoints
