# Baseline for the judged benchmark: the bin segmenter and the `centroid` selector, no wrinkle cues.
crease: 1
name: sim_baseline_centroid
description: centroid baseline on simulated bin scenes, judged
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
