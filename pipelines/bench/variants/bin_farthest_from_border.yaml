# Graspability suite variant: the bin segmenter and the region baseline `farthest_from_border`, no wrinkle cues.
crease: 1
name: bin_farthest_from_border
description: bin picking with the farthest_from_border region baseline, judged in simulation
source:
  plugin: picoflexx
  params: {scene: bin, cloth: towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: bin
  - id: select
    plugin: farthest_from_border
  - id: judge
    plugin: grasp_judge
