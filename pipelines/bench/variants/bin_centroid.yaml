# Graspability suite variant: the bin segmenter and the region baseline `centroid`, no wrinkle cues.
crease: 1
name: bin_centroid
description: bin picking with the centroid region baseline, judged in simulation
source:
  plugin: picoflexx
  params: {scene: bin, cloth: towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: bin
  - id: select
    plugin: centroid
  - id: judge
    plugin: grasp_judge
