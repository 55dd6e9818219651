# Graspability suite variant: the bin segmenter and the region baseline `highest_point`, no wrinkle cues.
crease: 1
name: bin_highest_point
description: bin picking with the highest_point region baseline, judged in simulation
source:
  plugin: picoflexx
  params: {scene: bin, cloth: towel, seed: 1, frames: 1}
stages:
  - id: segment
    plugin: bin
  - id: select
    plugin: highest_point
  - id: judge
    plugin: grasp_judge
