# Task pick-step variant (from pipelines/bench/variants/bin_centroid.yaml): the bin segmenter and the region baseline `centroid`, no wrinkle cues.
crease: 1
name: task_pick_centroid
description: bin picking with the centroid region baseline, planned for the Baxter
robot:
  plugin: baxter
sensor:
  plugin: picoflexx
  params: {scene: bin, cloth: towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: bin
  - id: select
    plugin: centroid
  - id: execute
    plugin: grasp_waypoints
