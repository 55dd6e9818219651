# Baseline for the judged benchmark: the bin segmenter and the `highest_point` selector, no wrinkle cues.
crease: 1
name: sim_baseline_highest_point
description: highest_point baseline on simulated bin scenes, judged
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
